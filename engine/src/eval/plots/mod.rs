//! The evaluation's PNG plots (plotters, bitmap back end only): success rates with their
//! 95% intervals per tier ([`success_bars`]), survival curves of time-to-find
//! ([`survival_curves`]), failure causes per method ([`failure_causes`]) and the soak's
//! success against a fault's level ([`degradation_curves`]). Each takes
//! plain numbers, not a mission or a table, and writes one `PLOT_WIDTH_PX` x
//! `PLOT_HEIGHT_PX` PNG.
//!
//! Text uses the Ubuntu typeface embedded by `epaint_default_fonts` (already the console's
//! font), laid out by `backend` with `ab_glyph`: no system font is looked up, so the plots
//! draw the same on a bare machine.

mod backend;
mod causes;
mod degradation;
mod slots;
mod success;
mod survival;

pub use causes::{failure_causes, FailureCauses};
pub use degradation::{degradation_curves, DegradationCurves};
pub use success::{success_bars, RateCell, SuccessBars};
pub use survival::{survival_curves, SurvivalCurves};

use std::error::Error;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use self::backend::{font, PlotBackend};
use crate::draw::Canvas;
use crate::error::{EngineError, Result};

/// Width of every plot, pixels.
pub const PLOT_WIDTH_PX: u32 = 960;
/// Height of every plot, pixels.
pub const PLOT_HEIGHT_PX: u32 = 540;

/// The font family plotters' text styles name (the back end sets all text in its one
/// embedded face, whatever the family).
const FONT: &str = "sans-serif";
/// Width of the legend strip at the right of every plot, pixels.
const LEGEND_WIDTH_PX: u32 = 190;
/// Okabe-Ito colours (distinguishable with colour-blindness), then grey and purple, one
/// per method or cause (six methods and four ablations need ten).
const PALETTE: [RGBColor; 10] = [
    RGBColor(0, 114, 178),
    RGBColor(230, 159, 0),
    RGBColor(0, 158, 115),
    RGBColor(213, 94, 0),
    RGBColor(86, 180, 233),
    RGBColor(204, 121, 167),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
    RGBColor(140, 140, 140),
    RGBColor(110, 60, 160),
];

/// The drawing area a plot draws on.
type Area<'a> = DrawingArea<PlotBackend<'a>, Shift>;
/// What drawing returns: plotters' errors, boxed, to be worded once in [`render`].
type Drawn = std::result::Result<(), Box<dyn Error>>;

/// The colour of series `index` (the palette repeats past ten).
fn colour(index: usize) -> RGBColor {
    PALETTE.get(index % PALETTE.len()).copied().unwrap_or(BLACK)
}

/// Draws a white `PLOT_WIDTH_PX` x `PLOT_HEIGHT_PX` picture with `draw` and writes it to
/// `path` as PNG.
fn render(path: &Path, draw: impl FnOnce(&Area) -> Drawn) -> Result<()> {
    let font = font()
        .ok_or_else(|| EngineError::Image("plots: the embedded font does not parse".into()))?;
    let (width, height) = (PLOT_WIDTH_PX, PLOT_HEIGHT_PX);
    let mut rgb = vec![255_u8; (width * height * 3) as usize];
    let drawn = {
        let area = PlotBackend::new(&mut rgb, (width, height), font).into_drawing_area();
        draw(&area).and_then(|()| Ok(area.present()?))
    };
    drawn.map_err(|e| EngineError::Image(format!("plot {}: {e}", path.display())))?;
    let rgba: Vec<u8> = rgb
        .chunks_exact(3)
        .flat_map(|pixel| {
            let [r, g, b] = <[u8; 3]>::try_from(pixel).unwrap_or_default();
            [r, g, b, 255]
        })
        .collect();
    Canvas::from_rgba8(width, height, &rgba)?.save_png(path)
}

/// Splits off the legend strip at the right and lists `names` in it, a swatch of
/// `colour(i)` before each; returns the area left for the chart.
fn with_legend<'a>(
    area: &Area<'a>,
    heading: &str,
    names: &[&str],
) -> Result<Area<'a>, Box<dyn Error>> {
    let (chart, legend) = area.split_horizontally(PLOT_WIDTH_PX - LEGEND_WIDTH_PX);
    let text = (FONT, 17).into_font().color(&BLACK);
    legend.draw(&Text::new(heading.to_string(), (8, 48), text.clone()))?;
    for (i, name) in names.iter().enumerate() {
        let y = 80 + 26 * i as i32;
        legend.draw(&Rectangle::new([(8, y), (26, y + 16)], colour(i).filled()))?;
        legend.draw(&Text::new(name.to_string(), (34, y), text.clone()))?;
    }
    Ok(chart)
}

/// An input error for plot `what`: `field` does not have the shape it should.
fn shape_error(
    what: &str,
    field: &str,
    value: impl std::fmt::Display,
    reason: &str,
) -> EngineError {
    EngineError::invalid(format!("plot {what}"), field, value, reason)
}

#[cfg(test)]
mod tests;
