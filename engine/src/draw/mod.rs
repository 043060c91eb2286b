//! A small 2D canvas over tiny-skia for pictures a person reads: scene maps, colour-mapped
//! depth, annotated camera frames. Text uses a built-in 5x7 bitmap font.

pub mod font;

use std::path::Path;

use glam::Vec2;
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use crate::error::{EngineError, InputError, Result};

/// An RGBA colour, 8 bits per channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rgba(pub [u8; 4]);

impl Rgba {
    /// Opaque colour.
    pub const fn rgb(r: u8, g: u8, b: u8) -> Self {
        Self([r, g, b, 255])
    }

    /// The same colour with alpha `a`.
    pub const fn with_alpha(self, a: u8) -> Self {
        let [r, g, b, _] = self.0;
        Self([r, g, b, a])
    }

    /// Scales the colour channels by `k` (0..=2), keeping alpha.
    pub fn shade(self, k: f32) -> Self {
        let [r, g, b, a] = self.0;
        let f = |c: u8| (c as f32 * k).clamp(0.0, 255.0) as u8;
        Self([f(r), f(g), f(b), a])
    }

    fn paint(self) -> Paint<'static> {
        let [r, g, b, a] = self.0;
        let mut paint = Paint::default();
        paint.set_color_rgba8(r, g, b, a);
        paint.anti_alias = true;
        paint
    }
}

/// A picture being drawn, in pixel coordinates (x right, y down).
pub struct Canvas {
    pixmap: Pixmap,
}

impl Canvas {
    /// A canvas of `width` x `height` filled with `background`.
    pub fn new(width: u32, height: u32, background: Rgba) -> Result<Self> {
        let mut pixmap = Pixmap::new(width, height)
            .ok_or_else(|| EngineError::Image(format!("cannot make a {width}x{height} picture")))?;
        let [r, g, b, a] = background.0;
        pixmap.fill(Color::from_rgba8(r, g, b, a));
        Ok(Self { pixmap })
    }

    /// A canvas holding an opaque RGBA8 picture (row-major from the top-left), for
    /// example a screenshot to write as PNG.
    pub fn from_rgba8(width: u32, height: u32, rgba: &[u8]) -> Result<Self> {
        let mut canvas = Self::new(width, height, Rgba::rgb(0, 0, 0))?;
        if rgba.len() != canvas.pixmap.data().len() {
            return Err(EngineError::Image(format!(
                "a {width}x{height} picture needs {} bytes, got {}",
                canvas.pixmap.data().len(),
                rgba.len()
            )));
        }
        // Opaque pixels are the same premultiplied or not.
        canvas.pixmap.data_mut().copy_from_slice(rgba);
        for px in canvas.pixmap.data_mut().chunks_exact_mut(4) {
            px[3] = 255;
        }
        Ok(canvas)
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.pixmap.width()
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.pixmap.height()
    }

    /// Sets one pixel (no blending); out-of-range pixels are ignored.
    pub fn put(&mut self, x: u32, y: u32, colour: Rgba) {
        let w = self.pixmap.width();
        if x >= w || y >= self.pixmap.height() {
            return;
        }
        let i = 4 * (y as usize * w as usize + x as usize);
        let [r, g, b, a] = colour.0;
        // Premultiplied storage.
        let pm = |c: u8| ((c as u16 * a as u16 + 127) / 255) as u8;
        if let Some(px) = self.pixmap.data_mut().get_mut(i..i + 4) {
            px.copy_from_slice(&[pm(r), pm(g), pm(b), a]);
        }
    }

    /// Fills an axis-aligned rectangle.
    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, colour: Rgba) {
        if let Some(r) = Rect::from_xywh(x, y, w.max(0.5), h.max(0.5)) {
            self.pixmap
                .fill_rect(r, &colour.paint(), Transform::identity(), None);
        }
    }

    /// Fills a polygon.
    pub fn polygon(&mut self, points: &[Vec2], colour: Rgba) {
        if let Some(path) = path_through(points, true).and_then(PathBuilder::finish) {
            self.fill(&path, colour);
        }
    }

    /// Outlines a polygon.
    pub fn polygon_outline(&mut self, points: &[Vec2], colour: Rgba, width: f32) {
        if let Some(pb) = path_through(points, true) {
            self.stroke(pb, colour, width);
        }
    }

    fn fill(&mut self, path: &tiny_skia::Path, colour: Rgba) {
        self.pixmap.fill_path(
            path,
            &colour.paint(),
            FillRule::Winding,
            Transform::identity(),
            None,
        );
    }

    fn stroke(&mut self, pb: PathBuilder, colour: Rgba, width: f32) {
        if let Some(path) = pb.finish() {
            let stroke = Stroke {
                width,
                ..Stroke::default()
            };
            self.pixmap
                .stroke_path(&path, &colour.paint(), &stroke, Transform::identity(), None);
        }
    }

    /// Fills a circle.
    pub fn circle(&mut self, centre: Vec2, radius: f32, colour: Rgba) {
        if let Some(path) = PathBuilder::from_circle(centre.x, centre.y, radius.max(0.5)) {
            self.fill(&path, colour);
        }
    }

    /// Outlines a circle.
    pub fn ring(&mut self, centre: Vec2, radius: f32, colour: Rgba, width: f32) {
        let mut pb = PathBuilder::new();
        pb.push_circle(centre.x, centre.y, radius.max(0.5));
        self.stroke(pb, colour, width);
    }

    /// A polyline.
    pub fn line(&mut self, points: &[Vec2], colour: Rgba, width: f32) {
        if let Some(pb) = path_through(points, false) {
            self.stroke(pb, colour, width);
        }
    }

    /// Draws `text` with its top-left corner at (x, y), each font pixel `scale` pixels.
    /// Returns the text's width in pixels.
    pub fn text(&mut self, x: f32, y: f32, text: &str, scale: u32, colour: Rgba) -> f32 {
        let s = scale.max(1) as f32;
        let mut cx = x;
        for c in text.chars() {
            let rows = font::glyph(c);
            for (row, bits) in rows.iter().enumerate() {
                for col in 0..5 {
                    if bits & (0b10000 >> col) != 0 {
                        self.rect(cx + col as f32 * s, y + row as f32 * s, s, s, colour);
                    }
                }
            }
            cx += font::ADVANCE as f32 * s;
        }
        cx - x
    }

    /// Text on a dark box, for labels over busy backgrounds.
    pub fn label(&mut self, x: f32, y: f32, text: &str, scale: u32, colour: Rgba) {
        let s = scale.max(1) as f32;
        let w = text.chars().count() as f32 * font::ADVANCE as f32 * s;
        self.rect(
            x - s,
            y - s,
            w + s,
            (font::HEIGHT as f32 + 2.0) * s,
            Rgba([0, 0, 0, 160]),
        );
        self.text(x, y, text, scale, colour);
    }

    /// The picture as PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        self.pixmap
            .encode_png()
            .map_err(|e| EngineError::Image(format!("PNG encoding: {e}")))
    }

    /// Writes the picture as a PNG file.
    pub fn save_png(&self, path: &Path) -> Result<()> {
        let bytes = self.to_png()?;
        Ok(
            std::fs::write(path, bytes).map_err(|source| InputError::Io {
                path: path.to_path_buf(),
                source,
            })?,
        )
    }
}

/// A path through `points` in order, back to the first when `closed`; `None` for no
/// points.
fn path_through(points: &[Vec2], closed: bool) -> Option<PathBuilder> {
    let mut pb = PathBuilder::new();
    let mut it = points.iter();
    let first = it.next()?;
    pb.move_to(first.x, first.y);
    for p in it {
        pb.line_to(p.x, p.y);
    }
    if closed {
        pb.close();
    }
    Some(pb)
}

/// Splits `text` into lines of at most `width` characters at spaces.
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.len() + 1 + word.len() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Vec2> {
        vec![
            Vec2::new(4.0, 4.0),
            Vec2::new(16.0, 4.0),
            Vec2::new(16.0, 16.0),
            Vec2::new(4.0, 16.0),
        ]
    }

    fn pixel(canvas: &Canvas, x: u32, y: u32) -> [u8; 4] {
        canvas
            .pixmap
            .pixel(x, y)
            .map_or([0; 4], |p| [p.red(), p.green(), p.blue(), p.alpha()])
    }

    #[test]
    fn a_polygon_is_filled_and_its_outline_is_closed() {
        let red = Rgba::rgb(255, 0, 0);
        let mut filled = Canvas::new(20, 20, Rgba::rgb(0, 0, 0)).unwrap();
        filled.polygon(&square(), red);
        assert_eq!(pixel(&filled, 10, 10), red.0);
        let mut outlined = Canvas::new(20, 20, Rgba::rgb(0, 0, 0)).unwrap();
        outlined.polygon_outline(&square(), red, 2.0);
        assert_eq!(pixel(&outlined, 10, 10), [0, 0, 0, 255]);
        // The closing edge, from the last corner back to the first, is drawn.
        assert_eq!(pixel(&outlined, 4, 10), red.0);
        // An open line through the same corners leaves that edge out.
        let mut line = Canvas::new(20, 20, Rgba::rgb(0, 0, 0)).unwrap();
        line.line(&square(), red, 2.0);
        assert_eq!(pixel(&line, 4, 10), [0, 0, 0, 255]);
        assert_eq!(pixel(&line, 16, 10), red.0);
    }

    #[test]
    fn no_points_draw_nothing() {
        let mut canvas = Canvas::new(8, 8, Rgba::rgb(0, 0, 0)).unwrap();
        let before = canvas.to_png().unwrap();
        canvas.polygon(&[], Rgba::rgb(255, 0, 0));
        canvas.polygon_outline(&[], Rgba::rgb(255, 0, 0), 1.0);
        canvas.line(&[], Rgba::rgb(255, 0, 0), 1.0);
        assert_eq!(canvas.to_png().unwrap(), before);
        assert!(path_through(&[], true).is_none());
    }
}
