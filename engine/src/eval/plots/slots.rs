//! An x axis of named slots: slot i spans [i - 1/2, i + 1/2], its tick and label at i, and
//! bars may sit anywhere inside it (plotters' segmented axis has no positions between
//! segment edges, and its key-point wrapper has no default label formatting).

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

/// `count` slots along a continuous axis from -1/2 to `count` - 1/2.
pub(super) struct Slots {
    /// How many slots.
    count: usize,
    /// The continuous axis underneath.
    axis: RangedCoordf64,
}

impl Slots {
    /// `count` slots.
    pub(super) fn new(count: usize) -> Self {
        let axis = (-0.5..count as f64 - 0.5).into();
        Self { count, axis }
    }
}

impl Ranged for Slots {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.axis.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, _hint: Hint) -> Vec<f64> {
        (0..self.count).map(|i| i as f64).collect()
    }

    fn range(&self) -> Range<f64> {
        self.axis.range()
    }
}

/// The name of the slot centred nearest `x` (empty off the ends).
pub(super) fn name_at(names: &[&str], x: f64) -> String {
    let slot = x.round();
    let found = (slot >= 0.0).then(|| names.get(slot as usize)).flatten();
    found.map(|name| name.to_string()).unwrap_or_default()
}
