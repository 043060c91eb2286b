//! Where a mission's wall time goes, per stage, for benchmarks. Wall time is noisy and
//! never enters the event log: an episode's results do not depend on it.

use std::ops::AddAssign;

/// Wall seconds spent in each stage of a mission so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    /// Building the world, the detector stage and the agents.
    pub setup_s: f64,
    /// Both robots' bodies: the UGV's character controller and the UAV's flight (an
    /// estimate: the time of one step in eight, times eight, as two clock reads cost
    /// about what a step in open ground does).
    pub physics_s: f64,
    /// The detector stage: rendering or lite geometry, detection, depth, verification.
    pub sensing_s: f64,
    /// Both agents' reflex ticks: belief, roles, routes, protocol.
    pub agents_s: f64,
}

impl AddAssign for StageTimes {
    fn add_assign(&mut self, other: Self) {
        self.setup_s += other.setup_s;
        self.physics_s += other.physics_s;
        self.sensing_s += other.sensing_s;
        self.agents_s += other.agents_s;
    }
}
