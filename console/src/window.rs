//! The native window: eframe on its wgpu backend (Vulkan; lavapipe where there is no GPU),
//! sharing its device with the renderer. Optionally closes itself after a while, takes a
//! screenshot first, and prints frame-time lines (the smoke test and the benchmark use this).

use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use heroic_engine::render::Gpu;

use crate::app::ConsoleApp;
use crate::frame_times::{FrameSummary, FrameTimes};
use crate::sim::SimOptions;
use crate::snapshot::MissionSpec;

/// What went wrong with the window.
#[derive(Debug, thiserror::Error)]
pub enum ConsoleError {
    /// The window or its graphics could not start.
    #[error("the console window could not start: {0} (is there a display? without one, run `heroic run` for the same mission headless)")]
    Window(String),
    /// Writing the screenshot failed.
    #[error("screenshot: {0}")]
    Screenshot(String),
}

/// How to run the window.
#[derive(Clone, Debug)]
pub struct WindowOptions {
    /// The mission.
    pub spec: MissionSpec,
    /// Clock settings.
    pub sim: SimOptions,
    /// Inner size, points.
    pub size: [f32; 2],
    /// Close after this many seconds.
    pub exit_after_s: Option<f32>,
    /// Write a PNG screenshot here just before closing.
    pub screenshot: Option<PathBuf>,
    /// Print a frame-time line every five seconds.
    pub frame_log: bool,
    /// An empty window instead of the console (the baseline the console's cost is
    /// measured against).
    pub empty: bool,
    /// Commands for the simulation as the console opens (`heroic replay --gui --fork`).
    pub commands: Vec<crate::sim::SimCommand>,
}

impl Default for WindowOptions {
    fn default() -> Self {
        Self {
            spec: MissionSpec::default(),
            sim: SimOptions::default(),
            size: [1280.0, 800.0],
            exit_after_s: None,
            screenshot: None,
            frame_log: false,
            empty: false,
            commands: Vec::new(),
        }
    }
}

enum Body {
    Console(Box<ConsoleApp>),
    Empty(FrameTimes),
}

struct Shell {
    body: Body,
    started: Instant,
    exit_after_s: Option<f32>,
    screenshot: Option<PathBuf>,
    shot_requested: bool,
    shot: Arc<Mutex<Option<Arc<egui::ColorImage>>>>,
    shot_error: Rc<RefCell<Option<String>>>,
    summary: Rc<RefCell<Option<FrameSummary>>>,
    frame_log: bool,
    closing: bool,
}

impl Shell {
    fn finish(&mut self, ctx: &egui::Context) {
        if self.closing {
            return;
        }
        self.closing = true;
        // Skip the first second of frames: start-up, first uploads.
        let summary = match &self.body {
            Body::Console(app) => app.frame_summary(30),
            Body::Empty(times) => times.summary(30),
        };
        *self.summary.borrow_mut() = Some(summary);
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    fn save_shot(&mut self) -> bool {
        let image = self
            .shot
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        let (Some(image), Some(path)) = (image, self.screenshot.as_ref()) else {
            return false;
        };
        let [w, h] = image.size;
        let rgba: Vec<u8> = image.pixels.iter().flat_map(|c| c.to_array()).collect();
        let saved = heroic_engine::draw::Canvas::from_rgba8(w as u32, h as u32, &rgba)
            .and_then(|c| c.save_png(path));
        if let Err(e) = saved {
            *self.shot_error.borrow_mut() = Some(e.to_string());
        }
        true
    }
}

impl eframe::App for Shell {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        match &mut self.body {
            Body::Console(app) => app.ui(ui),
            Body::Empty(times) => {
                let start = Instant::now();
                egui::CentralPanel::default().show(ui, |ui| {
                    ui.label("empty eframe window (baseline)");
                });
                ctx.request_repaint();
                if let Some(s) = times.record(start, start.elapsed()) {
                    if self.frame_log {
                        eprintln!("console(empty): {s}");
                    }
                }
            }
        }
        let Some(exit_after) = self.exit_after_s else {
            return;
        };
        let elapsed = self.started.elapsed().as_secs_f32();
        ctx.request_repaint();
        if self.screenshot.is_some() && !self.shot_requested && elapsed >= exit_after - 1.0 {
            self.shot_requested = true;
            let slot = Arc::clone(&self.shot);
            let waker = ctx.clone();
            ctx.request_screenshot(move |image| {
                *slot.lock().unwrap_or_else(PoisonError::into_inner) = Some(image);
                waker.request_repaint();
            });
        }
        let shot_done =
            self.screenshot.is_none() || self.save_shot() || elapsed > exit_after + 10.0;
        if shot_done {
            self.screenshot = None;
        }
        if elapsed >= exit_after && self.screenshot.is_none() {
            self.finish(&ctx);
        }
    }
}

/// Opens the window and runs until it is closed; returns the frame-time summary.
pub fn run_window(options: WindowOptions) -> Result<FrameSummary, ConsoleError> {
    let summary = Rc::new(RefCell::new(None));
    let shot_error = Rc::new(RefCell::new(None));
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_inner_size(options.size)
            .with_title("HEROIC mission control"),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: wgpu_configuration(),
        // Flat panels and maps show no banding; dithering costs a software rasterizer
        // (lavapipe) about a tenth of its frame time.
        dithering: false,
        ..Default::default()
    };
    let shell_summary = Rc::clone(&summary);
    let shell_error = Rc::clone(&shot_error);
    let frame_log = options.frame_log;
    eframe::run_native(
        "HEROIC mission control",
        native,
        Box::new(move |cc| {
            let gpu = cc.wgpu_render_state.as_ref().map(|rs| Gpu {
                device: rs.device.clone(),
                queue: rs.queue.clone(),
                adapter: rs.adapter.get_info(),
            });
            if frame_log {
                if let Some(g) = &gpu {
                    eprintln!("console: rendering on {}", g.describe());
                }
            }
            let body = if options.empty {
                Body::Empty(FrameTimes::new(Duration::from_secs(5)))
            } else {
                let mut app = ConsoleApp::new(options.spec, gpu, options.sim);
                for command in options.commands.iter().cloned() {
                    app.command(command);
                }
                if frame_log {
                    app.on_frame_report(|s| eprintln!("console: {s}"));
                }
                Body::Console(Box::new(app))
            };
            Ok(Box::new(Shell {
                body,
                started: Instant::now(),
                exit_after_s: options.exit_after_s,
                screenshot: options.screenshot.clone(),
                shot_requested: false,
                shot: Arc::new(Mutex::new(None)),
                shot_error: shell_error,
                summary: shell_summary,
                frame_log,
                closing: false,
            }))
        }),
    )
    .map_err(|e| ConsoleError::Window(e.to_string()))?;
    if let Some(e) = shot_error.borrow_mut().take() {
        return Err(ConsoleError::Screenshot(e));
    }
    let summary = summary.borrow_mut().take().unwrap_or_default();
    Ok(summary)
}

/// Vulkan, Metal or DX12 only: the renderer's depth target (R32Float) is not renderable on
/// the GL backend.
fn wgpu_configuration() -> egui_wgpu::WgpuConfiguration {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.instance_descriptor.backends =
        wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY);
    egui_wgpu::WgpuConfiguration {
        wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
        ..Default::default()
    }
}
