//! What-if forks in the console: from time t of the mission on screen (a replay, or the
//! live mission's own inputs so far), the recorded branch and the branch with one more
//! operator message at t, both run to their end on a thread of their own, compared event
//! by event. The fork window ([`crate::panels::fork`]) shows them side by side.

use std::sync::mpsc::{self, Receiver};
use std::sync::Arc;

use glam::Vec3;

use heroic_engine::mission::{Event, OperatorInput, Outcome};
use heroic_engine::planner::ModelAnswer;
use heroic_engine::render::Gpu;
use heroic_engine::replay::{first_divergence, fork_inputs, Divergence, ForkPlan, Header, Replay};

/// One branch, run to its end.
#[derive(Clone, Debug)]
pub struct BranchView {
    /// "recorded" or "what-if".
    pub name: &'static str,
    /// Its events.
    pub events: Vec<Event>,
    /// How it ended.
    pub outcome: Outcome,
    /// Positions once a sim second, UAV then UGV.
    pub tracks: [Vec<Vec3>; 2],
}

/// Both branches of a fork.
#[derive(Clone, Debug)]
pub struct ForkView {
    /// The fork point, sim seconds.
    pub at_s: f32,
    /// What the operator says there.
    pub text: String,
    /// The recorded branch, then the what-if branch.
    pub branches: [BranchView; 2],
    /// Where their logs first part (`None`: the message changed nothing).
    pub divergence: Option<Divergence>,
}

impl ForkView {
    /// Whether both branches share every event before the fork point.
    pub fn share_the_past(&self) -> bool {
        let before = |b: &BranchView| -> Vec<Event> {
            b.events
                .iter()
                .filter(|e| e.t_s() < self.at_s - 1e-4)
                .cloned()
                .collect()
        };
        before(&self.branches[0]) == before(&self.branches[1])
    }
}

/// Runs one branch to its end.
fn run_branch(
    name: &'static str,
    header: &Header,
    inputs: Vec<OperatorInput>,
    answers: &[ModelAnswer],
    gpu: Option<&Gpu>,
) -> Result<BranchView, String> {
    let mut replay = Replay::new(
        header.scene.clone(),
        header.config.clone(),
        header.mode,
        inputs,
        gpu,
    )
    .map_err(|e| e.to_string())?
    .with_answers(answers.to_vec());
    let mut events = Vec::new();
    let mut tracks: [Vec<Vec3>; 2] = Default::default();
    let mut next_sample_s = 0.0;
    while !replay.done() {
        replay.step(&mut events).map_err(|e| e.to_string())?;
        let m = replay.mission();
        if m.t_s() >= next_sample_s {
            next_sample_s += 1.0;
            tracks[0].push(m.uav().position_m);
            tracks[1].push(m.ugv().position_m);
        }
    }
    let outcome = replay
        .mission()
        .outcome()
        .cloned()
        .ok_or_else(|| "the branch ended without an outcome".to_string())?;
    Ok(BranchView {
        name,
        events,
        outcome,
        tracks,
    })
}

/// Computes the fork of the mission `header` with `recorded` inputs at `plan`, both
/// branches to their end, on a thread; the receiver gets the view (or why it failed).
pub fn spawn_fork(
    header: Header,
    recorded: Vec<OperatorInput>,
    answers: Vec<ModelAnswer>,
    plan: ForkPlan,
    gpu: Option<Gpu>,
) -> Receiver<Result<Arc<ForkView>, String>> {
    let (tx, rx) = mpsc::channel();
    let spawned = std::thread::Builder::new()
        .name("heroic-fork".into())
        .spawn(move || {
            let _ = tx.send(compute_fork(
                &header,
                &recorded,
                &answers,
                &plan,
                gpu.as_ref(),
            ));
        });
    if let Err(e) = spawned {
        let (tx, rx2) = mpsc::channel();
        let _ = tx.send(Err(format!("could not start the fork: {e}")));
        return rx2;
    }
    rx
}

/// The fork, computed here.
pub fn compute_fork(
    header: &Header,
    recorded: &[OperatorInput],
    answers: &[ModelAnswer],
    plan: &ForkPlan,
    gpu: Option<&Gpu>,
) -> Result<Arc<ForkView>, String> {
    let base = run_branch("recorded", header, recorded.to_vec(), answers, gpu)?;
    let fork = run_branch("what-if", header, fork_inputs(recorded, plan), answers, gpu)?;
    let divergence = first_divergence(&base.events, &fork.events);
    Ok(Arc::new(ForkView {
        at_s: plan.after_step as f32 * header.config.dt_s,
        text: plan.text.clone(),
        branches: [base, fork],
        divergence,
    }))
}
