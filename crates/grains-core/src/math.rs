//! Vectors and quaternions of the engine: glam's `DVec3` and `DQuat` (double precision), so that
//! the contact law reads like its equations (`n * -f_n + f_t`), plus the small-angle rotation and a
//! reproducible random number generator that glam does not have.

pub use glam::{DQuat, DVec3};

/// 3-vector of the engine (positions m, velocities m/s, forces N, … as each field documents).
pub type V3 = DVec3;

/// `v` scaled to unit length, or `None` for a zero or non-finite vector. Scaled by its largest
/// component first, so that `[0, 1e200, 0]` (|v|² overflows) and `[0, 1e-200, 0]` (|v|²
/// underflows) give `[0, 1, 0]` (issue 9, B14).
pub fn unit_vector(v: V3) -> Option<V3> {
    let m = v.abs().max_element();
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let w = v / m;
    let u = w / w.length();
    u.is_finite().then_some(u)
}

/// Unit quaternion of the rotation by the rotation vector `theta` (axis × angle, rad).
/// glam's `DQuat::from_scaled_axis` always calls `sin_cos`; a DEM step turns by far less than 1e-2 rad,
/// where the Taylor series below is exact to rounding and several times cheaper.
#[inline(always)]
pub fn quat_from_rotvec(theta: V3) -> DQuat {
    let a2 = theta.length_squared();
    // Taylor series of cos(a/2) and sin(a/2)/a, exact to rounding for a < 1e-2 (next terms a⁶/46080 and
    // a⁶/645120 < 3e-17); sin_cos otherwise.
    let (c, k) = if a2 < 1e-4 {
        (1.0 - a2 / 8.0 + a2 * a2 / 384.0, 0.5 - a2 / 48.0 + a2 * a2 / 3840.0)
    } else {
        let angle = a2.sqrt();
        let (s, c) = (0.5 * angle).sin_cos();
        (c, s / angle)
    };
    DQuat::from_xyzw(theta.x * k, theta.y * k, theta.z * k, c)
}

/// Orientation as the `[w, x, y, z]` array the output files and post-processing use.
#[inline]
pub fn quat_to_wxyz(q: DQuat) -> [f64; 4] {
    [q.w, q.x, q.y, q.z]
}

/// SplitMix64 (Steele, Lea & Flood 2014): ten lines give lattice velocities that stay the same
/// across crate versions, which a `rand` dependency would not promise.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_vector_quaternion_matches_the_closed_form_on_both_branches() {
        // q = (cos(a/2), sin(a/2) axis) for axis z, on either side of the series threshold a = 1e-2.
        for a in [0.0, 1e-8, 1e-3, 0.009_999, 0.010_001, 0.5, 3.0] {
            let q = quat_from_rotvec(DVec3::new(0.0, 0.0, a));
            let (s, c) = (0.5f64 * a).sin_cos();
            assert!((q.w - c).abs() < 4e-16 && (q.z - s).abs() < 4e-16 && q.x == 0.0, "a = {a}: {q:?}");
        }
        // Rotating x by 90° about z gives y.
        let v = quat_from_rotvec(DVec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2)) * DVec3::X;
        assert!((v.x).abs() < 1e-15 && (v.y - 1.0).abs() < 1e-15);
    }
}

#[cfg(test)]
mod unit_tests {
    use super::*;

    #[test]
    fn unit_vectors_survive_huge_and_tiny_components() {
        for s in [1e200, 1e-200, 1.0, 1e-320] {
            assert_eq!(unit_vector(V3::new(0.0, s, 0.0)), Some(V3::Y), "scale {s}");
        }
        let u = unit_vector(V3::new(3e250, 0.0, -4e250)).unwrap();
        assert!((u - V3::new(0.6, 0.0, -0.8)).length() < 1e-15);
        assert_eq!(unit_vector(V3::ZERO), None);
        assert_eq!(unit_vector(V3::new(f64::INFINITY, 0.0, 0.0)), None);
        assert_eq!(unit_vector(V3::new(f64::NAN, 1.0, 0.0)), None);
    }
}
