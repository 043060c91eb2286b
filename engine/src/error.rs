//! The engine's error type: every failure names what was wrong (file, field, value).
//! The robot stack's own failures (a brief without a known goal, a bad height table) pass
//! through unchanged as [`EngineError::Robot`], with the robot crate's words.

pub use heroic_robot::error::InputError;
use heroic_robot::error::RobotError;

/// Errors raised by the simulation (scenes, the physics world, the renderer, perception,
/// pictures) or passed up from the robot stack. Each variant's message is one line that
/// names the offending input, so the CLI can print it as is.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The robot stack failed (its message as is).
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// A tier name that is not one of the six tiers.
    #[error("unknown tier '{name}' (expected one of: {expected})")]
    UnknownTier {
        /// The name that was given.
        name: String,
        /// The accepted names, comma separated.
        expected: String,
    },
    /// Bad input: a scene, preset, picture or frame file, its text or a value in it (its
    /// words as is).
    #[error(transparent)]
    Input(#[from] InputError),
    /// The physics world could not be built from a scene.
    #[error("physics world: {0}")]
    World(String),
    /// The GPU could not be reached or failed.
    #[error("GPU: {0}")]
    Gpu(String),
    /// A picture could not be drawn or encoded.
    #[error("image: {0}")]
    Image(String),
    /// A recording sink failed (its file, or the viewer it streams to).
    #[error("recording: {0}")]
    Recording(String),
    /// The planner backend could not be opened or started.
    #[error("planner: {0}")]
    Planner(String),
}

/// The engine's result type.
pub type Result<T, E = EngineError> = std::result::Result<T, E>;

/// Reads a text file, naming it in the error.
pub fn read_text(path: &std::path::Path) -> Result<String> {
    Ok(heroic_robot::error::read_text(path)?)
}

impl EngineError {
    /// Shorthand for [`InputError::InvalidValue`].
    pub fn invalid(
        context: impl Into<String>,
        field: impl Into<String>,
        value: impl std::fmt::Display,
        reason: impl Into<String>,
    ) -> Self {
        InputError::invalid(context, field, value, reason).into()
    }
}

/// The text of a caught panic's payload (`catch_unwind`'s `Err`), for the error a sweep
/// or the console reports in its place.
pub fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic with no message".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A robot error reads as the robot crate wrote it; the engine's own keep their words.
    #[test]
    fn messages_keep_their_words() {
        let robot = RobotError::UnknownGoal {
            brief: "find it".into(),
            known: "person".into(),
        };
        let words = robot.to_string();
        assert_eq!(EngineError::from(robot).to_string(), words);
        let invalid = EngineError::invalid("scene.toml", "seed", -1, "must be positive");
        assert_eq!(
            invalid.to_string(),
            "scene.toml: field 'seed' = -1 is invalid: must be positive"
        );
        assert_eq!(EngineError::Gpu("lost".into()).to_string(), "GPU: lost");
    }
}
