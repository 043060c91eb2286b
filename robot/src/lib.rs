//! # heroic-robot
//!
//! Everything that runs on a HEROIC robot: the scale law, the camera model, the evidential
//! belief, what perception hands a robot, and (with the agent issue) the protocol and the
//! agent stack. This crate has no scene, no physics world and no renderer to read: the
//! paper's robots "never see the object list or ground truth", and here that is a crate
//! boundary, not a convention. The simulation around the robots is `heroic-engine`.
//!
//! Conventions: SI units and radians; the world frame is z-up with x east and y north;
//! names carry frames and units (`world_from_camera`, `range_m`, `dt_s`).

pub mod agent;
pub mod belief;
pub mod camera;
pub mod error;
pub mod paper;
pub mod perception;
pub mod protocol;
pub mod rng;
pub mod scale_law;

pub use error::{Result, RobotError};
