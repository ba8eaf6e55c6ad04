//! Small vector helpers on `[f64; 3]` and a reproducible random number generator.
//! Plain arrays keep the structure-of-arrays state free of wrapper types; the hot loops inline these.

/// 3-vector.
pub type V3 = [f64; 3];

#[inline(always)]
pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline(always)]
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
pub fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
#[inline(always)]
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
pub fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
#[inline(always)]
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
#[inline(always)]
pub fn neg(a: V3) -> V3 {
    [-a[0], -a[1], -a[2]]
}
/// Distance between two points, m.
#[inline(always)]
pub fn dist(a: V3, b: V3) -> f64 {
    norm(sub(a, b))
}

/// Quaternion `[w, x, y, z]` product a·b.
#[inline(always)]
pub fn quat_mul(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// Unit quaternion of the rotation by the rotation vector `theta` (axis × angle, rad).
#[inline(always)]
pub fn quat_from_rotvec(theta: V3) -> [f64; 4] {
    let a2 = dot(theta, theta);
    // Small angles (every time step of a DEM run): Taylor series of cos(a/2) and sin(a/2)/a, exact to
    // rounding for a < 1e-2 (next terms a⁶/46080 and a⁶/645120 < 3e-17); sin_cos otherwise.
    let (c, k) = if a2 < 1e-4 {
        (1.0 - a2 / 8.0 + a2 * a2 / 384.0, 0.5 - a2 / 48.0 + a2 * a2 / 3840.0)
    } else {
        let angle = a2.sqrt();
        let (s, c) = (0.5 * angle).sin_cos();
        (c, s / angle)
    };
    [c, theta[0] * k, theta[1] * k, theta[2] * k]
}

/// Rotate vector `v` by unit quaternion `q`.
#[inline(always)]
pub fn quat_rotate(q: [f64; 4], v: V3) -> V3 {
    let u = [q[1], q[2], q[3]];
    let t = scale(cross(u, v), 2.0);
    add(add(v, scale(t, q[0])), cross(u, t))
}

/// SplitMix64 (Steele, Lea & Flood 2014): ten lines give lattice velocities that stay the same
/// across crate versions, which a `rand` dependency would not promise.
#[derive(Debug, Clone)]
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
            let q = quat_from_rotvec([0.0, 0.0, a]);
            let (s, c) = (0.5f64 * a).sin_cos();
            assert!((q[0] - c).abs() < 4e-16 && (q[3] - s).abs() < 4e-16 && q[1] == 0.0, "a = {a}: {q:?}");
        }
        // Rotating x by 90° about z gives y.
        let v = quat_rotate(quat_from_rotvec([0.0, 0.0, std::f64::consts::FRAC_PI_2]), [1.0, 0.0, 0.0]);
        assert!((v[0]).abs() < 1e-15 && (v[1] - 1.0).abs() < 1e-15);
    }
}
