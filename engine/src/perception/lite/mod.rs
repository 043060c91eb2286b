//! Lite perception: the calibrated detector, the depth sensor and the verifier computed
//! from the scene's geometry instead of rendered frames (the same rates, far cheaper).

mod catalog;
mod depth;
mod detector;
mod verifier;

pub use catalog::LiteCatalog;
pub use depth::LITE_DEPTH_PX;
pub(crate) use depth::{lite_depth, LiteDepth};
pub use detector::LiteDetector;
pub use verifier::LiteVerifier;
