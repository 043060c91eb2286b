//! Starting a mission on the worker: the scene generated (or the replayed log's), the
//! planner and any recorded verdicts attached, the worker's per-mission state reset.

use super::*;

impl Worker {
    /// Starts `spec`'s mission (or the replayed log's), stopping the last one's
    /// recording; a mission that cannot be built leaves the error the banner shows.
    pub(super) fn start(&mut self, spec: MissionSpec) {
        self.stop_recording();
        self.missions_started += 1;
        self.last_spec = spec;
        self.mission = None;
        self.info = None;
        self.error = None;
        self.broken = false;
        self.log.clear();
        self.cameras_t_s = f32::NEG_INFINITY;
        self.track_t_s = f32::NEG_INFINITY;
        self.pending = Snapshot::default();
        self.new_mission = true;
        let mode = if self.gpu.is_some() {
            Mode::Full
        } else {
            Mode::Lite
        };
        let replay = self.replay.clone();
        let cue_prior = match &replay {
            Some(_) => None,
            None => self.model_cue_prior(&spec),
        };
        let built = catch_unwind(AssertUnwindSafe(|| {
            if let Some(log) = &replay {
                let h = &log.header;
                let mut m =
                    Mission::new(h.scene.clone(), h.config.clone(), h.mode, self.gpu.as_ref())?;
                // A vision verifier's verdicts come back from the recording.
                if !h.config.verifier.is_calibrated() {
                    m.attach_verifiers(RecordedVerdicts::of_events(&log.events))?;
                }
                return Ok(m);
            }
            Scene::generate(spec.tier, spec.seed).and_then(|scene| {
                let config = MissionConfig {
                    method: spec.method,
                    channel: self.channel.clone(),
                    planner: self.planner.config.clone(),
                    cue_prior,
                    ..MissionConfig::default()
                };
                Mission::new(scene, config, mode, self.gpu.as_ref())
            })
        }))
        .unwrap_or_else(|payload| {
            Err(heroic_engine::EngineError::World(format!(
                "a component panicked building the mission ({})",
                panic_text(payload.as_ref())
            )))
        });
        let built = built.and_then(|mut mission| {
            self.attach_planner(&mut mission)?;
            Ok(mission)
        });
        match built {
            Ok(mission) => {
                self.inputs = replay.map(|l| l.inputs.clone().into()).unwrap_or_default();
                let spec = MissionSpec {
                    tier: mission.scene().tier,
                    seed: mission.scene().seed,
                    method: mission.config().method,
                };
                self.last_spec = spec;
                self.info = Some(Arc::new(MissionInfo {
                    id: self.missions_started,
                    spec,
                    replay: self.replay.as_ref().map(|l| l.path.clone()),
                    scene: Arc::new(mission.scene().clone()),
                    goal: mission.goal().to_string(),
                    mode: mission.mode(),
                    budget_s: mission.config().budget_s,
                }));
                self.mission = Some(mission);
                if self.recording {
                    self.start_recording();
                }
            }
            Err(e) => self.error = Some(format!("could not start the mission: {e}")),
        }
        self.clock = Instant::now();
        self.debt_s = 0.0;
    }
}
