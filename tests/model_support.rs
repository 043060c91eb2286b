//! What the tests of the language-model pieces share: a canned model answering every
//! request with one text (after checking the request), the embedded SmolLM2 when its file
//! is present, and a mission recorded to an `.events` file and replayed from it.

use std::sync::atomic::{AtomicU32, Ordering};

use heroic_engine::mission::{Event, Mission};
use heroic_engine::record::Recorder;
use heroic_engine::replay::{EventsLog, EventsWriter, Replay};
use heroic_llm::smollm2::{self, SmolLm2};
use heroic_llm::{ChatRequest, Completion, LanguageModel, LlmError, ModelInfo, Reply};

/// A model that checks each request with `check` and answers `text` (or fails with
/// `text` as its error when `fails`), counting the calls. Its info is `canned/<name>`.
pub struct Canned {
    name: &'static str,
    text: String,
    fails: bool,
    check: fn(&ChatRequest),
    calls: AtomicU32,
}

impl Canned {
    /// Answers `text` to every request `check` accepts.
    pub fn answering(name: &'static str, text: &str, check: fn(&ChatRequest)) -> Self {
        Self {
            name,
            text: text.into(),
            fails: false,
            check,
            calls: AtomicU32::new(0),
        }
    }

    /// Fails every request with `why`.
    pub fn failing(name: &'static str, why: &str) -> Self {
        Self {
            fails: true,
            ..Self::answering(name, why, |_| {})
        }
    }

    /// The calls so far.
    pub fn calls(&self) -> u32 {
        self.calls.load(Ordering::Relaxed)
    }
}

impl LanguageModel for Canned {
    fn info(&self) -> ModelInfo {
        ModelInfo {
            backend: "canned".into(),
            model: self.name.into(),
        }
    }

    fn complete<'a>(&'a self, request: &'a ChatRequest) -> Reply<'a> {
        Box::pin(async move {
            (self.check)(request);
            self.calls.fetch_add(1, Ordering::Relaxed);
            if self.fails {
                return Err(LlmError::Unsupported(self.text.clone()));
            }
            Ok(Completion {
                text: self.text.clone(),
                prompt_tokens: 0,
                completion_tokens: 0,
            })
        })
    }
}

/// The embedded SmolLM2, or `None` (with the line saying how to fetch it) when its file is
/// not where `heroic model fetch` puts it.
pub fn smollm2_if_fetched() -> Option<SmolLm2> {
    let path = smollm2::model_path();
    if !path.is_file() {
        println!(
            "skipped: SmolLM2 model file not found at {}; run scripts/fetch-model (or heroic model fetch)",
            path.display()
        );
        return None;
    }
    Some(SmolLm2::load(&path).unwrap())
}

/// Runs `m` to its end recording it to `<temp>/<name>.events`; returns its events, the log
/// read back, and the events of that log's replay (no model attached).
pub fn record_and_replay(m: &mut Mission, name: &str) -> (Vec<Event>, EventsLog, Vec<Event>) {
    let dir = std::env::temp_dir().join(format!("heroic-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.events"));
    let mut writer = EventsWriter::create(&path, m).unwrap();
    let mut events = Vec::new();
    while !m.done() {
        m.step(&mut events).unwrap();
        writer.record(m, &events).unwrap();
    }
    writer.finish(m, &events).unwrap();
    let log = EventsLog::read(&path).unwrap();
    let (_, replayed) = Replay::of_log(&log, None).unwrap().run().unwrap();
    (events, log, replayed)
}
