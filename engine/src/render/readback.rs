//! Frames back to the CPU: copy each camera's targets into its read-back buffers, then map
//! every buffer, wait once, and assemble [`Frame`]s with the rows' padding stripped.

use super::camera::CameraPose;
use super::frame::Frame;
use super::targets::{padded_row, CameraSlot};
use crate::camera::Intrinsics;
use crate::error::{EngineError, Result};

/// Records the copies of `slot`'s colour, depth and id targets into its read-back buffers.
pub(super) fn encode_copies(encoder: &mut wgpu::CommandEncoder, slot: &CameraSlot, k: &Intrinsics) {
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

/// Maps every read-back buffer of `slots` (one per pose, copies already submitted), waits
/// once, and returns each pose's frame.
pub(super) fn read_frames(
    device: &wgpu::Device,
    slots: &[CameraSlot],
    poses: &[CameraPose],
    k: &Intrinsics,
) -> Result<Vec<Frame>> {
    for slot in slots {
        for buffer in &slot.readback {
            buffer.slice(..).map_async(wgpu::MapMode::Read, |_| {});
        }
    }
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| EngineError::Gpu(format!("waiting for frames: {e}")))?;
    let mut frames = Vec::with_capacity(poses.len());
    for (slot, pose) in slots.iter().zip(poses) {
        let [colour, depth, ids] = read_planes(slot, k)?;
        frames.push(Frame {
            intrinsics: *k,
            pose: *pose,
            colour_rgba8: colour,
            depth_m: bytemuck::pod_collect_to_vec(&depth),
            ids: bytemuck::pod_collect_to_vec(&ids),
        });
    }
    Ok(frames)
}

/// The bytes of `slot`'s three mapped read-back buffers, unpadded rows, each then unmapped.
fn read_planes(slot: &CameraSlot, k: &Intrinsics) -> Result<[Vec<u8>; 3]> {
    let row = padded_row(k.width_px) as usize;
    let width_bytes = (k.width_px * 4) as usize;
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
    Ok(planes)
}
