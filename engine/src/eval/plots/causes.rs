//! Failure causes per method as stacked bars: each method's failed episodes split by why
//! they failed.

use std::path::Path;

use plotters::prelude::*;

use super::slots::{name_at, Slots};
use super::{colour, render, shape_error, with_legend, Area, Drawn, FONT};
use crate::error::Result;

/// The stacked-bar chart: `counts[method][cause]` episodes.
#[derive(Clone, Copy, Debug)]
pub struct FailureCauses<'a> {
    /// The caption.
    pub title: &'a str,
    /// The bars along x, in order.
    pub methods: &'a [&'a str],
    /// The stacked segments, bottom up (and the legend).
    pub causes: &'a [&'a str],
    /// One row per method, one count per cause.
    pub counts: &'a [Vec<u64>],
}

/// Share of a method's slot its bar fills.
const BAR_WIDTH: f64 = 0.6;

/// Writes the chart to `path` as PNG. An input error when `counts` is not one row per
/// method of one count per cause, or when there are no methods or no causes.
pub fn failure_causes(path: &Path, chart: &FailureCauses) -> Result<()> {
    let (methods, causes) = (chart.methods.len(), chart.causes.len());
    if methods == 0 || causes == 0 {
        return Err(shape_error(
            "failure causes",
            "methods x causes",
            format!("{methods} x {causes}"),
            "needs at least one of each",
        ));
    }
    if chart.counts.len() != methods || chart.counts.iter().any(|row| row.len() != causes) {
        let shape: Vec<usize> = chart.counts.iter().map(Vec::len).collect();
        return Err(shape_error(
            "failure causes",
            "counts",
            format!("{shape:?}"),
            &format!("needs {methods} rows of {causes}"),
        ));
    }
    render(path, |area| draw(area, chart))
}

/// The chart itself: axes, one stacked bar per method, the legend of causes.
fn draw(area: &Area, chart: &FailureCauses) -> Drawn {
    let plot = with_legend(area, "cause", chart.causes)?;
    let tallest = chart
        .counts
        .iter()
        .map(|row| row.iter().sum::<u64>())
        .max()
        .unwrap_or(0);
    let top = (tallest.max(1) as f64 * 1.1).ceil();
    let mut axes = ChartBuilder::on(&plot)
        .caption(chart.title, (FONT, 24))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(Slots::new(chart.methods.len()), 0.0..top)?;
    let method_name = |x: &f64| name_at(chart.methods, *x);
    axes.configure_mesh()
        .disable_x_mesh()
        .x_label_formatter(&method_name)
        .y_label_formatter(&|y| format!("{y:.0}"))
        .y_desc("failed episodes")
        .max_light_lines(1)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 16))
        .draw()?;
    for (m, row) in chart.counts.iter().enumerate() {
        let (left, right) = (m as f64 - BAR_WIDTH / 2.0, m as f64 + BAR_WIDTH / 2.0);
        let mut base = 0.0;
        for (c, count) in row.iter().enumerate() {
            let next = base + *count as f64;
            axes.draw_series([Rectangle::new(
                [(left, base), (right, next)],
                colour(c).filled(),
            )])?;
            base = next;
        }
    }
    Ok(())
}
