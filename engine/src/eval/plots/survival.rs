//! Survival curves of time-to-find: the share of episodes not yet found against time, one
//! step line per method, failures censored at the budget.

use std::path::Path;

use plotters::prelude::*;

use super::{colour, render, shape_error, with_legend, Area, Drawn, FONT};
use crate::error::Result;
use crate::eval::stats::survival_steps;

/// The survival chart: one curve per `(method, times_s)`, `None` a failure.
#[derive(Clone, Copy, Debug)]
pub struct SurvivalCurves<'a> {
    /// The caption.
    pub title: &'a str,
    /// One series per method: its name and its episodes' find times, seconds.
    pub series: &'a [(&'a str, &'a [Option<f64>])],
    /// The budget: the x axis ends here and failures are censored at it, seconds.
    pub censor_s: f64,
    /// The legend's heading (what a series is: "method", "fault level").
    pub legend: &'a str,
}

/// Writes the chart to `path` as PNG. An input error for no series, a series without
/// episodes, or a budget that is not positive and finite.
pub fn survival_curves(path: &Path, chart: &SurvivalCurves) -> Result<()> {
    if !(chart.censor_s.is_finite() && chart.censor_s > 0.0) {
        return Err(shape_error(
            "survival",
            "censor_s",
            chart.censor_s,
            "must be positive",
        ));
    }
    let mut curves = Vec::with_capacity(chart.series.len());
    for (name, times_s) in chart.series {
        let steps = survival_steps(times_s, chart.censor_s);
        curves
            .push(steps.ok_or_else(|| shape_error("survival", "series", name, "has no episodes"))?);
    }
    if curves.is_empty() {
        return Err(shape_error(
            "survival",
            "series",
            "[]",
            "needs at least one method",
        ));
    }
    render(path, |area| draw(area, chart, &curves))
}

/// The chart itself: axes, one step line per method, the legend.
fn draw(area: &Area, chart: &SurvivalCurves, curves: &[Vec<(f64, f64)>]) -> Drawn {
    let names: Vec<&str> = chart.series.iter().map(|(name, _)| *name).collect();
    let plot = with_legend(area, chart.legend, &names)?;
    let mut axes = ChartBuilder::on(&plot)
        .caption(chart.title, (FONT, 24))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..chart.censor_s, 0.0..1.0_f64)?;
    axes.configure_mesh()
        .x_desc("time (s)")
        .x_label_formatter(&|t| format!("{t:.0}"))
        .y_desc("share not yet found")
        .y_label_formatter(&|y| format!("{:.0}%", y * 100.0))
        .max_light_lines(1)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 16))
        .draw()?;
    for (m, steps) in curves.iter().enumerate() {
        axes.draw_series(LineSeries::new(staircase(steps), colour(m).stroke_width(3)))?;
    }
    Ok(())
}

/// The corners of a step curve as a polyline: flat to each next time, then down.
fn staircase(steps: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut points = Vec::with_capacity(2 * steps.len());
    for pair in steps.windows(2) {
        if let [(t0, s0), (t1, s1)] = pair {
            points.extend([(*t0, *s0), (*t1, *s0), (*t1, *s1)]);
        }
    }
    points
}
