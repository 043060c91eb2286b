//! Recordings in Rerun's format: `heroic run --record mission.rrd` (or `--connect` to a
//! running viewer), on a `sim_time` timeline, with a blueprint laid out like the console.
//!
//! Entity paths (docs/RECORDING.md has the table):
//! - `world` (static): z-up view coordinates; `world/scene`: the scene as one mesh;
//!   `world/search_disk`: the disk's rim.
//! - `world/{uav,ugv}`: the body's pose; `world/{uav,ugv}/body`: its box.
//! - `world/trajectories/{uav,ugv}`: the path so far.
//! - `world/cameras/{uav,ugv}`: the camera pose and pinhole model; its `colour` (PNG),
//!   `depth` (16-bit millimetres, `meter` 1000: a depth image in metres) and `detections`
//!   (the detector's boxes with label and confidence). Full mode only.
//! - `world/beliefs/{uav,ugv}/posterior`: the belief grid (a grid map on the ground);
//!   `rays`, `leads`, `blacklist`, `hold` beside it.
//! - `log/messages` (level = the message's tag, text = "SENDER: text"), `log/agents` (role
//!   changes, gates, holds, vetoes), `log/rejections` (WARN), `log/outcome`.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use glam::Vec2;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, Horizontal, Spatial2DView, Spatial3DView, TextLogView, Vertical,
};
use rerun::{RecordingStream, RecordingStreamBuilder};

mod camera;
mod columns;

use super::sample::{self, BeliefSample, RobotSample, ROBOTS};
use super::{Every, Rates, Recorder};
use crate::error::{EngineError, Result};
use crate::mission::{Event, Mission};

/// The timeline every temporal entity is logged on (sim time, seconds).
pub const TIMELINE: &str = "sim_time";

/// The recording flushes at least this often, wall seconds.
pub const FLUSH_EVERY_S: f64 = 2.0;

/// The rows the recorder holds as columns are sent once they take this many bytes, between
/// flushes (the batcher's own bound, [`batching`]).
const HELD_BYTES_MAX: usize = 8 * 1024 * 1024;

/// Writes a mission to an `.rrd` file or a running viewer.
pub struct RrdRecorder {
    rec: RecordingStream,
    path: PathBuf,
    poses: Every,
    cameras: Every,
    beliefs: Every,
    camera_decimation: u32,
    tracks: [Vec<[f32; 3]>; 2],
    /// Poses, text logs and belief samples, held and sent as columns at each flush (here,
    /// and on the wall-time period by the encoder thread).
    columns: Arc<Mutex<columns::Columns>>,
    /// Whether each robot's belief statics are logged (with its first sample).
    belief_statics_logged: [bool; 2],
    events_logged: usize,
    last_flush: Instant,
    started: bool,
    /// Encodes and logs camera frames on a thread of its own.
    cameras_out: camera::CameraEncoder,
}

fn rerun_error(e: impl std::fmt::Display) -> EngineError {
    EngineError::Recording(e.to_string())
}

impl RrdRecorder {
    /// Records to the file `path`.
    pub fn save(path: &Path, rates: Rates) -> Result<Self> {
        let rec = RecordingStreamBuilder::new("heroic")
            .batcher_config(batching())
            .save(path)
            .map_err(rerun_error)?;
        Ok(Self::on(rec, path.to_path_buf(), rates))
    }

    /// Streams to a viewer listening at `url` (gRPC, e.g.
    /// `rerun+http://127.0.0.1:9876/proxy`).
    pub fn connect(url: &str, rates: Rates) -> Result<Self> {
        let rec = RecordingStreamBuilder::new("heroic")
            .connect_grpc_opts(url)
            .map_err(rerun_error)?;
        Ok(Self::on(rec, PathBuf::from(url), rates))
    }

    fn on(rec: RecordingStream, path: PathBuf, rates: Rates) -> Self {
        let held = Arc::new(Mutex::new(columns::Columns::default()));
        Self {
            cameras_out: camera::CameraEncoder::spawn(rec.clone(), Arc::clone(&held)),
            rec,
            path,
            poses: Every::new(rates.pose_period_s),
            cameras: Every::new(rates.camera_period_s),
            beliefs: Every::new(rates.belief_period_s),
            camera_decimation: rates.camera_decimation,
            tracks: [Vec::new(), Vec::new()],
            columns: held,
            belief_statics_logged: [false; 2],
            events_logged: 0,
            last_flush: Instant::now(),
            started: false,
        }
    }

    /// The static part, once: view coordinates, the scene mesh, the disk, the layout.
    fn start(&mut self, mission: &Mission) -> Result<()> {
        let rec = &self.rec;
        blueprint()
            .send(rec, BlueprintActivation::default())
            .map_err(rerun_error)?;
        rec.log_static("world", &rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(rerun_error)?;
        let mesh = sample::scene_mesh(mission.scene());
        rec.log_static(
            "world/scene",
            &rerun::Mesh3D::new(mesh.positions_m)
                .with_vertex_normals(mesh.normals)
                .with_vertex_colors(
                    mesh.colours_srgb
                        .iter()
                        .map(|[r, g, b]| rerun::Color::from_rgb(*r, *g, *b)),
                )
                .with_triangle_indices(mesh.triangles),
        )
        .map_err(rerun_error)?;
        let disk = &mission.scene().search_disk;
        let rim: Vec<[f32; 3]> = (0..=96)
            .map(|k| {
                let a = k as f32 / 96.0 * std::f32::consts::TAU;
                let p = disk.centre_m + disk.radius_m * Vec2::new(a.cos(), a.sin());
                [p.x, p.y, 0.3]
            })
            .collect();
        rec.log_static(
            "world/search_disk",
            &rerun::LineStrips3D::new([rim]).with_colors([rerun::Color::from_rgb(240, 200, 60)]),
        )
        .map_err(rerun_error)?;
        for name in ROBOTS {
            rec.log_static(
                format!("world/trajectories/{name}"),
                &rerun::LineStrips3D::update_fields().with_colors([robot_colour(name)]),
            )
            .map_err(rerun_error)?;
        }
        for (name, half) in ROBOTS.iter().zip([[0.4, 0.4, 0.1], [0.45, 0.25, 0.3]]) {
            rec.log_static(
                format!("world/{name}/body"),
                &rerun::Boxes3D::from_half_sizes([half])
                    .with_colors([robot_colour(name)])
                    .with_labels([name.to_uppercase()]),
            )
            .map_err(rerun_error)?;
        }
        self.started = true;
        Ok(())
    }

    fn log_robot(&mut self, k: usize, t_s: f32, robot: &RobotSample) {
        let p = robot.position_m;
        columns::lock(&self.columns).pose(
            &format!("world/{}", robot.name),
            t_s,
            p.to_array(),
            robot.heading_rad,
        );
        self.tracks[k].push(p.to_array());
    }

    /// Both robots' paths so far, as one line strip each (colours static, from `start`).
    fn log_tracks(&mut self, t_s: f32) {
        let mut held = columns::lock(&self.columns);
        for (name, track) in ROBOTS.iter().zip(&self.tracks) {
            held.strips(&format!("world/trajectories/{name}"), t_s, [track.clone()]);
        }
    }

    /// Robot `k`'s belief at `t_s`: the grid picture and the markers, held as columns; the
    /// grid's placement and the markers' looks are logged static with the first sample.
    fn log_belief(&mut self, k: usize, t_s: f32, b: &BeliefSample) -> Result<()> {
        let name = ROBOTS[k];
        let path = format!("world/beliefs/{name}");
        if !self.belief_statics_logged[k] {
            self.belief_statics_logged[k] = true;
            self.log_belief_statics(name, b)?;
        }
        let picture = grid_picture(b);
        let mut c = columns::lock(&self.columns);
        c.picture(&format!("{path}/posterior"), t_s, picture);
        let lift = |p: Vec2| [p.x, p.y, 0.5];
        c.strips(
            &format!("{path}/rays"),
            t_s,
            b.rays
                .iter()
                .map(|(o, d, _)| vec![lift(*o), lift(*o + *d * 60.0)]),
        );
        c.points(
            &format!("{path}/leads"),
            t_s,
            b.leads_m.iter().map(|p| lift(*p)),
        );
        c.points(
            &format!("{path}/blacklist"),
            t_s,
            b.blacklist_m.iter().map(|p| lift(*p)),
        );
        c.points(
            &format!("{path}/hold"),
            t_s,
            b.hold_m.iter().map(|p| lift(*p)),
        );
        Ok(())
    }

    /// What a robot's belief entities keep all mission: the grid's format, cell size and
    /// placement, its colour map; the markers' radii and colours.
    fn log_belief_statics(&self, name: &str, b: &BeliefSample) -> Result<()> {
        let path = format!("world/beliefs/{name}");
        let side = b.side as u32;
        let z_m = if name == "uav" { 0.15 } else { 0.1 };
        let rec = &self.rec;
        rec.log_static(
            format!("{path}/posterior"),
            &rerun::GridMap::update_fields()
                .with_format(rerun::components::ImageFormat::from_color_model(
                    [side, side],
                    rerun::ColorModel::L,
                    rerun::ChannelDatatype::U8,
                ))
                .with_cell_size(b.cell_m)
                .with_translation([b.origin_m.x, b.origin_m.y, z_m])
                .with_colormap(rerun::components::Colormap::Viridis)
                .with_opacity(0.6),
        )
        .map_err(rerun_error)?;
        rec.log_static(
            format!("{path}/rays"),
            &rerun::LineStrips3D::update_fields().with_colors([robot_colour(name)]),
        )
        .map_err(rerun_error)?;
        for (leaf, radius_m, rgb) in [
            ("leads", 0.8, rerun::Color::from_rgb(255, 140, 0)),
            ("blacklist", 0.8, rerun::Color::from_rgb(90, 90, 90)),
            ("hold", 1.5, rerun::Color::from_rgb(220, 30, 30)),
        ] {
            rec.log_static(
                format!("{path}/{leaf}"),
                &rerun::Points3D::update_fields()
                    .with_radii([radius_m])
                    .with_colors([rgb]),
            )
            .map_err(rerun_error)?;
        }
        Ok(())
    }

    fn log_event(&mut self, e: &Event) {
        let (path, level, text) = match e {
            Event::Message { from, tag, .. } => (
                "log/messages",
                tag.map_or("TEXT".to_string(), |t| {
                    t.text().trim_matches(['[', ']']).to_string()
                }),
                format!("{}: {e}", from.name().to_uppercase()),
            ),
            Event::Verified { robot, .. } | Event::Agent { robot, .. } => (
                "log/agents",
                "INFO".to_string(),
                format!("{}: {e}", robot.name().to_uppercase()),
            ),
            Event::Rejected { to, .. } => (
                "log/rejections",
                "WARN".to_string(),
                format!("{}: {e}", to.name().to_uppercase()),
            ),
            Event::OperatorWarning { .. } => ("log/messages", "WARN".to_string(), e.to_string()),
            Event::Detections { .. } => return,
            Event::VictimFound { .. } => ("log/outcome", "INFO".to_string(), e.to_string()),
            Event::Outcome { success, .. } => (
                "log/outcome",
                if *success { "INFO" } else { "ERROR" }.to_string(),
                e.to_string(),
            ),
        };
        columns::lock(&self.columns).text(path, e.t_s(), level, text);
    }
}

/// The belief's posterior as a grid map's cells: a log scale over three decades below the
/// maximum, as the console's heatmap (0 below that and outside the disk), row 0 south (a
/// grid map's row 0 is at its origin; the sample is north up).
fn grid_picture(b: &BeliefSample) -> Vec<u8> {
    let max = b.posterior.iter().copied().fold(0.0_f32, f32::max);
    let mut cells = Vec::with_capacity(b.posterior.len());
    for row in b.posterior.chunks_exact(b.side.max(1)).rev() {
        cells.extend(row.iter().map(|p| {
            if max > 0.0 && *p > 0.0 {
                let x = (1.0 + log10_approx(p / max) / 3.0).clamp(0.0, 1.0);
                // x * 254 rounded (x >= 0: adding a half and truncating is rounding).
                (x * 254.0 + 0.5) as u8
            } else {
                0
            }
        }));
    }
    cells
}

/// log10 from the float's exponent and a quadratic in its mantissa: within 0.002 of the
/// true value, a sixth of the grid picture's 0.012-decade step (and 4x cheaper than `log10`
/// over a 128x128 grid every belief sample).
fn log10_approx(x: f32) -> f32 {
    let bits = x.to_bits();
    let exponent = ((bits >> 23) & 0xff) as f32 - 127.0;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    // The quadratic is 1 + log2(m) on [1, 2), to within 0.005.
    let log2 = exponent - 1.0 + (-0.344_848_43 * m + 2.024_665_8) * m - 0.674_877_6;
    log2 * std::f32::consts::LOG10_2
}

fn robot_colour(name: &str) -> rerun::Color {
    if name == "uav" {
        rerun::Color::from_rgb(70, 160, 255)
    } else {
        rerun::Color::from_rgb(255, 120, 60)
    }
}

/// Fewer, larger chunks than the SDK's default (a 200 ms tick): a headless mission runs
/// hundreds of times faster than real time, and each chunk costs its encoding; the
/// recorder's own flush every [`FLUSH_EVERY_S`] bounds what a killed run loses.
fn batching() -> rerun::log::ChunkBatcherConfig {
    rerun::log::ChunkBatcherConfig {
        flush_tick: Duration::from_secs_f64(FLUSH_EVERY_S),
        flush_num_bytes: 8 * 1024 * 1024,
        ..rerun::log::ChunkBatcherConfig::DEFAULT
    }
}

/// The viewer layout, close to the console's: the 3D scene with both camera feeds beside it,
/// the message log below.
fn blueprint() -> Blueprint {
    let cameras = Vertical::new([
        Spatial2DView::new("UAV camera")
            .with_origin("world/cameras/uav")
            .into(),
        Spatial2DView::new("UGV camera")
            .with_origin("world/cameras/ugv")
            .into(),
    ]);
    Blueprint::new(Vertical::new([
        Horizontal::new([
            Spatial3DView::new("Scene").with_origin("world").into(),
            cameras.into(),
        ])
        .into(),
        TextLogView::new("Messages").with_origin("log").into(),
    ]))
}

/// A recorder dropped without [`Recorder::finish`] (a console closed mid-recording) still
/// hands its held rows to the stream, whose own drop flushes them to the file.
impl Drop for RrdRecorder {
    fn drop(&mut self) {
        let _ = columns::lock(&self.columns).send(&self.rec);
    }
}

impl Recorder for RrdRecorder {
    fn record(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        if !self.started {
            self.start(mission)?;
        }
        let t = mission.t_s();
        let poses_due = self.poses.due(t);
        let robots = poses_due.then(|| sample::robots(mission));
        for (k, r) in robots.iter().flatten().enumerate() {
            self.log_robot(k, t, r);
        }
        let reflex_step = sample::reflex_ticked(mission);
        let frames = mission.last_frames();
        if reflex_step && frames.len() >= 2 && self.cameras.due(t) {
            for (k, name) in ROBOTS.iter().enumerate() {
                self.cameras_out.send(camera::CameraJob {
                    t_s: t,
                    path: format!("world/cameras/{name}"),
                    frame: Arc::clone(&frames[k]),
                    boxes: mission.last_detections()[k].to_vec(),
                    decimation: self.camera_decimation,
                })?;
            }
        }
        if self.beliefs.due(t) {
            for (k, agent) in mission.agents().iter().enumerate() {
                self.log_belief(k, t, &sample::belief(agent))?;
            }
            self.log_tracks(t);
        }
        for e in &events[self.events_logged.min(events.len())..] {
            self.log_event(e);
        }
        self.events_logged = events.len();
        {
            let mut held = columns::lock(&self.columns);
            if held.held_bytes() >= HELD_BYTES_MAX {
                held.send(&self.rec)?;
            }
        }
        if self.last_flush.elapsed().as_secs_f64() >= FLUSH_EVERY_S {
            self.last_flush = Instant::now();
            columns::lock(&self.columns).send(&self.rec)?;
            self.rec
                .flush_with_timeout(Duration::from_secs(10))
                .map_err(rerun_error)?;
        }
        Ok(())
    }

    fn finish(&mut self, mission: &Mission, events: &[Event]) -> Result<()> {
        self.record(mission, events)?;
        self.log_tracks(mission.t_s());
        columns::lock(&self.columns).send(&self.rec)?;
        self.cameras_out.finish()?;
        self.rec.flush_blocking().map_err(rerun_error)
    }

    fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::log10_approx;

    #[test]
    fn the_log_approximation_is_within_two_thousandths_of_a_decade() {
        for k in 0..10_000 {
            let x = 10f32.powf(-4.0 * k as f32 / 10_000.0);
            let err = (log10_approx(x) - x.log10()).abs();
            assert!(err < 0.002, "x = {x}: {err}");
        }
    }
}
