//! The robots' bodies: the UGV ([`Ugv`]) and the UAV ([`Uav`]), each with its limits, its
//! character controller ([`mover`]), its memory of ground heights ([`GroundMemo`]) and its
//! camera mount ([`mounts`]).

mod body;
mod ground_memo;
mod mounts;
mod mover;
mod uav;
mod ugv;

pub(crate) use body::{Body, UavBody};
pub(crate) use ground_memo::GroundMemo;
pub use mover::{CONTROLLER_QUERY_REACH_M, CONTROLLER_REACH_M};
pub use uav::{FlyReport, Uav, UavParams};
pub use ugv::{DriveReport, Ugv, UgvParams};

/// Wraps an angle to (-pi, pi].
fn wrap_angle(a: f32) -> f32 {
    let t = std::f32::consts::TAU;
    let mut x = a % t;
    if x > std::f32::consts::PI {
        x -= t;
    } else if x <= -std::f32::consts::PI {
        x += t;
    }
    x
}

#[cfg(test)]
mod tests {
    use std::f32::consts::PI;

    use super::wrap_angle;

    #[test]
    fn angles_wrap_into_the_half_open_turn() {
        assert_eq!(wrap_angle(0.25), 0.25);
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-6);
        assert!((wrap_angle(-5.0 * PI / 2.0) + PI / 2.0).abs() < 1e-6);
    }
}
