//! An agent's state as plain data, for readers outside the agent (the console): one
//! [`AgentStatus`] built from [`Agent`]'s public getters, so a reader copies one value
//! instead of calling ten getters.

use glam::Vec2;

use super::{Agent, LinkStatus, Role};
use crate::protocol::Sender;
use crate::scale_law::ScaleLaw;

/// The times of a committed hold, sim seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoldTimes {
    /// When the hold (or its latest side) began, sim seconds.
    pub since_s: f32,
    /// Since when the partner has been on station, sim seconds; `None` while it is away.
    pub partner_on_station_since_s: Option<f32>,
}

/// One agent's state at one moment: its role, the law in force, the reflex state and its
/// targets, and the planner's activity.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentStatus {
    /// Which robot.
    pub robot: Sender,
    /// The current role.
    pub role: Role,
    /// The scale law in force (blind bit, R_max, cruise altitude, sweep spacing, footprint).
    pub law: ScaleLaw,
    /// The reflex state in one word: "sweep", "investigate" or "hold".
    pub reflex_state: &'static str,
    /// The current goal point, world frame x and y, metres.
    pub goal_xy_m: Option<Vec2>,
    /// The operator's redirect target while one is in force, world frame x and y, metres.
    pub redirect_xy_m: Option<Vec2>,
    /// The committed target while the agent holds one, world frame x and y, metres.
    pub committed_xy_m: Option<Vec2>,
    /// While holding: when the hold began and since when the partner is on station.
    pub hold: Option<HoldTimes>,
    /// Operator messages waiting for the planner's next turn.
    pub operator_pending: usize,
    /// Planner turns taken.
    pub planner_turns: u32,
    /// The last tool the planner called (empty before the first).
    pub last_tool: String,
    /// The external planner's turn out: its number and when it was asked, sim seconds.
    pub turn_in_flight: Option<(u32, f32)>,
    /// Why the agent is reflex-only, once its planner backend was given up.
    pub reflex_only: Option<String>,
    /// The partner link: when the partner was last heard, whether it is silent.
    pub link: LinkStatus,
}

impl AgentStatus {
    /// The status of `agent` now.
    pub fn of(agent: &Agent) -> Self {
        Self {
            robot: agent.robot(),
            role: agent.role(),
            law: *agent.law(),
            reflex_state: agent.state_name(),
            goal_xy_m: agent.goal_m(),
            redirect_xy_m: agent.redirect_m(),
            committed_xy_m: agent.committed_m(),
            hold: agent
                .hold_times_s()
                .map(|(since_s, partner_on_station_since_s)| HoldTimes {
                    since_s,
                    partner_on_station_since_s,
                }),
            operator_pending: agent.operator_pending(),
            planner_turns: agent.turns(),
            last_tool: agent.last_tool().to_string(),
            turn_in_flight: agent.turn_in_flight(),
            reflex_only: agent.reflex_only().map(str::to_string),
            link: agent.link(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::agent::tests::agent;

    #[test]
    fn a_new_agent_reads_as_its_getters_say() {
        let uav = agent(Sender::Uav, "Find the church.");
        let status = AgentStatus::of(&uav);
        assert_eq!(status.robot, Sender::Uav);
        assert_eq!(status.role, uav.role());
        assert_eq!(status.law, *uav.law());
        assert_eq!(status.reflex_state, "sweep");
        assert_eq!(status.goal_xy_m, uav.goal_m());
        assert_eq!(status.redirect_xy_m, None);
        assert_eq!(status.committed_xy_m, None);
        assert_eq!(status.hold, None);
        assert_eq!(status.operator_pending, 0);
        assert_eq!(status.planner_turns, 0);
        assert_eq!(status.last_tool, uav.last_tool());
    }

    #[test]
    fn the_ugv_is_a_ground_searcher() {
        let ugv = agent(Sender::Ugv, "Find the church.");
        assert_eq!(AgentStatus::of(&ugv).role, Role::Ground);
    }
}
