//! The plots' drawing back end: plotters' RGB bitmap, with text laid out and rasterised
//! here from the embedded font. (plotters' own `ab_glyph` text drops each glyph's left
//! side bearing, so letters sit unevenly; this places every glyph at its outline's
//! bounds.)

use std::sync::OnceLock;

use ab_glyph::{point, Font, FontRef, Glyph, PxScale, ScaleFont};
use plotters::prelude::BitMapBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// The error type of the bitmap back end underneath.
type BitmapError = <BitMapBackend<'static> as DrawingBackend>::ErrorType;
/// What a drawing call returns.
type Drawn<T = ()> = Result<T, DrawingErrorKind<BitmapError>>;

/// The embedded font (the Ubuntu typeface, as the console ships it), parsed once; `None`
/// if it does not parse.
pub(super) fn font() -> Option<&'static FontRef<'static>> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT).ok())
        .as_ref()
}

/// A bitmap back end whose text comes from [`font`].
pub(super) struct PlotBackend<'a> {
    /// Where everything but text is drawn (and text's pixels too).
    bitmap: BitMapBackend<'a>,
    /// The face text is set in.
    font: &'static FontRef<'static>,
}

impl<'a> PlotBackend<'a> {
    /// Draws into `rgb`, `size` pixels, in `font`.
    pub(super) fn new(
        rgb: &'a mut [u8],
        size: (u32, u32),
        font: &'static FontRef<'static>,
    ) -> Self {
        let bitmap = BitMapBackend::with_buffer(rgb, size);
        Self { bitmap, font }
    }

    /// `text` at `size_px` on a baseline at the ascent, so the line's box is
    /// (0, 0)-(width, height); returns the glyphs and that box's size.
    fn layout(&self, text: &str, size_px: f64) -> (Vec<Glyph>, (u32, u32)) {
        let scale = PxScale::from(size_px as f32);
        let face = self.font.as_scaled(scale);
        let (mut x, mut previous) = (0.0_f32, None);
        let mut glyphs = Vec::with_capacity(text.len());
        for c in text.chars() {
            let id = face.glyph_id(c);
            x += previous.map_or(0.0, |p| face.kern(p, id));
            glyphs.push(id.with_scale_and_position(scale, point(x, face.ascent())));
            x += face.h_advance(id);
            previous = Some(id);
        }
        let height = face.ascent() - face.descent();
        (
            glyphs,
            (x.ceil().max(0.0) as u32, height.ceil().max(0.0) as u32),
        )
    }
}

impl DrawingBackend for PlotBackend<'_> {
    type ErrorType = BitmapError;

    fn get_size(&self) -> (u32, u32) {
        self.bitmap.get_size()
    }

    fn ensure_prepared(&mut self) -> Drawn {
        self.bitmap.ensure_prepared()
    }

    fn present(&mut self) -> Drawn {
        self.bitmap.present()
    }

    fn draw_pixel(&mut self, point: BackendCoord, colour: BackendColor) -> Drawn {
        self.bitmap.draw_pixel(point, colour)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Drawn {
        self.bitmap.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Drawn {
        self.bitmap.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn blit_bitmap(&mut self, pos: BackendCoord, (w, h): (u32, u32), src: &[u8]) -> Drawn {
        self.bitmap.blit_bitmap(pos, (w, h), src)
    }

    fn estimate_text_size<S: BackendTextStyle>(&self, text: &str, style: &S) -> Drawn<(u32, u32)> {
        Ok(self.layout(text, style.size()).1)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Drawn {
        let colour = style.color();
        let (glyphs, (width, height)) = self.layout(text, style.size());
        let (width, height) = (width as i32, height as i32);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Center => -width / 2,
            HPos::Right => -width,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let turn = style.transform();
        for outline in glyphs
            .into_iter()
            .filter_map(|g| self.font.outline_glyph(g))
        {
            let bounds = outline.px_bounds();
            let (left, top) = (bounds.min.x as i32 + dx, bounds.min.y as i32 + dy);
            let mut pixels = Vec::new();
            outline.draw(|x, y, coverage| pixels.push((left + x as i32, top + y as i32, coverage)));
            for (x, y, coverage) in pixels {
                let (x, y) = turn.transform(x, y);
                let ink = BackendColor {
                    alpha: colour.alpha * f64::from(coverage),
                    rgb: colour.rgb,
                };
                self.bitmap.draw_pixel((pos.0 + x, pos.1 + y), ink)?;
            }
        }
        Ok(())
    }
}
