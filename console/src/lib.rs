//! The HEROIC operator console: an egui window over a live mission.
//!
//! The mission runs on its own thread ([`sim`]); the UI takes the newest [`snapshot`] each
//! frame, folds it into its [`state`] and never waits on the simulation. Panels, one file
//! each, live in [`panels`]: the 3D scene view drawn by the project's wgpu renderer, both
//! robots' camera feeds with detection boxes, belief heatmaps, the role and state panel,
//! the message log, the operator's text box, the top bar with the clock controls, the
//! banners, the timeline and the new-mission dialog. Each reads the state through one
//! [`PanelCtx`] and gives commands through it.
//!
//! [`ConsoleApp::ui`] draws into any `egui::Ui`, so the same console runs in the eframe
//! window ([`window::run_window`]) and under `egui_kittest` in tests.

pub mod app;
pub mod colours;
pub mod frame_times;
pub mod panels;
pub mod sim;
pub mod snapshot;
pub mod state;
pub mod whatif;
pub mod window;

pub use app::ConsoleApp;
pub use frame_times::FrameSummary;
pub use panels::PanelCtx;
pub use sim::{Sim, SimCommand, SimOptions};
pub use snapshot::MissionSpec;
pub use state::ConsoleState;
pub use window::{run_window, ConsoleError, WindowOptions};
