//! # heroic-engine
//!
//! The HEROIC mission engine: everything but the window. Layers depend one way,
//! `scale_law` -> `scene` -> `world` -> (render -> perception -> belief -> agent ->
//! mission -> eval), so that an agent can never reach into the scene's ground truth.
//! See `ARCHITECTURE.md` at the repository root for what each layer owns.
//!
//! Conventions: SI units and radians; the world frame is z-up with x east and y north;
//! names carry frames and units (`world_from_camera`, `range_m`, `dt_s`).

pub mod belief;
pub mod camera;
pub mod draw;
pub mod error;
pub mod paper;
pub mod perception;
pub mod render;
pub mod rng;
pub mod scale_law;
pub mod scene;
pub mod world;

pub use error::{EngineError, Result};
