//! 2-D overlays drawn on the finished frame: the colour bar of `--color-by velocity` (a gradient
//! strip with its title and min/max labels, like ParaView's) and the time stamp. Text uses a tiny
//! built-in 5×7 bitmap font, since no system font is guaranteed to exist.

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
        'e' => [".....", ".....", ".###.", "#...#", "#####", "#....", ".###."],
        'm' => [".....", ".....", "##.#.", "#.#.#", "#.#.#", "#...#", "#...#"],
        's' => [".....", ".....", ".####", "#....", ".###.", "....#", "####."],
        'p' => [".....", ".....", "####.", "#...#", "####.", "#....", "#...."],
        'd' => ["....#", "....#", ".##.#", "#..##", "#...#", "#...#", ".####"],
        't' => [".#...", ".#...", "###..", ".#...", ".#...", ".#..#", "..##."],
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
