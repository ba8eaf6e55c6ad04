//! The colour map for `--color-by velocity`: ParaView's default "Cool to Warm" diverging map
//! (K. Moreland, "Diverging Color Maps for Scientific Visualization", ISVC 2009), as five sRGB
//! control points from that paper's table, interpolated linearly between them in linear light.

use super::texture::rgb8;
use glam::Vec3;

/// Control points (position in [0, 1], sRGB bytes).
const COOL_WARM: [(f32, (u8, u8, u8)); 5] = [
    (0.0, (59, 76, 192)),
    (0.25, (141, 176, 254)),
    (0.5, (221, 221, 221)),
    (0.75, (244, 154, 123)),
    (1.0, (180, 4, 38)),
];

/// Colour (linear RGB) at `s` in [0, 1] (clamped; NaN maps to the low end).
pub fn cool_warm(s: f32) -> Vec3 {
    let s = if s.is_nan() { 0.0 } else { s.clamp(0.0, 1.0) };
    for w in COOL_WARM.windows(2) {
        let (a, ca) = w[0];
        let (b, cb) = w[1];
        if s <= b {
            let t = (s - a) / (b - a);
            return rgb8(ca.0, ca.1, ca.2).lerp(rgb8(cb.0, cb.1, cb.2), t);
        }
    }
    let (_, c) = COOL_WARM[4];
    rgb8(c.0, c.1, c.2)
}

/// Position of `value` in `[lo, hi]` (0 when the range is empty).
pub fn normalise(value: f64, lo: f64, hi: f64) -> f32 {
    if hi > lo {
        ((value - lo) / (hi - lo)) as f32
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::texture::linear_to_srgb;

    #[test]
    fn ends_and_middle_are_moreland_s_colours() {
        let to8 = |c: Vec3| {
            [linear_to_srgb(c.x), linear_to_srgb(c.y), linear_to_srgb(c.z)].map(|v| (v * 255.0).round() as i32)
        };
        assert_eq!(to8(cool_warm(0.0)), [59, 76, 192]);
        assert_eq!(to8(cool_warm(0.5)), [221, 221, 221]);
        assert_eq!(to8(cool_warm(1.0)), [180, 4, 38]);
        assert_eq!(to8(cool_warm(7.0)), [180, 4, 38]);
        assert!((normalise(0.25, 0.0, 0.5) - 0.5).abs() < 1e-6);
        assert_eq!(normalise(1.0, 2.0, 2.0), 0.0);
    }
}
