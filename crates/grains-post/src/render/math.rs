//! The few vector helpers the renderer needs beyond `glam`.
//!
//! The tracer works in single precision ([`Vec3`], [`Quat`]) in *camera-relative* coordinates
//! (world position minus the camera position, m), which keeps the round-off of a 1 mm sphere seen
//! from metres away far below a pixel. Camera set-up and bounds stay in double precision
//! ([`DVec3`]) on the world coordinates the run folder stores as `[f64; 3]`.

use glam::{DVec3, Quat, Vec3};

/// A world-space `[f64; 3]` (position or direction) as a single-precision vector; for positions
/// subtract the camera first, in double precision ([`camera_relative`]).
#[inline]
pub fn from_f64(a: [f64; 3]) -> Vec3 {
    DVec3::from_array(a).as_vec3()
}

/// The point `p` (m, world) relative to the camera at `cam` (m, world): the difference is taken in
/// double precision, then rounded to single.
#[inline]
pub fn camera_relative(p: [f64; 3], cam: DVec3) -> Vec3 {
    (DVec3::from_array(p) - cam).as_vec3()
}

/// ⌊x⌋ as an integer without a libm call (baseline x86-64 has no rounding instruction);
/// for |x| < 2⁶³.
#[inline(always)]
pub fn floor_i(x: f32) -> i64 {
    let i = x as i64;
    i - ((i as f32) > x) as i64
}

/// Unit vector along `a`, or `None` for a zero or non-finite vector. Unlike glam's
/// `try_normalize` (which multiplies by the reciprocal length) each component is divided by the
/// length, so camera axes come out as they always did.
#[inline]
pub fn unit(a: DVec3) -> Option<DVec3> {
    let n = a.length();
    if n > 0.0 && n.is_finite() {
        Some(a / n)
    } else {
        None
    }
}

/// A unit quaternion from `[w, x, y, z]` (the run folder's order), normalised in double precision
/// before rounding; a zero or non-finite quaternion becomes the identity.
pub fn quat_from_wxyz(q: [f64; 4]) -> Quat {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if !(n > 0.0 && n.is_finite()) {
        return Quat::IDENTITY;
    }
    Quat::from_xyzw((q[1] / n) as f32, (q[2] / n) as f32, (q[3] / n) as f32, (q[0] / n) as f32)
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
        let q = quat_from_wxyz([h.cos(), 0.0, 0.0, h.sin()]);
        let r = q * Vec3::X;
        assert!((r - Vec3::Y).length() < 1e-6, "{r:?}");
        let back = q.conjugate() * r;
        assert!((back - Vec3::X).length() < 1e-6, "{back:?}");
        assert_eq!(quat_from_wxyz([0.0; 4]), Quat::IDENTITY);
        assert_eq!(quat_from_wxyz([f64::NAN, 0.0, 0.0, 1.0]), Quat::IDENTITY);
    }

    #[test]
    fn unit_refuses_zero_and_non_finite() {
        assert_eq!(unit(DVec3::new(0.0, 3.0, 4.0)), Some(DVec3::new(0.0, 0.6, 0.8)));
        assert_eq!(unit(DVec3::ZERO), None);
        assert_eq!(unit(DVec3::new(f64::INFINITY, 0.0, 0.0)), None);
        assert_eq!(unit(DVec3::new(f64::NAN, 0.0, 0.0)), None);
    }

    #[test]
    fn camera_relative_subtracts_in_double_precision() {
        // 1000 m + 1 µm is not representable in f32; the difference is.
        let p = camera_relative([1_000.000_001, 0.0, -2.0], DVec3::new(1000.0, 0.0, 0.0));
        assert!((p.x - 1e-6).abs() < 1e-9 && p.z == -2.0, "{p:?}");
        assert_eq!(from_f64([0.5, -1.0, 2.0]), Vec3::new(0.5, -1.0, 2.0));
    }
}
