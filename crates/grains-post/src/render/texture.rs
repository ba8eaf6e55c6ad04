//! Sphere textures, looked up in the particle's own (body) frame so that spin is visible.
//!
//! Mapping (as Blender's "Projection → Sphere" with "Coordinates → Object", which the tutorial
//! uses): for a unit direction n = (x, y, z) in the body frame, the poles are on the body z axis and
//!
//! * u = 1/2 − atan2(x, y) / (2π)  ∈ [0, 1)   (longitude; u = 1/2 on +y, u = 1/4 on +x),
//! * v = 1 − acos(z) / π           ∈ [0, 1]   (latitude; v = 1 at the +z pole).
//!
//! An image is an equirectangular map: u runs along its width, v = 1 is its top row.

use super::math::floor_i;
use crate::PostError;
use glam::Vec3;
use std::f32::consts::PI;
use std::path::Path;

/// Longitude/latitude texture coordinates of a unit body-frame direction (see the module doc).
#[inline]
pub fn sphere_uv(n: Vec3) -> (f32, f32) {
    let u = if n.x == 0.0 && n.y == 0.0 { 0.0 } else { 0.5 - n.x.atan2(n.y) / (2.0 * PI) };
    let v = 1.0 - n.z.clamp(-1.0, 1.0).acos() / PI;
    (u.rem_euclid(1.0), v)
}

/// sRGB-encoded component (0..1) to linear light; IEC 61966-2-1.
#[inline]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear light (0..1) to the sRGB-encoded component; IEC 61966-2-1.
#[inline]
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// An sRGB byte colour as linear light.
pub fn rgb8(r: u8, g: u8, b: u8) -> Vec3 {
    Vec3::new(srgb_to_linear(r as f32 / 255.0), srgb_to_linear(g as f32 / 255.0), srgb_to_linear(b as f32 / 255.0))
}

/// What is painted on the spheres.
#[derive(Debug, Clone)]
pub enum Texture {
    /// The built-in beach ball: six coloured gores, white polar caps, thin dark seams between the
    /// gores and a broad black seam at u = 0 so that the phase of a rotation reads at a glance.
    BeachBall,
    /// An equirectangular image (linear RGB), e.g. the tutorial's `ptcl_pattern.png`.
    Image(ImageTexture),
}

/// An image texture in linear light, sampled bilinearly, wrapping in u.
#[derive(Debug, Clone)]
pub struct ImageTexture {
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
    /// Row-major pixels, top row first, linear RGB.
    pub texels: Vec<Vec3>,
}

impl ImageTexture {
    /// From sRGB bytes (row-major RGB, top row first).
    pub fn from_rgb8(width: usize, height: usize, rgb: &[u8]) -> ImageTexture {
        let lut: Vec<f32> = (0..256).map(|i| srgb_to_linear(i as f32 / 255.0)).collect();
        let texels = rgb
            .chunks_exact(3)
            .map(|p| Vec3::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize]))
            .collect();
        ImageTexture { width, height, texels }
    }

    /// Load a PNG (or any format the `image` crate was built with).
    pub fn load(path: &Path) -> Result<ImageTexture, PostError> {
        let img = image::open(path).map_err(|e| PostError::Format {
            path: path.to_path_buf(),
            what: format!("cannot read the texture image: {e}"),
        })?;
        let rgb = img.to_rgb8();
        if rgb.width() == 0 || rgb.height() == 0 {
            return Err(PostError::Format { path: path.to_path_buf(), what: "the texture image is empty".into() });
        }
        Ok(ImageTexture::from_rgb8(rgb.width() as usize, rgb.height() as usize, rgb.as_raw()))
    }

    /// Bilinear sample at (u, v); u wraps, v is clamped.
    pub fn sample(&self, u: f32, v: f32) -> Vec3 {
        let (w, h) = (self.width, self.height);
        let x = u * w as f32 - 0.5;
        let y = (1.0 - v) * h as f32 - 0.5;
        let x0 = x.floor();
        let y0 = y.floor();
        let fx = x - x0;
        let fy = y - y0;
        let xi = |k: f32| (k as i64).rem_euclid(w as i64) as usize;
        let yi = |k: f32| (k.max(0.0) as usize).min(h - 1);
        let (xa, xb, ya, yb) = (xi(x0), xi(x0 + 1.0), yi(y0), yi(y0 + 1.0));
        let t = |xx: usize, yy: usize| self.texels[yy * w + xx];
        let top = t(xa, ya).lerp(t(xb, ya), fx);
        let bot = t(xa, yb).lerp(t(xb, yb), fx);
        top.lerp(bot, fy)
    }
}

/// Gore colours of the beach ball (sRGB).
const GORES: [(u8, u8, u8); 6] =
    [(220, 40, 40), (250, 200, 30), (40, 90, 210), (245, 245, 240), (40, 170, 70), (245, 130, 30)];

/// The beach ball's colours in linear light, converted once: gores, cap, seam.
fn beach_palette() -> &'static ([Vec3; 6], Vec3, Vec3) {
    static PALETTE: std::sync::OnceLock<([Vec3; 6], Vec3, Vec3)> = std::sync::OnceLock::new();
    PALETTE.get_or_init(|| (GORES.map(|(r, g, b)| rgb8(r, g, b)), rgb8(250, 250, 250), Vec3::splat(0.02)))
}

impl Texture {
    /// Colour (linear RGB) at the unit body-frame direction `n`.
    pub fn sample(&self, n: Vec3) -> Vec3 {
        let (u, v) = sphere_uv(n);
        match self {
            Texture::Image(img) => img.sample(u, v),
            Texture::BeachBall => beach_ball(n, u),
        }
    }
}

/// The built-in beach-ball pattern.
fn beach_ball(n: Vec3, u: f32) -> Vec3 {
    let (gores, white, dark) = beach_palette();
    let dark = *dark;
    let z = n.z.abs();
    // Polar caps within 20° of the poles, edged by a thin dark ring to 22°.
    const CAP: f32 = 0.939_692_6; // cos 20°
    const RING: f32 = 0.927_183_8; // cos 22°
    let (cap, ring) = (CAP, RING);
    if z >= cap {
        return *white;
    }
    if z >= ring {
        return dark;
    }
    // Seams: constant width on the surface, so the angular half-width in longitude grows as
    // 1/sin(colatitude).
    let sin_colat = (1.0 - n.z * n.z).max(1e-6).sqrt();
    let g = u * 6.0;
    let gi = floor_i(g);
    let gore = (gi.max(0) as usize).min(5);
    let frac = g - gi as f32;
    // Distance to the nearest gore boundary along the surface, in radians of arc.
    let to_edge = frac.min(1.0 - frac) * (2.0 * PI / 6.0) * sin_colat;
    let near_zero = (u.min(1.0 - u)) * 2.0 * PI * sin_colat;
    if near_zero < 0.09 {
        return dark;
    }
    if to_edge < 0.025 {
        return dark;
    }
    gores[gore]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uv_convention_matches_the_documented_one() {
        // +y: u = 1/2, on the equator (v = 1/2); +x: u = 1/4; −y: u = 0; +z pole: v = 1.
        let (u, v) = sphere_uv(Vec3::new(0.0, 1.0, 0.0));
        assert!((u - 0.5).abs() < 1e-6 && (v - 0.5).abs() < 1e-6, "{u} {v}");
        let (u, _) = sphere_uv(Vec3::new(1.0, 0.0, 0.0));
        assert!((u - 0.25).abs() < 1e-6, "{u}");
        let (u, _) = sphere_uv(Vec3::new(-1.0, 0.0, 0.0));
        assert!((u - 0.75).abs() < 1e-6, "{u}");
        let (_, v) = sphere_uv(Vec3::new(0.0, 0.0, 1.0));
        assert!((v - 1.0).abs() < 1e-6);
        // 45° colatitude → v = 3/4.
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let (_, v) = sphere_uv(Vec3::new(h, 0.0, h));
        assert!((v - 0.75).abs() < 1e-6, "{v}");
    }

    #[test]
    fn srgb_round_trip_and_known_point() {
        // sRGB 0.5 is 0.2140 in linear light (IEC 61966-2-1).
        assert!((srgb_to_linear(0.5) - 0.214_04).abs() < 1e-4);
        for i in 0..=20 {
            let c = i as f32 / 20.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-5);
        }
    }

    #[test]
    fn image_sample_picks_the_texel_at_the_top_for_the_north_pole() {
        // 2×2 image: top row red, bottom row blue; v near 1 is the top row.
        let img = ImageTexture::from_rgb8(2, 2, &[255, 0, 0, 255, 0, 0, 0, 0, 255, 0, 0, 255]);
        let top = img.sample(0.3, 0.99);
        let bottom = img.sample(0.3, 0.01);
        assert!(top.x > 0.99 && top.z < 0.01, "{top:?}");
        assert!(bottom.z > 0.99 && bottom.x < 0.01, "{bottom:?}");
    }
}
