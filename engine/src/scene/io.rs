//! Scene files: a scene as JSON or TOML text and back, and reading and writing files by
//! extension. Every scene read is validated ([`Scene::validate`]).

use std::path::Path;

use super::Scene;
use crate::error::{read_text, InputError, Result};

impl Scene {
    /// The scene as pretty JSON (byte-identical for the same tier and seed).
    pub fn to_json(&self) -> Result<String> {
        Ok(
            serde_json::to_string_pretty(self).map_err(|e| InputError::Parse {
                path: "scene".into(),
                message: e.to_string(),
            })?,
        )
    }

    /// The scene as TOML.
    pub fn to_toml(&self) -> Result<String> {
        Ok(toml::to_string(self).map_err(|e| InputError::Parse {
            path: "scene".into(),
            message: e.to_string(),
        })?)
    }

    /// Parses a scene from JSON text; `path` names the source in errors.
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        let scene: Self = serde_json::from_str(text).map_err(|e| InputError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        scene.validate(&path.display().to_string())?;
        Ok(scene)
    }

    /// Parses a scene from TOML text.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self> {
        let scene: Self = toml::from_str(text).map_err(|e| InputError::Parse {
            path: path.to_path_buf(),
            message: e.to_string().lines().next().unwrap_or_default().to_string()
                + &e.span()
                    .map(|s| format!(" (at byte {})", s.start))
                    .unwrap_or_default(),
        })?;
        scene.validate(&path.display().to_string())?;
        Ok(scene)
    }

    /// Reads a scene file (`.json` or `.toml`, by extension).
    pub fn load(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        match path.extension().and_then(|e| e.to_str()) {
            Some("toml") => Self::from_toml(&text, path),
            _ => Self::from_json(&text, path),
        }
    }

    /// Writes the scene (`.json` or `.toml`, by extension).
    pub fn save(&self, path: &Path) -> Result<()> {
        let text = match path.extension().and_then(|e| e.to_str()) {
            Some("toml") => self.to_toml()?,
            _ => self.to_json()?,
        };
        Ok(std::fs::write(path, text).map_err(|source| InputError::Io {
            path: path.to_path_buf(),
            source,
        })?)
    }
}
