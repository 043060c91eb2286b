//! The simulation thread's replay controls: seeking, what-if forks and recording.

use std::sync::Arc;

use super::*;

impl Worker {
    /// The mission on screen as a recording: its header and every operator input, those it
    /// has received (typed here, or replayed) and a replay's still to come.
    fn as_recorded(&self) -> Option<(Header, Vec<OperatorInput>)> {
        let mission = self.mission.as_ref()?;
        let mut inputs = mission.inputs().to_vec();
        inputs.extend(self.inputs.iter().cloned());
        Some((Header::of(mission), inputs))
    }

    /// The language-model answers of the mission on screen: those it has received, then a
    /// replay's still to come.
    fn answers_recorded(&self) -> Vec<heroic_engine::planner::ModelAnswer> {
        let mut answers = self
            .mission
            .as_ref()
            .map_or_else(Vec::new, |m| m.answers().to_vec());
        if let Some(log) = &self.replay {
            answers.extend(log.answers.iter().skip(answers.len()).cloned());
        }
        answers
    }

    /// Goes to sim time `t_s`: ahead by stepping; back by re-running the mission from its
    /// inputs (a live mission becomes a replay of itself up to now, then goes on live).
    pub(super) fn seek(&mut self, t_s: f32) {
        if !t_s.is_finite() || self.broken {
            return;
        }
        let Some(now_s) = self.mission.as_ref().map(Mission::t_s) else {
            return;
        };
        if t_s < now_s - 1e-3 {
            let Some((header, inputs)) = self.as_recorded() else {
                return;
            };
            let path = self.replay.as_ref().map_or_else(
                || PathBuf::from("(this console's mission)"),
                |l| l.path.clone(),
            );
            let answers = self.answers_recorded();
            // A recording's events carry a vision verifier's verdicts, fed back on the way.
            let events = (self.replay.as_ref()).map_or_else(Vec::new, |l| l.events.clone());
            self.replay = Some(Arc::new(EventsLog {
                path,
                header,
                inputs,
                answers,
                events,
                end: None,
                cut_short: false,
            }));
            if self.sinks.is_some() {
                // Going back rewrites the mission's history: the recording so far stays
                // as it is (a cut-off recording, replayable to its end) and stops.
                self.stop_recording();
                self.recording = false;
                self.record_note = Some(format!(
                    "{} (stopped: seeking back rewrites the mission)",
                    self.record_note.take().unwrap_or_default()
                ));
            }
            let spec = self.last_spec;
            let playing = self.playing;
            self.start(spec);
            self.playing = playing;
        }
        while self.mission.as_ref().is_some_and(|m| m.t_s() < t_s - 1e-4) {
            if !self.step_once() {
                break;
            }
            self.publish(false);
        }
    }

    /// Starts computing a what-if fork at `at_s` (rounded to a step) with `text`.
    pub(super) fn fork(&mut self, at_s: f32, text: String) {
        let Some((header, inputs)) = self.as_recorded() else {
            return;
        };
        if !at_s.is_finite() || at_s < 0.0 || text.trim().is_empty() {
            self.error = Some("a fork needs a time of 0 s or more and some text".into());
            return;
        }
        let plan = ForkPlan {
            after_step: (at_s / header.config.dt_s).round() as u64,
            text,
        };
        self.pending.fork_status = Some(format!("computing the fork at {at_s:.1} s…"));
        let answers = self.answers_recorded();
        self.fork = Some(whatif::spawn_fork(
            header,
            inputs,
            answers,
            plan,
            self.gpu.clone(),
        ));
    }

    /// Takes a finished fork into the next snapshot; whether one arrived.
    pub(super) fn poll_fork(&mut self) -> bool {
        let Some(rx) = &self.fork else {
            return false;
        };
        let result = match rx.try_recv() {
            Ok(r) => r,
            Err(mpsc::TryRecvError::Empty) => return false,
            Err(mpsc::TryRecvError::Disconnected) => Err("the fork's thread stopped".into()),
        };
        self.fork = None;
        match result {
            Ok(view) => {
                self.pending.fork = Some(view);
                self.pending.fork_status = Some(String::new());
            }
            Err(e) => self.pending.fork_status = Some(format!("the fork failed: {e}")),
        }
        true
    }

    /// Where this mission records: the given paths (with `-N` for the N-th mission), or
    /// `heroic-TIER-SEED-METHOD-N.rrd` (where built with Rerun) and `.events`.
    fn record_paths_now(&self) -> Vec<PathBuf> {
        let n = self.missions_started;
        if !self.record_paths.is_empty() {
            return self
                .record_paths
                .iter()
                .map(|p| {
                    if n <= 1 {
                        return p.clone();
                    }
                    let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or("mission");
                    let ext = p.extension().and_then(|s| s.to_str()).unwrap_or("events");
                    p.with_file_name(format!("{stem}-{n}.{ext}"))
                })
                .collect();
        }
        let spec = self.last_spec;
        let stem = format!(
            "heroic-{}-{}-{}-{n}-{}",
            spec.tier.name(),
            spec.seed,
            spec.method.name(),
            self.recordings
        );
        let rrd = PathBuf::from(format!("{stem}.rrd"));
        if record::check_path(&rrd).is_ok() {
            vec![rrd]
        } else {
            vec![PathBuf::from(format!("{stem}.events"))]
        }
    }

    /// Opens the recording on the mission as it stands (the .events file gets every input
    /// and event so far; the .rrd starts now, with the message log so far).
    pub(super) fn start_recording(&mut self) {
        if self.sinks.is_some() {
            return;
        }
        self.recordings += 1;
        let paths = self.record_paths_now();
        let Some(mission) = self.mission.as_ref() else {
            return;
        };
        match record::open_all(&paths, None, mission, Rates::default()) {
            Ok(mut sinks) => {
                sinks.record(mission, &self.log);
                self.sinks = Some(sinks);
            }
            Err(e) => {
                self.recording = false;
                self.error = Some(format!("could not start recording: {e}"));
            }
        }
    }

    /// Closes the recording, flushing it (once: the sinks are gone after).
    pub(super) fn stop_recording(&mut self) {
        if let (Some(mut sinks), Some(mission)) = (self.sinks.take(), self.mission.as_ref()) {
            let paths: Vec<String> = sinks
                .paths()
                .iter()
                .map(|p| p.display().to_string())
                .collect();
            sinks.finish(mission, &self.log);
            let failures = sinks.take_failures();
            self.record_note = Some(if failures.is_empty() {
                format!("recorded to {}", paths.join(", "))
            } else {
                format!("recording failed: {}", failures.join("; "))
            });
        }
    }

    /// The top bar's line about the recording: where to, or why it stopped.
    pub(super) fn recording_status(&mut self) -> Option<String> {
        let Some(sinks) = self.sinks.as_mut() else {
            return self.record_note.clone();
        };
        let failures = sinks.take_failures();
        if !failures.is_empty() {
            self.record_note = Some(format!("recording failed: {}", failures.join("; ")));
        }
        if let Some(note) = self
            .record_note
            .as_ref()
            .filter(|n| n.starts_with("recording failed"))
        {
            return Some(note.clone());
        }
        let paths: Vec<String> = sinks
            .paths()
            .iter()
            .map(|p| p.display().to_string())
            .collect();
        Some(format!("recording to {}", paths.join(", ")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use heroic_engine::scene::Tier;

    fn lite_worker(budget_s: f32) -> Worker {
        let options = SimOptions {
            playing: false,
            ..SimOptions::default()
        };
        let mut worker = Worker::new(None, options, Arc::new(Shared::default()));
        worker.start(MissionSpec {
            tier: Tier::Disaster,
            seed: 3,
            method: heroic_engine::agent::Method::Heroic,
        });
        if let Some(m) = worker.mission.as_mut() {
            let mut config = m.config().clone();
            config.budget_s = budget_s;
            let scene = m.scene().clone();
            *m = Mission::new(scene, config, Mode::Lite, None).unwrap_or_else(|e| panic!("{e}"));
        }
        worker
    }

    /// Seeking back re-runs the mission from its own inputs: the same events again.
    #[test]
    fn seeking_back_replays_the_same_events() {
        let mut worker = lite_worker(200.0);
        worker.handle(SimCommand::Step(20.0));
        worker.handle(SimCommand::Operator(
            "search the north-east corner first".into(),
        ));
        worker.handle(SimCommand::Step(40.0));
        let first: Vec<_> = worker.log.clone();
        worker.handle(SimCommand::Seek(10.0));
        assert!(
            worker.replay.is_some(),
            "the live mission became a replay of itself"
        );
        let t = worker.mission.as_ref().map_or(0.0, Mission::t_s);
        assert!((t - 10.0).abs() < 0.05, "t = {t}");
        worker.handle(SimCommand::Seek(60.0));
        assert_eq!(
            worker.log, first,
            "the same events, operator message included"
        );
    }

    /// A fork at t gives two outcomes whose logs share every event before t.
    #[test]
    fn a_fork_shows_two_outcomes_that_share_the_past() {
        let mut worker = lite_worker(240.0);
        worker.handle(SimCommand::Step(30.0));
        worker.handle(SimCommand::Fork {
            at_s: 30.0,
            text: "search the south-west corner first".into(),
        });
        let deadline = Instant::now() + Duration::from_secs(300);
        while worker.pending.fork.is_none() && Instant::now() < deadline {
            worker.poll_fork();
            std::thread::sleep(Duration::from_millis(20));
        }
        let fork = worker
            .pending
            .fork
            .clone()
            .unwrap_or_else(|| panic!("no fork"));
        assert!(
            fork.share_the_past(),
            "the branches share every event before 30 s"
        );
        let d = fork
            .divergence
            .unwrap_or_else(|| panic!("the redirect changed nothing"));
        assert!(d.t_s >= 30.0, "they part at {} s", d.t_s);
        for b in &fork.branches {
            assert!(b.outcome.ended_s > 30.0 && !b.tracks[1].is_empty());
        }
    }

    /// A console recording ends once (at the mission's end), however often it is closed
    /// after, and the file replays to the console's own events.
    #[test]
    fn a_console_recording_replays_to_the_consoles_events() {
        let path =
            std::env::temp_dir().join(format!("heroic-console-{}.events", std::process::id()));
        let mut worker = lite_worker(90.0);
        worker.record_paths = vec![path.clone()];
        worker.handle(SimCommand::Record(true));
        worker.handle(SimCommand::Step(20.0));
        worker.handle(SimCommand::Operator(
            "search the north-east corner first".into(),
        ));
        for _ in 0..10 {
            worker.handle(SimCommand::Step(60.0));
        }
        assert!(worker.mission.as_ref().is_some_and(Mission::done));
        worker.handle(SimCommand::Record(false));
        let log = EventsLog::read(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(log.end.is_some(), "one end line");
        assert_eq!(log.inputs.len(), 1);
        assert_eq!(log.events, worker.log);
        let replayed = heroic_engine::replay::Replay::of_log(&log, None)
            .and_then(heroic_engine::replay::Replay::run)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            replayed.1, worker.log,
            "the replay gives the console's events"
        );
        let _ = std::fs::remove_file(&path);
    }
}
