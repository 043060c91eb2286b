//! Camera frames for the Rerun recording, decimated, PNG-encoded and logged on a thread of
//! their own (the encoding is most of a full-mode recording's cost): the recorder hands each
//! [`CameraSample`] over and the mission goes on; a bounded queue holds it back if the
//! encoder falls behind.

use std::sync::mpsc::{self, Receiver, SyncSender};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;

use glam::Vec3;
use rerun::RecordingStream;

use super::{rerun_error, TIMELINE};
use crate::error::{EngineError, Result};
use crate::record::camera::CameraSample;

/// One camera sample to log.
pub(super) struct CameraJob {
    /// Its sim time, seconds.
    pub t_s: f32,
    /// Its entity path (`world/cameras/uav`).
    pub path: String,
    /// The frame, decimated, with the detector's boxes on it (made on the mission's
    /// thread: a quarter of the frame's bytes to hand over, and no copy of the frame).
    pub sample: CameraSample,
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
    /// Starts the thread, logging into `rec`.
    pub fn spawn(rec: RecordingStream) -> Self {
        let (tx, rx) = mpsc::sync_channel(QUEUE);
        let error = Arc::new(Mutex::new(None));
        let thread_error = Arc::clone(&error);
        let thread = std::thread::Builder::new()
            .name("heroic-rrd-camera".into())
            .spawn(move || encode_all(&rec, &rx, &thread_error))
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

fn encode_all(rec: &RecordingStream, rx: &Receiver<CameraJob>, error: &Mutex<Option<String>>) {
    for job in rx {
        if let Err(e) = log_camera(rec, &job) {
            *error.lock().unwrap_or_else(PoisonError::into_inner) = Some(e.to_string());
            return;
        }
    }
}

fn log_camera(rec: &RecordingStream, job: &CameraJob) -> Result<()> {
    let (path, frame) = (&job.path, &job.sample);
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
