//! Hertz normal contact with the LIGGGHTS `hertz` / EDEM Hertz–Mindlin viscous damping, and the "exact"
//! damping factor that gives a requested restitution when the normal force may not pull.
//!
//! # The model
//!
//! During a head-on impact the overlap δ (m) obeys
//!
//! ```text
//! m* δ'' = −k δ^{3/2} − c_n δ',     k = (4/3) E* √R*,
//! c_n = −2 √(5/6) β √(S_n m*),      S_n = 2 E* √(R* δ),
//! ```
//!
//! with m* (kg), E* (Pa), R* (m), β = ln e / √(ln² e + π²) < 0 (dimensionless). Because S_n ∝ δ^{1/2}, the
//! damping force is `−2√(5/6)·β·√(2E*√R*·m*)·δ^{1/4}·δ'`, i.e. `c δ^{1/4} δ'` with the constant
//! `c = −2√(5/6) β √(2 E* √R* m*)` (N s m^{-5/4}). Since `2E*√R* = (3/2) k`,
//! `c = −2 √(5/6) β √(3/2) √(k m*) = −√5 β √(k m*)`.
//!
//! # Nondimensionalisation (restitution depends on the damping factor only)
//!
//! Put δ = L X, t = T τ, with T² = m*/(k √L) and L = v0 T (v0 the approach speed, m/s). Dividing
//! `m* L/T² X'' = −k L^{3/2} X^{3/2} − c L^{1/4} (L/T) X^{1/4} X'` by `m* L/T²` gives
//!
//! ```text
//! X'' = −(k T² √L / m*) X^{3/2} − (c T L^{1/4} / m*) X^{1/4} X'.
//! ```
//!
//! The first coefficient is 1 by the choice of T. The second is `γ = −√5 β √(k/m*) T L^{1/4}`, and
//! `√(k/m*) T L^{1/4} = (k T² √L / m*)^{1/2} = 1`, so `γ = √5 (−β)`. The initial data are X(0) = 0 and
//! X'(0) = v0 T / L = 1. Hence `X'' = −X^{3/2} − γ X^{1/4} X'`, X(0)=0, X'(0)=1: neither the impact speed
//! nor the material enters, and the restitution e = −X'(end) is a function of γ (i.e. of β) alone.
//! (Explicitly T = (m*/k)^{2/5} v0^{−1/5} and L = (m*/k)^{2/5} v0^{4/5}.)

use std::f64::consts::PI;

/// √5, the factor between the damping factor β̃ = −β and the nondimensional damping γ = √5 β̃.
const SQRT_5: f64 = 2.236_067_977_499_79;

/// Largest RK4 step (nondimensional time) away from the ends of the contact.
const H_MAX: f64 = 1.0e-3;
/// Step as a fraction of the time for the overlap to change by itself (X / |X'|): grades the mesh near X = 0.
const C_GRADE: f64 = 0.02;
/// Step as a fraction of the local damping time 1 / (γ X^{1/4}) (stability and accuracy for strong damping).
const C_STIFF: f64 = 0.05;
/// Start time of the numerical integration; before it the two-term series is used.
const TAU_0: f64 = 1.0e-9;
/// The rebound is taken to have reached X = 0 once X is below this (the rest changes X' by about γ X^{5/4}).
const X_END: f64 = 1.0e-15;
/// With tension, a rebound still creeping with P = X' + (4/5) γ X^{5/4} ≥ 0 at this time counts as captured.
const TAU_CAP: f64 = 1.0e6;
/// Safety cap on the number of RK4 steps in one impact.
const MAX_STEPS: usize = 200_000_000;

/// The LIGGGHTS/EDEM damping ratio from a restitution: β = ln e / √(ln² e + π²).
///
/// `e` (dimensionless) in (0, 1]; returns β (dimensionless, ≤ 0). e = 0 gives −1.
/// Source: physics.md "More contact models" (notation), as in LIGGGHTS `hertz` (Tsuji-type damping).
pub fn formula_beta(e: f64) -> f64 {
    -crate::world::damping_factor(e)
}

/// Right-hand side of the nondimensional impact X'' = −X^{3/2} − γ X^{1/4} X' (all dimensionless).
#[inline]
fn accel(x: f64, v: f64, gamma: f64) -> f64 {
    let xp = x.max(0.0);
    let q = xp.sqrt().sqrt();
    -xp * xp.sqrt() - gamma * q * v
}

/// One classical RK4 step of (X, X') over the nondimensional time h.
/// Implements X'' = −X^{3/2} − γ X^{1/4} X' (module doc), all dimensionless.
#[inline]
fn rk4(x: f64, v: f64, h: f64, gamma: f64) -> (f64, f64) {
    let a1 = accel(x, v, gamma);
    let (x2, v2) = (x + 0.5 * h * v, v + 0.5 * h * a1);
    let a2 = accel(x2, v2, gamma);
    let (x3, v3) = (x + 0.5 * h * v2, v + 0.5 * h * a2);
    let a3 = accel(x3, v3, gamma);
    let (x4, v4) = (x + h * v3, v + h * a3);
    let a4 = accel(x4, v4, gamma);
    (x + h / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4), v + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4))
}

/// Nondimensional end-of-contact test function for the no-tension contact: g = X^{5/4} + γ X'.
/// The force X^{3/2} + γ X^{1/4} X' equals X^{1/4} g, so it has the sign of g while X > 0 (dimensionless).
#[inline]
fn no_tension_g(x: f64, v: f64, gamma: f64) -> f64 {
    let xp = x.max(0.0);
    xp * xp.sqrt().sqrt() + gamma * v
}

/// Restitution of the nondimensional Hertz impact with the LIGGGHTS/EDEM damping.
///
/// `gamma` = √5 (−β) (dimensionless, ≥ 0); returns e = −X'(end) (dimensionless, in [0, 1]).
///
/// Integrates X'' = −X^{3/2} − γ X^{1/4} X', X(0) = 0, X'(0) = 1 (module doc; the Hertz law of Hertz 1882 with
/// the damping of Tsuji, Tanaka & Ishida 1992 in the LIGGGHTS form `−2√(5/6) β √(S_n m*) v_n`).
/// The first τ₀ = 1e-9 is covered by the series X = τ − (16/45) γ τ^{9/4}, X' = 1 − (4/5) γ τ^{5/4}; then RK4
/// with a step that is at most 1e-3, at most 2 % of X/|X'| (a graded mesh at both ends, where X^{1/4} is not
/// smooth) and at most 5 % of 1/(γ X^{1/4}).
///
/// * `tension = true`: the contact ends when X returns to 0 (the force may be attractive near the end). Then
///   e = exp(−π β̃/√(1 − β̃²)) exactly, β̃ = γ/√5 (Antypov & Elliott 2011; checked in the tests to 1e-9). For
///   β̃ ≥ 1 (γ ≥ √5) the attraction captures the spheres: the rebound either turns back
///   or creeps towards X = 0 only as τ → ∞ (X ~ τ^{-4}); both return 0 (a creep is declared captured when
///   P = X' + (4/5) γ X^{5/4}, which obeys P' = −X^{3/2} and must be negative for a finite-time separation, is
///   still ≥ 0 at τ = 1e6).
/// * `tension = false`: the contact ends when the total force X^{3/2} + γ X^{1/4} X' first becomes ≤ 0 during
///   the rebound (the force is clamped at 0 from then on, so the spheres leave at that speed); the event is
///   located inside the step by bisection on the step length.
///
/// Accuracy: better than 1e-9 for γ ≤ 10 (checked by halving every step and against the closed form); the
/// cost grows for large γ (about 1 ms at γ = 1, 70 ms at γ = 10, 1 s at γ = 100 in a release build).
pub fn hertz_restitution(gamma: f64, tension: bool) -> f64 {
    integrate_impact(gamma, tension, 1.0)
}

/// [`hertz_restitution`] with every step limit multiplied by `refine` (dimensionless; 1 = default), for
/// convergence checks. Same equation and units as [`hertz_restitution`].
fn integrate_impact(gamma: f64, tension: bool, refine: f64) -> f64 {
    assert!(gamma >= 0.0 && gamma.is_finite(), "gamma must be finite and >= 0");
    let h_max = H_MAX * refine;
    let c_grade = C_GRADE * refine;
    let c_stiff = C_STIFF * refine;
    let tau0 = TAU_0;
    let mut x = tau0 - 16.0 / 45.0 * gamma * tau0.powf(2.25);
    let mut v = 1.0 - 0.8 * gamma * tau0.powf(1.25);
    let mut rebound = false;
    let mut tau = tau0;
    let mut q_max = 0.0_f64;
    for _ in 0..MAX_STEPS {
        let q = x.max(0.0).sqrt().sqrt();
        q_max = q_max.max(q);
        // The local spring period scales as X^{-1/4}: let the largest step grow accordingly in a slow creep.
        let mut h = if q > 0.0 { h_max * (q_max / q).max(1.0) } else { h_max };
        if v.abs() > 0.0 {
            h = h.min(c_grade * x / v.abs());
        }
        let damp_rate = gamma * q;
        if damp_rate > 0.0 {
            h = h.min(c_stiff / damp_rate);
        }
        let (xn, vn) = rk4(x, v, h, gamma);
        if !rebound && vn < 0.0 {
            rebound = true;
        }
        if rebound {
            if !tension && no_tension_g(xn, vn, gamma) <= 0.0 {
                return -locate_no_tension_end(x, v, h, gamma);
            }
            if vn >= 0.0 {
                // Captured by the attractive part of the damping force.
                return 0.0;
            }
            // P = X' + (4/5) γ X^{5/4} obeys P' = −X^{3/2}; once P < 0 the contact must end in finite time. A
            // rebound that still has P ≥ 0 at τ = TAU_CAP is creeping towards X = 0 (X ~ τ^{-4}, P ~ τ^{-5}):
            // asymptotically captured.
            let p = vn + 0.8 * gamma * xn * xn.max(0.0).sqrt().sqrt();
            if tension && p >= 0.0 && tau > TAU_CAP {
                return 0.0;
            }
            if xn <= X_END {
                return -vn;
            }
        }
        x = xn;
        v = vn;
        tau += h;
    }
    panic!("hertz_restitution: no end of contact after {MAX_STEPS} steps (gamma = {gamma})");
}

/// Bisection on the step length h* ∈ (0, h] for the zero of g = X^{5/4} + γ X' after one RK4 step from
/// (x, v); returns X' at the event (all dimensionless). Implements the no-tension end condition of
/// [`hertz_restitution`].
fn locate_no_tension_end(x: f64, v: f64, h: f64, gamma: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, h);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let (xm, vm) = rk4(x, v, mid, gamma);
        if no_tension_g(xm, vm, gamma) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    rk4(x, v, hi, gamma).1
}

/// The "exact" damping factor β̃ = −β ≥ 0 (stored positive) for which a Hertz contact that may not pull
/// rebounds with restitution `e`: `hertz_restitution(√5 β̃, false) == e`.
///
/// `e` (dimensionless) in (0, 1]; returns β̃ (dimensionless, ≥ 0); use β = −β̃ in
/// `c_n = −2√(5/6) β √(S_n m*)`. Source: physics.md "More contact models" ("exact" damping for `hertz`),
/// inverting the nondimensional impact of the module doc.
///
/// * e = 1 returns 0.
/// * e = 0 returns `f64::INFINITY`: for every finite γ the contact rebounds (for large γ the no-tension
///   restitution decays like a constant over γ², the contact creeping back along the zero-force curve), so no
///   finite factor gives e = 0; an infinite factor is the exact answer and makes a caller that cannot use it
///   fail loudly instead of silently getting a finite cap that still bounces. Callers should require e above a
///   floor (LIGGGHTS requires e > 0.05).
/// * e outside [0, 1] or NaN returns NaN.
///
/// Solved by bracketing (doubling from the formula β, whose no-tension restitution is above e) and the Illinois
/// variant of regula falsi, to 1e-13 relative in β̃. Each evaluation is one impact integration; measured in a
/// release build: about 5 ms per call for e = 0.05, 0.02 or 0.01 (β̃ = 1.945, 3.303, 4.807); call it once per
/// material pair, not per contact.
pub fn hertz_exact_damping_factor(e: f64) -> f64 {
    if e.is_nan() || !(0.0..=1.0).contains(&e) {
        return f64::NAN;
    }
    if e == 1.0 {
        return 0.0;
    }
    if e == 0.0 {
        return f64::INFINITY;
    }
    let f = |g: f64| hertz_restitution(g, false) - e;
    let (mut a, mut fa) = (0.0, 1.0 - e);
    let mut b = SQRT_5 * (-formula_beta(e));
    let mut fb = f(b);
    while fb > 0.0 {
        a = b;
        fa = fb;
        b *= 2.0;
        fb = f(b);
    }
    if fb == 0.0 {
        return b / SQRT_5;
    }
    // Illinois regula falsi on [a, b], f(a) > 0 > f(b).
    let mut side = 0i8;
    for _ in 0..200 {
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = f(c);
        if fc == 0.0 || (b - a).abs() <= 1e-13 * b.abs() {
            return c / SQRT_5;
        }
        if fc > 0.0 {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    0.5 * (a + b) / SQRT_5
}

/// Undamped Hertz head-on impact: maximum overlap, maximum force and contact time.
///
/// Inputs: `m_eff` m* (kg), `r_eff` R* (m), `e_eff` E* (Pa), `v` the approach speed, i.e. the relative normal
/// speed of the two surfaces (m/s; 20 m/s for two spheres each moving at 10 m/s towards the other).
/// Returns (δ_max (m), F_max (N), t_c (s)).
///
/// Implements δ_max = (15 m* v² / (16 E* √R*))^{2/5}, F_max = (4/3) E* √R* δ_max^{3/2},
/// t_c = 2.868 (m*² / (R* E*² v))^{1/5} (Hertz 1882; Johnson, Contact Mechanics, 1985, §11.1; physics.md).
/// The constant is used unrounded: t_c = 2 (δ_max / v) ∫₀¹ (1 − s^{5/2})^{−1/2} ds
/// = 2 (15/16)^{2/5} (2/5) B(2/5, 1/2) (m*²/(R* E*² v))^{1/5} = 2.868 265 699 195… (…)^{1/5}.
pub fn hertz_theory(m_eff: f64, r_eff: f64, e_eff: f64, v: f64) -> (f64, f64, f64) {
    const T_C_CONST: f64 = 2.868_265_699_195_331;
    let k = 4.0 / 3.0 * e_eff * r_eff.sqrt();
    let delta_max = (15.0 * m_eff * v * v / (16.0 * e_eff * r_eff.sqrt())).powf(0.4);
    let f_max = k * delta_max.powf(1.5);
    let t_c = T_C_CONST * (m_eff * m_eff / (r_eff * e_eff * e_eff * v)).powf(0.2);
    (delta_max, f_max, t_c)
}

/// Rayleigh time step of a sphere.
///
/// `radius` r (m), `density` ρ (kg/m³), `shear_modulus` G (Pa), `poisson` ν (dimensionless); returns Δt_R (s).
/// Implements Δt_R = π r √(ρ/G) / (0.1631 ν + 0.8766) (the Rayleigh-wave time; physics.md, as LIGGGHTS).
pub fn rayleigh_time_step(radius: f64, density: f64, shear_modulus: f64, poisson: f64) -> f64 {
    PI * radius * (density / shear_modulus).sqrt() / (0.1631 * poisson + 0.8766)
}

/// The damping factor β̃ ≥ 0 of the Hertz law for restitution `e` under the chosen rule (physics.md,
/// "Hertz–Mindlin"): with tension allowed the formula β is exact; without, the integrated
/// [`hertz_exact_damping_factor`]. e = 0 would need infinite damping: it gives critical damping β̃ = 1.
pub fn exact_damping_factor(e: f64, tension: bool) -> f64 {
    if e <= 0.0 {
        return 1.0;
    }
    if tension {
        -formula_beta(e)
    } else {
        hertz_exact_damping_factor(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_damping_is_elastic() {
        for tension in [true, false] {
            let e = hertz_restitution(0.0, tension);
            assert!((e - 1.0).abs() < 1e-9, "e = {e}");
        }
    }

    #[test]
    fn converged_under_step_halving() {
        for &g in &[0.1, 0.5, 1.3, 3.0, 10.0] {
            for tension in [true, false] {
                let a = integrate_impact(g, tension, 1.0);
                let b = integrate_impact(g, tension, 0.5);
                assert!((a - b).abs() < 1e-9, "gamma {g} tension {tension}: {a} vs {b}");
            }
        }
    }

    /// The formula β = ln e/√(ln² e + π²), γ = √5(−β), measured with this code (12 digits):
    /// ```text
    /// e     tension          no tension (force clamped at 0)
    /// 0.1   0.100000000001   0.252729379588
    /// 0.2   0.200000000001   0.324862847955
    /// 0.3   0.300000000001   0.397140499886
    /// 0.4   0.400000000001   0.472013980171
    /// 0.5   0.500000000001   0.550283169627
    /// 0.6   0.600000000001   0.632290516353
    /// 0.7   0.700000000001   0.718201361008
    /// 0.8   0.800000000001   0.808099335254
    /// 0.9   0.900000000000   0.902026068717
    /// ```
    /// With tension the formula is exact, not approximate (Antypov & Elliott 2011, EPL 94:50004, found the
    /// closed-form solution of the Tsuji–Hertz oscillator; Feng 2026, arXiv:2603.27764, generalises it to
    /// F ∝ δ^p with damping ∝ δ^{(p−1)/2}: α = √(2(p+1))·(−ln e)/√(π² + ln² e), √5 β̃ for p = 3/2).
    /// Without tension the contact rebounds above e, by +0.15 at e = 0.1 and +0.002 at e = 0.9.
    #[test]
    fn formula_beta_restitution() {
        for i in 1..=9 {
            let e = i as f64 / 10.0;
            let g = SQRT_5 * (-formula_beta(e));
            let et = hertz_restitution(g, true);
            let en = hertz_restitution(g, false);
            assert!((et - e).abs() < 1e-9, "tension restitution {et} for e {e}");
            assert!(en > e, "no-tension restitution {en} not above e {e}");
        }
    }

    /// With tension, e = exp(−π β̃/√(1 − β̃²)) for β̃ = γ/√5 < 1 (inverse of the formula β), and capture (e = 0)
    /// for β̃ ≥ 1 (the overdamped linear oscillator of the exact mapping).
    #[test]
    fn tension_closed_form_and_capture() {
        for &g in &[0.05, 0.3, 1.0, 1.5, 2.0, 2.2] {
            let b = g / SQRT_5;
            let expect = (-PI * b / (1.0 - b * b).sqrt()).exp();
            let got = hertz_restitution(g, true);
            assert!((got - expect).abs() < 1e-9, "gamma {g}: {got} vs {expect}");
        }
        for &g in &[2.3, 3.0, 10.0] {
            let got = hertz_restitution(g, true);
            assert!(got < 1e-12, "gamma {g}: not captured, e = {got}");
        }
    }

    /// Dimensional damped impact m* δ'' = −(4/3)E*√R* δ^{3/2} + 2√(5/6) β √(2E*√(R*δ) m*) δ' (LIGGGHTS form),
    /// simple fixed-step RK4 with a fine step, no nondimensional scaling: the restitution with tension must not
    /// depend on speed or material and must equal e.
    #[test]
    fn dimensional_damped_impact_with_tension() {
        for &(m, r, e_mod, v, e) in &[(0.0058643, 0.005, 25.0e9, 20.0, 0.5), (1.0e-3, 1.0e-3, 1.0e8, 0.7, 0.3)] {
            let beta = formula_beta(e);
            let k = 4.0 / 3.0 * e_mod * f64::sqrt(r);
            let c = -2.0 * (5.0_f64 / 6.0).sqrt() * beta * (2.0 * e_mod * f64::sqrt(r) * m).sqrt();
            let acc = |d: f64, u: f64| {
                let dp = d.max(0.0);
                (-k * dp.powf(1.5) - c * dp.powf(0.25) * u) / m
            };
            let (_, _, tc) = hertz_theory(m, r, e_mod, v);
            let h = tc * 2e-6;
            let (mut d, mut u) = (0.0, v);
            let mut t = 0.0;
            while t == 0.0 || d > 0.0 {
                let (k1d, k1u) = (u, acc(d, u));
                let (k2d, k2u) = (u + 0.5 * h * k1u, acc(d + 0.5 * h * k1d, u + 0.5 * h * k1u));
                let (k3d, k3u) = (u + 0.5 * h * k2u, acc(d + 0.5 * h * k2d, u + 0.5 * h * k2u));
                let (k4d, k4u) = (u + h * k3u, acc(d + h * k3d, u + h * k3u));
                d += h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
                u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
                t += h;
            }
            let got = -u / v;
            assert!((got - e).abs() < 1e-5, "m {m} v {v}: e {got} vs {e}");
        }
    }

    #[test]
    fn restitution_is_monotonic_in_gamma() {
        for tension in [true, false] {
            let mut last = 1.0 + 1e-12;
            for i in 0..=40 {
                let g = 0.1 * i as f64;
                let e = hertz_restitution(g, tension);
                assert!(e < last || (tension && e < 1e-12), "not decreasing at gamma {g}: {e} >= {last}");
                last = e;
            }
        }
    }

    #[test]
    fn exact_damping_round_trip() {
        assert_eq!(hertz_exact_damping_factor(1.0), 0.0);
        assert_eq!(hertz_exact_damping_factor(0.0), f64::INFINITY);
        assert!(hertz_exact_damping_factor(1.5).is_nan());
        assert!(hertz_exact_damping_factor(-0.1).is_nan());
        let mut last = 0.0;
        for &e in &[0.99, 0.9, 0.8, 0.7, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1, 0.05] {
            let b = hertz_exact_damping_factor(e);
            let back = hertz_restitution(SQRT_5 * b, false);
            eprintln!("e {e}  exact beta~ {b:.9}  formula beta~ {:.9}", -formula_beta(e));
            assert!((back - e).abs() < 1e-9, "e {e}: round trip {back}");
            assert!(b > -formula_beta(e), "exact factor must exceed the formula one");
            assert!(b > last, "factor must grow as e falls");
            last = b;
        }
    }

    /// Dimensional impact m* δ'' = −(4/3) E* √R* δ^{3/2} by RK4 on (δ, δ'), independent of the nondimensional
    /// code; returns (δ_max (m), F_max (N), t_c (s)) for the approach speed v (m/s). The turning point and
    /// the separation are located inside their step by bisection on the step length.
    fn integrate_dimensional(m: f64, r: f64, e: f64, v: f64) -> (f64, f64, f64) {
        let k = 4.0 / 3.0 * e * r.sqrt();
        let step = |d: f64, u: f64, h: f64| {
            let a = |d: f64| -k * d.max(0.0).powf(1.5) / m;
            let (k1d, k1u) = (u, a(d));
            let (k2d, k2u) = (u + 0.5 * h * k1u, a(d + 0.5 * h * k1d));
            let (k3d, k3u) = (u + 0.5 * h * k2u, a(d + 0.5 * h * k2d));
            let (k4d, k4u) = (u + h * k3u, a(d + h * k3d));
            (d + h / 6.0 * (k1d + 2.0 * k2d + 2.0 * k3d + k4d), u + h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u))
        };
        // Bisection for the step length at which component `which` (0: δ, 1: δ') of the state crosses 0.
        let locate = |d: f64, u: f64, h: f64, which: usize| {
            let (mut lo, mut hi) = (0.0, h);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                let s = step(d, u, mid);
                let val = if which == 0 { s.0 } else { s.1 };
                if val <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            (hi, step(d, u, hi))
        };
        let h = 2e-10;
        let (mut t, mut d, mut u) = (0.0, 0.0, v);
        let mut dmax = 0.0;
        loop {
            let (dn, un) = step(d, u, h);
            if u > 0.0 && un <= 0.0 {
                let (_, (dp, _)) = locate(d, u, h, 1);
                dmax = dp;
            }
            if t > 0.0 && dn <= 0.0 {
                let (hs, _) = locate(d, u, h, 0);
                return (dmax, k * dmax.powf(1.5), t + hs);
            }
            t += h;
            d = dn;
            u = un;
        }
    }

    #[test]
    fn chung_ooi_test_1_glass() {
        let (e, nu, rho, r) = (48.0e9, 0.2, 2800.0, 0.010);
        let e_eff = e / (2.0 * (1.0 - nu * nu));
        let r_eff = r / 2.0;
        let m = rho * 4.0 / 3.0 * PI * r * r * r;
        let m_eff = m / 2.0;
        let v = 20.0; // approach speed: each sphere at 10 m/s
        let (dm, fm, tc) = hertz_theory(m_eff, r_eff, e_eff, v);
        let (dn, fn_, tn) = integrate_dimensional(m_eff, r_eff, e_eff, v);
        eprintln!("theory: {dm:e} m {fm:e} N {tc:e} s; numerical: {dn:e} m {fn_:e} N {tn:e} s");
        assert!((dn / dm - 1.0).abs() < 1e-6);
        assert!((fn_ / fm - 1.0).abs() < 1e-6);
        assert!((tn / tc - 1.0).abs() < 1e-5);
        // Published values (physics.md, Chung & Ooi 2011 test 1), 3 significant figures.
        assert!((dm / 274e-6 - 1.0).abs() < 0.002);
        assert!((fm / 10.7e3 - 1.0).abs() < 0.005);
        assert!((tc / 40.3e-6 - 1.0).abs() < 0.002);
        // The 4-digit constant 2.868 agrees with the unrounded one to 1e-4.
        assert!((2.868 / 2.868_265_699_195_331_f64 - 1.0).abs() < 1e-4);
        // With v = 10 m/s (speed of one sphere) the published numbers are not reproduced.
        let (d10, _, _) = hertz_theory(m_eff, r_eff, e_eff, 10.0);
        assert!((d10 / 274e-6 - 1.0).abs() > 0.1);
    }

    #[test]
    fn nondimensional_scales_match_dimensional() {
        // δ_max = L X_max with X_max = (5/4)^{2/5}, L = (m*/k)^{2/5} v^{4/5}.
        let (m, r, e, v): (f64, f64, f64, f64) = (0.005, 0.004, 3.0e9, 2.5);
        let k = 4.0 / 3.0 * e * r.sqrt();
        let l = (m / k).powf(0.4) * v.powf(0.8);
        let (dm, _, _) = hertz_theory(m, r, e, v);
        assert!((dm / (l * 1.25_f64.powf(0.4)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn rayleigh_glass() {
        // G = E / (2 (1 + ν)) = 20 GPa; hand value π·0.01·√(2800/2e10)/(0.1631·0.2 + 0.8766).
        let dt = rayleigh_time_step(0.01, 2800.0, 20.0e9, 0.2);
        let hand = PI * 0.01 * (1.4e-7_f64).sqrt() / 0.90922;
        assert!((dt / hand - 1.0).abs() < 1e-12);
        assert!((dt - 1.2929e-5).abs() < 1e-9, "dt = {dt}");
    }
}
