//! Simplified JKR cohesion (LIGGGHTS `cohesion sjkr`): an attractive normal force k_c·A while two bodies
//! overlap, A the area of the circle in which their surfaces intersect, k_c the cohesion energy density
//! (J/m³ = N/m²). The force magnitude is k_c·A (N), directed so as to pull the bodies together.
//!
//! # The intersection circle of two spheres
//!
//! Spheres of radii r_i, r_j (m) with centres a distance d (m) apart; put the x axis along the line of
//! centres, origin at centre i. Subtracting the sphere equations x² + ρ² = r_i² and (x − d)² + ρ² = r_j² gives
//! the plane of the circle, x = (d² + r_i² − r_j²) / (2d), and its radius ρ² = r_i² − x², i.e.
//!
//! ```text
//! ρ² = [4 d² r_i² − (d² + r_i² − r_j²)²] / (4 d²)
//!    = (r_i + r_j − d)(d + r_j − r_i)(d + r_i − r_j)(d + r_i + r_j) / (4 d²),
//! ```
//!
//! (difference of squares twice), and A = π ρ². The factored form has the overlap δ = r_i + r_j − d as a factor,
//! so it keeps full relative precision for small overlaps.
//!
//! # A sphere on a plane (r_j → ∞)
//!
//! The plane cuts the sphere at distance r − δ from its centre, so ρ² = r² − (r − δ)² = 2 r δ − δ² and
//! A = π (2 r δ − δ²). The sphere formula tends to it: with d = r_i + r_j − δ and r_j → ∞,
//! (d + r_j − r_i) → 2 r_j, (d + r_i − r_j) = 2 r_i − δ, (d + r_i + r_j) → 2 r_j, 4 d² → 4 r_j², leaving δ (2 r_i − δ).

use crate::world::PairParams;
use std::f64::consts::PI;

/// Area of the circle in which the surfaces of two overlapping spheres intersect.
///
/// `distance` centre distance d (m), `r_i`, `r_j` radii (m); returns A (m²). Zero when the spheres do not
/// overlap (d ≥ r_i + r_j), when d = 0, or when one sphere lies inside the other (d ≤ |r_i − r_j|, no
/// intersection circle).
/// Implements A = π (r_i + r_j − d)(d + r_j − r_i)(d + r_i − r_j)(d + r_i + r_j) / (4 d²) (sphere–sphere
/// intersection, module doc; the area LIGGGHTS `cohesion sjkr` multiplies by k_c).
pub fn sjkr_area(distance: f64, r_i: f64, r_j: f64) -> f64 {
    let d = distance;
    if d <= 0.0 || d >= r_i + r_j || d <= (r_i - r_j).abs() {
        return 0.0;
    }
    let rho2 = (r_i + r_j - d) * (d + r_j - r_i) * (d + r_i - r_j) * (d + r_i + r_j) / (4.0 * d * d);
    PI * rho2.max(0.0)
}

/// Area of the circle in which a plane cuts a sphere.
///
/// `overlap` δ = r − (distance from centre to plane) (m), `r` sphere radius (m); returns A (m²). Zero for
/// δ ≤ 0 (no contact) and for δ ≥ 2r (the sphere is entirely behind the plane).
/// Implements A = π (2 r δ − δ²) (plane section of a sphere, module doc).
pub fn sjkr_area_wall(overlap: f64, r: f64) -> f64 {
    if overlap <= 0.0 || overlap >= 2.0 * r {
        return 0.0;
    }
    PI * overlap * (2.0 * r - overlap)
}

/// SJKR cohesive force magnitude (attractive).
///
/// `k_c` cohesion energy density (J/m³ = N/m²), `area` intersection area A (m²); returns k_c·A (N, ≥ 0 for
/// k_c ≥ 0; the caller applies it so that it pulls the bodies together).
/// Implements F_coh = k_c A (LIGGGHTS `cohesion sjkr`; physics.md "Cohesion").
pub fn sjkr_force(k_c: f64, area: f64) -> f64 {
    k_c * area
}

/// Magnitude of the attractive SJKR force on a contact, N: k_c A with A of two spheres of radii `r_i`, `r_j`
/// (m) at overlap `overlap` (m), or of a sphere on a wall when `r_j` is infinite; k_c is the pair's
/// cohesion energy density (J/m³).
#[inline]
pub fn force(overlap: f64, r_i: f64, r_j: f64, p: &PairParams) -> f64 {
    let area = if r_j.is_finite() { sjkr_area(r_i + r_j - overlap, r_i, r_j) } else { sjkr_area_wall(overlap, r_i) };
    sjkr_force(p.cohesion_energy_density, area)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_values() {
        // Two unit spheres at d = 1: the circle lies at x = 1/2, ρ² = 1 − 1/4 = 3/4.
        assert!((sjkr_area(1.0, 1.0, 1.0) - 0.75 * PI).abs() < 1e-15);
        // r_i = 3, r_j = 4, d = 5 (right angle at the circle): ρ = 3·4/5 = 2.4.
        assert!((sjkr_area(5.0, 3.0, 4.0) - PI * 2.4 * 2.4).abs() < 1e-13);
        // Plane through the centre of a sphere of radius 2: a great circle, A = 4π.
        assert!((sjkr_area_wall(2.0, 2.0) - 4.0 * PI).abs() < 1e-14);
        // r = 1 mm, δ = 1 µm: A = π (2e-9 − 1e-12).
        assert!((sjkr_area_wall(1e-6, 1e-3) / (PI * (2e-9 - 1e-12)) - 1.0).abs() < 1e-14);
        assert!((sjkr_force(2.0e5, 1.0e-6) - 0.2).abs() < 1e-15);
    }

    #[test]
    fn no_contact_gives_zero() {
        assert_eq!(sjkr_area(2.0, 1.0, 1.0), 0.0);
        assert_eq!(sjkr_area(2.5, 1.0, 1.0), 0.0);
        assert_eq!(sjkr_area(0.5, 1.0, 3.0), 0.0); // i inside j
        assert_eq!(sjkr_area_wall(0.0, 1.0), 0.0);
        assert_eq!(sjkr_area_wall(-1e-3, 1.0), 0.0);
    }

    #[test]
    fn sphere_tends_to_wall_for_large_partner() {
        let (r, delta) = (1.0e-3, 2.0e-5);
        let wall = sjkr_area_wall(delta, r);
        for &rj in &[1e0, 1e2, 1e4] {
            let d = r + rj - delta;
            let a = sjkr_area(d, r, rj);
            // The relative difference is of order r/r_j.
            let rel = (a / wall - 1.0).abs();
            assert!(rel < 5.0 * r / rj + 1e-9, "r_j {rj}: rel. diff {rel}");
        }
    }

    #[test]
    fn equal_spheres_small_overlap() {
        // Equal spheres: the circle is at the midplane, each cap of depth δ/2: ρ² = r δ − δ²/4.
        let (r, delta) = (5.0e-3, 1.0e-9);
        let a = sjkr_area(2.0 * r - delta, r, r);
        let expect = PI * (r * delta - 0.25 * delta * delta);
        assert!((a / expect - 1.0).abs() < 1e-9, "{a} vs {expect}");
    }

    #[test]
    fn symmetric_in_the_two_radii() {
        let a = sjkr_area(1.7, 1.0, 0.9);
        let b = sjkr_area(1.7, 0.9, 1.0);
        assert!((a - b).abs() < 1e-15);
    }
}
