//! Lite perception: the calibrated detector, the depth sensor and the verifier computed
//! from the scene's geometry instead of rendered frames (the same rates, far cheaper).

mod depth;
mod detector;
mod verifier;

pub use depth::LITE_DEPTH_PX;
pub(crate) use depth::{lite_depth, LiteDepth};
pub use detector::{LiteCatalog, LiteDetector};
pub use verifier::{LiteTarget, LiteVerifier};
