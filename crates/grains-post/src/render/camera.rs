//! The pinhole camera: from the scene's `[camera]`, from the command line, or framed
//! automatically on the particles.
//!
//! Pixel convention: pixel (i, j) covers [i, i+1) × [j, j+1) of the image plane, i to the right,
//! j downwards; its centre is (i + 0.5, j + 0.5). The image plane lies at unit distance along the
//! view direction and spans ±tan(fov/2) vertically, ±tan(fov/2)·W/H horizontally.

use super::math::{from_f64, unit};
use glam::{DVec3, Vec3};

/// A pinhole camera in world coordinates (double precision), with its image size.
#[derive(Debug, Clone, PartialEq)]
pub struct PinholeCamera {
    /// Eye position, m (world).
    pub position: [f64; 3],
    /// Unit view direction (world).
    pub forward: [f64; 3],
    /// Unit image-right direction (world).
    pub right: [f64; 3],
    /// Unit image-up direction (world), orthogonal to `forward`.
    pub up: [f64; 3],
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
}

impl PinholeCamera {
    /// A camera at `position` (m) looking at `look_at` (m) with `up` roughly up and vertical field
    /// of view `fov_deg` (degrees, in (0, 180)). Errors are messages for people.
    pub fn look_at(
        position: [f64; 3],
        look_at: [f64; 3],
        up: [f64; 3],
        fov_deg: f64,
        width: u32,
        height: u32,
    ) -> Result<PinholeCamera, String> {
        if !(fov_deg > 0.0 && fov_deg < 180.0) {
            return Err(format!("camera field of view {fov_deg}° must lie between 0 and 180 degrees"));
        }
        if position.iter().chain(look_at.iter()).chain(up.iter()).any(|v| !v.is_finite()) {
            return Err("camera position, look-at point and up direction must be finite numbers".into());
        }
        let forward = unit(DVec3::from(look_at) - DVec3::from(position))
            .ok_or_else(|| "camera position and look-at point are the same point".to_string())?;
        let right = unit(forward.cross(DVec3::from(up))).ok_or_else(|| {
            let forward = forward.to_array();
            format!("camera up direction {up:?} is parallel to the view direction {forward:?}; give another --up")
        })?;
        let up = right.cross(forward);
        Ok(PinholeCamera {
            position,
            forward: forward.to_array(),
            right: right.to_array(),
            up: up.to_array(),
            fov_deg,
            width,
            height,
        })
    }

    /// tan(fov/2), the half-height of the image plane at unit distance.
    pub fn tan_half(&self) -> f64 {
        (self.fov_deg.to_radians() * 0.5).tan()
    }

    /// Focal length in pixels: (H/2) / tan(fov/2). A length L at depth z along the view
    /// direction spans L · focal_px / z pixels.
    pub fn focal_px(&self) -> f64 {
        0.5 * self.height as f64 / self.tan_half()
    }

    /// The single-precision frame the tracer uses: (forward, right·sx, up·sy) such that the ray
    /// through image point (px, py) (pixels) has direction forward + right·(px − W/2)·s + up·(H/2 − py)·s
    /// with s = 1 / focal_px.
    pub fn ray_basis(&self) -> RayBasis {
        let s = 1.0 / self.focal_px();
        RayBasis {
            forward: from_f64(self.forward),
            right: from_f64(self.right) * s as f32,
            up: from_f64(self.up) * s as f32,
            half_w: self.width as f32 * 0.5,
            half_h: self.height as f32 * 0.5,
        }
    }

    /// A camera looking along −z at the x–y plane (the tutorial's views), with `up` as image up
    /// when it is not along z (else +y), placed so that the box `lo..hi` (m) fits the image with a
    /// margin.
    pub fn frame_box(
        lo: [f64; 3],
        hi: [f64; 3],
        up: [f64; 3],
        fov_deg: f64,
        width: u32,
        height: u32,
    ) -> Result<PinholeCamera, String> {
        let (lo, hi) = (DVec3::from(lo), DVec3::from(hi));
        let centre = 0.5 * (lo + hi);
        let ext = hi - lo;
        // The image up direction: the scene's up projected on the x–y plane.
        let up_xy = unit(DVec3::new(up[0], up[1], 0.0)).unwrap_or(DVec3::Y);
        let right_xy = DVec3::new(up_xy.y, -up_xy.x, 0.0);
        // Half-extents of the box's x–y footprint along image right and up.
        let half_r = 0.5 * (ext.x * right_xy.x.abs() + ext.y * right_xy.y.abs());
        let half_u = 0.5 * (ext.x * up_xy.x.abs() + ext.y * up_xy.y.abs());
        let aspect = width as f64 / height.max(1) as f64;
        let tan_half = (fov_deg.to_radians() * 0.5).tan();
        // 12 % margin on each side; a floor for a single point.
        let need = (half_u.max(half_r / aspect) * 1.12).max(1e-6);
        // Fit the front face (largest z) of the box: it is the nearest, so it appears largest.
        let z = hi.z + need / tan_half;
        PinholeCamera::look_at([centre.x, centre.y, z], centre.to_array(), up_xy.to_array(), fov_deg, width, height)
    }
}

impl PinholeCamera {
    /// A camera looking at the centre of the box `lo..hi` (m) from the unit direction `dir`
    /// (from the centre towards the camera), with `up` as image up, far enough that the box's
    /// bounding sphere fits the image with a margin of 5 %.
    pub fn frame_box_from(
        lo: [f64; 3],
        hi: [f64; 3],
        dir: [f64; 3],
        up: [f64; 3],
        fov_deg: f64,
        width: u32,
        height: u32,
    ) -> Result<PinholeCamera, String> {
        let (lo, hi) = (DVec3::from(lo), DVec3::from(hi));
        let centre = 0.5 * (lo + hi);
        let radius = (0.5 * (hi - lo).length()).max(1e-6);
        let dir = unit(DVec3::from(dir)).ok_or("the view direction is zero")?;
        let tan_v = (fov_deg.to_radians() * 0.5).tan();
        let tan_h = tan_v * width as f64 / height.max(1) as f64;
        // A sphere of radius R at distance D fills the half-angle asin(R/D): fit the narrower one.
        let half = tan_v.min(tan_h).atan();
        let dist = 1.05 * radius / half.sin();
        PinholeCamera::look_at((centre + dir * dist).to_array(), centre.to_array(), up, fov_deg, width, height)
    }
}

/// The camera's axes scaled so that a pixel step is one unit (see [`PinholeCamera::ray_basis`]).
#[derive(Debug, Clone, Copy)]
pub struct RayBasis {
    /// Unit view direction.
    pub forward: Vec3,
    /// Image right, per pixel.
    pub right: Vec3,
    /// Image up, per pixel.
    pub up: Vec3,
    /// W/2, pixels.
    pub half_w: f32,
    /// H/2, pixels.
    pub half_h: f32,
}

impl RayBasis {
    /// Unit direction of the ray through image point (px, py), pixels from the top-left corner.
    #[inline]
    pub fn dir(&self, px: f32, py: f32) -> Vec3 {
        (self.forward + self.right * (px - self.half_w) + self.up * (self.half_h - py)).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_through_corner_makes_half_fov_angle_vertically() {
        // A 90° vertical fov: the ray through the top edge's middle is 45° above the axis.
        let cam = PinholeCamera::look_at([0.0; 3], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0], 90.0, 200, 100).unwrap();
        let d = cam.ray_basis().dir(100.0, 0.0);
        let angle = (d.y as f64).atan2(-d.z as f64).to_degrees();
        assert!((angle - 45.0).abs() < 1e-4, "{angle}");
        assert!(d.x.abs() < 1e-6);
    }

    #[test]
    fn automatic_framing_keeps_every_corner_of_the_box_in_the_picture() {
        // Camera looking along −z: by hand a corner (x, y, z) lands at
        // (W/2 + f (x − cx)/(cz − z), H/2 − f (y − cy)/(cz − z)), f = (H/2)/tan(fov/2).
        let (lo, hi) = ([-0.01, 0.0, -0.01], [0.062, 0.02, 0.01]);
        let (w, h, fov) = (1280u32, 720u32, 40.0f64);
        let cam = PinholeCamera::frame_box(lo, hi, [0.0, 1.0, 0.0], fov, w, h).unwrap();
        assert!((cam.forward[2] + 1.0).abs() < 1e-12, "looks along −z");
        let f = 0.5 * h as f64 / (fov.to_radians() / 2.0).tan();
        let c = cam.position;
        let (mut xmin, mut xmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..8 {
            let p = [
                if k & 1 == 0 { lo[0] } else { hi[0] },
                if k & 2 == 0 { lo[1] } else { hi[1] },
                if k & 4 == 0 { lo[2] } else { hi[2] },
            ];
            let depth = c[2] - p[2];
            let x = w as f64 / 2.0 + f * (p[0] - c[0]) / depth;
            let y = h as f64 / 2.0 - f * (p[1] - c[1]) / depth;
            assert!((0.0..=w as f64).contains(&x) && (0.0..=h as f64).contains(&y), "corner {p:?} at ({x:.1}, {y:.1})");
            xmin = xmin.min(x);
            xmax = xmax.max(x);
        }
        // The box is wide: it should span most of the width (margins are 12 %), not a corner of it.
        assert!(xmax - xmin > 0.7 * w as f64, "box spans only {:.0} px", xmax - xmin);
    }

    #[test]
    fn bad_cameras_are_refused() {
        assert!(PinholeCamera::look_at([0.0; 3], [0.0; 3], [0.0, 1.0, 0.0], 40.0, 10, 10).is_err());
        assert!(PinholeCamera::look_at([0.0; 3], [0.0, 1.0, 0.0], [0.0, 1.0, 0.0], 40.0, 10, 10).is_err());
        assert!(PinholeCamera::look_at([0.0; 3], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], 180.0, 10, 10).is_err());
    }
}
