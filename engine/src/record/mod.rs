//! Mission recordings: sinks that follow a running mission step by step and write it
//! somewhere. Each sink is a [`Recorder`]: the mission's own event log
//! ([`crate::replay::EventsWriter`], `.events`), Rerun's format ([`rrd`], `.rrd`, with the
//! `rerun` feature), MCAP with Foxglove's schemas ([`mcap`], `.mcap`) and raw camera frames
//! as files ([`frames`], `heroic run --frames`). What a recording
//! holds and how often is [`Rates`]'; the numbers every sink logs are read off the mission
//! once, by [`sample`].

pub mod camera;
pub mod frames;
pub mod mcap;
#[cfg(feature = "rerun")]
pub mod rrd;
pub mod sample;

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::mission::{Event, Mission};

/// A sink following a mission. The runner calls [`Recorder::record`] after every step
/// with the whole event log so far (each sink keeps its own place in it), and
/// [`Recorder::finish`] once at the end (or when the run stops early).
pub trait Recorder: Send {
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
    /// Camera frames are recorded at the renderer's resolution divided by this (2: 320x240
    /// from 640x480; 1: full resolution), see [`camera::camera_sample`].
    pub camera_decimation: u32,
}

impl Default for Rates {
    fn default() -> Self {
        Self {
            pose_period_s: 1.0,
            camera_period_s: 2.0,
            belief_period_s: 10.0,
            camera_decimation: 2,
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

/// Several sinks as one. A sink that fails is dropped with its error kept (one failing
/// sink never stops the mission or the other sinks; the caller reports the failures).
#[derive(Default)]
pub struct Recorders {
    sinks: Vec<Box<dyn Recorder>>,
    failures: Vec<String>,
}

impl Recorders {
    /// No sinks yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a sink.
    pub fn push(&mut self, sink: Box<dyn Recorder>) {
        self.sinks.push(sink);
    }

    /// Whether there are no sinks.
    pub fn is_empty(&self) -> bool {
        self.sinks.is_empty()
    }

    /// Where each live sink writes.
    pub fn paths(&self) -> Vec<std::path::PathBuf> {
        self.sinks.iter().map(|s| s.path().to_path_buf()).collect()
    }

    /// Calls every sink's `record`; one that fails is dropped.
    pub fn record(&mut self, mission: &Mission, events: &[Event]) {
        self.each(|sink| sink.record(mission, events));
    }

    /// Calls every sink's `finish`.
    pub fn finish(&mut self, mission: &Mission, events: &[Event]) {
        self.each(|sink| sink.finish(mission, events));
    }

    /// The failures so far ("PATH: error"), each once.
    pub fn take_failures(&mut self) -> Vec<String> {
        std::mem::take(&mut self.failures)
    }

    fn each(&mut self, mut call: impl FnMut(&mut dyn Recorder) -> Result<()>) {
        let failures = &mut self.failures;
        self.sinks.retain_mut(|sink| {
            let called =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| call(sink.as_mut())));
            let why = match called {
                Ok(Ok(())) => return true,
                Ok(Err(e)) => e.to_string(),
                Err(payload) => format!("panicked: {}", crate::error::panic_text(payload.as_ref())),
            };
            failures.push(format!("{}: {why}", sink.path().display()));
            false
        });
    }
}

/// The sinks of `paths` (by extension: `.rrd`, `.mcap`, `.events`; each `.rrd` and `.mcap`
/// gets its `.events` beside it, so the recording can be replayed) and of `connect` (a
/// running Rerun viewer's URL), opened on `mission` before its first step or in the middle
/// (the `.events` file then holds the inputs and the `events` given so far).
pub fn open_all(
    paths: &[PathBuf],
    connect: Option<&str>,
    mission: &Mission,
    rates: Rates,
) -> Result<Recorders> {
    let mut sinks = Recorders::new();
    let mut events_files: Vec<PathBuf> = Vec::new();
    for path in paths {
        match extension(path) {
            "events" => events_files.push(path.clone()),
            "rrd" => {
                sinks.push(open_rrd(path, rates)?);
                events_files.push(path.with_extension("events"));
            }
            "mcap" => {
                sinks.push(open_mcap(path, mission, rates)?);
                events_files.push(path.with_extension("events"));
            }
            other => return Err(unknown_extension(path, other)),
        }
    }
    events_files.sort();
    events_files.dedup();
    for path in events_files {
        sinks.push(Box::new(crate::replay::EventsWriter::create(
            &path, mission,
        )?));
    }
    if let Some(url) = connect {
        sinks.push(connect_rrd(url, rates)?);
    }
    Ok(sinks)
}

/// Checks a recording path's extension (before a mission is built).
pub fn check_path(path: &Path) -> Result<()> {
    match extension(path) {
        "rrd" if !cfg!(feature = "rerun") => Err(no_rerun(path)),
        "rrd" | "mcap" | "events" => Ok(()),
        other => Err(unknown_extension(path, other)),
    }
}

fn extension(path: &Path) -> &str {
    path.extension().and_then(|e| e.to_str()).unwrap_or("")
}

fn unknown_extension(path: &Path, ext: &str) -> crate::EngineError {
    crate::EngineError::Recording(format!(
        "{}: unknown extension '{ext}' (expected .rrd, .mcap or .events)",
        path.display()
    ))
}

fn no_rerun(path: &Path) -> crate::EngineError {
    crate::EngineError::Recording(format!(
        "{}: this build has no Rerun recording (the engine's `rerun` feature is off)",
        path.display()
    ))
}

#[cfg(feature = "rerun")]
fn open_rrd(path: &Path, rates: Rates) -> Result<Box<dyn Recorder>> {
    Ok(Box::new(rrd::RrdRecorder::save(path, rates)?))
}

#[cfg(not(feature = "rerun"))]
fn open_rrd(path: &Path, _rates: Rates) -> Result<Box<dyn Recorder>> {
    Err(no_rerun(path))
}

#[cfg(feature = "rerun")]
fn connect_rrd(url: &str, rates: Rates) -> Result<Box<dyn Recorder>> {
    Ok(Box::new(rrd::RrdRecorder::connect(url, rates)?))
}

#[cfg(not(feature = "rerun"))]
fn connect_rrd(url: &str, _rates: Rates) -> Result<Box<dyn Recorder>> {
    Err(no_rerun(Path::new(url)))
}

fn open_mcap(path: &Path, mission: &Mission, rates: Rates) -> Result<Box<dyn Recorder>> {
    Ok(Box::new(mcap::McapRecorder::create(path, mission, rates)?))
}
