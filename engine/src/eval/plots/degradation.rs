//! Degradation curves: success against one fault's level (drop share, delay), one line per
//! series (a tier, or all tiers), each point with its 95% interval as a whisker.

use std::path::Path;

use plotters::prelude::*;

use super::{colour, render, shape_error, with_legend, Area, Drawn, RateCell, FONT};
use crate::error::Result;

/// The chart: `series[i]` is a name and one cell per x in `xs`.
#[derive(Clone, Copy, Debug)]
pub struct DegradationCurves<'a> {
    /// The caption.
    pub title: &'a str,
    /// The x axis's description (with its unit).
    pub x_desc: &'a str,
    /// The fault levels along x, ascending.
    pub xs: &'a [f64],
    /// One line per series: its name and a cell per x.
    pub series: &'a [(&'a str, Vec<RateCell>)],
}

/// Writes the chart to `path` as PNG. An input error when there are fewer than two x
/// values, they do not ascend, or a series lacks a cell per x.
pub fn degradation_curves(path: &Path, chart: &DegradationCurves) -> Result<()> {
    let xs = chart.xs;
    if xs.len() < 2 || !xs.iter().all(|x| x.is_finite()) || xs.windows(2).any(|w| w[0] >= w[1]) {
        return Err(shape_error(
            "degradation",
            "xs",
            format!("{xs:?}"),
            "needs two or more ascending values",
        ));
    }
    if chart.series.is_empty()
        || chart
            .series
            .iter()
            .any(|(_, cells)| cells.len() != xs.len())
    {
        return Err(shape_error(
            "degradation",
            "series",
            chart.series.len(),
            &format!("needs at least one series of {} cells", xs.len()),
        ));
    }
    render(path, |area| draw(area, chart))
}

/// The chart itself: axes, one line with whiskers per series, the legend.
fn draw(area: &Area, chart: &DegradationCurves) -> Drawn {
    let names: Vec<&str> = chart.series.iter().map(|(name, _)| *name).collect();
    let plot = with_legend(area, "tier", &names)?;
    let (first, last) = (chart.xs[0], chart.xs[chart.xs.len() - 1]);
    let pad = 0.04 * (last - first);
    let mut axes = ChartBuilder::on(&plot)
        .caption(chart.title, (FONT, 24))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(first - pad..last + pad, 0.0..1.0_f64)?;
    axes.configure_mesh()
        .x_desc(chart.x_desc)
        .y_desc("success (95% Wilson interval)")
        .y_label_formatter(&|y| format!("{:.0}%", y * 100.0))
        .max_light_lines(1)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 16))
        .draw()?;
    let cap = 0.01 * (last - first);
    for (s, (_, cells)) in chart.series.iter().enumerate() {
        let points: Vec<(f64, f64)> = chart
            .xs
            .iter()
            .zip(cells)
            .map(|(x, c)| (*x, c.rate))
            .collect();
        axes.draw_series(LineSeries::new(points.clone(), colour(s).stroke_width(3)))?;
        axes.draw_series(
            points
                .iter()
                .map(|p| Circle::new(*p, 5, colour(s).filled())),
        )?;
        let whiskers = chart.xs.iter().zip(cells).flat_map(|(x, c)| {
            let line = |pts: Vec<(f64, f64)>| PathElement::new(pts, colour(s).stroke_width(1));
            [
                line(vec![(*x, c.low), (*x, c.high)]),
                line(vec![(x - cap, c.low), (x + cap, c.low)]),
                line(vec![(x - cap, c.high), (x + cap, c.high)]),
            ]
        });
        axes.draw_series(whiskers)?;
    }
    Ok(())
}
