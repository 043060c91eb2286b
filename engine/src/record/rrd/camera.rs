//! Camera frames for the Rerun recording, decimated, PNG-encoded and logged on a thread of
//! their own (the encoding is most of a full-mode recording's cost): the recorder hands each
//! frame over and the mission goes on; a bounded queue holds it back if the
//! encoder falls behind. The frame itself is shared with the mission and decimated here. The same thread sends the recorder's held [`Columns`] every
//! [`FLUSH_EVERY_S`] of wall time, so a mission step that blocks (a language-model turn, a
//! vision verifier) does not hold them back from the file.

use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use glam::Vec3;
use rerun::RecordingStream;

use super::columns::{lock, Columns};
use super::{rerun_error, FLUSH_EVERY_S, TIMELINE};
use crate::error::{EngineError, Result};
use crate::record::camera::camera_sample;
use crate::render::Frame;
use heroic_robot::perception::Detection;

/// One camera sample to log.
pub(super) struct CameraJob {
    /// Its sim time, seconds.
    pub t_s: f32,
    /// Its entity path (`world/cameras/uav`).
    pub path: String,
    /// The frame (shared with the mission: no copy), decimated and encoded here.
    pub frame: Arc<Frame>,
    /// The detector's boxes on it.
    pub boxes: Vec<Detection>,
    /// [`Rates::camera_decimation`](crate::record::Rates).
    pub decimation: u32,
}

/// Samples waiting for the encoder before the recorder waits for it.
const QUEUE: usize = 4;

/// The encoder thread and its queue.
pub(super) struct CameraEncoder {
    tx: Option<SyncSender<CameraJob>>,
    thread: Option<JoinHandle<()>>,
    error: Arc<Mutex<Option<String>>>,
}

impl CameraEncoder {
    /// Starts the thread, logging into `rec` (and sending `held` on the wall-time period).
    pub fn spawn(rec: RecordingStream, held: Arc<Mutex<Columns>>) -> Self {
        let (tx, rx) = mpsc::sync_channel(QUEUE);
        let error = Arc::new(Mutex::new(None));
        let thread_error = Arc::clone(&error);
        let thread = std::thread::Builder::new()
            .name("heroic-rrd-camera".into())
            .spawn(move || {
                idle_priority();
                encode_all(&rec, &rx, &held, &thread_error)
            })
            .ok();
        Self {
            tx: Some(tx).filter(|_| thread.is_some()),
            thread,
            error,
        }
    }

    fn failure(&self) -> Option<String> {
        self.error
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Queues a sample; the encoder's first error, if it had one.
    pub fn send(&self, job: CameraJob) -> Result<()> {
        if let Some(e) = self.failure() {
            return Err(EngineError::Recording(e));
        }
        let tx = self
            .tx
            .as_ref()
            .ok_or_else(|| EngineError::Recording("the camera encoder did not start".into()))?;
        tx.send(job)
            .map_err(|_| EngineError::Recording("the camera encoder stopped".into()))
    }

    /// Waits for every queued sample to be logged.
    pub fn finish(&mut self) -> Result<()> {
        self.tx = None;
        if let Some(thread) = self.thread.take() {
            if thread.join().is_err() {
                return Err(EngineError::Recording("the camera encoder panicked".into()));
            }
        }
        match self.failure() {
            Some(e) => Err(EngineError::Recording(e)),
            None => Ok(()),
        }
    }
}

impl Drop for CameraEncoder {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

/// Puts the calling thread in Linux's idle scheduling class (`SCHED_IDLE`): it runs only
/// on a core that the mission and the renderer leave free, so encoding never delays a step
/// on a machine with cores to spare, and when the cores are busy the bounded queue holds the
/// mission back instead (the encoder then gets the core the waiting mission left). Measured
/// in docs/RECORDING.md. Elsewhere, or if refused, the thread keeps the normal class.
fn idle_priority() {
    #[cfg(target_os = "linux")]
    #[allow(unsafe_code)]
    {
        let param = libc::sched_param { sched_priority: 0 };
        // SAFETY: `sched_setscheduler` reads `param`, a valid local, and changes only the
        // calling thread's policy (pid 0 is the calling thread); its result is not needed.
        let _ = unsafe { libc::sched_setscheduler(0, libc::SCHED_IDLE, &param) };
    }
}

fn encode_all(
    rec: &RecordingStream,
    rx: &Receiver<CameraJob>,
    held: &Mutex<Columns>,
    error: &Mutex<Option<String>>,
) {
    let period = Duration::from_secs_f64(FLUSH_EVERY_S);
    let mut last_send = Instant::now();
    loop {
        let done = match rx.recv_timeout(period) {
            Ok(job) => log_camera(rec, &job),
            Err(RecvTimeoutError::Timeout) => Ok(()),
            Err(RecvTimeoutError::Disconnected) => return,
        };
        let sent = if last_send.elapsed() >= period {
            last_send = Instant::now();
            lock(held).send(rec)
        } else {
            Ok(())
        };
        if let Err(e) = done.and(sent) {
            *error.lock().unwrap_or_else(PoisonError::into_inner) = Some(e.to_string());
            return;
        }
    }
}

fn log_camera(rec: &RecordingStream, job: &CameraJob) -> Result<()> {
    let sample = camera_sample(&job.frame, &job.boxes, job.decimation);
    let (path, frame) = (&job.path, &sample);
    rec.set_duration_secs(TIMELINE, job.t_s);
    let m = frame.world_from_camera;
    let cols = [m.matrix3.x_axis, m.matrix3.y_axis, m.matrix3.z_axis]
        .map(|c| rerun::Vec3D::new(c.x, c.y, c.z));
    let t: Vec3 = m.translation.into();
    rec.log(
        path.as_str(),
        &rerun::Transform3D::from_translation_mat3x3(t.to_array(), cols),
    )
    .map_err(rerun_error)?;
    let i = frame.intrinsics;
    let (w, h) = (frame.width(), frame.height());
    rec.log(
        path.as_str(),
        &rerun::Pinhole::from_focal_length_and_resolution([i.fx_px, i.fy_px], [w as f32, h as f32])
            .with_principal_point([i.cx_px, i.cy_px])
            .with_image_plane_distance(2.0),
    )
    .map_err(rerun_error)?;
    rec.log(
        format!("{path}/colour"),
        &rerun::EncodedImage::new(frame.colour_png()?).with_media_type(rerun::MediaType::PNG),
    )
    .map_err(rerun_error)?;
    rec.log(
        format!("{path}/depth"),
        &rerun::DepthImage::from_gray16(frame.depth_le_bytes(), [w, h]).with_meter(1000.0),
    )
    .map_err(rerun_error)?;
    let boxes = &frame.boxes;
    rec.log(
        format!("{path}/detections"),
        &rerun::Boxes2D::from_mins_and_sizes(
            boxes.iter().map(|d| [d.bbox.u0, d.bbox.v0]),
            boxes
                .iter()
                .map(|d| [d.bbox.u1 - d.bbox.u0, d.bbox.v1 - d.bbox.v0]),
        )
        .with_labels(
            boxes
                .iter()
                .map(|d| format!("{} {:.2}", d.label, d.confidence)),
        ),
    )
    .map_err(rerun_error)?;
    Ok(())
}
