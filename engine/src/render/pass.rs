//! One camera's render pass: clear the targets (sky colour, no depth, [`super::SKY_ID`]),
//! then draw its culled ranges with the scene pipeline.

use super::cull::DrawRange;
use super::geometry::Geometry;
use super::targets::CameraSlot;

/// The sky's clear colour (linear RGB).
const SKY: wgpu::Color = wgpu::Color {
    r: 0.45,
    g: 0.62,
    b: 0.85,
    a: 1.0,
};

/// What one pass drew.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct Drawn {
    /// Instances drawn.
    pub instances: usize,
    /// Triangles submitted.
    pub triangles: usize,
}

/// Records the pass of `slot` drawing `ranges` of `geometry` into `encoder`.
pub(super) fn encode(
    encoder: &mut wgpu::CommandEncoder,
    pipeline: &wgpu::RenderPipeline,
    geometry: &Geometry,
    slot: &CameraSlot,
    ranges: &[DrawRange],
) -> Drawn {
    let clear = |c| wgpu::Operations {
        load: wgpu::LoadOp::Clear(c),
        store: wgpu::StoreOp::Store,
    };
    let attachment = |view, c| {
        Some(wgpu::RenderPassColorAttachment {
            view,
            depth_slice: None,
            resolve_target: None,
            ops: clear(c),
        })
    };
    let attachments = [
        attachment(&slot.views[0], SKY),
        attachment(&slot.views[1], wgpu::Color::TRANSPARENT),
        attachment(&slot.views[2], wgpu::Color::TRANSPARENT),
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
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, &slot.bind_group, &[]);
    pass.set_vertex_buffer(0, geometry.vertices.slice(..));
    pass.set_index_buffer(geometry.indices.slice(..), wgpu::IndexFormat::Uint32);
    let mut drawn = Drawn::default();
    for range in ranges {
        let Some(m) = geometry.meshes.get(range.mesh_slot) else {
            continue;
        };
        let (start, count) = (range.start, range.count);
        pass.draw_indexed(
            m.first_index..m.first_index + m.index_count,
            m.base_vertex,
            start..start + count,
        );
        drawn.instances += count as usize;
        drawn.triangles += (m.index_count / 3) as usize * count as usize;
    }
    drawn
}
