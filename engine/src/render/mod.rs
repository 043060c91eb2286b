//! The wgpu renderer: real RGB-D and instance-id frames of a [`Scene`] from each robot's
//! camera, offscreen, with read-back to the CPU.
//!
//! The renderer borrows a device and queue (headless from [`Gpu::headless`], or the
//! console's own), uploads the scene's meshes and instances once, and per frame uploads
//! only each camera's uniform and its list of instances that survived frustum culling and
//! level-of-detail selection. One submission renders every requested camera.

pub mod camera;
mod frame;
mod gpu;
pub mod instances;
pub mod mesh;

use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3};

pub use camera::{uav_camera, ugv_camera, CameraPose, UGV_CAMERA_DECLINE_RAD};
pub use frame::{depth_colour, id_colour, Frame};
pub use gpu::{Gpu, NO_ADAPTER_HELP};
pub use instances::{MeshKind, SKY_ID, TERRAIN_ID};

use crate::camera::Intrinsics;
use crate::error::{EngineError, Result};
use crate::scene::Scene;

/// The WGSL source of the scene shader (`shaders/scene.wgsl`).
pub const SCENE_WGSL: &str = include_str!("../../../shaders/scene.wgsl");

/// Texture formats of the three targets.
pub const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Linear depth in metres.
pub const DEPTH_M_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// Instance ids.
pub const ID_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
const ZBUFFER_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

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

/// Levels of detail of the round shapes: segments around, by on-screen radius.
const LOD_SEGMENTS: [u32; 3] = [24, 12, 6];

/// On-screen radius (pixels) above which each level of detail is used. A polygon of n
/// sides misses its circle by r (1 - cos(pi / n)); these bounds keep that under 1% of the
/// range (the renderer's depth contract) and under a pixel at the silhouette.
const LOD_MIN_PX: [f32; 3] = [64.0, 16.0, 0.0];

/// The unit meshes, in upload order: the cube, then each round shape at each level; the
/// terrain chunks follow them.
const MESH_SLOTS: [(MeshKind, usize); 13] = [
    (MeshKind::Cube, 0),
    (MeshKind::OpenCylinder, 0),
    (MeshKind::OpenCylinder, 1),
    (MeshKind::OpenCylinder, 2),
    (MeshKind::Cylinder, 0),
    (MeshKind::Cylinder, 1),
    (MeshKind::Cylinder, 2),
    (MeshKind::Cone, 0),
    (MeshKind::Cone, 1),
    (MeshKind::Cone, 2),
    (MeshKind::Sphere, 0),
    (MeshKind::Sphere, 1),
    (MeshKind::Sphere, 2),
];

/// The mesh slot an instance draws at a level of detail. Slots are in draw order: near
/// occluders (sorted front to back within each slot) first, so early depth tests reject
/// what they hide, and the terrain, which everything stands on, last.
fn slot_of(inst: &instances::Instance, lod: usize) -> usize {
    if let Some(chunk) = inst.terrain_chunk {
        return MESH_SLOTS.len() + chunk;
    }
    let lod = if inst.mesh == MeshKind::Cube {
        0
    } else {
        lod.min(2)
    };
    MESH_SLOTS
        .iter()
        .position(|s| *s == (inst.mesh, lod))
        .unwrap_or(0)
}

fn lod_for(fy_px: f32, radius_m: f32, z_m: f32) -> usize {
    let px = fy_px * radius_m / z_m.max(camera::NEAR_M);
    LOD_MIN_PX.iter().position(|min| px >= *min).unwrap_or(2)
}

#[derive(Clone, Copy, Debug)]
struct MeshRange {
    base_vertex: i32,
    first_index: u32,
    index_count: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct CameraUniform {
    clip_from_world: [[f32; 4]; 4],
    camera_from_world: [[f32; 4]; 4],
    eye_world: [f32; 4],
    sun_dir_world: [f32; 4],
}

/// Per-camera GPU resources: targets, read-back buffers, uniform and visible list.
struct Slot {
    colour: wgpu::Texture,
    depth_m: wgpu::Texture,
    ids: wgpu::Texture,
    views: [wgpu::TextureView; 3],
    zbuffer: wgpu::TextureView,
    readback: [wgpu::Buffer; 3],
    camera: wgpu::Buffer,
    visible: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// Renders a scene's RGB-D and id frames.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: RenderConfig,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    meshes: Vec<MeshRange>,
    instances: Vec<instances::Instance>,
    instance_buffer: wgpu::Buffer,
    slots: Vec<Slot>,
    /// Per mesh slot, (depth bits << 32 | instance index) of this frame's visible instances.
    visible_by_mesh: Vec<Vec<u64>>,
    /// This frame's visible instance indices in draw order (kept to reuse its capacity).
    flat: Vec<u32>,
    stats: RenderStats,
}

/// Bytes per row padded to wgpu's copy alignment.
fn padded_row(width: u32) -> u32 {
    let unpadded = width * 4;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    unpadded.div_ceil(align) * align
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
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SCENE_WGSL.into()),
        });
        let storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: true },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene bind group"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage(1),
                storage(2),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let target = |format| {
            Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("scene"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<mesh::Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                // The OpenCV camera frame is a proper rotation of OpenGL's, so outward
                // faces (counter-clockwise seen from outside) stay counter-clockwise.
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: ZBUFFER_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Greater),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[
                    target(COLOUR_FORMAT),
                    target(DEPTH_M_FORMAT),
                    target(ID_FORMAT),
                ],
            }),
            multiview_mask: None,
            cache: None,
        });

        // Meshes, one vertex and one index buffer.
        let mut all_vertices: Vec<mesh::Vertex> = Vec::new();
        let mut all_indices: Vec<u32> = Vec::new();
        let mut meshes = Vec::with_capacity(MESH_SLOTS.len());
        let unit = MESH_SLOTS.iter().map(|(kind, lod)| {
            let n = LOD_SEGMENTS[*lod];
            match kind {
                MeshKind::Cube | MeshKind::Terrain => mesh::cube(),
                MeshKind::Cylinder => mesh::cylinder(n),
                MeshKind::OpenCylinder => mesh::open_cylinder(n),
                MeshKind::Cone => mesh::cone(n),
                MeshKind::Sphere => mesh::sphere(n, (n / 2 + 2).max(5)),
            }
        });
        let chunks = mesh::terrain_chunks(&scene.terrain)
            .into_iter()
            .map(|c| mesh::terrain_chunk_mesh(&scene.terrain, c));
        for data in unit.chain(chunks) {
            meshes.push(MeshRange {
                base_vertex: all_vertices.len() as i32,
                first_index: all_indices.len() as u32,
                index_count: data.indices.len() as u32,
            });
            all_vertices.extend(data.vertices);
            all_indices.extend(data.indices);
        }
        let mesh_count = meshes.len();
        let vertices = buffer_init(
            device,
            "vertices",
            bytemuck::cast_slice(&all_vertices),
            wgpu::BufferUsages::VERTEX,
        );
        let indices = buffer_init(
            device,
            "indices",
            bytemuck::cast_slice(&all_indices),
            wgpu::BufferUsages::INDEX,
        );

        let instances = instances::from_scene(scene);
        let gpu_instances: Vec<instances::GpuInstance> = instances.iter().map(|i| i.gpu).collect();
        let instance_buffer = buffer_init(
            device,
            "instances",
            bytemuck::cast_slice(&gpu_instances),
            wgpu::BufferUsages::STORAGE,
        );

        Ok(Self {
            device: device.clone(),
            queue: queue.clone(),
            config,
            pipeline,
            layout,
            vertices,
            indices,
            meshes,
            visible_by_mesh: vec![Vec::new(); mesh_count],
            flat: Vec::new(),
            stats: RenderStats {
                instances: instances.len(),
                ..Default::default()
            },
            instances,
            instance_buffer,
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
        self.instances
            .iter()
            .map(|i| {
                self.meshes
                    .get(slot_of(i, 0))
                    .map_or(0, |m| m.index_count as usize / 3)
            })
            .sum()
    }

    fn make_slot(&self) -> Slot {
        let k = self.config.intrinsics;
        let size = wgpu::Extent3d {
            width: k.width_px,
            height: k.height_px,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, usage| {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let target_usage = wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::COPY_SRC
            | wgpu::TextureUsages::TEXTURE_BINDING;
        let colour = texture("colour", COLOUR_FORMAT, target_usage);
        let depth_m = texture("depth_m", DEPTH_M_FORMAT, target_usage);
        let ids = texture("ids", ID_FORMAT, target_usage);
        let zbuffer = texture(
            "zbuffer",
            ZBUFFER_FORMAT,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        let views = [view(&colour), view(&depth_m), view(&ids)];
        let bytes = u64::from(padded_row(k.width_px)) * u64::from(k.height_px);
        let readback = std::array::from_fn(|i| {
            self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(["colour readback", "depth readback", "ids readback"][i]),
                size: bytes,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        let camera = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: std::mem::size_of::<CameraUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let visible = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("visible"),
            size: (4 * self.instances.len().max(1)) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: camera.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.instance_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: visible.as_entire_binding(),
                },
            ],
        });
        Slot {
            colour,
            depth_m,
            ids,
            views,
            zbuffer: view(&zbuffer),
            readback,
            camera,
            visible,
            bind_group,
        }
    }

    /// Culls for one camera and picks levels of detail; writes the visible instances to
    /// `flat` (front to back within each mesh) and returns (mesh slot, start, count) draw
    /// ranges over it, in draw order.
    fn cull(&mut self, pose: &CameraPose, flat: &mut Vec<u32>) -> Vec<(usize, u32, u32)> {
        let k = self.config.intrinsics;
        let camera_from_world = pose.camera_from_world();
        let x_min = -k.cx_px / k.fx_px;
        let x_max = (k.width_px as f32 - k.cx_px) / k.fx_px;
        let y_min = -k.cy_px / k.fy_px;
        let y_max = (k.height_px as f32 - k.cy_px) / k.fy_px;
        let norm = |s: f32| (1.0 + s * s).sqrt();
        for list in &mut self.visible_by_mesh {
            list.clear();
        }
        for (index, inst) in self.instances.iter().enumerate() {
            let r = inst.radius_m;
            let (lod, z) = if r.is_finite() {
                let p = camera_from_world.transform_point3(inst.centre_m);
                if self.config.frustum_culling {
                    let outside = p.z + r < camera::NEAR_M
                        || p.z - r > self.config.max_range_m
                        || (p.x - x_min * p.z) / norm(x_min) < -r
                        || (x_max * p.z - p.x) / norm(x_max) < -r
                        || (p.y - y_min * p.z) / norm(y_min) < -r
                        || (y_max * p.z - p.y) / norm(y_max) < -r;
                    if outside {
                        continue;
                    }
                }
                let lod = if self.config.level_of_detail {
                    lod_for(k.fy_px, inst.round_radius_m, p.z - r)
                } else {
                    0
                };
                (lod, p.z)
            } else {
                (0, f32::INFINITY)
            };
            if let Some(list) = self.visible_by_mesh.get_mut(slot_of(inst, lod)) {
                list.push(((z.max(0.0).to_bits() as u64) << 32) | index as u64);
            }
        }
        flat.clear();
        let mut ranges = Vec::new();
        for (slot, list) in self.visible_by_mesh.iter_mut().enumerate() {
            if list.is_empty() {
                continue;
            }
            // Non-negative f32 bits sort like the floats: front to back.
            list.sort_unstable();
            ranges.push((slot, flat.len() as u32, list.len() as u32));
            flat.extend(list.iter().map(|key| (*key & 0xFFFF_FFFF) as u32));
        }
        ranges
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
        while self.slots.len() < poses.len() {
            let slot = self.make_slot();
            self.slots.push(slot);
        }
        let k = self.config.intrinsics;
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frames"),
            });
        let mut stats = RenderStats {
            instances: self.instances.len(),
            ..Default::default()
        };
        let mut flat = std::mem::take(&mut self.flat);
        for (i, pose) in poses.iter().enumerate() {
            let ranges = self.cull(pose, &mut flat);
            let Some(slot) = self.slots.get(i) else {
                continue;
            };
            let camera_from_world = Mat4::from(pose.camera_from_world());
            let uniform = CameraUniform {
                clip_from_world: (camera::clip_from_camera(&k) * camera_from_world)
                    .to_cols_array_2d(),
                camera_from_world: camera_from_world.to_cols_array_2d(),
                eye_world: pose.position_m().extend(1.0).to_array(),
                sun_dir_world: self
                    .config
                    .sun_dir
                    .normalize_or(Vec3::Z)
                    .extend(0.0)
                    .to_array(),
            };
            self.queue
                .write_buffer(&slot.camera, 0, bytemuck::bytes_of(&uniform));
            if !flat.is_empty() {
                self.queue
                    .write_buffer(&slot.visible, 0, bytemuck::cast_slice(&flat));
            }
            {
                let clear = |c| wgpu::Operations {
                    load: wgpu::LoadOp::Clear(c),
                    store: wgpu::StoreOp::Store,
                };
                let sky = wgpu::Color {
                    r: 0.45,
                    g: 0.62,
                    b: 0.85,
                    a: 1.0,
                };
                let attachments = [
                    Some(wgpu::RenderPassColorAttachment {
                        view: &slot.views[0],
                        depth_slice: None,
                        resolve_target: None,
                        ops: clear(sky),
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &slot.views[1],
                        depth_slice: None,
                        resolve_target: None,
                        ops: clear(wgpu::Color::TRANSPARENT),
                    }),
                    Some(wgpu::RenderPassColorAttachment {
                        view: &slot.views[2],
                        depth_slice: None,
                        resolve_target: None,
                        ops: clear(wgpu::Color::TRANSPARENT),
                    }),
                ];
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("scene"),
                    color_attachments: &attachments,
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &slot.zbuffer,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(0.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, &slot.bind_group, &[]);
                pass.set_vertex_buffer(0, self.vertices.slice(..));
                pass.set_index_buffer(self.indices.slice(..), wgpu::IndexFormat::Uint32);
                for (mesh_slot, start, count) in ranges {
                    let m = self.meshes[mesh_slot];
                    pass.draw_indexed(
                        m.first_index..m.first_index + m.index_count,
                        m.base_vertex,
                        start..start + count,
                    );
                    stats.instances_drawn += count as usize;
                    stats.triangles_drawn += (m.index_count / 3) as usize * count as usize;
                }
            }
            for (texture, buffer) in [
                (&slot.colour, &slot.readback[0]),
                (&slot.depth_m, &slot.readback[1]),
                (&slot.ids, &slot.readback[2]),
            ] {
                encoder.copy_texture_to_buffer(
                    wgpu::TexelCopyTextureInfo {
                        texture,
                        mip_level: 0,
                        origin: wgpu::Origin3d::ZERO,
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::TexelCopyBufferInfo {
                        buffer,
                        layout: wgpu::TexelCopyBufferLayout {
                            offset: 0,
                            bytes_per_row: Some(padded_row(k.width_px)),
                            rows_per_image: Some(k.height_px),
                        },
                    },
                    wgpu::Extent3d {
                        width: k.width_px,
                        height: k.height_px,
                        depth_or_array_layers: 1,
                    },
                );
            }
        }
        self.queue.submit([encoder.finish()]);
        self.stats = stats;
        self.flat = flat;

        // Map every read-back buffer, wait once, copy out.
        let used = &self.slots[..poses.len()];
        for slot in used {
            for buffer in &slot.readback {
                buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
            }
        }
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| EngineError::Gpu(format!("waiting for frames: {e}")))?;
        let mut frames = Vec::with_capacity(poses.len());
        let row = padded_row(k.width_px) as usize;
        let width_bytes = (k.width_px * 4) as usize;
        for (slot, pose) in used.iter().zip(poses) {
            let mut planes: [Vec<u8>; 3] = Default::default();
            for (plane, buffer) in planes.iter_mut().zip(&slot.readback) {
                let view = buffer
                    .slice(..)
                    .get_mapped_range()
                    .map_err(|e| EngineError::Gpu(format!("reading a frame back: {e}")))?;
                plane.reserve(width_bytes * k.height_px as usize);
                for r in 0..k.height_px as usize {
                    plane.extend_from_slice(&view[r * row..r * row + width_bytes]);
                }
                drop(view);
                buffer.unmap();
            }
            let [colour, depth, ids] = planes;
            frames.push(Frame {
                intrinsics: k,
                pose: *pose,
                colour_rgba8: colour,
                depth_m: bytemuck::pod_collect_to_vec(&depth),
                ids: bytemuck::pod_collect_to_vec(&ids),
            });
        }
        Ok(frames)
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

fn buffer_init(
    device: &wgpu::Device,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    let mut padded = contents.to_vec();
    let size = padded
        .len()
        .max(4)
        .next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT as usize);
    padded.resize(size, 0);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: &padded,
        usage,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every WGSL file in `shaders/` parses and validates with naga.
    #[test]
    fn every_shader_validates_with_naga() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shaders");
        let mut checked = 0;
        let mut entries: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .collect();
        entries.sort_by_key(|e| e.path());
        for entry in entries {
            let path = entry.path();
            if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
                continue;
            }
            let source = std::fs::read_to_string(&path).unwrap();
            let module = naga::front::wgsl::parse_str(&source)
                .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
            checked += 1;
        }
        assert!(checked >= 1, "no shaders found in {}", dir.display());
    }

    #[test]
    fn rows_are_padded_to_the_copy_alignment() {
        assert_eq!(padded_row(640), 2560);
        assert_eq!(padded_row(100), 512);
    }
}
