//! Small single-precision vector and quaternion helpers for the ray tracer.
//!
//! The renderer works in single precision in *camera-relative* coordinates (world position minus
//! the camera position, m), which keeps the round-off of a 1 mm sphere seen from metres away far
//! below a pixel.

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A 3-vector, single precision. Positions in m (camera-relative), directions unitless.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct V3 {
    pub x: f32,
    pub y: f32,
    pub z: f32,
}

impl V3 {
    /// The vector (x, y, z).
    #[inline]
    pub const fn new(x: f32, y: f32, z: f32) -> V3 {
        V3 { x, y, z }
    }

    /// All components equal to `v`.
    #[inline]
    pub const fn splat(v: f32) -> V3 {
        V3 { x: v, y: v, z: v }
    }

    /// From a double-precision array.
    #[inline]
    pub fn from_f64(a: [f64; 3]) -> V3 {
        V3::new(a[0] as f32, a[1] as f32, a[2] as f32)
    }

    /// Component `i` (0, 1, 2).
    #[inline]
    pub fn get(self, i: usize) -> f32 {
        match i {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }

    /// Dot product.
    #[inline]
    pub fn dot(self, o: V3) -> f32 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Cross product.
    #[inline]
    pub fn cross(self, o: V3) -> V3 {
        V3::new(self.y * o.z - self.z * o.y, self.z * o.x - self.x * o.z, self.x * o.y - self.y * o.x)
    }

    /// Euclidean length.
    #[inline]
    pub fn length(self) -> f32 {
        self.dot(self).sqrt()
    }

    /// Unit vector along `self` (the zero vector stays zero).
    #[inline]
    pub fn normalize(self) -> V3 {
        let l = self.length();
        if l > 0.0 {
            self * (1.0 / l)
        } else {
            self
        }
    }

    /// Component-wise minimum.
    #[inline]
    pub fn min(self, o: V3) -> V3 {
        V3::new(self.x.min(o.x), self.y.min(o.y), self.z.min(o.z))
    }

    /// Component-wise maximum.
    #[inline]
    pub fn max(self, o: V3) -> V3 {
        V3::new(self.x.max(o.x), self.y.max(o.y), self.z.max(o.z))
    }

    /// Component-wise product.
    #[inline]
    pub fn mul_v(self, o: V3) -> V3 {
        V3::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }

    /// Linear interpolation `self + (o - self) t`.
    #[inline]
    pub fn lerp(self, o: V3, t: f32) -> V3 {
        self + (o - self) * t
    }
}

impl Add for V3 {
    type Output = V3;
    #[inline]
    fn add(self, o: V3) -> V3 {
        V3::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}

impl AddAssign for V3 {
    #[inline]
    fn add_assign(&mut self, o: V3) {
        *self = *self + o;
    }
}

impl Sub for V3 {
    type Output = V3;
    #[inline]
    fn sub(self, o: V3) -> V3 {
        V3::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}

impl Mul<f32> for V3 {
    type Output = V3;
    #[inline]
    fn mul(self, s: f32) -> V3 {
        V3::new(self.x * s, self.y * s, self.z * s)
    }
}

impl Neg for V3 {
    type Output = V3;
    #[inline]
    fn neg(self) -> V3 {
        V3::new(-self.x, -self.y, -self.z)
    }
}

/// ⌊x⌋ as an integer without a libm call (baseline x86-64 has no rounding instruction);
/// for |x| < 2⁶³.
#[inline(always)]
pub fn floor_i(x: f32) -> i64 {
    let i = x as i64;
    i - ((i as f32) > x) as i64
}

/// Double-precision helpers on `[f64; 3]`, for camera set-up and bounds.
pub mod d3 {
    /// a − b.
    pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
    }
    /// a + b s.
    pub fn add_scaled(a: [f64; 3], b: [f64; 3], s: f64) -> [f64; 3] {
        [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s]
    }
    /// Dot product.
    pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    /// Cross product.
    pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    }
    /// Euclidean length.
    pub fn norm(a: [f64; 3]) -> f64 {
        dot(a, a).sqrt()
    }
    /// Unit vector, or `None` for a zero or non-finite vector.
    pub fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
        let n = norm(a);
        if n > 0.0 && n.is_finite() {
            Some([a[0] / n, a[1] / n, a[2] / n])
        } else {
            None
        }
    }
}

/// A unit quaternion `[w, x, y, z]`, single precision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quat {
    pub w: f32,
    pub v: V3,
}

impl Quat {
    /// The identity rotation.
    pub const IDENTITY: Quat = Quat { w: 1.0, v: V3::new(0.0, 0.0, 0.0) };

    /// From `[w, x, y, z]`, normalised; a zero or non-finite quaternion becomes the identity.
    pub fn from_wxyz(q: [f64; 4]) -> Quat {
        let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        if !(n > 0.0 && n.is_finite()) {
            return Quat::IDENTITY;
        }
        Quat { w: (q[0] / n) as f32, v: V3::new((q[1] / n) as f32, (q[2] / n) as f32, (q[3] / n) as f32) }
    }

    /// The inverse rotation (conjugate of a unit quaternion).
    #[inline]
    pub fn conjugate(self) -> Quat {
        Quat { w: self.w, v: -self.v }
    }

    /// Rotate `p`: q p q*, expanded as p + 2w (u×p) + 2 u×(u×p) with u the vector part.
    #[inline]
    pub fn rotate(self, p: V3) -> V3 {
        let t = self.v.cross(p) * 2.0;
        p + t * self.w + self.v.cross(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floor_i_is_floor() {
        for &x in &[-2.5f32, -2.0, -0.1, 0.0, 0.3, 1.0, 7.99] {
            assert_eq!(floor_i(x), x.floor() as i64, "{x}");
        }
    }

    #[test]
    fn quaternion_rotates_x_to_y_about_z() {
        // 90° about +z: q = (cos 45°, 0, 0, sin 45°) takes +x to +y (right-hand rule).
        let h = std::f64::consts::FRAC_PI_4;
        let q = Quat::from_wxyz([h.cos(), 0.0, 0.0, h.sin()]);
        let r = q.rotate(V3::new(1.0, 0.0, 0.0));
        assert!((r - V3::new(0.0, 1.0, 0.0)).length() < 1e-6, "{r:?}");
        let back = q.conjugate().rotate(r);
        assert!((back - V3::new(1.0, 0.0, 0.0)).length() < 1e-6, "{back:?}");
    }
}
