//! MCAP recordings with Foxglove's well-known schemas, JSON-encoded (message encoding
//! "json", schema encoding "jsonschema"), for Foxglove and the other MCAP tools. Every log
//! and publish time, and every message's `timestamp`, is sim time since the mission start
//! in nanoseconds (rounded to the millisecond). The topics are [`topics`]'; what each holds
//! and how often is in docs/RECORDING.md ("MCAP"). Chunks are zstd-compressed and closed at
//! least every [`FLUSH_EVERY_S`] of wall time, so a killed run leaves a file the mcap
//! crate's reader reads up to its last closed chunk (with `Options::IgnoreEndMagic`: the
//! summary and footer are missing).

pub mod foxglove;
pub mod messages;
pub mod scene;
pub mod schema;

#[cfg(test)]
mod tests;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::Vec3;
use heroic_robot::camera::Intrinsics;
use serde::Serialize;

use crate::error::{InputError, Result};
use crate::mission::{Event, Mission, Mode};
use crate::record::camera::{camera_sample, decimated, scale_boxes};
use crate::record::sample::{self, reflex_ticked, ROBOTS};
use crate::record::{Every, Rates, Recorder};
use foxglove::sim_time_ns;

/// Chunks are closed and the file flushed at least this often, wall seconds.
pub const FLUSH_EVERY_S: f64 = 2.0;

/// Every topic a recording of a mission in `mode` has, with its schema name, in the order
/// the channels are written. Per robot (`uav`, `ugv`): the camera's calibration, colour and
/// depth (full mode), detector boxes, and the belief's posterior and markers.
pub fn topics(mode: Mode) -> Vec<(String, &'static str)> {
    let mut out: Vec<(String, &'static str)> = vec![
        ("/scene".into(), "foxglove.SceneUpdate"),
        ("/tf".into(), "foxglove.FrameTransform"),
        ("/robots".into(), "foxglove.SceneUpdate"),
        ("/trajectories".into(), "foxglove.SceneUpdate"),
        ("/log".into(), "foxglove.Log"),
    ];
    for robot in ROBOTS {
        out.push((
            format!("/{robot}/camera/calibration"),
            "foxglove.CameraCalibration",
        ));
        if mode == Mode::Full {
            out.push((format!("/{robot}/camera/color"), "foxglove.CompressedImage"));
            out.push((format!("/{robot}/camera/depth"), "foxglove.RawImage"));
        }
        out.push((
            format!("/{robot}/camera/detections"),
            "foxglove.ImageAnnotations",
        ));
        out.push((format!("/{robot}/belief/posterior"), "foxglove.Grid"));
        out.push((format!("/{robot}/belief/markers"), "foxglove.SceneUpdate"));
    }
    out
}

type McapWriter = ::mcap::Writer<BufWriter<File>>;

/// Writes a mission as MCAP as it runs (a [`Recorder`]).
pub struct McapRecorder {
    path: PathBuf,
    /// `None` once finished.
    writer: Option<McapWriter>,
    /// Channel id and next sequence number per topic.
    channels: BTreeMap<String, (u16, u32)>,
    pose: Every,
    camera: Every,
    belief: Every,
    camera_decimation: u32,
    events_written: usize,
    last_step: Option<u64>,
    last_flush: Instant,
    /// Each robot's body positions at the pose samples, UAV first.
    paths_m: [Vec<Vec3>; 2],
    /// The height the belief is drawn at (just above the highest terrain under the grid).
    belief_z_m: Option<f32>,
    goal: String,
}

impl McapRecorder {
    /// Creates `path`: the schemas and channels, the mission's settings as metadata
    /// `heroic`, the static scene, then the first pose and belief samples of `mission`,
    /// sampled from then on at `rates`.
    pub fn create(path: &Path, mission: &Mission, rates: Rates) -> Result<Self> {
        let file = File::create(path).map_err(|source| InputError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let options = ::mcap::WriteOptions::new()
            .compression(Some(::mcap::Compression::Zstd))
            // zstd's fastest level: on the mission's thread, level 3 cost a lite mission
            // about 15 points more for a file 7% smaller (docs/RECORDING.md).
            .compression_level(1)
            .compression_threads(0)
            .library(format!("heroic {}", env!("CARGO_PKG_VERSION")));
        let writer = options
            .create(BufWriter::new(file))
            .map_err(mcap_error(path))?;
        let mut recorder = Self {
            path: path.to_path_buf(),
            writer: Some(writer),
            channels: BTreeMap::new(),
            pose: Every::new(rates.pose_period_s),
            camera: Every::new(rates.camera_period_s),
            belief: Every::new(rates.belief_period_s),
            camera_decimation: rates.camera_decimation.max(1),
            events_written: 0,
            last_step: None,
            last_flush: Instant::now(),
            paths_m: [Vec::new(), Vec::new()],
            belief_z_m: None,
            goal: mission.goal().to_string(),
        };
        recorder.channels_and_metadata(mission)?;
        let t_s = mission.t_s();
        recorder.write(
            "/scene",
            t_s,
            &messages::scene(&sample::scene_mesh(mission.scene())),
        )?;
        // No frames or boxes before the first reflex tick: the camera's first sample is
        // the first tick on or after one period.
        recorder.camera.due(t_s);
        recorder.sample(mission, &[])?;
        recorder.flush()?;
        Ok(recorder)
    }

    fn channels_and_metadata(&mut self, mission: &Mission) -> Result<()> {
        let path = self.path.clone();
        let writer = self.writer_mut()?;
        let mut schema_ids = BTreeMap::new();
        for (name, schema) in schema::all() {
            let data = serde_json::to_vec(&schema).map_err(json_error(&path))?;
            let id = writer
                .add_schema(name, "jsonschema", &data)
                .map_err(mcap_error(&path))?;
            schema_ids.insert(name, id);
        }
        let mut channels = BTreeMap::new();
        for (topic, schema_name) in topics(mission.mode()) {
            let schema_id = schema_ids.get(schema_name).copied().unwrap_or(0);
            let id = writer
                .add_channel(schema_id, &topic, "json", &BTreeMap::new())
                .map_err(mcap_error(&path))?;
            channels.insert(topic, (id, 0));
        }
        let scene = mission.scene();
        let config = mission.config();
        let metadata: BTreeMap<String, String> = [
            ("tier", scene.tier.to_string()),
            ("seed", scene.seed.to_string()),
            ("brief", scene.mission.clone()),
            ("method", config.method.to_string()),
            ("mode", format!("{:?}", mission.mode()).to_lowercase()),
            ("budget_s", config.budget_s.to_string()),
            ("heroic", env!("CARGO_PKG_VERSION").to_string()),
            ("time", "sim time since the mission start, ns".to_string()),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        writer
            .write_metadata(&::mcap::records::Metadata {
                name: "heroic".into(),
                metadata,
            })
            .map_err(mcap_error(&path))?;
        self.channels = channels;
        Ok(())
    }

    fn writer_mut(&mut self) -> Result<&mut McapWriter> {
        let path = &self.path;
        self.writer.as_mut().ok_or_else(|| {
            InputError::Io {
                path: path.clone(),
                source: std::io::Error::other("the recording is finished"),
            }
            .into()
        })
    }

    /// Writes `message` on `topic` at sim time `t_s` (nothing for a topic this mode does
    /// not have: [`topics`] lists them).
    fn write<T: Serialize>(&mut self, topic: &str, t_s: f32, message: &T) -> Result<()> {
        let path = self.path.clone();
        let data = serde_json::to_vec(message).map_err(json_error(&path))?;
        let Some((channel_id, sequence)) = self.channels.get_mut(topic).map(|c| {
            c.1 += 1;
            *c
        }) else {
            return Ok(());
        };
        let header = ::mcap::records::MessageHeader {
            channel_id,
            sequence,
            log_time: sim_time_ns(t_s),
            publish_time: sim_time_ns(t_s),
        };
        self.writer_mut()?
            .write_to_known_channel(&header, &data)
            .map_err(mcap_error(&path))
    }

    /// Closes the chunk being written and flushes the file: everything so far is
    /// readable, even if the process dies next.
    pub fn flush(&mut self) -> Result<()> {
        let path = self.path.clone();
        self.last_flush = Instant::now();
        self.writer_mut()?.flush().map_err(mcap_error(&path))
    }

    /// Writes the events not yet written to `/log`.
    fn sample_events(&mut self, events: &[Event]) -> Result<()> {
        for event in &events[self.events_written.min(events.len())..] {
            self.write("/log", event.t_s(), &messages::log(event))?;
        }
        self.events_written = events.len();
        Ok(())
    }

    /// Writes what is due at the mission's time: new events, then poses, camera and
    /// belief samples at their rates.
    fn sample(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        let t_s = mission.t_s();
        self.sample_events(events)?;
        if self.pose.due(t_s) {
            let robots = sample::robots(mission);
            for tf in messages::transforms(t_s, &robots) {
                self.write("/tf", t_s, &tf)?;
            }
            self.write("/robots", t_s, &messages::robot_markers(t_s, &robots))?;
            for (path, robot) in self.paths_m.iter_mut().zip(&robots) {
                path.push(robot.position_m);
            }
        }
        if reflex_ticked(mission) && self.camera.due(t_s) {
            self.camera_sample(mission)?;
        }
        if self.belief.due(t_s) {
            self.belief_sample(mission)?;
        }
        Ok(())
    }

    fn camera_sample(&mut self, mission: &Mission) -> Result<()> {
        let t_s = mission.t_s();
        let frames = mission.last_frames();
        let detections = mission.last_detections();
        for (k, name) in ROBOTS.into_iter().enumerate() {
            let boxes = detections.get(k).copied().unwrap_or_default();
            let sample = frames
                .get(k)
                .map(|f| camera_sample(f, boxes, self.camera_decimation));
            let intrinsics = sample
                .as_ref()
                .map_or(decimated(&Intrinsics::PAPER, self.camera_decimation), |s| {
                    s.intrinsics
                });
            let topic = |what: &str| format!("/{name}/camera/{what}");
            self.write(
                &topic("calibration"),
                t_s,
                &messages::calibration(t_s, name, &intrinsics),
            )?;
            // Lite mode renders no frame, but its detector's boxes are recorded all the same.
            let lite_boxes;
            let boxes = match &sample {
                Some(sample) => {
                    self.write(
                        &topic("color"),
                        t_s,
                        &messages::colour_image(t_s, name, sample)?,
                    )?;
                    self.write(
                        &topic("depth"),
                        t_s,
                        &messages::depth_image(t_s, name, sample),
                    )?;
                    sample.boxes.as_slice()
                }
                None => {
                    lite_boxes = scale_boxes(boxes, self.camera_decimation);
                    lite_boxes.as_slice()
                }
            };
            let annotations = messages::annotations(t_s, boxes, &self.goal);
            self.write(&topic("detections"), t_s, &annotations)?;
        }
        Ok(())
    }

    fn belief_sample(&mut self, mission: &Mission) -> Result<()> {
        let t_s = mission.t_s();
        for (agent, name) in mission.agents().into_iter().zip(ROBOTS) {
            let belief = sample::belief(agent);
            let z_m = *self
                .belief_z_m
                .get_or_insert_with(|| belief_height_m(mission, &belief));
            let topic = |what: &str| format!("/{name}/belief/{what}");
            self.write(
                &topic("posterior"),
                t_s,
                &messages::posterior_grid(t_s, &belief, z_m),
            )?;
            self.write(
                &topic("markers"),
                t_s,
                &messages::belief_markers(t_s, name, &belief, z_m),
            )?;
        }
        let trajectories = messages::trajectories(t_s, &self.paths_m);
        self.write("/trajectories", t_s, &trajectories)
    }
}

/// Just above the highest terrain under the belief grid's cell centres.
fn belief_height_m(mission: &Mission, belief: &sample::BeliefSample) -> f32 {
    let terrain = &mission.scene().terrain;
    let (side, cell) = (belief.side, belief.cell_m);
    let mut top = f32::NEG_INFINITY;
    for j in 0..side {
        for i in 0..side {
            let centre = belief.origin_m + glam::Vec2::new(i as f32 + 0.5, j as f32 + 0.5) * cell;
            top = top.max(terrain.height_at(centre));
        }
    }
    if top.is_finite() {
        top + 0.1
    } else {
        0.0
    }
}

fn mcap_error(path: &Path) -> impl Fn(::mcap::McapError) -> crate::EngineError + '_ {
    move |e| {
        InputError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        }
        .into()
    }
}

fn json_error(path: &Path) -> impl Fn(serde_json::Error) -> crate::EngineError + '_ {
    move |e| {
        InputError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(format!("JSON: {e}")),
        }
        .into()
    }
}

impl Recorder for McapRecorder {
    fn record(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        let step = mission.step_index();
        if self.last_step == Some(step) {
            return Ok(());
        }
        self.last_step = Some(step);
        self.sample(mission, events)?;
        if self.last_flush.elapsed().as_secs_f64() >= FLUSH_EVERY_S {
            self.flush()?;
        }
        Ok(())
    }

    /// The rest, the trajectories once more (to the end), then the summary and footer.
    fn finish(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        if self.writer.is_none() {
            return Ok(());
        }
        self.record(mission, events)?;
        // Events appended after the last step's record (none from `heroic run`).
        self.sample_events(events)?;
        let t_s = mission.t_s();
        self.write(
            "/trajectories",
            t_s,
            &messages::trajectories(t_s, &self.paths_m),
        )?;
        let path = self.path.clone();
        let Some(mut writer) = self.writer.take() else {
            return Ok(());
        };
        writer.finish().map_err(mcap_error(&path))?;
        writer
            .into_inner()
            .flush()
            .map_err(|source| InputError::Io { path, source }.into())
    }

    fn path(&self) -> &Path {
        &self.path
    }
}
