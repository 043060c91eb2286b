//! [`TurnService`]: the agents' turn requests answered on a tokio runtime, each answer
//! entering the simulation at the step its [`LatencyRule`] gives; or, in a replay, the
//! recorded answers fed back at their recorded steps without a model.

use std::sync::Arc;
use std::time::{Duration, Instant};

use heroic_llm::{
    ArgKind, ArgSpec, ChatMessage, ChatRequest, Completion, LanguageModel, LlmError, Role, ToolSpec,
};
use heroic_robot::agent::turns::tools::TOOLS;
use heroic_robot::agent::{TurnAnswer, TurnFailure, TurnRequest};
use heroic_robot::protocol::Sender;
use tokio::runtime::Runtime;
use tokio::task::JoinHandle;

use super::{Backend, LatencyRule, ModelAnswer, PlannerConfig};
use crate::error::{EngineError, Result};

/// Consecutive failed turns after which a robot's backend is given up (the agent goes
/// reflex-only). Each turn already carries the backend's own retries.
pub const GIVE_UP_AFTER_FAILURES: u32 = 3;

/// What a live task returns: the backend's result and its wall time.
type Answered = (std::result::Result<Completion, LlmError>, f32);

/// A turn out to the backend.
struct Asked {
    turn: u32,
    t_s: f32,
    prompt_hash: String,
    started: Instant,
    task: Option<JoinHandle<Answered>>,
    done: Option<Answered>,
}

/// A language model opened once and shared by the missions that use it (the console's
/// missions, one after another).
#[derive(Clone)]
pub struct SharedModel(pub Arc<dyn LanguageModel>);

impl std::fmt::Debug for SharedModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let info = self.0.info();
        write!(f, "SharedModel({}/{})", info.backend, info.model)
    }
}

/// A language model on a runtime of its own.
struct Live {
    runtime: Runtime,
    model: Arc<dyn LanguageModel>,
}

impl Drop for TurnService {
    /// A turn still out is abandoned, not waited for (an embedded model's generation on
    /// the blocking pool would otherwise hold up a new mission or the end of a run).
    fn drop(&mut self) {
        if let Some(live) = self.live.take() {
            live.runtime.shutdown_background();
        }
    }
}

/// The mission's planner service: recorded answers first (a replay's), then a live model
/// (if it has one) for the turns the recording does not hold.
pub struct TurnService {
    recorded: Vec<ModelAnswer>,
    live: Option<Live>,
    latency: LatencyRule,
    max_tokens: u32,
    /// The turn out per robot, UAV first.
    out: [Option<Asked>; 2],
    /// Consecutive failures per robot.
    failures: [u32; 2],
}

fn slot(robot: Sender) -> usize {
    usize::from(robot == Sender::Ugv)
}

/// The language model `config` names (`None` for the scripted planner).
pub fn open_backend(config: &PlannerConfig) -> Result<Option<Arc<dyn LanguageModel>>> {
    let planner = |e: LlmError| EngineError::Planner(e.to_string());
    Ok(match &config.backend {
        Backend::Scripted => None,
        Backend::Openai(c) => Some(Arc::new(
            heroic_llm::openai::OpenAi::new(c.clone()).map_err(planner)?,
        )),
        Backend::Smollm2 { model_path } => {
            let path = model_path
                .clone()
                .unwrap_or_else(heroic_llm::smollm2::model_path);
            Some(Arc::new(
                heroic_llm::smollm2::SmolLm2::load(&path).map_err(planner)?,
            ))
        }
    })
}

/// The chat request of a turn: its prompt and the tool set.
pub fn chat_request(request: &TurnRequest, max_tokens: u32) -> ChatRequest {
    let tools = TOOLS
        .iter()
        .map(|t| ToolSpec {
            name: t.name.into(),
            description: t.description.into(),
            args: t
                .args
                .iter()
                .map(|a| ArgSpec {
                    name: a.name.into(),
                    kind: a
                        .max_chars
                        .map_or(ArgKind::Number, |max_chars| ArgKind::Text { max_chars }),
                    description: a.description.into(),
                })
                .collect(),
        })
        .collect();
    ChatRequest {
        messages: vec![
            ChatMessage::text(Role::System, request.prompt.system.clone()),
            ChatMessage::text(Role::User, request.prompt.user.clone()),
        ],
        tools,
        max_tokens,
    }
}

impl TurnService {
    /// A service asking `model`, answers entering by `config`'s latency rule.
    pub fn live(model: Arc<dyn LanguageModel>, config: &PlannerConfig) -> Result<Self> {
        Self::replay(Vec::new()).then_live(model, config)
    }

    /// A service feeding back `answers` (a replay's), never calling a model: a turn the
    /// recording does not hold fails and the agent goes reflex-only.
    pub fn replay(answers: Vec<ModelAnswer>) -> Self {
        Self {
            recorded: answers,
            live: None,
            latency: LatencyRule::Measured,
            max_tokens: 0,
            out: [None, None],
            failures: [0, 0],
        }
    }

    /// This service, asking `model` for the turns its recording does not hold (a replay
    /// that goes on live), answers entering by `config`'s latency rule.
    pub fn then_live(
        mut self,
        model: Arc<dyn LanguageModel>,
        config: &PlannerConfig,
    ) -> Result<Self> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("heroic-planner")
            .enable_all()
            .build()
            .map_err(|e| EngineError::Planner(format!("cannot start the planner runtime: {e}")))?;
        self.live = Some(Live { runtime, model });
        self.latency = config.latency;
        self.max_tokens = config.max_tokens;
        Ok(self)
    }

    /// Which backend and model answer (`recorded/replay` without a live model).
    pub fn describe(&self) -> String {
        match &self.live {
            Some(l) => {
                let info = l.model.info();
                format!("{}/{}", info.backend, info.model)
            }
            None => "recorded/replay".into(),
        }
    }

    /// Sends `request` to the backend (a recorded answer is looked up when it is due).
    pub fn ask(&mut self, request: TurnRequest) {
        let prompt_hash = format!("{:016x}", request.prompt.hash());
        let held =
            (self.recorded.iter()).any(|a| a.robot == request.robot && a.turn == request.turn);
        let task = match &self.live {
            Some(Live { runtime, model }) if !held => {
                let model = Arc::clone(model);
                let chat = chat_request(&request, self.max_tokens);
                Some(runtime.spawn(async move {
                    let started = Instant::now();
                    let result = model.complete(&chat).await;
                    (result, started.elapsed().as_secs_f32())
                }))
            }
            _ => None,
        };
        self.out[slot(request.robot)] = Some(Asked {
            turn: request.turn,
            t_s: request.t_s,
            prompt_hash,
            started: Instant::now(),
            task,
            done: None,
        });
    }

    /// The answers entering at step `step` (sim time `t_s`), as recorded; waits for a
    /// model as the latency rule says.
    pub fn due(&mut self, step: u64, t_s: f32) -> Vec<ModelAnswer> {
        let mut entering = Vec::new();
        for robot in [Sender::Uav, Sender::Ugv] {
            let k = slot(robot);
            let Some(asked) = self.out[k].as_mut() else {
                continue;
            };
            let is_live = asked.task.is_some() || asked.done.is_some();
            let answer = match &self.live {
                Some(Live { runtime, model }) if is_live => live(runtime, self.latency, asked, t_s)
                    .map(|(r, latency)| {
                        let info = model.info();
                        let mut a = ModelAnswer {
                            robot,
                            turn: asked.turn,
                            asked_t_s: asked.t_s,
                            at_step: step,
                            prompt_hash: asked.prompt_hash.clone(),
                            backend: info.backend,
                            model: info.model,
                            answer: None,
                            error: None,
                            give_up: false,
                            latency_s: latency,
                            prompt_tokens: 0,
                            completion_tokens: 0,
                        };
                        match r {
                            Ok(c) => {
                                a.answer = Some(c.text);
                                a.prompt_tokens = c.prompt_tokens;
                                a.completion_tokens = c.completion_tokens;
                            }
                            Err(e) => a.error = Some(e.to_string()),
                        }
                        a
                    }),
                _ => recorded(&self.recorded, robot, asked, step),
            };
            if let Some(mut a) = answer {
                if is_live {
                    self.failures[k] = if a.answer.is_some() {
                        0
                    } else {
                        self.failures[k] + 1
                    };
                    a.give_up = self.failures[k] >= GIVE_UP_AFTER_FAILURES;
                }
                self.out[k] = None;
                entering.push(a);
            }
        }
        entering
    }

    /// Whether a turn is out for `robot`.
    pub fn waiting(&self, robot: Sender) -> bool {
        self.out[slot(robot)].is_some()
    }
}

/// The recorded answer to `asked`, when its step has come; a turn the recording does not
/// hold (or asked with another prompt: the replay has diverged) fails at once and gives the
/// backend up.
fn recorded(
    answers: &[ModelAnswer],
    robot: Sender,
    asked: &Asked,
    step: u64,
) -> Option<ModelAnswer> {
    let found = answers
        .iter()
        .find(|a| a.robot == robot && a.turn == asked.turn);
    let fail = |why: String| ModelAnswer {
        robot,
        turn: asked.turn,
        asked_t_s: asked.t_s,
        at_step: step,
        prompt_hash: asked.prompt_hash.clone(),
        backend: "recorded".into(),
        model: "replay".into(),
        answer: None,
        error: Some(why),
        give_up: true,
        latency_s: 0.0,
        prompt_tokens: 0,
        completion_tokens: 0,
    };
    match found {
        None => Some(fail(format!(
            "the recording holds no answer to turn {}",
            asked.turn
        ))),
        Some(a) if a.prompt_hash != asked.prompt_hash => Some(fail(format!(
            "turn {} asked another prompt than the recording's (the replay has diverged)",
            asked.turn
        ))),
        Some(a) => (a.at_step <= step).then(|| a.clone()),
    }
}

/// A live answer when it is due at sim time `t_s`, waiting for the model as `rule` says.
fn live(runtime: &Runtime, rule: LatencyRule, asked: &mut Asked, t_s: f32) -> Option<Answered> {
    let sim_elapsed = (t_s - asked.t_s).max(0.0);
    if asked.done.is_none() {
        let wait = match rule {
            // Only once the answer is due, and then as long as the model takes.
            LatencyRule::Fixed { seconds } => (sim_elapsed >= seconds).then_some(None),
            // The sim may not run ahead of the wall clock while the turn is out.
            LatencyRule::Measured => {
                let wall = asked.started.elapsed().as_secs_f32();
                Some(Some(Duration::from_secs_f32((sim_elapsed - wall).max(0.0))))
            }
        };
        if let (Some(limit), Some(task)) = (wait, asked.task.as_mut()) {
            let joined = runtime.block_on(async {
                match limit {
                    None => Some(task.await),
                    Some(d) => tokio::time::timeout(d, task).await.ok(),
                }
            });
            if let Some(joined) = joined {
                asked.task = None;
                asked.done = Some(joined.unwrap_or_else(|e| {
                    (
                        Err(LlmError::Model(format!("the planner task failed: {e}"))),
                        asked.started.elapsed().as_secs_f32(),
                    )
                }));
            }
        }
    }
    let enters_after_s = match rule {
        LatencyRule::Fixed { seconds } => seconds,
        LatencyRule::Measured => asked.done.as_ref().map_or(f32::INFINITY, |(_, w)| *w),
    };
    if sim_elapsed >= enters_after_s {
        asked.done.take()
    } else {
        None
    }
}

/// The agent's side of a recorded answer.
pub(crate) fn to_agent(a: &ModelAnswer) -> std::result::Result<TurnAnswer, TurnFailure> {
    match &a.answer {
        Some(text) => Ok(TurnAnswer {
            turn: a.turn,
            text: text.clone(),
        }),
        None => Err(TurnFailure {
            turn: a.turn,
            reason: a.error.clone().unwrap_or_else(|| "no answer".into()),
            give_up: a.give_up,
        }),
    }
}
