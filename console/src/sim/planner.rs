//! The simulation thread's planner: a mission planned by a language model gets its
//! `TurnService` (a replay's recorded answers first, then the console's model), and
//! HEROIC's cue prior written by that model (`planner::cues`; asked once per brief).

use super::*;
use heroic_engine::agent::cue_prior::Cue;
use heroic_engine::agent::Method;
use heroic_engine::perception::Vocabulary;
use heroic_engine::scale_law::ScaleLaw;

/// The sim thread's planner: which one generated missions get, the language model behind
/// it, and the cue prior that model wrote for each brief asked so far.
pub(super) struct Planning {
    /// The planner of generated missions.
    pub(super) config: PlannerConfig,
    /// The language model behind it.
    model: Option<SharedModel>,
    /// Whether the model writes the cue prior ([`SimOptions::model_cue_prior`]).
    model_cue_prior: bool,
    /// Per brief: the cue prior the model wrote (`None`: its answer had no usable cue, the
    /// documented table stands). Asked once per brief.
    cue_priors: Vec<(String, Option<Vec<Cue>>)>,
}

impl Planning {
    /// The planning `options` name.
    pub(super) fn new(options: &SimOptions) -> Self {
        Self {
            config: options.planner.clone(),
            model: options.planner_model.clone(),
            model_cue_prior: options.model_cue_prior,
            cue_priors: Vec::new(),
        }
    }
}

impl Worker {
    /// A mission planned by a language model gets its service: the replay's recorded
    /// answers, then the console's model (if it has one) for the turns past them.
    pub(super) fn attach_planner(&self, mission: &mut Mission) -> heroic_engine::Result<()> {
        let config = mission.config().planner.clone();
        if config.is_scripted() {
            return Ok(());
        }
        let recorded = (self.replay.as_ref()).map_or_else(Vec::new, |l| l.answers.clone());
        let mut service = TurnService::replay(recorded);
        if let Some(model) = &self.planner.model {
            service = service.then_live(Arc::clone(&model.0), &config)?;
        }
        mission.attach_planner(service);
        Ok(())
    }

    /// The cue prior the console's model writes for `spec`'s brief (HEROIC with a model
    /// only; `None`: the documented table): asked once per brief, before the mission is
    /// built (the model's answer is logged).
    pub(super) fn model_cue_prior(&mut self, spec: &MissionSpec) -> Option<Vec<Cue>> {
        let planning = &mut self.planner;
        let model = (planning.model.as_ref())
            .filter(|_| planning.model_cue_prior && spec.method == Method::Heroic)?;
        let brief = Scene::generate(spec.tier, spec.seed).ok()?.mission;
        if let Some((_, known)) = planning.cue_priors.iter().find(|(b, _)| *b == brief) {
            return known.clone();
        }
        let goal = ScaleLaw::from_text(&brief).ok()?.0.goal.noun;
        let labels = Vocabulary::builtin().ok()?.context;
        let written = match heroic_engine::planner::write_cue_prior(
            Arc::clone(&model.0),
            &brief,
            &goal,
            &labels,
        ) {
            Ok((cues, _)) => Some(cues),
            Err(e) => {
                log::warn!("{e}; the documented cue table stands");
                None
            }
        };
        planning.cue_priors.push((brief, written.clone()));
        written
    }
}
