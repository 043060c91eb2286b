//! The simulation thread's planner: a mission planned by a language model gets its
//! `TurnService` (a replay's recorded answers first, then the console's model).

use super::*;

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
        if let Some(model) = &self.planner_model {
            service = service.then_live(Arc::clone(&model.0), &config)?;
        }
        mission.attach_planner(service);
        Ok(())
    }
}
