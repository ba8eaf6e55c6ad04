//! JKR adhesive elastic contact (Johnson, Kendall & Roberts 1971, Proc. R. Soc. Lond. A 324:301) on Hertz.
//!
//! With R* (m), E* (Pa) and the work of adhesion w (J/m² = N/m; w = 2γ for two like surfaces of surface
//! energy γ), the contact radius a (m) fixes overlap and force:
//!
//! ```text
//! δ(a) = a²/R* − √(2π w a / E*),      F(a) = 4 E* a³ / (3 R*) − √(8 π w E* a³)   (F > 0 repulsive).
//! ```
//!
//! # Branches
//!
//! dδ/da = 2a/R* − ½ √(2π w / (E* a)) vanishes at a_c = (π w R*² / (8 E*))^{1/3}, where δ has its minimum
//! δ_c = −(3/4) (π² w² R* / E*²)^{1/3}. The edge of the contact is a crack: with the energy release rate
//! G(a, δ) = E* (a²/R* − δ)² / (2π a), equilibrium is G = w, and it is stable when a small advance of the
//! crack (a smaller a) lowers G below w, i.e. ∂G/∂a|_δ > 0. Since ∂G/∂δ|_a < 0 on the adhesive side, along the
//! equilibrium curve dδ/da = −G_a/G_δ has the sign of G_a: under displacement control (the DEM case: δ comes
//! from the positions) the stable branch is the one with dδ/da > 0, a ≥ a_c; the branch a < a_c is unstable
//! (Maugis, Contact, Adhesion and Rupture of Elastic Solids, 2000, ch. 5). Under force control the stable
//! branch is instead dF/da > 0, a > a_F = (9 π w R*² / (8 E*))^{1/3}, where F is minimal,
//! F(a_F) = −(3/2) π w R* (the pull-off force). On a_c < a < a_F the force falls as δ grows.
//!
//! # Hysteresis (what the engine must store)
//!
//! On approach two surfaces meet at δ = 0 and the contact jumps to the stable branch there, with
//! a₀ = (2π w R*² / E*)^{1/3} and an attractive force F = −(4/3) π w R*. On separation the contact follows the
//! stable branch into negative overlap and breaks only at δ_c (a = a_c, F = −(5/6) π w R*). Between δ_c and 0
//! the force therefore depends on the history: the engine keeps a per-contact "bonded" flag, set when δ
//! first reaches 0 and cleared when δ < δ_c, and uses [`jkr_force`] only while it is set.

use crate::contact::normal::NormalForce;
use crate::contact::tangential::mindlin::dashpot;
use crate::world::PairParams;
use std::f64::consts::PI;

/// Overlap at which a JKR contact breaks under displacement control (the minimum of δ(a)).
///
/// `r_eff` R* (m), `e_eff` E* (Pa), `w` work of adhesion (J/m²); returns δ_c (m, ≤ 0).
/// Implements δ_c = −(3/4) (π² w² R* / E*²)^{1/3} (Johnson, Kendall & Roberts 1971; physics.md).
pub fn jkr_break_overlap(r_eff: f64, e_eff: f64, w: f64) -> f64 {
    -0.75 * (PI * PI * w * w * r_eff / (e_eff * e_eff)).cbrt()
}

/// Contact radius of a JKR contact on the displacement-stable branch (a ≥ a_c, dδ/da ≥ 0).
///
/// `delta` overlap δ (m; may be negative down to δ_c), `r_eff` R* (m), `e_eff` E* (Pa), `w` work of adhesion
/// (J/m²); returns a (m), or `None` when δ < δ_c (no contact on that branch).
/// Solves δ = a²/R* − √(2π w a / E*) (Johnson, Kendall & Roberts 1971). With s = √a this is the quartic
/// h(s) = s⁴ − R* K s − R* δ = 0, K = √(2π w / E*), which is convex in s and increasing for s > s_c = √a_c;
/// the wanted root is its largest one. Newton from an upper bound decreases monotonically onto it (convexity);
/// a bisection on [s_c, s_hi] takes over if Newton stalls. The residual |δ(a) − δ| is at rounding level
/// everywhere; the error in a is below 1e-12 relative except within ~1e-6·|δ_c| of δ_c, where the root is
/// double and a is only determined to ~√ε (tested: 1e-6 relative at δ = δ_c).
pub fn jkr_contact_radius(delta: f64, r_eff: f64, e_eff: f64, w: f64) -> Option<f64> {
    let dc = jkr_break_overlap(r_eff, e_eff, w);
    if delta.is_nan() || delta < dc {
        return None;
    }
    let kk = (2.0 * PI * w / e_eff).sqrt();
    let rk = r_eff * kk;
    let rd = r_eff * delta;
    let h = |s: f64| s * s * s * s - rk * s - rd;
    let dh = |s: f64| 4.0 * s * s * s - rk;
    // s_c: minimum of h, s_c³ = R* K / 4.
    let s_c = (0.25 * rk).cbrt();
    if h(s_c) >= 0.0 {
        // δ = δ_c up to rounding (or δ = 0 with w = 0): the root is the minimum itself.
        return Some(s_c * s_c);
    }
    // Upper bound: s⁴ ≥ R*K s + R*δ holds for s ≥ max((2 R*K)^{1/3}, (2 R*|δ|)^{1/4}, s_c).
    let mut s_hi = (2.0 * rk).cbrt().max((2.0 * rd.abs()).sqrt().sqrt()).max(s_c);
    while h(s_hi) < 0.0 {
        s_hi *= 2.0;
    }
    let mut s = s_hi;
    let mut converged = false;
    for _ in 0..100 {
        let d = dh(s);
        if d <= 0.0 {
            break;
        }
        let step = h(s) / d;
        let next = s - step;
        if !(next > s_c && next <= s) {
            // Rounding at the root, or a step out of the bracket: stop Newton here.
            converged = step.abs() <= 1e-15 * s;
            break;
        }
        s = next;
        if step.abs() <= 1e-15 * s {
            converged = true;
            break;
        }
    }
    if !converged {
        let (mut lo, mut hi) = (s_c, s_hi.min(s));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if h(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        s = hi;
    }
    Some(s * s)
}

/// JKR normal force as a function of the contact radius (positive = repulsive).
///
/// `a` contact radius (m), `r_eff` R* (m), `e_eff` E* (Pa), `w` work of adhesion (J/m²); returns F (N).
/// Implements F = 4 E* a³ / (3 R*) − √(8 π w E* a³) (Johnson, Kendall & Roberts 1971).
pub fn jkr_force_of_radius(a: f64, r_eff: f64, e_eff: f64, w: f64) -> f64 {
    let a3 = a * a * a;
    4.0 * e_eff * a3 / (3.0 * r_eff) - (8.0 * PI * w * e_eff * a3).sqrt()
}

/// JKR normal force of a bonded contact at overlap δ, on the displacement-stable branch.
///
/// `delta` overlap δ (m; may be negative down to δ_c), `r_eff` R* (m), `e_eff` E* (Pa), `w` work of adhesion
/// (J/m²); returns F (N, positive = repulsive), or `None` below δ_c (the bond has broken).
/// Implements F(a(δ)) with δ = a²/R* − √(2π w a/E*), F = 4E*a³/(3R*) − √(8π w E* a³) (JKR 1971). Note that at
/// δ = 0 the force is attractive, −(4/3) π w R*: only call this for a contact whose "bonded" flag is set
/// (module doc).
pub fn jkr_force(delta: f64, r_eff: f64, e_eff: f64, w: f64) -> Option<f64> {
    jkr_contact_radius(delta, r_eff, e_eff, w).map(|a| jkr_force_of_radius(a, r_eff, e_eff, w))
}

/// Magnitude of the JKR pull-off force (the most tensile force on the force-controlled branch).
///
/// `r_eff` R* (m), `w` work of adhesion (J/m²); returns (3/2) π w R* (N, ≥ 0; the force is −this).
/// Implements F_pull = (3/2) π w R* (Johnson, Kendall & Roberts 1971).
pub fn jkr_pull_off_force(r_eff: f64, w: f64) -> f64 {
    1.5 * PI * w * r_eff
}

/// The JKR normal force of a bonded contact, as the contact law uses it: F(a(δ)) plus the Hertz dashpot
/// 2 √(5/6) β̃ √(S_n m*) v_n with S_n = 2 E* a (physics.md, "Cohesion"). `overlap` δ (m, ≥ δ_c),
/// `normal_velocity` v_n (m/s, positive approaching), `effective_mass` m* (kg), `effective_radius` R* (m).
#[inline]
pub fn force(
    overlap: f64,
    normal_velocity: f64,
    effective_mass: f64,
    effective_radius: f64,
    p: &PairParams,
) -> NormalForce {
    let (e, w) = (p.e_star, p.work_of_adhesion);
    let a = jkr_contact_radius(overlap, effective_radius, e, w).unwrap_or(0.0);
    let elastic = jkr_force_of_radius(a, effective_radius, e, w);
    let s_n = 2.0 * e * a;
    let eta_n = dashpot(p.normal_damping_factor, s_n, effective_mass);
    NormalForce { total: elastic + eta_n * normal_velocity, elastic, stiffness: s_n }
}

/// δ_c (m, ≤ 0) of a pair: see [`jkr_break_overlap`]; `effective_radius` R* (m), `e_star` E* (Pa), `w` (J/m²).
#[inline]
pub fn break_overlap(effective_radius: f64, e_star: f64, w: f64) -> f64 {
    jkr_break_overlap(effective_radius, e_star, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// δ(a) of the JKR theory (m), for a (m), R* (m), E* (Pa), w (J/m²).
    fn delta_of_a(a: f64, r: f64, e: f64, w: f64) -> f64 {
        a * a / r - (2.0 * PI * w * a / e).sqrt()
    }

    /// Golden-section minimisation of f on [lo, hi]; returns (x_min, f_min).
    fn golden_min(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> (f64, f64) {
        let g = (5.0_f64.sqrt() - 1.0) / 2.0;
        let mut x1 = hi - g * (hi - lo);
        let mut x2 = lo + g * (hi - lo);
        let (mut f1, mut f2) = (f(x1), f(x2));
        for _ in 0..300 {
            if f1 < f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - g * (hi - lo);
                f1 = f(x1);
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + g * (hi - lo);
                f2 = f(x2);
            }
        }
        let x = 0.5 * (lo + hi);
        (x, f(x))
    }

    // A glass-like pair: R* = 5 mm, E* = 25 GPa, w = 0.1 J/m²; and a soft, sticky one.
    const CASES: [(f64, f64, f64); 3] = [(5.0e-3, 25.0e9, 0.1), (1.0e-5, 1.0e7, 0.05), (2.0e-4, 1.0e6, 1.0)];

    #[test]
    fn break_overlap_is_minimum_of_delta() {
        for &(r, e, w) in &CASES {
            let a_c = (PI * w * r * r / (8.0 * e)).cbrt();
            let (a_min, d_min) = golden_min(|a| delta_of_a(a, r, e, w), 0.0, 10.0 * a_c);
            let dc = jkr_break_overlap(r, e, w);
            assert!((d_min / dc - 1.0).abs() < 1e-12, "{d_min} vs {dc}");
            assert!((a_min / a_c - 1.0).abs() < 1e-6);
            // The contact radius at δ_c is a_c.
            let a = jkr_contact_radius(dc, r, e, w).unwrap();
            assert!((a / a_c - 1.0).abs() < 1e-6, "{a} vs {a_c}");
            assert!(jkr_contact_radius(dc * (1.0 + 1e-9), r, e, w).is_none());
        }
    }

    #[test]
    fn contact_radius_solves_the_relation_on_stable_branch() {
        for &(r, e, w) in &CASES {
            let dc = jkr_break_overlap(r, e, w);
            let a_c = (PI * w * r * r / (8.0 * e)).cbrt();
            for i in 0..=200 {
                // From just above δ_c to a large compression.
                let delta = dc + (i as f64 / 20.0).powi(3) * dc.abs() + 1e-9 * dc.abs();
                let a = jkr_contact_radius(delta, r, e, w).unwrap();
                assert!(a >= a_c * (1.0 - 1e-12));
                // Relative residual in a: |δ(a) − δ| / (a · dδ/da) when not at the double root.
                let slope = 2.0 * a / r - 0.5 * (2.0 * PI * w / (e * a)).sqrt();
                let res = (delta_of_a(a, r, e, w) - delta).abs();
                if slope > 1e-3 * a / r {
                    assert!(res / (slope * a) < 1e-12, "delta {delta}: rel. error {}", res / (slope * a));
                }
            }
        }
    }

    #[test]
    fn force_at_zero_overlap_and_at_break() {
        for &(r, e, w) in &CASES {
            let f0 = jkr_force(0.0, r, e, w).unwrap();
            assert!((f0 / (-4.0 / 3.0 * PI * w * r) - 1.0).abs() < 1e-10, "F(0) = {f0}");
            let fc = jkr_force(jkr_break_overlap(r, e, w), r, e, w).unwrap();
            assert!((fc / (-5.0 / 6.0 * PI * w * r) - 1.0).abs() < 1e-9, "F(δ_c) = {fc}");
        }
    }

    #[test]
    fn pull_off_force_is_minimum_of_force() {
        for &(r, e, w) in &CASES {
            let target = -jkr_pull_off_force(r, w);
            let a_c = (PI * w * r * r / (8.0 * e)).cbrt();
            // Directly over a.
            let (_, fmin) = golden_min(|a| jkr_force_of_radius(a, r, e, w), a_c, 10.0 * a_c);
            assert!((fmin / target - 1.0).abs() < 1e-9, "{fmin} vs {target}");
            // Through the solver, over δ ∈ [δ_c, 0].
            let dc = jkr_break_overlap(r, e, w);
            let (_, fmin2) = golden_min(|d| jkr_force(d, r, e, w).unwrap(), dc, 0.0);
            assert!((fmin2 / target - 1.0).abs() < 1e-9, "{fmin2} vs {target}");
        }
    }

    #[test]
    fn zero_adhesion_recovers_hertz() {
        let (r, e): (f64, f64) = (5.0e-3, 25.0e9);
        for &delta in &[1e-9_f64, 1e-6, 2.74e-4] {
            let hertz = 4.0 / 3.0 * e * r.sqrt() * delta.powf(1.5);
            let f = jkr_force(delta, r, e, 0.0).unwrap();
            assert!((f / hertz - 1.0).abs() < 1e-12, "{f} vs {hertz}");
            let f_small = jkr_force(delta, r, e, 1e-12).unwrap();
            assert!((f_small / hertz - 1.0).abs() < 1e-3);
        }
        assert_eq!(jkr_force(0.0, r, e, 0.0), Some(0.0));
        assert!(jkr_force(-1e-12, r, e, 0.0).is_none());
    }

    #[test]
    fn contact_radius_increases_with_overlap() {
        let (r, e, w) = CASES[0];
        let dc = jkr_break_overlap(r, e, w);
        let mut last = f64::NEG_INFINITY;
        for i in 0..=100 {
            let d = dc + i as f64 * 0.1 * dc.abs();
            let a = jkr_contact_radius(d, r, e, w).unwrap();
            assert!(a > last);
            last = a;
        }
    }
}
