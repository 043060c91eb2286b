//! The wgpu renderer: real RGB-D and instance-id frames of a [`Scene`] from each robot's
//! camera, offscreen, with read-back to the CPU.
//!
//! The renderer borrows a device and queue (headless from [`Gpu::headless`], or the
//! console's own), uploads the scene's meshes and instances once, and per frame uploads
//! only each camera's uniform and its list of instances that survived frustum culling and
//! level-of-detail selection. One submission renders every requested camera.
//!
//! This module holds the public surface ([`Renderer`], [`RenderConfig`], [`RenderStats`])
//! and the order of one render call; the modules it calls: `pipeline` (shader, formats, bind
//! group layout, pipeline), `geometry` (meshes and instances on the GPU), `targets`
//! (per-camera targets and buffers), `cull` (frustum, level of detail, front-to-back
//! order), `pass` (one camera's render pass) and `readback` (copies, mapping, [`Frame`]s).

pub mod camera;
mod cull;
pub mod depth_export;
mod frame;
mod geometry;
mod gpu;
pub mod instances;
pub mod mesh;
mod pass;
mod pipeline;
mod readback;
mod targets;

use glam::Vec3;

pub use camera::{CameraPose, UGV_CAMERA_DECLINE_RAD};
pub use frame::{depth_colour, depth_to_mm, id_colour, Frame, DEPTH_MM_MAX_M};
pub use gpu::{Gpu, NO_ADAPTER_HELP};
pub use instances::{MeshKind, SKY_ID, TERRAIN_ID};
pub use pipeline::{COLOUR_FORMAT, DEPTH_M_FORMAT, ID_FORMAT, SCENE_WGSL};

use crate::camera::Intrinsics;
use crate::error::{EngineError, Result};
use crate::scene::Scene;
use cull::Culler;
use geometry::Geometry;
use pipeline::CameraUniform;
use targets::CameraSlot;

/// Renderer settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderConfig {
    /// The camera model (resolution included).
    pub intrinsics: Intrinsics,
    /// Cull instances outside the view frustum.
    pub frustum_culling: bool,
    /// Pick round shapes' level of detail by their on-screen size (off: always the finest).
    pub level_of_detail: bool,
    /// Nothing beyond this range is drawn, metres.
    pub max_range_m: f32,
    /// Direction toward the sun, world frame.
    pub sun_dir: Vec3,
}

impl Default for RenderConfig {
    fn default() -> Self {
        Self {
            intrinsics: Intrinsics::PAPER,
            frustum_culling: true,
            level_of_detail: true,
            max_range_m: 1000.0,
            sun_dir: Vec3::new(0.4, 0.3, 0.85).normalize(),
        }
    }
}

/// What the last `render` call drew.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderStats {
    /// Instances in the scene.
    pub instances: usize,
    /// Instances drawn, summed over cameras.
    pub instances_drawn: usize,
    /// Triangles submitted, summed over cameras.
    pub triangles_drawn: usize,
}

/// Renders a scene's RGB-D and id frames.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: RenderConfig,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    geometry: Geometry,
    /// One per camera of the widest render call so far.
    slots: Vec<CameraSlot>,
    culler: Culler,
    stats: RenderStats,
}

impl Renderer {
    /// Uploads `scene` to `device` and builds the pipeline.
    pub fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
        config: RenderConfig,
    ) -> Result<Self> {
        let k = config.intrinsics;
        if k.width_px == 0 || k.height_px == 0 || k.width_px > 8192 || k.height_px > 8192 {
            return Err(EngineError::invalid(
                "render config",
                "intrinsics",
                format!("{}x{}", k.width_px, k.height_px),
                "resolution must be between 1x1 and 8192x8192",
            ));
        }
        let layout = pipeline::bind_group_layout(device);
        let pipeline = pipeline::scene_pipeline(device, &layout);
        let geometry = Geometry::upload(device, scene);
        Ok(Self {
            device: device.clone(),
            queue: queue.clone(),
            config,
            pipeline,
            layout,
            culler: Culler::new(geometry.meshes.len()),
            stats: RenderStats {
                instances: geometry.instances.len(),
                ..Default::default()
            },
            geometry,
            slots: Vec::new(),
        })
    }

    /// The settings.
    pub fn config(&self) -> &RenderConfig {
        &self.config
    }

    /// What the last render drew.
    pub fn stats(&self) -> RenderStats {
        self.stats
    }

    /// Triangles of every instance, drawn at full detail (what an unculled frame costs).
    pub fn scene_triangles(&self) -> usize {
        self.geometry.full_detail_triangles()
    }

    /// Renders one frame per pose, in one submission, and reads them back.
    pub fn render(&mut self, poses: &[CameraPose]) -> Result<Vec<Frame>> {
        if let Some(bad) = poses.iter().find(|p| !p.is_valid()) {
            return Err(EngineError::invalid(
                "render",
                "pose",
                format!("{:?}", bad.world_from_camera),
                "camera poses must be finite rigid transforms",
            ));
        }
        let k = self.config.intrinsics;
        while self.slots.len() < poses.len() {
            let slot = CameraSlot::new(&self.device, &self.layout, &self.geometry, &k);
            self.slots.push(slot);
        }
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frames"),
            });
        let mut stats = RenderStats {
            instances: self.geometry.instances.len(),
            ..Default::default()
        };
        for (i, pose) in poses.iter().enumerate() {
            let ranges = self
                .culler
                .cull(&self.config, &self.geometry.instances, pose);
            let Some(slot) = self.slots.get(i) else {
                continue;
            };
            let uniform = CameraUniform::new(pose, &k, self.config.sun_dir);
            self.queue
                .write_buffer(&slot.camera, 0, bytemuck::bytes_of(&uniform));
            let visible = self.culler.visible();
            if !visible.is_empty() {
                self.queue
                    .write_buffer(&slot.visible, 0, bytemuck::cast_slice(visible));
            }
            let drawn = pass::encode(&mut encoder, &self.pipeline, &self.geometry, slot, &ranges);
            stats.instances_drawn += drawn.instances;
            stats.triangles_drawn += drawn.triangles;
            readback::encode_copies(&mut encoder, slot, &k);
        }
        self.queue.submit([encoder.finish()]);
        self.stats = stats;
        let used = self.slots.get(..poses.len()).unwrap_or(&self.slots);
        readback::read_frames(&self.device, used, poses, &k)
    }

    /// The colour target of camera slot `i` (for drawing into a UI on the same device).
    pub fn colour_texture(&self, i: usize) -> Option<&wgpu::Texture> {
        self.slots.get(i).map(|s| &s.colour)
    }

    /// The depth target of camera slot `i`.
    pub fn depth_texture(&self, i: usize) -> Option<&wgpu::Texture> {
        self.slots.get(i).map(|s| &s.depth_m)
    }

    /// The id target of camera slot `i`.
    pub fn id_texture(&self, i: usize) -> Option<&wgpu::Texture> {
        self.slots.get(i).map(|s| &s.ids)
    }
}
