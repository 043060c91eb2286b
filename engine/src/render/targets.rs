//! Per-camera GPU resources, one slot per camera a render call draws: the three colour
//! targets and the z-buffer, their read-back buffers, the camera uniform, the visible list
//! and the bind group over them. Slots are made on first use and kept.

use super::geometry::Geometry;
use super::pipeline::{CameraUniform, COLOUR_FORMAT, DEPTH_M_FORMAT, ID_FORMAT, ZBUFFER_FORMAT};
use crate::camera::Intrinsics;

/// Bytes per row padded to wgpu's copy alignment.
pub(super) fn padded_row(width: u32) -> u32 {
    let unpadded = width * 4;
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    unpadded.div_ceil(align) * align
}

/// One camera's targets, read-back buffers, uniform and visible list.
pub(super) struct CameraSlot {
    /// sRGB colour target.
    pub colour: wgpu::Texture,
    /// Linear depth target, metres.
    pub depth_m: wgpu::Texture,
    /// Instance id target.
    pub ids: wgpu::Texture,
    /// Views of colour, depth and ids, in that order (the pipeline's target order).
    pub views: [wgpu::TextureView; 3],
    /// The z-buffer's view.
    pub zbuffer: wgpu::TextureView,
    /// Read-back buffers of colour, depth and ids, rows padded by [`padded_row`].
    pub readback: [wgpu::Buffer; 3],
    /// The camera uniform (binding 0).
    pub camera: wgpu::Buffer,
    /// This camera's visible instance indices in draw order (binding 2).
    pub visible: wgpu::Buffer,
    /// The bind group over the uniform, the instances and the visible list.
    pub bind_group: wgpu::BindGroup,
}

impl CameraSlot {
    /// A slot for frames of intrinsics `k` over `geometry`'s instances.
    pub fn new(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        geometry: &Geometry,
        k: &Intrinsics,
    ) -> Self {
        let size = wgpu::Extent3d {
            width: k.width_px,
            height: k.height_px,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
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
        let (readback, camera, visible) = buffers(device, k, geometry.instances.len());
        let bind_group = bind_group(device, layout, geometry, &camera, &visible);
        Self {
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
}

/// The read-back buffers, the camera uniform and a visible list for `instances` indices.
fn buffers(
    device: &wgpu::Device,
    k: &Intrinsics,
    instances: usize,
) -> ([wgpu::Buffer; 3], wgpu::Buffer, wgpu::Buffer) {
    let bytes = u64::from(padded_row(k.width_px)) * u64::from(k.height_px);
    let readback = std::array::from_fn(|i| {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(["colour readback", "depth readback", "ids readback"][i]),
            size: bytes,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    });
    let camera = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("camera"),
        size: std::mem::size_of::<CameraUniform>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let visible = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("visible"),
        size: (4 * instances.max(1)) as u64,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    (readback, camera, visible)
}

/// The bind group of one camera: its uniform, the shared instances, its visible list.
fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    geometry: &Geometry,
    camera: &wgpu::Buffer,
    visible: &wgpu::Buffer,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("scene"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: camera.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: geometry.instance_buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: visible.as_entire_binding(),
            },
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_padded_to_the_copy_alignment() {
        assert_eq!(padded_row(640), 2560);
        assert_eq!(padded_row(100), 512);
    }
}
