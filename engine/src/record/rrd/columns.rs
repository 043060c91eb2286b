//! The recording's many small rows, held and sent as columns: robot poses (one a second
//! per robot), the text logs (messages, agent decisions), and the belief samples (the grid
//! picture, rays, leads, blacklist, hold, the path so far; what stays the same, the grid's
//! placement and the markers' colours, is logged once, static). A row logged on its own costs
//! the SDK a row of its batcher and a slice of a chunk, most of a lite recording's cost;
//! `send_columns` hands the same data over as one chunk per entity. The recorder sends what
//! it holds at each of its flushes (every few seconds of wall time) and at the end, so a
//! killed run loses no more than it did row by row.

use std::collections::BTreeMap;
use std::sync::{Mutex, MutexGuard, PoisonError};

use rerun::RecordingStream;

use super::{rerun_error, TIMELINE};
use crate::error::Result;

/// The held columns, whoever panicked while holding them (they are plain rows).
pub(super) fn lock(held: &Mutex<Columns>) -> MutexGuard<'_, Columns> {
    held.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Pose rows of one robot, waiting.
#[derive(Default)]
struct Poses {
    t_s: Vec<f64>,
    translation_m: Vec<[f32; 3]>,
    heading_rad: Vec<f32>,
}

/// Text-log rows of one entity path, waiting.
#[derive(Default)]
struct Texts {
    t_s: Vec<f64>,
    text: Vec<String>,
    level: Vec<String>,
}

/// A point list or a set of line strips per row (leads, rays, the path so far).
#[derive(Default)]
struct Lists {
    t_s: Vec<f64>,
    /// The rows' items, one after another.
    items: Vec<Vec<[f32; 3]>>,
    /// Items per row.
    lengths: Vec<usize>,
}

impl Lists {
    /// Holds a row; about how many bytes it takes.
    fn push(&mut self, t_s: f32, items: impl IntoIterator<Item = Vec<[f32; 3]>>) -> usize {
        let before = self.items.len();
        self.items.extend(items);
        self.t_s.push(f64::from(t_s));
        self.lengths.push(self.items.len() - before);
        let points: usize = self.items[before..].iter().map(Vec::len).sum();
        16 + 12 * points
    }
}

/// The rows held until the next send.
#[derive(Default)]
pub(super) struct Columns {
    poses: BTreeMap<String, Poses>,
    texts: BTreeMap<&'static str, Texts>,
    /// About how many bytes the held rows take.
    held_bytes: usize,
    /// Grid pictures per entity path.
    pictures: BTreeMap<String, (Vec<f64>, Vec<Vec<u8>>)>,
    /// Point lists per entity path (one point per item).
    points: BTreeMap<String, Lists>,
    /// Line strips per entity path.
    strips: BTreeMap<String, Lists>,
}

impl Columns {
    /// Holds a robot's pose at `path` (its position, and its heading about z).
    pub fn pose(&mut self, path: &str, t_s: f32, translation_m: [f32; 3], heading_rad: f32) {
        self.held_bytes += 24;
        let p = self.poses.entry(path.to_string()).or_default();
        p.t_s.push(f64::from(t_s));
        p.translation_m.push(translation_m);
        p.heading_rad.push(heading_rad);
    }

    /// Holds a text-log row at `path`.
    pub fn text(&mut self, path: &'static str, t_s: f32, level: String, text: String) {
        self.held_bytes += 8 + level.len() + text.len();
        let p = self.texts.entry(path).or_default();
        p.t_s.push(f64::from(t_s));
        p.level.push(level);
        p.text.push(text);
    }

    /// Holds a grid picture (the data of a `GridMap` whose format and placement were
    /// logged static) at `path`.
    pub fn picture(&mut self, path: &str, t_s: f32, cells: Vec<u8>) {
        self.held_bytes += 8 + cells.len();
        let p = self.pictures.entry(path.to_string()).or_default();
        p.0.push(f64::from(t_s));
        p.1.push(cells);
    }

    /// Holds the points at `path` (their radii and colours logged static).
    pub fn points(&mut self, path: &str, t_s: f32, points: impl IntoIterator<Item = [f32; 3]>) {
        let lists = self.points.entry(path.to_string()).or_default();
        self.held_bytes += lists.push(t_s, points.into_iter().map(|p| vec![p]));
    }

    /// Holds the line strips at `path` (their colour logged static).
    pub fn strips(
        &mut self,
        path: &str,
        t_s: f32,
        strips: impl IntoIterator<Item = Vec<[f32; 3]>>,
    ) {
        self.held_bytes += self
            .strips
            .entry(path.to_string())
            .or_default()
            .push(t_s, strips);
    }

    /// About how many bytes the held rows take (the recorder sends them past a bound, as
    /// the SDK's batcher flushes past its own).
    pub fn held_bytes(&self) -> usize {
        self.held_bytes
    }

    /// Sends every held row to `rec`, one chunk per entity path, and forgets them.
    pub fn send(&mut self, rec: &RecordingStream) -> Result<()> {
        self.held_bytes = 0;
        for (path, (t_s, cells)) in std::mem::take(&mut self.pictures) {
            let columns = rerun::GridMap::update_fields()
                .with_many_data(cells)
                .columns_of_unit_batches()
                .map_err(rerun_error)?;
            let times = rerun::TimeColumn::new_duration_secs(TIMELINE, t_s);
            rec.send_columns(path, [times], columns)
                .map_err(rerun_error)?;
        }
        for (path, lists) in std::mem::take(&mut self.points) {
            let columns = rerun::Points3D::update_fields()
                .with_positions(lists.items.into_iter().flatten())
                .columns(lists.lengths)
                .map_err(rerun_error)?;
            let times = rerun::TimeColumn::new_duration_secs(TIMELINE, lists.t_s);
            rec.send_columns(path, [times], columns)
                .map_err(rerun_error)?;
        }
        for (path, lists) in std::mem::take(&mut self.strips) {
            let columns = rerun::LineStrips3D::update_fields()
                .with_strips(lists.items)
                .columns(lists.lengths)
                .map_err(rerun_error)?;
            let times = rerun::TimeColumn::new_duration_secs(TIMELINE, lists.t_s);
            rec.send_columns(path, [times], columns)
                .map_err(rerun_error)?;
        }
        for (path, p) in std::mem::take(&mut self.poses) {
            let rotations = p.heading_rad.iter().map(|a| {
                rerun::RotationAxisAngle::new([0.0, 0.0, 1.0], rerun::Angle::from_radians(*a))
            });
            let columns = rerun::Transform3D::update_fields()
                .with_many_translation(p.translation_m)
                .with_many_rotation_axis_angle(rotations)
                .columns_of_unit_batches()
                .map_err(rerun_error)?;
            let times = rerun::TimeColumn::new_duration_secs(TIMELINE, p.t_s);
            rec.send_columns(path, [times], columns)
                .map_err(rerun_error)?;
        }
        for (path, p) in std::mem::take(&mut self.texts) {
            let columns = rerun::TextLog::update_fields()
                .with_many_text(p.text)
                .with_many_level(p.level)
                .columns_of_unit_batches()
                .map_err(rerun_error)?;
            let times = rerun::TimeColumn::new_duration_secs(TIMELINE, p.t_s);
            rec.send_columns(path, [times], columns)
                .map_err(rerun_error)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rerun::log::{Chunk, LogMsg};

    /// Timed rows per entity path, and the items (list lengths) of each row's first
    /// component column, as the stream handed them to its sink.
    fn sent(storage: &rerun::sink::MemorySinkStorage) -> BTreeMap<String, Vec<usize>> {
        let mut rows: BTreeMap<String, Vec<usize>> = BTreeMap::new();
        for msg in storage.take() {
            let LogMsg::ArrowMsg(_, arrow) = msg else {
                continue;
            };
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            let path = chunk.entity_path().to_string();
            let lengths = chunk
                .components()
                .values()
                .next()
                .map(|c| {
                    let offsets = c.list_array.offsets();
                    offsets.windows(2).map(|w| (w[1] - w[0]) as usize).collect()
                })
                .unwrap_or_default();
            rows.entry(path).or_default().extend::<Vec<usize>>(lengths);
        }
        rows
    }

    /// Held rows arrive as one chunk per entity, every row at its length (empty rows too:
    /// they clear the points as an empty log did), and nothing is held after a send.
    #[test]
    fn held_rows_arrive_as_columns_with_their_lengths() {
        let (rec, storage) = rerun::RecordingStreamBuilder::new("columns-test")
            .memory()
            .unwrap();
        let mut c = Columns::default();
        c.points("leads", 0.0, []);
        c.points(
            "leads",
            10.0,
            [[1.0, 2.0, 0.5], [3.0, 4.0, 0.5], [5.0, 6.0, 0.5]],
        );
        c.strips(
            "rays",
            0.0,
            [vec![[0.0; 3], [1.0; 3]], vec![[0.0; 3], [2.0; 3]]],
        );
        c.strips("rays", 10.0, []);
        c.pose("world/uav", 1.0, [1.0, 2.0, 3.0], 0.5);
        c.pose("world/uav", 2.0, [1.5, 2.0, 3.0], 0.6);
        c.text(
            "log/messages",
            1.0,
            "LEAD".into(),
            "UAV: [LEAD] (1, 2)".into(),
        );
        c.picture("grid", 0.0, vec![7; 16]);
        assert!(c.held_bytes() > 0);
        c.send(&rec).unwrap();
        assert_eq!(c.held_bytes(), 0);
        let rows = sent(&storage);
        assert_eq!(rows["/leads"], vec![0, 3]);
        assert_eq!(rows["/rays"], vec![2, 0]);
        assert_eq!(rows["/world/uav"].len(), 2);
        assert_eq!(rows["/log/messages"].len(), 1);
        assert_eq!(rows["/grid"].len(), 1);
        c.send(&rec).unwrap();
        assert!(
            sent(&storage).is_empty(),
            "a second send has nothing to send"
        );
    }
}
