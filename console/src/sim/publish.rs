//! What the worker hands the UI: a [`Snapshot`] at most every [`PUBLISH_EVERY`] of wall
//! time (camera frames and belief pictures at their own, slower periods), merged with any
//! older one the UI has not taken yet, then a repaint request.

use super::*;

impl Worker {
    /// Publishes a snapshot; a panic while reading the mission for it stops the mission
    /// (as one in its step does), not the thread.
    pub(super) fn publish(&mut self, force: bool) {
        if let Err(payload) = catch_unwind(AssertUnwindSafe(|| self.publish_now(force))) {
            self.fail(&panic_text(payload.as_ref()));
        }
    }

    fn publish_now(&mut self, force: bool) {
        let now = Instant::now();
        if !force && now.duration_since(self.last_publish) < PUBLISH_EVERY {
            return;
        }
        self.last_publish = now;
        let mut snap = std::mem::take(&mut self.pending);
        snap.acked = self.acked;
        snap.playing = self.playing;
        snap.speed = self.speed;
        snap.achieved_speed = if self.playing {
            self.achieved_speed
        } else {
            0.0
        };
        snap.error.clone_from(&self.error);
        snap.recording = self.recording_status();
        snap.recording_on = self.sinks.is_some();
        if self.new_mission {
            snap.mission.clone_from(&self.info);
            self.new_mission = false;
        }
        if let Some(mission) = self.mission.as_ref() {
            snap.t_s = mission.t_s();
            snap.robots = snapshot::robot_views(mission);
            snap.outcome = mission.outcome().cloned();
            let reflexed = (mission.t_s() - self.cameras_t_s).abs() > 1e-3;
            if reflexed && (force || now.duration_since(self.last_cameras) >= CAMERAS_EVERY) {
                snap.cameras = snapshot::camera_views(mission);
                self.cameras_t_s = mission.t_s();
                self.last_cameras = now;
            }
            if force || now.duration_since(self.last_beliefs) >= BELIEFS_EVERY {
                snap.beliefs = Some(snapshot::belief_views(mission));
                self.last_beliefs = now;
            }
        }
        {
            let mut slot = self
                .shared
                .latest
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            if let Some(older) = slot.take() {
                snap.absorb_older(older);
            }
            *slot = Some(snap);
        }
        {
            let mut acked = self
                .shared
                .acked
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            *acked = self.acked;
            self.shared.acked_changed.notify_all();
        }
        if let Some(ctx) = self
            .shared
            .repaint
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .as_ref()
        {
            ctx.request_repaint();
        }
    }
}
