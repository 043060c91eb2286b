//! Long runs (`heroic gui --cycle`): when a mission is over, its log is audited and the
//! next seed of the same tier and method starts.

use super::*;

impl Worker {
    /// Whether the mission is over: ended, failed, or never started.
    pub(super) fn over(&self) -> bool {
        self.broken || self.error.is_some() || self.mission.as_ref().is_none_or(Mission::done)
    }

    /// Cycle runs: audits the ended mission's log (stderr says how it went; a mission that
    /// failed or never started is reported as such), then starts the next seed of the same
    /// tier and method.
    pub(super) fn next_in_cycle(&mut self) {
        let spec = self.last_spec;
        let next = MissionSpec {
            seed: spec.seed.wrapping_add(1),
            ..spec
        };
        // The next seed is a live mission, whatever this one was.
        self.replay = None;
        let (Some(mission), Some(info)) = (self.mission.as_ref(), self.info.clone()) else {
            eprintln!(
                "console: mission ({} seed {}) ended at 0 s: LOG INCOMPLETE: it did not start: {}",
                spec.tier,
                spec.seed,
                self.error.as_deref().unwrap_or("no mission")
            );
            self.start(next);
            self.playing = true;
            return;
        };
        let mut problems: Vec<String> =
            heroic_engine::mission::audit_saved(&self.log, mission.deliveries())
                .iter()
                .map(ToString::to_string)
                .collect();
        if let Some(e) = &self.error {
            problems.insert(0, e.clone());
        }
        let verdict = if problems.is_empty() {
            "log complete".to_string()
        } else {
            format!("LOG INCOMPLETE: {}", problems.join("; "))
        };
        let mode = if mission.mode() == Mode::Full {
            "full"
        } else {
            "lite"
        };
        let result = match mission.outcome() {
            Some(o) if o.success => "success",
            Some(_) => "failure",
            None => "no outcome",
        };
        eprintln!(
            "console: mission {} ({} seed {}, {mode} mode) ended at {:.0} s: {result}, {} events, {verdict}",
            info.id,
            info.spec.tier,
            info.spec.seed,
            mission.t_s(),
            self.log.len()
        );
        self.start(next);
        self.playing = true;
    }
}
