//! The console's panels, one file each.

pub mod cameras;
pub mod controls;
pub mod heatmaps;
pub mod log;
pub mod roles;
pub mod scene_view;
