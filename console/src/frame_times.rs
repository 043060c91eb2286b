//! Frame-time bookkeeping: how often the UI presented and how long its own work took,
//! reported as a log line every few seconds and summed up at the end.

use std::time::{Duration, Instant};

/// Frame intervals and UI work per frame.
#[derive(Debug)]
pub struct FrameTimes {
    started: Instant,
    last_frame: Option<Instant>,
    window_start: Instant,
    window_intervals_ms: Vec<f32>,
    window_work_ms: Vec<f32>,
    all_intervals_ms: Vec<f32>,
    all_work_ms: Vec<f32>,
    report_every: Duration,
}

/// A summary of frame times.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameSummary {
    /// Frames counted.
    pub frames: usize,
    /// Frames per second over the span.
    pub fps: f32,
    /// Mean interval between frames, milliseconds.
    pub mean_interval_ms: f32,
    /// 95th percentile interval, milliseconds.
    pub p95_interval_ms: f32,
    /// Mean time the console's own UI code took per frame, milliseconds.
    pub mean_work_ms: f32,
    /// 95th percentile UI work, milliseconds.
    pub p95_work_ms: f32,
}

impl std::fmt::Display for FrameSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} frames, {:.1} fps, interval mean {:.1} ms p95 {:.1} ms, ui work mean {:.2} ms p95 {:.2} ms",
            self.frames,
            self.fps,
            self.mean_interval_ms,
            self.p95_interval_ms,
            self.mean_work_ms,
            self.p95_work_ms
        )
    }
}

fn percentile(values: &[f32], q: f32) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(f32::total_cmp);
    let k = ((v.len() - 1) as f32 * q).round() as usize;
    v[k.min(v.len() - 1)]
}

fn summarize(intervals_ms: &[f32], work_ms: &[f32]) -> FrameSummary {
    let n = intervals_ms.len();
    let total_ms: f32 = intervals_ms.iter().sum();
    FrameSummary {
        frames: n,
        fps: if total_ms > 0.0 {
            1000.0 * n as f32 / total_ms
        } else {
            0.0
        },
        mean_interval_ms: if n > 0 { total_ms / n as f32 } else { 0.0 },
        p95_interval_ms: percentile(intervals_ms, 0.95),
        mean_work_ms: if work_ms.is_empty() {
            0.0
        } else {
            work_ms.iter().sum::<f32>() / work_ms.len() as f32
        },
        p95_work_ms: percentile(work_ms, 0.95),
    }
}

impl FrameTimes {
    /// Starts counting; reports every `report_every`.
    pub fn new(report_every: Duration) -> Self {
        let now = Instant::now();
        Self {
            started: now,
            last_frame: None,
            window_start: now,
            window_intervals_ms: Vec::new(),
            window_work_ms: Vec::new(),
            all_intervals_ms: Vec::new(),
            all_work_ms: Vec::new(),
            report_every,
        }
    }

    /// Seconds since counting began.
    pub fn elapsed_s(&self) -> f32 {
        self.started.elapsed().as_secs_f32()
    }

    /// Records a frame that began at `frame_start` and whose UI work took `work`; returns
    /// a report line when one is due.
    pub fn record(&mut self, frame_start: Instant, work: Duration) -> Option<FrameSummary> {
        if let Some(last) = self.last_frame {
            let interval = frame_start.duration_since(last).as_secs_f32() * 1000.0;
            self.window_intervals_ms.push(interval);
            self.all_intervals_ms.push(interval);
        }
        self.last_frame = Some(frame_start);
        let w = work.as_secs_f32() * 1000.0;
        self.window_work_ms.push(w);
        self.all_work_ms.push(w);
        if self.window_start.elapsed() < self.report_every {
            return None;
        }
        let s = summarize(&self.window_intervals_ms, &self.window_work_ms);
        self.window_intervals_ms.clear();
        self.window_work_ms.clear();
        self.window_start = Instant::now();
        Some(s)
    }

    /// The recent fps (the current window).
    pub fn recent_fps(&self) -> f32 {
        summarize(&self.window_intervals_ms, &[]).fps
    }

    /// Every frame since the start, after skipping the first `warmup_s` seconds' worth.
    pub fn summary(&self, warmup_frames: usize) -> FrameSummary {
        let skip = warmup_frames.min(self.all_intervals_ms.len());
        let skip_w = warmup_frames.min(self.all_work_ms.len());
        summarize(&self.all_intervals_ms[skip..], &self.all_work_ms[skip_w..])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_steady_frames() {
        let s = summarize(&[20.0; 10], &[2.0; 10]);
        assert_eq!(s.frames, 10);
        assert!((s.fps - 50.0).abs() < 1e-3);
        assert!((s.p95_interval_ms - 20.0).abs() < 1e-6);
        assert!((s.mean_work_ms - 2.0).abs() < 1e-6);
    }

    #[test]
    fn percentile_picks_the_tail() {
        let v: Vec<f32> = (1..=100).map(|x| x as f32).collect();
        assert_eq!(percentile(&v, 0.95), 95.0);
        assert_eq!(percentile(&[], 0.5), 0.0);
    }
}
