//! # heroic-engine
//!
//! The HEROIC simulation: everything but the window and the robots' own minds. Layers
//! depend one way, `scene` -> `world` -> `render` -> `perception` (-> mission -> eval),
//! and the robot-side stack (scale law, belief, agent) lives in `heroic-robot`, which
//! cannot name a scene. The robot crate's modules are re-exported here for convenience.
//! See `ARCHITECTURE.md` at the repository root for what each layer owns.
//!
//! Conventions: SI units and radians; the world frame is z-up with x east and y north;
//! names carry frames and units (`world_from_camera`, `range_m`, `dt_s`).

pub mod draw;
pub mod error;
pub mod eval;
pub mod mission;
pub mod perception;
pub mod planner;
pub mod record;
pub mod render;
pub mod replay;
pub mod scene;
pub mod world;

pub use error::{EngineError, Result};
pub use heroic_robot::error::RobotError;
pub use heroic_robot::{agent, belief, camera, paper, protocol, rng, scale_law};
