//! Why a mission failed, read against the truth (evaluation code; the robots never see
//! it): a [`Diagnosis`] kept through the mission, and the one [`FailureCause`] it gives
//! for a mission that ended without co-arrival. The causes are ordered as a mission
//! progresses, and the furthest stage reached is the cause: never localised the goal (no
//! track near it: not seen, or seen only from afar and placed elsewhere), localised it but
//! never committed, committed only to phantoms, identified it but the UGV could not reach
//! it, or reached and identified it but the team never held the radii for the dwell.

use glam::Vec2;
use serde::{Deserialize, Serialize};

use heroic_robot::agent::{Agent, AgentEvent};

use crate::mission::claim::names_a_target;
use crate::mission::events::Event;
use crate::paper;
use crate::scene::Scene;

/// Why a mission ended without success.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureCause {
    /// No robot's ray tracker ever held a track naming a true target: never seen, or seen
    /// only where its track was placed elsewhere (a far sighting's wrong depth).
    NeverLocalised,
    /// A track named a target, but no arrival gate passed anywhere.
    LocalisedNeverCommitted,
    /// Gates passed, none at a true target.
    CommittedToPhantom,
    /// A gate passed at a true target, but the UGV did not come within its arrival radius
    /// of one after that (walled in, stalled, or the pass was the UAV's from the air).
    CouldNotReach,
    /// Identified and reached, but both robots never held the radii for the dwell: out of
    /// time in a hold, or a hold vetoed.
    NoCoArrival,
}

impl FailureCause {
    /// Every cause, in the order a mission gets further.
    pub const ALL: [FailureCause; 5] = [
        FailureCause::NeverLocalised,
        FailureCause::LocalisedNeverCommitted,
        FailureCause::CommittedToPhantom,
        FailureCause::CouldNotReach,
        FailureCause::NoCoArrival,
    ];

    /// Its name in records and tables.
    pub fn name(self) -> &'static str {
        match self {
            FailureCause::NeverLocalised => "never_localised",
            FailureCause::LocalisedNeverCommitted => "localised_never_committed",
            FailureCause::CommittedToPhantom => "committed_to_phantom",
            FailureCause::CouldNotReach => "could_not_reach",
            FailureCause::NoCoArrival => "no_co_arrival",
        }
    }
}

/// What the scorer notes through a mission to name a failure's cause.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Diagnosis {
    /// A robot's track named a true target.
    saw_goal: bool,
    /// A gate passed somewhere.
    committed: bool,
    /// A gate passed at a true target.
    identified: bool,
    /// The UGV came within its arrival radius of a true target once one was identified.
    ugv_reached: bool,
}

impl Diagnosis {
    /// Notes the gate passes among `events`.
    pub(crate) fn observe(&mut self, scene: &Scene, events: &[Event]) {
        for event in events {
            if let Event::Agent {
                decision:
                    AgentEvent::Gate {
                        site_m,
                        passed: true,
                        ..
                    },
                ..
            } = event
            {
                self.committed = true;
                self.identified |= names_a_target(scene, *site_m);
            }
        }
    }

    /// Notes what the agents' beliefs hold after a reflex tick: a track naming a target.
    pub(crate) fn observe_beliefs(&mut self, scene: &Scene, agents: [&Agent; 2]) {
        if self.saw_goal {
            return;
        }
        self.saw_goal = agents.iter().any(|a| {
            a.belief.rays.tracks().iter().any(|t| {
                t.position_m()
                    .is_some_and(|p| names_a_target(scene, p.truncate()))
            })
        });
    }

    /// Notes the UGV's position after a step (from the first identification on).
    pub(crate) fn observe_ugv(&mut self, scene: &Scene, ugv_xy_m: Vec2) {
        if self.identified && !self.ugv_reached {
            self.ugv_reached = scene
                .targets()
                .any(|t| t.position_xy().distance(ugv_xy_m) <= paper::ARRIVAL_RADIUS_UGV_M);
        }
    }

    /// The cause of a failure: the furthest stage the mission reached.
    pub(crate) fn cause(&self) -> FailureCause {
        if self.identified {
            if self.ugv_reached {
                FailureCause::NoCoArrival
            } else {
                FailureCause::CouldNotReach
            }
        } else if self.committed {
            FailureCause::CommittedToPhantom
        } else if self.saw_goal {
            FailureCause::LocalisedNeverCommitted
        } else {
            FailureCause::NeverLocalised
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The furthest stage is the cause, whatever came before it.
    #[test]
    fn the_furthest_stage_names_the_cause() {
        let mut d = Diagnosis::default();
        assert_eq!(d.cause(), FailureCause::NeverLocalised);
        d.saw_goal = true;
        assert_eq!(d.cause(), FailureCause::LocalisedNeverCommitted);
        d.committed = true;
        assert_eq!(d.cause(), FailureCause::CommittedToPhantom);
        d.identified = true;
        assert_eq!(d.cause(), FailureCause::CouldNotReach);
        d.ugv_reached = true;
        assert_eq!(d.cause(), FailureCause::NoCoArrival);
        d.saw_goal = false;
        assert_eq!(d.cause(), FailureCause::NoCoArrival);
    }
}
