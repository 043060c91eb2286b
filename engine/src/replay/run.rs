//! [`Replay`]: a mission rebuilt from a `.events` header, fed its recorded operator inputs
//! at the steps they arrived after.

use std::collections::VecDeque;

use crate::error::Result;
use crate::mission::{Event, Mission, MissionConfig, Mode, OperatorInput, Outcome};
use crate::perception::vlm::RecordedVerdicts;
use crate::perception::Gpu;
use crate::planner::{ModelAnswer, TurnService};
use crate::scene::Scene;

use super::EventsLog;

/// A mission re-run from its inputs.
pub struct Replay {
    mission: Mission,
    pending: VecDeque<OperatorInput>,
}

impl Replay {
    /// The mission of `log`, to be fed `log`'s inputs; a mission planned by a language
    /// model gets the recorded answers instead of a model ([`TurnService::replay`]).
    pub fn of_log(log: &EventsLog, gpu: Option<&Gpu>) -> Result<Self> {
        let replay = Self::new(
            log.header.scene.clone(),
            log.header.config.clone(),
            log.header.mode,
            log.inputs.clone(),
            gpu,
        )?;
        replay
            .with_answers(log.answers.clone())
            .with_verdicts(&log.events)
    }

    /// A mission whose verifier was a vision model gets the verdicts the recording's
    /// `events` hold instead of a model ([`RecordedVerdicts`]); no-op for the calibrated
    /// verifier, which the replay runs again.
    pub fn with_verdicts(mut self, events: &[Event]) -> Result<Self> {
        if !self.mission.config().verifier.is_calibrated() {
            let recorded = RecordedVerdicts::of_events(events);
            self.mission.attach_verifiers(recorded)?;
        }
        Ok(self)
    }

    /// A mission planned by a language model gets `answers` (a recording's) instead of a
    /// model: a turn they do not hold (past a fork point, where the prompts part) fails
    /// and the agent goes reflex-only. No-op for the scripted planner.
    pub fn with_answers(mut self, answers: Vec<ModelAnswer>) -> Self {
        if !self.mission.config().planner.is_scripted() {
            (self.mission).attach_planner(TurnService::replay(answers));
        }
        self
    }

    /// The mission on `scene` with `config` in `mode`, to be fed `inputs` (sorted by the
    /// step they arrived after; ties keep their order).
    pub fn new(
        scene: Scene,
        config: MissionConfig,
        mode: Mode,
        mut inputs: Vec<OperatorInput>,
        gpu: Option<&Gpu>,
    ) -> Result<Self> {
        inputs.sort_by_key(|i| i.after_step);
        Ok(Self {
            mission: Mission::new(scene, config, mode, gpu)?,
            pending: inputs.into(),
        })
    }

    /// The mission as it stands.
    pub fn mission(&self) -> &Mission {
        &self.mission
    }

    /// The mission, to add inputs of its own (a fork's operator) or read it.
    pub fn mission_mut(&mut self) -> &mut Mission {
        &mut self.mission
    }

    /// Inputs not yet sent.
    pub fn pending(&self) -> usize {
        self.pending.len()
    }

    /// Sends the inputs due before the next step, then takes it.
    pub fn step(&mut self, events: &mut Vec<Event>) -> Result<()> {
        while self
            .pending
            .front()
            .is_some_and(|i| i.after_step <= self.mission.step_index())
        {
            if let Some(input) = self.pending.pop_front() {
                self.mission.send_operator(&input.text, events);
            }
        }
        self.mission.step(events)
    }

    /// Whether the mission has ended.
    pub fn done(&self) -> bool {
        self.mission.done()
    }

    /// Steps until sim time `t_s` (or the end).
    pub fn run_until(&mut self, t_s: f32, events: &mut Vec<Event>) -> Result<()> {
        while !self.done() && self.mission.t_s() < t_s {
            self.step(events)?;
        }
        Ok(())
    }

    /// Runs to the end: the outcome and every event.
    pub fn run(mut self) -> Result<(Outcome, Vec<Event>)> {
        let mut events = Vec::new();
        while !self.done() {
            self.step(&mut events)?;
        }
        let outcome = self.mission.outcome().cloned().ok_or_else(|| {
            crate::EngineError::World("the replay ended without an outcome".into())
        })?;
        Ok((outcome, events))
    }
}
