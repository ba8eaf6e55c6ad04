//! 2-D overlays drawn on the finished frame: the colour bar of `--color-by FIELD` (a gradient
//! strip with its title and min/max labels, like ParaView's), the scale bar (a length at the depth
//! of the scene's centre) and the time stamp. Text uses a tiny built-in 5×7 bitmap font, since no
//! system font is guaranteed to exist.

use super::colormap::cool_warm;
use super::texture::linear_to_srgb;

/// Glyph cell: 5 columns × 7 rows, one string per row, '#' = ink.
const GLYPH_W: usize = 5;
const GLYPH_H: usize = 7;

fn glyph(c: char) -> Option<[&'static str; GLYPH_H]> {
    Some(match c {
        '0' => [".###.", "#...#", "#..##", "#.#.#", "##..#", "#...#", ".###."],
        '1' => ["..#..", ".##..", "..#..", "..#..", "..#..", "..#..", ".###."],
        '2' => [".###.", "#...#", "....#", "...#.", "..#..", ".#...", "#####"],
        '3' => ["#####", "...#.", "..#..", "...#.", "....#", "#...#", ".###."],
        '4' => ["...#.", "..##.", ".#.#.", "#..#.", "#####", "...#.", "...#."],
        '5' => ["#####", "#....", "####.", "....#", "....#", "#...#", ".###."],
        '6' => ["..##.", ".#...", "#....", "####.", "#...#", "#...#", ".###."],
        '7' => ["#####", "....#", "...#.", "..#..", ".#...", ".#...", ".#..."],
        '8' => [".###.", "#...#", "#...#", ".###.", "#...#", "#...#", ".###."],
        '9' => [".###.", "#...#", "#...#", ".####", "....#", "...#.", ".##.."],
        '.' => [".....", ".....", ".....", ".....", ".....", ".##..", ".##.."],
        '-' => [".....", ".....", ".....", "#####", ".....", ".....", "....."],
        '+' => [".....", "..#..", "..#..", "#####", "..#..", "..#..", "....."],
        '=' => [".....", ".....", "#####", ".....", "#####", ".....", "....."],
        ' ' => [".....", ".....", ".....", ".....", ".....", ".....", "....."],
        '(' => ["...#.", "..#..", ".#...", ".#...", ".#...", "..#..", "...#."],
        ')' => [".#...", "..#..", "...#.", "...#.", "...#.", "..#..", ".#..."],
        '/' => [".....", "....#", "...#.", "..#..", ".#...", "#....", "....."],
        ':' => [".....", ".##..", ".##..", ".....", ".##..", ".##..", "....."],
        'a' => [".....", ".....", ".###.", "....#", ".####", "#...#", ".####"],
        'b' => ["#....", "#....", "####.", "#...#", "#...#", "#...#", "####."],
        'c' => [".....", ".....", ".###.", "#....", "#....", "#...#", ".###."],
        'd' => ["....#", "....#", ".##.#", "#..##", "#...#", "#...#", ".####"],
        'e' => [".....", ".....", ".###.", "#...#", "#####", "#....", ".###."],
        'f' => ["..##.", ".#..#", ".#...", "###..", ".#...", ".#...", ".#..."],
        'g' => [".....", ".####", "#...#", "#...#", ".####", "....#", ".###."],
        'h' => ["#....", "#....", "#.##.", "##..#", "#...#", "#...#", "#...#"],
        'i' => ["..#..", ".....", ".##..", "..#..", "..#..", "..#..", ".###."],
        'k' => ["#....", "#....", "#..#.", "#.#..", "##...", "#.#..", "#..#."],
        'l' => [".##..", "..#..", "..#..", "..#..", "..#..", "..#..", ".###."],
        'm' => [".....", ".....", "##.#.", "#.#.#", "#.#.#", "#...#", "#...#"],
        'n' => [".....", ".....", "#.##.", "##..#", "#...#", "#...#", "#...#"],
        'o' => [".....", ".....", ".###.", "#...#", "#...#", "#...#", ".###."],
        'p' => [".....", ".....", "####.", "#...#", "####.", "#....", "#...."],
        'r' => [".....", ".....", "#.##.", "##..#", "#....", "#....", "#...."],
        's' => [".....", ".....", ".####", "#....", ".###.", "....#", "####."],
        't' => [".#...", ".#...", "###..", ".#...", ".#...", ".#..#", "..##."],
        'u' => [".....", ".....", "#...#", "#...#", "#...#", "#..##", ".##.#"],
        'v' => [".....", ".....", "#...#", "#...#", "#...#", ".#.#.", "..#.."],
        'N' => ["#...#", "#...#", "##..#", "#.#.#", "#..##", "#...#", "#...#"],
        '|' => ["..#..", "..#..", "..#..", "..#..", "..#..", "..#..", "..#.."],
        _ => return None,
    })
}

/// Width in pixels of `text` drawn at integer `scale` (6 columns per character, less the last gap).
pub fn text_width(text: &str, scale: usize) -> usize {
    let n = text.chars().count();
    if n == 0 {
        0
    } else {
        (n * (GLYPH_W + 1) - 1) * scale
    }
}

/// An RGB8 image being decorated.
pub struct Canvas<'a> {
    /// Row-major RGB bytes.
    pub rgb: &'a mut [u8],
    /// Width, pixels.
    pub width: usize,
    /// Height, pixels.
    pub height: usize,
}

impl Canvas<'_> {
    /// Blend `color` over the pixel at (x, y) with opacity `alpha` in [0, 1]; outside is ignored.
    fn blend(&mut self, x: i64, y: i64, color: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x >= self.width as i64 || y >= self.height as i64 {
            return;
        }
        let i = (y as usize * self.width + x as usize) * 3;
        for (dst, &c) in self.rgb[i..i + 3].iter_mut().zip(color.iter()) {
            let old = *dst as f32;
            *dst = (old + (c as f32 - old) * alpha).round() as u8;
        }
    }

    /// Fill the rectangle [x0, x1) × [y0, y1) with `color` at opacity `alpha`.
    pub fn fill(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, color: [u8; 3], alpha: f32) {
        for y in y0..y1 {
            for x in x0..x1 {
                self.blend(x, y, color, alpha);
            }
        }
    }

    /// Draw `text` with its top-left corner at (x, y); unknown characters leave a blank cell.
    pub fn text(&mut self, x: i64, y: i64, text: &str, scale: usize, color: [u8; 3]) {
        let s = scale as i64;
        for (k, c) in text.chars().enumerate() {
            let Some(rows) = glyph(c) else { continue };
            let gx = x + k as i64 * (GLYPH_W as i64 + 1) * s;
            for (r, row) in rows.iter().enumerate() {
                for (col, b) in row.bytes().enumerate() {
                    if b == b'#' {
                        let px = gx + col as i64 * s;
                        let py = y + r as i64 * s;
                        self.fill(px, py, px + s, py + s, color, 1.0);
                    }
                }
            }
        }
    }

    /// Text scale for this image: 1 up to 540 rows, then one more per 360 rows.
    pub fn scale(&self) -> usize {
        (self.height / 360).max(1)
    }

    /// The colour bar at the right edge: a vertical Cool-to-Warm strip, `lo` at the bottom and
    /// `hi` at the top, with `title` above it.
    pub fn colour_bar(&mut self, lo: f64, hi: f64, title: &str) {
        let s = self.scale();
        let (w, h) = (self.width as i64, self.height as i64);
        let bar_h = (h / 2).max(20);
        let bar_w = (h / 36).max(6);
        let lo_s = format_value(lo);
        let hi_s = format_value(hi);
        let label_w = text_width(&lo_s, s).max(text_width(&hi_s, s)) as i64;
        let gap = 4 * s as i64;
        let margin = (h / 30).max(6);
        let x1 = w - margin;
        let x0 = x1 - bar_w - gap - label_w;
        let title_w = text_width(title, s) as i64;
        let y0 = (h - bar_h) / 2;
        let y1 = y0 + bar_h;
        // A translucent panel keeps the labels legible over any background.
        let pad = 3 * s as i64;
        let panel_x0 = x0.min(x1 - title_w) - pad;
        let text_h = (GLYPH_H * s) as i64;
        self.fill(panel_x0, y0 - text_h - 3 * pad, x1 + pad, y1 + pad + text_h / 2, [20, 20, 25], 0.55);
        for y in y0..y1 {
            let t = (y1 - 1 - y) as f32 / (bar_h - 1).max(1) as f32;
            let c = cool_warm(t);
            let px = [c.x, c.y, c.z].map(|v| (linear_to_srgb(v) * 255.0).round() as u8);
            self.fill(x0, y, x0 + bar_w, y + 1, px, 1.0);
        }
        let white = [245, 245, 245];
        let lx = x0 + bar_w + gap;
        self.text(lx, y0, &hi_s, s, white);
        self.text(lx, y1 - text_h, &lo_s, s, white);
        self.text(x1 - title_w, y0 - text_h - 2 * pad, title, s, white);
    }

    /// A scale bar in the bottom-left corner: a nice length (1, 2 or 5 × 10^k m, about a sixth
    /// of the image width) as it appears at the depth of `centre` (m, world) seen by `camera`,
    /// with its label. Nothing when `centre` is not in front of the camera. Returns the bar's
    /// length (m) and its width in pixels.
    pub fn scale_bar(&mut self, camera: &super::camera::PinholeCamera, centre: [f64; 3]) -> Option<(f64, i64)> {
        let depth: f64 = (0..3).map(|k| (centre[k] - camera.position[k]) * camera.forward[k]).sum();
        if !(depth > 0.0 && depth.is_finite()) {
            return None;
        }
        let m_per_px = depth / camera.focal_px();
        let length = super::scene::nice_length(self.width as f64 / 6.0 * m_per_px);
        let px = (length / m_per_px).round() as i64;
        if px < 4 {
            return None;
        }
        let s = self.scale();
        let label = format_length(length);
        let (h, m) = (self.height as i64, (self.height as i64 / 30).max(6));
        let th = (GLYPH_H * s) as i64;
        let pad = 3 * s as i64;
        let thick = (2 * s) as i64;
        let x0 = m;
        let y1 = h - m;
        let panel_w = px.max(text_width(&label, s) as i64);
        self.fill(x0 - pad, y1 - th - 3 * pad - thick, x0 + panel_w + pad, y1 + pad, [20, 20, 25], 0.55);
        let white = [245, 245, 245];
        self.fill(x0, y1 - thick, x0 + px, y1, white, 1.0);
        self.fill(x0, y1 - 3 * thick, x0 + thick, y1, white, 1.0);
        self.fill(x0 + px - thick, y1 - 3 * thick, x0 + px, y1, white, 1.0);
        self.text(x0, y1 - thick - 2 * pad - th, &label, s, white);
        Some((length, px))
    }

    /// "t = … s" in the top-left corner.
    pub fn time_label(&mut self, time: f64) {
        let s = self.scale();
        let text = format!("t = {} s", format_time(time));
        let m = (self.height as i64 / 30).max(6);
        let pad = 3 * s as i64;
        let tw = text_width(&text, s) as i64;
        let th = (GLYPH_H * s) as i64;
        self.fill(m - pad, m - pad, m + tw + pad, m + th + pad, [20, 20, 25], 0.55);
        self.text(m, m, &text, s, [245, 245, 245]);
    }
}

/// A value with three significant digits in the font's characters: "0", "0.512", "12.5", "1.23e-5".
pub fn format_value(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_nan() { "-".into() } else { "0".into() };
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let decimals = (2 - a.log10().floor() as i64).max(0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

/// A length for the scale bar: "5 mm", "2 cm", "10 cm", "1 m", "200 m"; below 1 mm in mm
/// ("0.5 mm").
pub fn format_length(l: f64) -> String {
    let trim = |v: f64| {
        let t = format!("{v:.3}");
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    if l >= 1.0 {
        format!("{} m", trim(l))
    } else if l >= 0.01 {
        format!("{} cm", trim(l * 100.0))
    } else {
        format!("{} mm", trim(l * 1000.0))
    }
}

/// Simulation time with enough decimals for millisecond frames: "0.150".
fn format_time(t: f64) -> String {
    if t.abs() >= 1000.0 {
        format!("{t:.1}")
    } else {
        format!("{t:.3}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_written_with_three_significant_digits() {
        assert_eq!(format_value(0.0), "0");
        assert_eq!(format_value(0.5), "0.500");
        assert_eq!(format_value(12.345), "12.3");
        assert_eq!(format_value(-3.0), "-3.00");
        assert_eq!(format_value(1.234e-5), "1.23e-5");
        for c in format_value(-1.234e-5).chars().chain("speed (m/s)t = 0.150 s".chars()) {
            assert!(glyph(c).is_some(), "no glyph for {c:?}");
        }
        // Every colour bar title and scale label can be written.
        for f in crate::field::ColorField::ALL {
            for c in f.title().chars().chain(format_length(0.02).chars()).chain(format_length(0.005).chars()) {
                assert!(glyph(c).is_some(), "no glyph for {c:?} in {:?}", f.title());
            }
        }
        assert_eq!(format_length(0.02), "2 cm");
        assert_eq!(format_length(0.005), "5 mm");
        assert_eq!(format_length(0.1), "10 cm");
        assert_eq!(format_length(2.0), "2 m");
        assert_eq!(format_length(0.0005), "0.5 mm");
    }

    /// A camera 1 m from the centre with fov 90° at 600×600: focal 300 px, so 1 m spans 300 px at
    /// that depth; a sixth of the width is 100 px = 1/3 m, whose nice length (1, 2, 5 × 10^k,
    /// `nice_length`) is 0.2 m = 60 px.
    #[test]
    fn scale_bar_spans_its_length_at_the_centre_depth() {
        let cam =
            crate::render::camera::PinholeCamera::look_at([0.0, 0.0, 1.0], [0.0; 3], [0.0, 1.0, 0.0], 90.0, 600, 600)
                .unwrap();
        let mut rgb = vec![0u8; 600 * 600 * 3];
        let mut c = Canvas { rgb: &mut rgb, width: 600, height: 600 };
        let (l, px) = c.scale_bar(&cam, [0.0; 3]).unwrap();
        assert!((l - 0.2).abs() < 1e-12 && px == 60, "{l} m, {px} px");
        // The bar's white row (the bottom row of the bar, y = 600 − 20 − 1) is 60 px long.
        let y = 600 - 20 - 1;
        let white = (0..600).filter(|&x| rgb[(y * 600 + x) * 3] == 245).count();
        assert_eq!(white, 60);
        // Behind the camera: no bar.
        let mut rgb = vec![0u8; 600 * 600 * 3];
        let mut c = Canvas { rgb: &mut rgb, width: 600, height: 600 };
        assert!(c.scale_bar(&cam, [0.0, 0.0, 2.0]).is_none());
    }

    #[test]
    fn text_ink_covers_the_glyph_cells_it_should() {
        // "1" at scale 2 inks 1+2+1+1+1+1+3 = 10 font pixels of 2×2 image pixels = 40 pixels.
        let mut rgb = vec![0u8; 20 * 20 * 3];
        let mut c = Canvas { rgb: &mut rgb, width: 20, height: 20 };
        c.text(1, 1, "1", 2, [255, 255, 255]);
        let inked = rgb.chunks(3).filter(|p| p[0] == 255).count();
        assert_eq!(inked, 40);
        assert_eq!(text_width("12", 2), 22);
    }
}
