//! The `.events` file: JSON lines, one object per line, each with one key saying what it is:
//! `{"header": ..}` first (format, version, scene, mode, settings), then `{"input": ..}` for
//! each operator text, `{"answer": ..}` for each language-model answer
//! ([`ModelAnswer`]) and `{"event": ..}` for each event, in the order they happened, then
//! `{"end": ..}` with the outcome and the event-log hash. [`EventsWriter`] writes it as the
//! mission runs, flushing at least every [`FLUSH_EVERY_S`] of wall time, so a killed run
//! leaves a file that replays to its last flush ([`EventsLog::read`] accepts a last line
//! cut short and a missing end).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use crate::error::{read_text, InputError, Result};
use crate::mission::{log_hash, Event, Mission, MissionConfig, Mode, OperatorInput, Outcome};
use crate::planner::ModelAnswer;
use crate::record::Recorder;
use crate::scene::Scene;

/// The `format` of a header.
pub const EVENTS_FORMAT: &str = "heroic-events";

/// The format version this build writes and reads: 3 answers a verifier request about the
/// frame it was asked on (session 15), so a version-2 recording, whose verdicts came from
/// the next frame, would not replay to its own events; 2 logged the hold's gate (iv) (the
/// `on_station` agent event) and may carry a language model's goal estimate and cue prior
/// in the header's config.
pub const EVENTS_FORMAT_VERSION: u32 = 3;

/// The writer flushes at least this often, wall seconds.
pub const FLUSH_EVERY_S: f64 = 2.0;

/// What a replay needs to rebuild the mission.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`EVENTS_FORMAT`].
    pub format: String,
    /// [`EVENTS_FORMAT_VERSION`].
    pub version: u32,
    /// The heroic build that wrote it.
    pub heroic: String,
    /// The scene, whole (a generated scene is only reproducible by the same generator).
    pub scene: Scene,
    /// Full or lite perception.
    pub mode: Mode,
    /// The mission settings.
    pub config: MissionConfig,
}

impl Header {
    /// The header of `mission`.
    pub fn of(mission: &Mission) -> Self {
        Self {
            format: EVENTS_FORMAT.into(),
            version: EVENTS_FORMAT_VERSION,
            heroic: env!("CARGO_PKG_VERSION").into(),
            scene: mission.scene().clone(),
            mode: mission.mode(),
            config: mission.config().clone(),
        }
    }
}

/// The last line: how it ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct End {
    /// The outcome.
    pub outcome: Outcome,
    /// [`log_hash`] of every event, as 16 hex digits.
    pub event_log_hash: String,
    /// Steps taken.
    pub steps: u64,
}

/// One line of the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Line {
    Header(Box<Header>),
    Input(OperatorInput),
    Answer(Box<ModelAnswer>),
    Event(Event),
    End(End),
}

/// A `.events` file read back.
#[derive(Clone, Debug, PartialEq)]
pub struct EventsLog {
    /// Where it was read from.
    pub path: PathBuf,
    /// The header.
    pub header: Header,
    /// Every operator input, in order.
    pub inputs: Vec<OperatorInput>,
    /// Every language-model answer, in order.
    pub answers: Vec<ModelAnswer>,
    /// Every event, in order.
    pub events: Vec<Event>,
    /// The end line; `None` for a run killed before it ended.
    pub end: Option<End>,
    /// Whether the last line was cut short (and skipped).
    pub cut_short: bool,
}

impl EventsLog {
    /// Reads `path`: the header must be there and of this version; a last line cut short
    /// and a missing end are accepted (the run was killed); anything else unreadable is an
    /// error naming the line.
    pub fn read(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        let bad = |line: usize, message: String| InputError::Parse {
            path: path.to_path_buf(),
            message: format!("line {line}: {message}"),
        };
        let lines: Vec<&str> = text.lines().collect();
        let mut header = None;
        let (mut inputs, mut answers, mut events, mut end) =
            (Vec::new(), Vec::new(), Vec::new(), None);
        let mut cut_short = false;
        for (k, raw) in lines.iter().enumerate() {
            let line = match serde_json::from_str::<Line>(raw) {
                Ok(line) => line,
                Err(e) if k + 1 == lines.len() && !text.ends_with('\n') && e.is_eof() => {
                    cut_short = true;
                    break;
                }
                Err(e) => return Err(bad(k + 1, e.to_string()).into()),
            };
            match (line, &header) {
                (Line::Header(h), None) => {
                    if h.format != EVENTS_FORMAT || h.version != EVENTS_FORMAT_VERSION {
                        return Err(bad(
                            1,
                            format!(
                                "format {} version {} (this build reads {EVENTS_FORMAT} version {EVENTS_FORMAT_VERSION})",
                                h.format, h.version
                            ),
                        )
                        .into());
                    }
                    h.scene.validate(&path.display().to_string())?;
                    check_config(&h.config).map_err(|m| bad(1, m))?;
                    header = Some(*h);
                }
                (_, None) => return Err(bad(1, "the first line is not the header".into()).into()),
                (Line::Header(_), Some(_)) => {
                    return Err(bad(k + 1, "a second header".into()).into())
                }
                (_, Some(_)) if end.is_some() => {
                    return Err(bad(k + 1, "a line after the end".into()).into())
                }
                (Line::Input(i), _) => inputs.push(i),
                (Line::Answer(a), _) => answers.push(*a),
                (Line::Event(e), _) => events.push(e),
                (Line::End(e), _) => end = Some(e),
            }
        }
        let header = header.ok_or_else(|| bad(1, "no header: not a .events file".into()))?;
        Ok(Self {
            path: path.to_path_buf(),
            header,
            inputs,
            answers,
            events,
            end,
            cut_short,
        })
    }

    /// The recorded event-log hash: the end line's, or (for a killed run) that of the
    /// events read.
    pub fn hash(&self) -> u64 {
        self.end
            .as_ref()
            .and_then(|e| u64::from_str_radix(&e.event_log_hash, 16).ok())
            .unwrap_or_else(|| log_hash(&self.events))
    }
}

/// The header's settings, checked as a mission file's are (an edited header must not make
/// a replay run forever).
fn check_config(c: &MissionConfig) -> std::result::Result<(), String> {
    let ok = |x: f32, lo: f32, hi: f32| x.is_finite() && x > lo && x <= hi;
    if !ok(c.dt_s, 0.0, 1.0) {
        return Err(format!("config.dt_s {}: must be in (0, 1] seconds", c.dt_s));
    }
    if !ok(c.reflex_period_s, 0.0, 60.0) || c.reflex_period_s < c.dt_s {
        return Err(format!(
            "config.reflex_period_s {}: must be at least dt_s and at most 60 s",
            c.reflex_period_s
        ));
    }
    if !ok(c.budget_s, 0.0, 86_400.0) {
        return Err(format!(
            "config.budget_s {}: must be positive seconds, at most a day",
            c.budget_s
        ));
    }
    c.channel
        .validate()
        .map_err(|e| format!("config.channel: {e}"))
}

/// Writes a mission's `.events` file as it runs (a [`Recorder`]).
pub struct EventsWriter {
    path: PathBuf,
    out: BufWriter<File>,
    inputs_written: usize,
    answers_written: usize,
    events_written: usize,
    last_flush: Instant,
    finished: bool,
}

impl EventsWriter {
    /// Creates `path` and writes the header of `mission`.
    pub fn create(path: &Path, mission: &Mission) -> Result<Self> {
        let file = File::create(path).map_err(|source| InputError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut writer = Self {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            inputs_written: 0,
            answers_written: 0,
            events_written: 0,
            last_flush: Instant::now(),
            finished: false,
        };
        writer.line(&Line::Header(Box::new(Header::of(mission))))?;
        writer.flush()?;
        Ok(writer)
    }

    fn line(&mut self, line: &Line) -> Result<()> {
        let io = |source| InputError::Io {
            path: self.path.clone(),
            source,
        };
        serde_json::to_writer(&mut self.out, line).map_err(|e| io(e.into()))?;
        self.out.write_all(b"\n").map_err(io)?;
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        self.last_flush = Instant::now();
        Ok(self.out.flush().map_err(|source| InputError::Io {
            path: self.path.clone(),
            source,
        })?)
    }
}

impl Recorder for EventsWriter {
    fn record(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        for input in &mission.inputs()[self.inputs_written.min(mission.inputs().len())..] {
            self.line(&Line::Input(input.clone()))?;
        }
        self.inputs_written = mission.inputs().len();
        let answers = mission.answers();
        for a in &answers[self.answers_written.min(answers.len())..] {
            self.line(&Line::Answer(Box::new(a.clone())))?;
        }
        self.answers_written = answers.len();
        for event in &events[self.events_written.min(events.len())..] {
            self.line(&Line::Event(event.clone()))?;
        }
        self.events_written = events.len();
        if self.last_flush.elapsed().as_secs_f64() >= FLUSH_EVERY_S {
            self.flush()?;
        }
        Ok(())
    }

    fn finish(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        if self.finished {
            return Ok(());
        }
        self.finished = true;
        self.record(mission, events)?;
        if let Some(outcome) = mission.outcome() {
            self.line(&Line::End(End {
                outcome: outcome.clone(),
                event_log_hash: format!("{:016x}", log_hash(events)),
                steps: mission.step_index(),
            }))?;
        }
        self.flush()
    }

    fn path(&self) -> &Path {
        &self.path
    }
}
