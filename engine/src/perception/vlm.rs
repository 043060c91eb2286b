//! The arrival gate's verifier as a real vision-language model (paper, Sec. "Arrival
//! Gate", condition iii: "the VLM verifier, run on the robot's own frame"): full mode sends
//! the robot's rendered close-range view of the asked location, as a PNG crop centred on
//! it, to an OpenAI-compatible server that serves a vision model (vLLM with Qwen3-VL-8B, as
//! the paper; llama.cpp's server or Ollama with a vision model), which answers with one
//! call `{"tool": "verdict", "args": {"answer": "confirmed" | "rejected" | "unsure"}}`.
//!
//! The call blocks the sensing stage for its latency: simulated time does not pass while
//! the model looks (as `--turn-latency fixed:0`), so a run is a pure function of the
//! model's answers. Each answer is in the event log as the verifier's event, which is
//! what a replay feeds back ([`RecordedVerdicts`]) without the model. A failed call (no
//! server, a time-out, an answer of another form) is "unsure", logged: the reflex goes on.

use std::collections::VecDeque;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use glam::Vec3;
use heroic_llm::openai::OpenAiConfig;
use heroic_llm::{ArgKind, ArgSpec, ChatMessage, ChatRequest, LanguageModel, Role, ToolSpec};
use heroic_robot::perception::Verdict;
use heroic_robot::protocol::Sender;
use serde::{Deserialize, Serialize};

use super::verifier::Verifier;
use crate::error::{EngineError, Result};
use crate::mission::Event;
use crate::render::camera::project;
use crate::render::Frame;

/// The tool the model answers with.
pub const VERDICT_TOOL: &str = "verdict";

/// The crop's side, metres at the location's depth (about the paper's "close-range"
/// window round a person), and its bounds in pixels.
const CROP_SIDE_M: f32 = 3.0;
const CROP_PX: (f32, f32) = (96.0, 480.0);

/// Answer tokens allowed (room for a short reason, which the JSON-schema style requires).
const MAX_TOKENS: u32 = 128;

/// What a mission's vision verifiers did: calls, failures (each one "unsure") and the
/// last failure's words, shared by both robots' verifiers and read by the runner.
#[derive(Debug, Default)]
pub struct VerifierStats {
    calls: AtomicU32,
    failed: AtomicU32,
    failed_in_a_row: AtomicU32,
    last_error: Mutex<Option<String>>,
}

/// After this many failed calls in a row the verifiers stop asking (a server that times out
/// would hold every tick for its time-out) and answer "unsure" to the mission's end, as the
/// planner goes reflex-only ([`crate::planner::GIVE_UP_AFTER_FAILURES`]).
pub const GIVE_UP_AFTER_FAILURES: u32 = 3;

impl VerifierStats {
    /// Calls made to the model.
    pub fn calls(&self) -> u32 {
        self.calls.load(Ordering::Relaxed)
    }

    /// Calls that failed (no server, a time-out, an answer of another form).
    pub fn failed(&self) -> u32 {
        self.failed.load(Ordering::Relaxed)
    }

    /// Whether the verifiers gave up asking ([`GIVE_UP_AFTER_FAILURES`] in a row).
    pub fn gave_up(&self) -> bool {
        self.failed_in_a_row.load(Ordering::Relaxed) >= GIVE_UP_AFTER_FAILURES
    }

    /// The last failure's words.
    pub fn last_error(&self) -> Option<String> {
        self.last_error
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clone()
    }
}

/// A verifier that asks a vision model.
pub struct VlmVerifier {
    model: Arc<dyn LanguageModel>,
    runtime: tokio::runtime::Runtime,
    timeout: Duration,
    stats: Arc<VerifierStats>,
}

impl VlmVerifier {
    /// A verifier asking `model` (it must accept images), each call given at most
    /// `timeout_s` of wall time.
    pub fn new(model: Arc<dyn LanguageModel>, timeout_s: f64) -> Result<Self> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("heroic-vlm")
            .enable_all()
            .build()
            .map_err(|e| EngineError::Planner(format!("cannot start the verifier runtime: {e}")))?;
        Ok(Self {
            model,
            runtime,
            timeout: Duration::from_secs_f64(timeout_s.clamp(0.1, 600.0)),
            stats: Arc::default(),
        })
    }

    /// The same verifier counting into `stats` (shared with the other robot's).
    pub fn with_stats(mut self, stats: Arc<VerifierStats>) -> Self {
        self.stats = stats;
        self
    }

    /// The model's verdict, or why there is none.
    fn ask(&self, request: &ChatRequest) -> std::result::Result<Verdict, String> {
        let answer = self.runtime.block_on(async {
            tokio::time::timeout(self.timeout, self.model.complete(request)).await
        });
        let completion = answer
            .map_err(|_| format!("no answer within {:.0} s", self.timeout.as_secs_f64()))?
            .map_err(|e| e.to_string())?;
        parse_verdict(&completion.text)
    }
}

impl Verifier for VlmVerifier {
    fn verify(&mut self, frame: &Frame, location_m: Vec3, goal: &str) -> Verdict {
        if self.stats.gave_up() {
            return Verdict::Unsure;
        }
        let Some(request) = verdict_request(frame, location_m, goal) else {
            // The frame does not show the location: nothing to ask.
            return Verdict::Unsure;
        };
        self.stats.calls.fetch_add(1, Ordering::Relaxed);
        match self.ask(&request) {
            Ok(verdict) => {
                self.stats.failed_in_a_row.store(0, Ordering::Relaxed);
                verdict
            }
            Err(why) => {
                self.stats.failed_in_a_row.fetch_add(1, Ordering::Relaxed);
                let info = self.model.info();
                let words = format!("{}/{}: {why}", info.backend, info.model);
                log::warn!("verifier {words}; unsure");
                self.stats.failed.fetch_add(1, Ordering::Relaxed);
                *self
                    .stats
                    .last_error
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner) = Some(words);
                Verdict::Unsure
            }
        }
    }
}

/// The request about `location_m` in `frame`: a PNG crop of the frame centred on the
/// location's pixel and the question; `None` when the location is behind the camera or
/// outside the frame.
pub fn verdict_request(frame: &Frame, location_m: Vec3, goal: &str) -> Option<ChatRequest> {
    let k = frame.intrinsics;
    let (px, z) = in_frame(frame, location_m)?;
    let (w, h) = (k.width_px as f32, k.height_px as f32);
    let most = CROP_PX.1.min(w).min(h);
    let side = (k.fy_px * CROP_SIDE_M / z).clamp(CROP_PX.0.min(most), most);
    let u0 = (px.x - side / 2.0).clamp(0.0, w - side) as u32;
    let v0 = (px.y - side / 2.0).clamp(0.0, h - side) as u32;
    let png = crop_png(frame, u0, v0, side as u32).ok()?;
    let system = format!(
        "You check a search robot's detections on its own camera image. Answer by calling \
verdict with answer: confirmed if a {goal} is at the point the robot asks about, rejected \
if there is none, unsure if you cannot tell."
    );
    let mut user = ChatMessage::text(
        Role::User,
        format!(
            "Is there a {goal} at the point marked by this image's centre ({:.0}, {:.0} px of \
{}x{} px)? It is {z:.1} m from the camera.",
            px.x - u0 as f32,
            px.y - v0 as f32,
            side as u32,
            side as u32
        ),
    );
    user.images.push(png);
    Some(ChatRequest {
        messages: vec![ChatMessage::text(Role::System, system), user],
        tools: vec![ToolSpec {
            name: VERDICT_TOOL.into(),
            description: "Whether the goal is at the asked point".into(),
            args: vec![ArgSpec {
                name: "answer".into(),
                kind: ArgKind::Text { max_chars: 12 },
                description: "confirmed, rejected or unsure".into(),
            }],
        }],
        max_tokens: MAX_TOKENS,
    })
}

/// The `side` x `side` pixels of `frame` from (`u0`, `v0`), RGB, as PNG bytes.
fn crop_png(frame: &Frame, u0: u32, v0: u32, side: u32) -> std::result::Result<Vec<u8>, String> {
    let mut rgb = Vec::with_capacity((side * side * 3) as usize);
    for v in v0..v0 + side {
        for u in u0..u0 + side {
            let i = ((v * frame.width() + u) * 4) as usize;
            let px = frame
                .colour_rgba8
                .get(i..i + 3)
                .ok_or("crop outside the frame")?;
            rgb.extend_from_slice(px);
        }
    }
    let mut bytes = Vec::new();
    let mut encoder = png::Encoder::new(&mut bytes, side, side);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(|e| e.to_string())?;
    writer.write_image_data(&rgb).map_err(|e| e.to_string())?;
    writer.finish().map_err(|e| e.to_string())?;
    Ok(bytes)
}

/// The verdict an answer `text` gives: the `verdict` call's `answer`, read leniently
/// (`confirm`, `yes` confirm; `reject`, `no` reject; `unsure` or anything else unsure),
/// or why it is no such call.
pub fn parse_verdict(text: &str) -> std::result::Result<Verdict, String> {
    let value: serde_json::Value =
        serde_json::from_str(text.trim()).map_err(|e| format!("not a {VERDICT_TOOL} call: {e}"))?;
    if value["tool"] != VERDICT_TOOL {
        return Err(format!("called {}, not {VERDICT_TOOL}", value["tool"]));
    }
    let answer = value["args"]["answer"]
        .as_str()
        .ok_or("no answer in the call")?
        .trim()
        .to_lowercase();
    Ok(if answer.starts_with("confirm") || answer == "yes" {
        Verdict::Confirmed
    } else if answer.starts_with("reject") || answer == "no" {
        Verdict::Rejected
    } else {
        Verdict::Unsure
    })
}

/// A replay's verifier: the verdicts a recording holds (the log's verifier events), robot
/// by robot in order, one per call as the live verifier answered them, fed back without
/// the model. A call about another location than the recording's next (a what-if branch
/// past its fork point) or past its end is "unsure", and so is every call after it.
#[derive(Default)]
pub struct RecordedVerdicts {
    verdicts: VecDeque<(glam::Vec2, Verdict)>,
    parted: bool,
}

impl RecordedVerdicts {
    /// The verdicts of one robot, with the planar location each was about, in the order
    /// its verifier gave them.
    pub fn new(verdicts: impl IntoIterator<Item = (glam::Vec2, Verdict)>) -> Self {
        Self {
            verdicts: verdicts.into_iter().collect(),
            parted: false,
        }
    }

    /// Both robots' recorded verifiers (UAV first) from a log's `events`.
    pub fn of_events(events: &[Event]) -> Verifiers {
        let of = |who: Sender| -> Box<dyn Verifier + Send> {
            Box::new(Self::new(events.iter().filter_map(|e| match e {
                Event::Verified {
                    robot,
                    site_m,
                    verdict,
                    ..
                } if *robot == who => Some((*site_m, *verdict)),
                _ => None,
            })))
        };
        [of(Sender::Uav), of(Sender::Ugv)]
    }
}

/// Both robots' verifiers, UAV first.
pub type Verifiers = [Box<dyn Verifier + Send>; 2];

/// The verifier of a mission whose config names a vision model before one (or a replay's
/// recorded verdicts) is attached: every answer "unsure". Never the calibrated verifier,
/// which reads the renderer's ids: a recording made with a model must not be replayed
/// against the scene's truth.
pub struct Unattached;

impl Verifier for Unattached {
    fn verify(&mut self, _frame: &Frame, _location_m: Vec3, _goal: &str) -> Verdict {
        Verdict::Unsure
    }
}

/// Which verifier a full-mode mission's robots ask (part of the
/// [`MissionConfig`](crate::mission::MissionConfig), so a recording names it).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum VerifierBackend {
    /// The calibrated model of the paper's verifier ([`super::CalibratedVerifier`]).
    #[default]
    Calibrated,
    /// A vision model on an OpenAI-compatible server ([`VlmVerifier`]).
    Openai(OpenAiConfig),
}

impl VerifierBackend {
    /// Whether this is the calibrated default (left out of a config's JSON).
    pub fn is_calibrated(&self) -> bool {
        *self == Self::Calibrated
    }

    /// Both robots' live verifiers for this backend (UAV first) and what they will have
    /// done; `None` for the calibrated default, which the sensing stage builds itself.
    pub fn open(&self) -> Result<Option<(Verifiers, Arc<VerifierStats>)>> {
        let Self::Openai(config) = self else {
            return Ok(None);
        };
        let model: Arc<dyn LanguageModel> = Arc::new(
            heroic_llm::openai::OpenAi::new(config.clone())
                .map_err(|e| EngineError::Planner(format!("the verifier's server: {e}")))?,
        );
        // Every attempt's time-out, and a second of backoff between attempts.
        let timeout_s = (config.timeout_s + 1.0) * f64::from(config.retries + 1);
        let stats = Arc::new(VerifierStats::default());
        let live = |model: Arc<dyn LanguageModel>| -> Result<Box<dyn Verifier + Send>> {
            Ok(Box::new(
                VlmVerifier::new(model, timeout_s)?.with_stats(Arc::clone(&stats)),
            ))
        };
        Ok(Some(([live(Arc::clone(&model))?, live(model)?], stats)))
    }
}

impl Verifier for RecordedVerdicts {
    fn verify(&mut self, _frame: &Frame, location_m: Vec3, _goal: &str) -> Verdict {
        match self.verdicts.pop_front() {
            Some((site_m, verdict)) if !self.parted && site_m == location_m.truncate() => verdict,
            _ => {
                self.parted = true;
                Verdict::Unsure
            }
        }
    }
}

/// The pixel and z-depth of `location_m` in `frame`, if the frame shows it (in front of
/// the camera, inside the image): only then is the model asked.
fn in_frame(frame: &Frame, location_m: Vec3) -> Option<(glam::Vec2, f32)> {
    let k = frame.intrinsics;
    let (px, z) = project(&frame.pose, &k, location_m)?;
    let (w, h) = (k.width_px as f32, k.height_px as f32);
    (px.x >= 0.0 && px.y >= 0.0 && px.x < w && px.y < h && z > 0.0).then_some((px, z))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn call(answer: &str) -> String {
        format!(r#"{{"tool": "verdict", "args": {{"answer": "{answer}"}}}}"#)
    }

    #[test]
    fn answers_read_as_verdicts_and_other_forms_are_refused() {
        assert_eq!(parse_verdict(&call("Confirmed")), Ok(Verdict::Confirmed));
        assert_eq!(parse_verdict(&call("yes")), Ok(Verdict::Confirmed));
        assert_eq!(parse_verdict(&call("rejected")), Ok(Verdict::Rejected));
        assert_eq!(parse_verdict(&call("no")), Ok(Verdict::Rejected));
        assert_eq!(parse_verdict(&call("unsure")), Ok(Verdict::Unsure));
        assert_eq!(parse_verdict(&call("a cat")), Ok(Verdict::Unsure));
        assert!(parse_verdict("yes")
            .unwrap_err()
            .contains("not a verdict call"));
        let other = r#"{"tool": "broadcast", "args": {"answer": "yes"}}"#;
        assert!(parse_verdict(other).unwrap_err().contains("not verdict"));
    }
}
