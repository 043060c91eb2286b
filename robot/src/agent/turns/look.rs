//! The planner's camera commands (paper, Sec. "Problem Formulation": the action's camera
//! command, "gimbal or heading sweep"): [`Look::scan`] stops the robot and turns it a full
//! circle; [`Look::gimbal`] raises the UAV's gimbal toward the horizon and back (looking
//! farther out while it flies on), or pans the UGV left and right from where it stands.
//! The reflex outranks a look: a lead or a hold ends it.

use glam::Vec2;

use crate::agent::me::Me;

/// How long a scan takes, seconds (four quarter turns).
pub const SCAN_S: f32 = 12.0;
/// How long a gimbal sweep takes, seconds.
pub const GIMBAL_SWEEP_S: f32 = 8.0;
/// How far the UAV's gimbal rises toward the horizon at the top of a sweep, radians.
pub const GIMBAL_RISE_RAD: f32 = 0.45;
/// The shallowest decline a sweep may reach, radians.
pub const GIMBAL_MIN_DECLINE_RAD: f32 = 0.35;
/// How far the UGV pans each way, radians.
pub const PAN_RAD: f32 = 1.0;

/// Which camera command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LookKind {
    /// Stop and turn a full circle.
    Scan,
    /// The UAV's gimbal rise, the UGV's pan.
    Gimbal,
}

/// A camera command in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Look {
    /// Which.
    pub kind: LookKind,
    /// When it began, sim seconds.
    pub started_s: f32,
    /// Where the robot stood.
    pub at_m: Vec2,
    /// Its heading then, radians.
    pub heading_rad: f32,
}

/// What a look asks of this tick's command.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookCommand {
    /// Stay here instead of the tick's target (`None`: go on).
    pub hold_m: Option<Vec2>,
    /// Heading to turn to.
    pub yaw_rad: Option<f32>,
    /// The UAV's gimbal decline instead of the law's.
    pub decline_rad: Option<f32>,
}

impl Look {
    /// A look of `kind` starting now.
    pub(crate) fn new(kind: LookKind, me: &Me<'_>) -> Self {
        Self {
            kind,
            started_s: me.t_s,
            at_m: me.at_m,
            heading_rad: me.heading_rad,
        }
    }

    /// Its length, seconds.
    pub fn duration_s(&self) -> f32 {
        match self.kind {
            LookKind::Scan => SCAN_S,
            LookKind::Gimbal => GIMBAL_SWEEP_S,
        }
    }

    /// Whether it is over at `t_s`.
    pub fn done(&self, t_s: f32) -> bool {
        t_s - self.started_s >= self.duration_s()
    }

    /// Its command at `t_s` for a UAV (`is_uav`) whose law declines the gimbal
    /// `law_decline_rad`.
    pub fn command(&self, t_s: f32, is_uav: bool, law_decline_rad: f32) -> LookCommand {
        let phase = ((t_s - self.started_s) / self.duration_s()).clamp(0.0, 1.0);
        match (self.kind, is_uav) {
            (LookKind::Scan, _) => {
                // A quarter turn at a time: the heading controller turns the short way.
                let quarter = (phase * 4.0).floor() + 1.0;
                LookCommand {
                    hold_m: Some(self.at_m),
                    yaw_rad: Some(self.heading_rad + quarter * std::f32::consts::FRAC_PI_2),
                    decline_rad: None,
                }
            }
            (LookKind::Gimbal, true) => {
                let rise = GIMBAL_RISE_RAD * (std::f32::consts::PI * phase).sin();
                LookCommand {
                    hold_m: None,
                    yaw_rad: None,
                    decline_rad: Some((law_decline_rad - rise).max(GIMBAL_MIN_DECLINE_RAD)),
                }
            }
            (LookKind::Gimbal, false) => {
                let side = match (phase * 3.0) as u32 {
                    0 => PAN_RAD,
                    1 => -PAN_RAD,
                    _ => 0.0,
                };
                LookCommand {
                    hold_m: Some(self.at_m),
                    yaw_rad: Some(self.heading_rad + side),
                    decline_rad: None,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn look(kind: LookKind) -> Look {
        Look {
            kind,
            started_s: 10.0,
            at_m: Vec2::new(3.0, 4.0),
            heading_rad: 0.0,
        }
    }

    #[test]
    fn a_scan_holds_still_and_turns_all_round() {
        let l = look(LookKind::Scan);
        let yaws: Vec<f32> = (0..4)
            .map(|k| {
                let c = l.command(10.5 + 3.0 * k as f32, true, 1.2);
                assert_eq!(c.hold_m, Some(Vec2::new(3.0, 4.0)));
                c.yaw_rad.unwrap_or(f32::NAN)
            })
            .collect();
        let quarter = std::f32::consts::FRAC_PI_2;
        for (k, y) in yaws.iter().enumerate() {
            assert!((y - quarter * (k + 1) as f32).abs() < 1e-5);
        }
        assert!(!l.done(21.9) && l.done(22.0));
    }

    #[test]
    fn the_uav_gimbal_rises_and_returns_the_ugv_pans() {
        let l = look(LookKind::Gimbal);
        let mid = l.command(14.0, true, 1.2);
        assert_eq!(mid.hold_m, None);
        assert!((mid.decline_rad.unwrap_or(0.0) - (1.2 - GIMBAL_RISE_RAD)).abs() < 1e-4);
        let end = l.command(18.0, true, 1.2).decline_rad.unwrap_or(0.0);
        assert!((end - 1.2).abs() < 1e-3);
        let shallow = l.command(14.0, true, 0.5).decline_rad.unwrap_or(0.0);
        assert!((shallow - GIMBAL_MIN_DECLINE_RAD).abs() < 1e-6);
        let left = l.command(11.0, false, 0.0);
        let right = l.command(14.0, false, 0.0);
        assert_eq!(left.yaw_rad, Some(PAN_RAD));
        assert_eq!(right.yaw_rad, Some(-PAN_RAD));
        assert!(left.hold_m.is_some());
    }
}
