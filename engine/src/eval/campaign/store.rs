//! `DIR/episodes.jsonl`: one JSON line per finished episode, appended and flushed as each
//! one ends, so an interrupted sweep resumes where it stopped. A last line cut short by
//! the interruption is dropped (and run again); a bad line anywhere else is an error
//! naming its line.

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, PoisonError};

use crate::error::{InputError, Result};

use super::record::{EpisodeKey, EpisodeRecord, EPISODE_FORMAT_VERSION};

/// The file name of the episode log inside an evaluation directory.
pub const EPISODES_FILE: &str = "episodes.jsonl";

/// Reads the records of `path` (none if it does not exist), the last one per episode.
pub fn read_records(path: &Path) -> Result<BTreeMap<EpisodeKey, EpisodeRecord>> {
    let text = match std::fs::read_to_string(path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(BTreeMap::new()),
        Err(source) => {
            return Err(InputError::Io {
                path: path.to_path_buf(),
                source,
            }
            .into())
        }
    };
    let lines: Vec<&str> = text.lines().collect();
    let complete = text.ends_with('\n');
    let mut records = BTreeMap::new();
    for (i, line) in lines.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        match serde_json::from_str::<EpisodeRecord>(line) {
            Ok(r) if r.format_version != EPISODE_FORMAT_VERSION => {
                return Err(InputError::Parse {
                    path: path.to_path_buf(),
                    message: format!(
                        "line {}: episode format {}, this build reads {EPISODE_FORMAT_VERSION}",
                        i + 1,
                        r.format_version
                    ),
                }
                .into())
            }
            Ok(r) => {
                records.insert(r.key(), r);
            }
            // The line an interrupted run was writing.
            Err(_) if i + 1 == lines.len() && !complete => {
                log::warn!("{}: last line cut short, dropped", path.display());
            }
            Err(e) => {
                return Err(InputError::Parse {
                    path: path.to_path_buf(),
                    message: format!("line {}: {e}", i + 1),
                }
                .into())
            }
        }
    }
    Ok(records)
}

/// The episode log being appended to.
pub struct EpisodeStore {
    path: PathBuf,
    file: Mutex<File>,
}

impl EpisodeStore {
    /// Opens (or creates) `dir/episodes.jsonl` for appending; a last line cut short by an
    /// interrupted run is cut off first. Returns the store and the records already in it.
    pub fn open(dir: &Path) -> Result<(Self, BTreeMap<EpisodeKey, EpisodeRecord>)> {
        let io = |path: &Path, source| InputError::Io {
            path: path.to_path_buf(),
            source,
        };
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let path = dir.join(EPISODES_FILE);
        let records = read_records(&path)?;
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .map_err(|e| io(&path, e))?;
        if let Ok(text) = std::fs::read_to_string(&path) {
            if !text.is_empty() && !text.ends_with('\n') {
                // Cut the interrupted line off in place (appends then start a fresh line).
                let keep = text.rfind('\n').map_or(0, |i| i + 1);
                file.set_len(keep as u64).map_err(|e| io(&path, e))?;
            }
        }
        let store = Self {
            path,
            file: Mutex::new(file),
        };
        Ok((store, records))
    }

    /// Appends one record as a line and flushes it.
    pub fn append(&self, record: &EpisodeRecord) -> Result<()> {
        let mut line = serde_json::to_string(record).map_err(|e| InputError::Parse {
            path: self.path.clone(),
            message: e.to_string(),
        })?;
        line.push('\n');
        let mut file = self.file.lock().unwrap_or_else(PoisonError::into_inner);
        file.write_all(line.as_bytes())
            .and_then(|()| file.flush())
            .map_err(|source| InputError::Io {
                path: self.path.clone(),
                source,
            })?;
        Ok(())
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
