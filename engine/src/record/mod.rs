//! Mission recordings: sinks that follow a running mission step by step and write it
//! somewhere. Each sink is a [`Recorder`]: the mission's own event log
//! ([`crate::replay::EventsWriter`], `.events`), Rerun's format ([`rrd`], `.rrd`, with the
//! `rerun` feature), MCAP with Foxglove's schemas ([`mcap`], `.mcap`) and raw camera frames
//! as files ([`frames`], `heroic run --frames`). What a recording
//! holds and how often is [`Rates`]'; the numbers every sink logs are read off the mission
//! once, by [`sample`].

pub mod frames;
pub mod mcap;
#[cfg(feature = "rerun")]
pub mod rrd;
pub mod sample;

use std::path::Path;

use crate::error::Result;
use crate::mission::{Event, Mission};

/// A sink following a mission. The runner calls [`Recorder::record`] after every step
/// with the whole event log so far (each sink keeps its own place in it), and
/// [`Recorder::finish`] once at the end (or when the run stops early).
pub trait Recorder {
    /// Records what changed since the last call.
    fn record(&mut self, mission: &Mission, events: &[Event]) -> Result<()>;
    /// Records the rest and the outcome, and flushes.
    fn finish(&mut self, mission: &Mission, events: &[Event]) -> Result<()>;
    /// Where it writes.
    fn path(&self) -> &Path;
}

/// How often a recording samples the mission (the defaults are the README's "default
/// rates").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// Robot poses and trajectories: every this many sim seconds.
    pub pose_period_s: f32,
    /// Camera colour, depth and boxes (full mode): every this many sim seconds, at the
    /// first reflex tick on or after each multiple.
    pub camera_period_s: f32,
    /// Belief grids, rays, leads, blacklists: every this many sim seconds.
    pub belief_period_s: f32,
}

impl Default for Rates {
    fn default() -> Self {
        Self {
            pose_period_s: 0.5,
            camera_period_s: 2.0,
            belief_period_s: 5.0,
        }
    }
}

/// A clock that fires once per period of sim time (the first call fires).
#[derive(Clone, Copy, Debug)]
pub struct Every {
    period_s: f32,
    next_s: f32,
}

impl Every {
    /// Fires every `period_s` sim seconds.
    pub fn new(period_s: f32) -> Self {
        Self {
            period_s,
            next_s: 0.0,
        }
    }

    /// Whether sim time `t_s` is due; if so, the next is a period on.
    pub fn due(&mut self, t_s: f32) -> bool {
        if t_s + 1e-4 < self.next_s {
            return false;
        }
        while self.next_s <= t_s + 1e-4 {
            self.next_s += self.period_s.max(1e-3);
        }
        true
    }
}

/// Several sinks as one: each is called in turn; the first error is returned after all
/// have been called (one failing sink does not stop the others recording).
#[derive(Default)]
pub struct Recorders(pub Vec<Box<dyn Recorder>>);

impl Recorders {
    /// Calls every sink's `record`.
    pub fn record(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        let mut first = Ok(());
        for r in &mut self.0 {
            if let Err(e) = r.record(mission, events) {
                first = first.and(Err(e));
            }
        }
        first
    }

    /// Calls every sink's `finish`.
    pub fn finish(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        let mut first = Ok(());
        for r in &mut self.0 {
            if let Err(e) = r.finish(mission, events) {
                first = first.and(Err(e));
            }
        }
        first
    }
}
