//! Text for the PNG plots, laid out with the font's own metrics.
//!
//! plotters 0.3.7 draws `ab_glyph` text by placing each glyph's bitmap at the pen position but
//! dropping the glyph's left side bearing (the offset from the pen to the glyph's ink), and it
//! truncates the pen to whole pixels. Narrow glyphs with a wide bearing ('i', 'l', 'e') then shift
//! left into their neighbours and wide gaps open after them: "tim e (s)", "partide". [`TextBackend`]
//! wraps a drawing backend and draws every text itself: the pen advances by each glyph's
//! horizontal advance plus the kerning of the pair, at sub-pixel precision, and each glyph's outline
//! is rasterised at its true position (bearing included). The SVG files are not affected: they hold
//! `<text>` elements that the viewer lays out.

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};
use plotters_backend::{
    text_anchor::{HPos, VPos},
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// DejaVu Sans, embedded in the binary (Bitstream Vera licence, `assets/DejaVuSans-LICENSE.txt`).
pub static FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The embedded font, parsed once.
pub fn font() -> &'static FontRef<'static> {
    static FONT: std::sync::LazyLock<FontRef<'static>> = std::sync::LazyLock::new(|| {
        // The file is compiled in and is a valid TrueType font; a failure here is a build defect.
        FontRef::try_from_slice(FONT_BYTES).expect("embedded DejaVuSans.ttf parses")
    });
    &FONT
}

/// One line of text laid out at a font size: each glyph with its pen position.
#[derive(Debug, Clone)]
pub struct Layout {
    /// Glyphs in order, each with its pen x, px from the start of the line.
    pub glyphs: Vec<(GlyphId, f32)>,
    /// Pen position after the last glyph (advance width of the line), px.
    pub width: f32,
    /// Ascent above the baseline, px (the baseline is this far below the top of the line box).
    pub ascent: f32,
    /// Height of the line box (ascent − descent), px; equals the font size.
    pub height: f32,
}

/// Lay out `text` on one line at font size `size` (px, ascent − descent, as plotters' font size):
/// pen positions advance by each glyph's horizontal advance plus the pair's kerning.
pub fn layout(text: &str, size: f32) -> Layout {
    let f = font().as_scaled(PxScale::from(size));
    let mut pen = 0.0f32;
    let mut prev: Option<GlyphId> = None;
    let mut glyphs = Vec::with_capacity(text.len());
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = prev {
            pen += f.kern(p, id);
        }
        glyphs.push((id, pen));
        pen += f.h_advance(id);
        prev = Some(id);
    }
    Layout { glyphs, width: pen, ascent: f.ascent(), height: f.ascent() - f.descent() }
}

/// Rasterise `text` with the top left of its line box at (0, 0): calls `put(x, y, coverage)` for
/// every pixel the glyphs cover (coverage in 0..=1).
pub fn rasterize(text: &str, size: f32, mut put: impl FnMut(i32, i32, f32)) {
    let lay = layout(text, size);
    let scale = PxScale::from(size);
    for &(id, x) in &lay.glyphs {
        let glyph = id.with_scale_and_position(scale, point(x, lay.ascent));
        if let Some(outline) = font().outline_glyph(glyph) {
            let b = outline.px_bounds();
            let (bx, by) = (b.min.x as i32, b.min.y as i32);
            outline.draw(|gx, gy, c| {
                if c > 0.0 {
                    put(bx + gx as i32, by + gy as i32, c.min(1.0));
                }
            });
        }
    }
}

/// Size of the line box of `text`, whole pixels (width rounded up, height the font size).
pub fn text_box(text: &str, size: f32) -> (u32, u32) {
    let lay = layout(text, size);
    (lay.width.ceil().max(0.0) as u32, lay.height.ceil().max(0.0) as u32)
}

/// A drawing backend whose text is drawn by [`rasterize`] (everything else goes to the inner backend).
pub struct TextBackend<B>(pub B);

impl<B: DrawingBackend> DrawingBackend for TextBackend<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }
    fn draw_pixel(&mut self, p: BackendCoord, c: BackendColor) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(p, c)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        ul: BackendCoord,
        br: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(ul, br, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        centre: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(centre, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<T: BackendTextStyle>(
        &self,
        text: &str,
        style: &T,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        Ok(text_box(text, style.size() as f32))
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let size = style.size() as f32;
        let (w, h) = text_box(text, size);
        let (w, h) = (w as i32, h as i32);
        // The anchor is a point of the unrotated line box; the rotation turns the box about it.
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Center => -w / 2,
            HPos::Right => -w,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -h / 2,
            VPos::Bottom => -h,
        };
        let trans = style.transform();
        let (iw, ih) = self.get_size();
        let mut pixels = Vec::new();
        rasterize(text, size, |x, y, c| pixels.push((x, y, c)));
        for (x, y, c) in pixels {
            let (tx, ty) = trans.transform(x + dx, y + dy);
            let (px, py) = (pos.0 + tx, pos.1 + ty);
            if px >= 0 && py >= 0 && (px as u32) < iw && (py as u32) < ih {
                self.0.draw_pixel((px, py), BackendColor { alpha: colour.alpha * c as f64, rgb: colour.rgb })?;
            }
        }
        Ok(())
    }
}
