//! Success rate per tier, one bar per method, with its 95% interval as a whisker.

use std::path::Path;

use plotters::prelude::*;

use super::slots::{name_at, Slots};
use super::{colour, render, shape_error, with_legend, Area, Drawn, FONT};
use crate::error::Result;
use crate::eval::stats::wilson_95;

/// One bar: a success rate and its interval, shares in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateCell {
    /// The success rate.
    pub rate: f64,
    /// The interval's lower end.
    pub low: f64,
    /// The interval's upper end.
    pub high: f64,
}

impl RateCell {
    /// `successes` out of `n` with its 95% Wilson interval; `None` where
    /// [`wilson_95`] has none.
    pub fn wilson(successes: u64, n: u64) -> Option<Self> {
        let (low, high) = wilson_95(successes, n)?;
        let rate = successes as f64 / n as f64;
        Some(Self { rate, low, high })
    }
}

/// The grouped-bar chart: `cells[tier][method]`.
#[derive(Clone, Copy, Debug)]
pub struct SuccessBars<'a> {
    /// The caption.
    pub title: &'a str,
    /// The groups along x, in order.
    pub tiers: &'a [&'a str],
    /// The bars in each group, in order (and the legend).
    pub methods: &'a [&'a str],
    /// One row per tier, one cell per method.
    pub cells: &'a [Vec<RateCell>],
}

/// Share of a tier's slot the bars fill (the rest is the gap between tiers).
const GROUP_WIDTH: f64 = 0.8;

/// Writes the chart to `path` as PNG. An input error when `cells` is not one row per tier
/// of one cell per method, or when there are no tiers or no methods.
pub fn success_bars(path: &Path, chart: &SuccessBars) -> Result<()> {
    let (tiers, methods) = (chart.tiers.len(), chart.methods.len());
    if tiers == 0 || methods == 0 {
        return Err(shape_error(
            "success bars",
            "tiers x methods",
            format!("{tiers} x {methods}"),
            "needs at least one of each",
        ));
    }
    if chart.cells.len() != tiers || chart.cells.iter().any(|row| row.len() != methods) {
        let shape: Vec<usize> = chart.cells.iter().map(Vec::len).collect();
        return Err(shape_error(
            "success bars",
            "cells",
            format!("{shape:?}"),
            &format!("needs {tiers} rows of {methods}"),
        ));
    }
    render(path, |area| draw(area, chart))
}

/// The chart itself: axes, one series of bars and whiskers per method, the legend.
fn draw(area: &Area, chart: &SuccessBars) -> Drawn {
    let plot = with_legend(area, "method", chart.methods)?;
    let mut axes = ChartBuilder::on(&plot)
        .caption(chart.title, (FONT, 24))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(Slots::new(chart.tiers.len()), 0.0..1.0_f64)?;
    let tier_name = |x: &f64| name_at(chart.tiers, *x);
    axes.configure_mesh()
        .disable_x_mesh()
        .x_label_formatter(&tier_name)
        .y_label_formatter(&|y| format!("{:.0}%", y * 100.0))
        .y_desc("success (95% Wilson interval)")
        .max_light_lines(1)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 16))
        .draw()?;
    let bar_width = GROUP_WIDTH / chart.methods.len() as f64;
    for m in 0..chart.methods.len() {
        let fill = colour(m).filled();
        let cells = chart
            .cells
            .iter()
            .enumerate()
            .filter_map(|(t, row)| Some((t, *row.get(m)?)));
        let left_of = |t: usize| t as f64 - GROUP_WIDTH / 2.0 + m as f64 * bar_width;
        let bars = cells.clone().map(|(t, c)| {
            Rectangle::new([(left_of(t), 0.0), (left_of(t) + bar_width, c.rate)], fill)
        });
        axes.draw_series(bars)?;
        let whiskers =
            cells.flat_map(|(t, c)| whisker(left_of(t) + bar_width / 2.0, bar_width / 4.0, c));
        axes.draw_series(whiskers)?;
    }
    Ok(())
}

/// The interval of `cell` at `x`: a vertical line from low to high and a cap `cap` wide
/// each side at either end.
fn whisker(x: f64, cap: f64, cell: RateCell) -> [PathElement<(f64, f64)>; 3] {
    let (low, high) = (cell.low, cell.high);
    let line = |points: Vec<(f64, f64)>| PathElement::new(points, BLACK.stroke_width(2));
    [
        line(vec![(x, low), (x, high)]),
        line(vec![(x - cap, low), (x + cap, low)]),
        line(vec![(x - cap, high), (x + cap, high)]),
    ]
}
