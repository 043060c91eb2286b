//! The team's own claim, scored beside co-arrival success: which [MISSION COMPLETE]
//! messages named a true target, whether gate condition (iv) held at one (the team's
//! declaration, with the message), and whether an arrival gate passed at one.
//! Evaluation code: it reads the scene's truth; the robots never see this.
//!
//! One rule says what "naming a target" is ([`names_a_target`]): a point within the UGV's
//! arrival radius of a true target's position, or of a building target's footprint (a
//! church is 24 x 8 m: a point 3 m outside its long wall names it though it is 7 m from its
//! centre). The co-arrival criterion still scores from the target's position.

use glam::Vec2;

use heroic_robot::agent::AgentEvent;
use heroic_robot::protocol::{self, Tag};

use crate::mission::events::Event;
use crate::paper;
use crate::scene::{Entity, Scene};

/// The labels of building targets (the detector vocabulary's structures), named anywhere
/// within the arrival radius of their footprint; any other target (a person, a truck, a
/// bench) is named within the radius of its position.
pub(crate) const BUILDING_LABELS: [&str; 10] = [
    "church",
    "hut",
    "house",
    "farmhouse",
    "barn",
    "shed",
    "warehouse",
    "collapsed house",
    "silo",
    "water tower",
];

/// Whether `point_m` (planar, world frame) names a true target of `scene`: within
/// [`paper::ARRIVAL_RADIUS_UGV_M`] of a target's position, or of a building target's
/// footprint.
pub(crate) fn names_a_target(scene: &Scene, point_m: Vec2) -> bool {
    scene.targets().any(|target| {
        let from_m = if is_building(target) {
            footprint_distance_m(target, point_m)
        } else {
            target.position_xy().distance(point_m)
        };
        from_m <= paper::ARRIVAL_RADIUS_UGV_M
    })
}

/// Whether `entity` is a building: its label is one of [`BUILDING_LABELS`].
fn is_building(entity: &Entity) -> bool {
    BUILDING_LABELS.contains(&entity.label.as_str())
}

/// How far `point_m` lies from `entity`'s planar footprint (0 inside it): the rectangle of
/// its size along local x and y, centred on its position, turned by its yaw.
fn footprint_distance_m(entity: &Entity, point_m: Vec2) -> f32 {
    let local_m = Vec2::from_angle(-entity.yaw_rad).rotate(point_m - entity.position_xy());
    let half_m = 0.5 * entity.size_m.truncate();
    (local_m.abs() - half_m).max(Vec2::ZERO).length()
}

/// What the team has claimed so far in one mission, scored against the truth.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Claims {
    /// [MISSION COMPLETE] messages sent, by either robot.
    pub messages: u32,
    /// Of those, the ones naming no true target (or no point at all).
    pub false_declarations: u32,
    /// When the team first declared a true target, seconds: a [MISSION COMPLETE] naming
    /// one, or gate condition (iv) holding at a site naming one.
    pub first_true_declaration_s: Option<f32>,
    /// When an arrival gate first passed at a site naming a true target, seconds.
    pub identified_s: Option<f32>,
}

impl Claims {
    /// Scores the messages and gate decisions among `events` (any other event is passed
    /// over).
    pub(crate) fn observe(&mut self, scene: &Scene, events: &[Event]) {
        for event in events {
            match event {
                Event::Message {
                    t_s,
                    from,
                    tag: Some(Tag::MissionComplete),
                    text,
                } => {
                    self.messages += 1;
                    let point_m = protocol::parse(*from, text).ok().and_then(|m| m.point_m);
                    if point_m.is_some_and(|p| names_a_target(scene, p)) {
                        self.first_true_declaration_s.get_or_insert(*t_s);
                    } else {
                        self.false_declarations += 1;
                    }
                }
                Event::Agent {
                    t_s,
                    decision:
                        AgentEvent::Gate {
                            site_m,
                            passed: true,
                            ..
                        },
                    ..
                } if names_a_target(scene, *site_m) => {
                    self.identified_s.get_or_insert(*t_s);
                }
                Event::Agent {
                    t_s,
                    decision: AgentEvent::OnStation { site_m },
                    ..
                } if names_a_target(scene, *site_m) => {
                    self.first_true_declaration_s.get_or_insert(*t_s);
                }
                _ => {}
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Tier;
    use heroic_robot::protocol::Sender;

    /// A generated scene of `tier` and `seed` and its primary target.
    fn scene_and_target(tier: Tier, seed: u64) -> (Scene, Entity) {
        let Ok(scene) = Scene::generate(tier, seed) else {
            panic!("scene");
        };
        let Some(target) = scene.primary_target().cloned() else {
            panic!("target");
        };
        (scene, target)
    }

    /// A point `along_m` metres from `e`'s centre along its local x axis.
    fn along_x(e: &Entity, along_m: f32) -> Vec2 {
        e.position_xy() + Vec2::from_angle(e.yaw_rad) * along_m
    }

    #[test]
    fn a_point_near_a_person_names_it_and_one_11_m_away_does_not() {
        let (scene, person) = scene_and_target(Tier::Disaster, 2);
        assert_eq!(person.label, "person");
        let at = person.position_xy();
        assert!(names_a_target(&scene, at));
        assert!(names_a_target(&scene, at + Vec2::new(0.0, 4.9)));
        assert!(!names_a_target(&scene, at + Vec2::new(0.0, 5.2)));
        assert!(!names_a_target(&scene, at + Vec2::new(11.0, 0.0)));
    }

    /// A church's tower end is 11 m from its centre and inside its footprint; a point
    /// 4.5 m beyond its end or its long wall is within the arrival radius of the footprint;
    /// 5.5 m beyond either is not.
    #[test]
    fn a_building_is_named_within_the_radius_of_its_footprint() {
        let (scene, church) = scene_and_target(Tier::Standard, 2);
        assert_eq!(church.label, "church");
        assert!(is_building(&church));
        let half_m = 0.5 * church.size_m.truncate();
        let tower_end = along_x(&church, 11.0);
        assert_eq!(footprint_distance_m(&church, tower_end), 0.0);
        assert!(names_a_target(&scene, tower_end));
        assert!(names_a_target(&scene, along_x(&church, half_m.x + 4.5)));
        assert!(!names_a_target(&scene, along_x(&church, half_m.x + 5.5)));
        let across = Vec2::from_angle(church.yaw_rad).perp();
        let beside = church.position_xy() + across * (half_m.y + 4.5);
        assert!((footprint_distance_m(&church, beside) - 4.5).abs() < 1e-3);
        assert!(names_a_target(&scene, beside));
        assert!(!names_a_target(
            &scene,
            church.position_xy() + across * (half_m.y + 5.5)
        ));
        // Off a corner the distance is to the corner.
        let corner = church.position_xy()
            + Vec2::from_angle(church.yaw_rad) * (half_m.x + 3.0)
            + across * (half_m.y + 4.0);
        assert!((footprint_distance_m(&church, corner) - 5.0).abs() < 1e-3);
    }

    /// A person, a truck or a bench is no building: it is named from its position alone
    /// (a truck 6.5 x 2.4 m is not named 8 m from its centre at its footprint's end).
    #[test]
    fn a_person_or_a_vehicle_is_no_building() {
        let (_, person) = scene_and_target(Tier::Disaster, 2);
        assert!(!is_building(&person));
        let (_, hut) = scene_and_target(Tier::Forest, 2);
        assert!(is_building(&hut));
        let truck = Entity {
            label: "truck".into(),
            ..hut
        };
        assert!(!is_building(&truck));
    }

    /// A robot's [MISSION COMPLETE] at `point_m` (none: no point), as the log has it.
    fn complete(t_s: f32, point_m: Option<Vec2>) -> Event {
        let m = protocol::Message::new(Sender::Ugv, Tag::MissionComplete, point_m, "done");
        Event::Message {
            t_s,
            from: Sender::Ugv,
            tag: Some(Tag::MissionComplete),
            text: protocol::format(&m),
        }
    }

    /// A gate decision at `site_m`.
    fn gate(t_s: f32, site_m: Vec2, passed: bool) -> Event {
        Event::Agent {
            t_s,
            robot: Sender::Uav,
            decision: AgentEvent::Gate {
                site_m,
                passed,
                reason: "test".into(),
            },
        }
    }

    #[test]
    fn declarations_naming_no_target_or_no_point_are_false() {
        let (scene, person) = scene_and_target(Tier::Disaster, 2);
        let at = person.position_xy();
        let mut claims = Claims::default();
        claims.observe(
            &scene,
            &[
                complete(10.0, Some(at + Vec2::new(11.0, 0.0))),
                complete(20.0, None),
                complete(30.0, Some(at + Vec2::new(1.0, 1.0))),
                complete(40.0, Some(at)),
            ],
        );
        assert_eq!(claims.messages, 4);
        assert_eq!(claims.false_declarations, 2);
        assert_eq!(claims.first_true_declaration_s, Some(30.0));
    }

    #[test]
    fn only_a_passed_gate_at_a_true_target_identifies_it() {
        let (scene, person) = scene_and_target(Tier::Disaster, 2);
        let at = person.position_xy();
        let mut claims = Claims::default();
        claims.observe(
            &scene,
            &[
                gate(5.0, at, false),
                gate(6.0, at + Vec2::new(11.0, 0.0), true),
            ],
        );
        assert_eq!(claims.identified_s, None);
        claims.observe(&scene, &[gate(7.0, at + Vec2::new(2.0, 0.0), true)]);
        claims.observe(&scene, &[gate(8.0, at, true)]);
        assert_eq!(claims.identified_s, Some(7.0));
        assert_eq!(claims.messages, 0);
    }

    /// Gate condition (iv) holding at `site_m`: the partner on station.
    fn on_station(t_s: f32, site_m: Vec2) -> Event {
        Event::Agent {
            t_s,
            robot: Sender::Ugv,
            decision: AgentEvent::OnStation { site_m },
        }
    }

    /// Gate (iv) at a true target declares it, message or not; at a wrong site it declares
    /// nothing and is no false [MISSION COMPLETE] (no message was sent).
    #[test]
    fn gate_iv_at_a_true_target_is_a_declaration() {
        let (scene, person) = scene_and_target(Tier::Disaster, 2);
        let at = person.position_xy();
        let mut claims = Claims::default();
        claims.observe(&scene, &[on_station(9.0, at + Vec2::new(11.0, 0.0))]);
        assert_eq!(claims.first_true_declaration_s, None);
        claims.observe(&scene, &[on_station(12.0, at + Vec2::new(1.0, 0.0))]);
        claims.observe(&scene, &[complete(15.0, Some(at))]);
        assert_eq!(claims.first_true_declaration_s, Some(12.0));
        assert_eq!((claims.messages, claims.false_declarations), (1, 0));
    }
}
