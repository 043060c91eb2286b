//! A camera frame as the recordings log it: colour as RGB8 and depth as 16-bit
//! millimetres, decimated by [`Rates::camera_decimation`](super::Rates) (2 by default:
//! 320x240 from the renderer's 640x480), with the camera model and the detector's boxes at
//! the sample's resolution. Built from a borrowed frame (the Rerun sink does it on its
//! encoder thread, from the frame the mission shares; MCAP on the mission's thread), so the
//! encoders get a quarter of the pixels.
//! The raw frames of `heroic run --frames` and `heroic render` stay at full resolution.

use glam::Affine3A;

use heroic_robot::camera::Intrinsics;
use heroic_robot::perception::{Detection, PixelBox};

use crate::error::{EngineError, Result};
use crate::render::{depth_to_mm, Frame};

/// One robot's camera at one sim time, ready to encode.
#[derive(Clone, Debug)]
pub struct CameraSample {
    /// The camera model at the sample's resolution (the same field of view).
    pub intrinsics: Intrinsics,
    /// Where the camera was: `world_from_camera` (x right, y down, z forward).
    pub world_from_camera: Affine3A,
    /// sRGB colour, RGB8, row-major from the top-left.
    pub rgb8: Vec<u8>,
    /// z-depth as millimetres, ROS's `16UC1`: 0 = no return or beyond 65.535 m.
    pub depth_mm: Vec<u16>,
    /// The detector's boxes, in the sample's pixels.
    pub boxes: Vec<Detection>,
}

impl CameraSample {
    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.intrinsics.width_px
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.intrinsics.height_px
    }

    /// The colour as a PNG (RGB8, the png crate's fast compression: lossless, and on
    /// rendered frames several times cheaper to make than a JPEG, and a little larger).
    pub fn colour_png(&self) -> Result<Vec<u8>> {
        let png_error = |e: png::EncodingError| EngineError::Image(format!("colour PNG: {e}"));
        let mut bytes = Vec::new();
        let mut encoder = png::Encoder::new(&mut bytes, self.width(), self.height());
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::Fast);
        let mut writer = encoder.write_header().map_err(png_error)?;
        writer.write_image_data(&self.rgb8).map_err(png_error)?;
        writer.finish().map_err(png_error)?;
        Ok(bytes)
    }

    /// The depth as little-endian bytes (what a `16UC1` image or Rerun's `DepthImage`
    /// holds).
    pub fn depth_le_bytes(&self) -> Vec<u8> {
        let mut bytes = Vec::with_capacity(2 * self.depth_mm.len());
        for mm in &self.depth_mm {
            bytes.extend_from_slice(&mm.to_le_bytes());
        }
        bytes
    }
}

/// `frame` and its `boxes` decimated by `decimation` (1 keeps the frame's resolution):
/// each sample pixel's colour is the mean of its `decimation` x `decimation` block, its
/// depth the block's nearest return (averaging depths across an edge would invent a
/// surface between the two; 0 only where the whole block had none).
pub fn camera_sample(frame: &Frame, boxes: &[Detection], decimation: u32) -> CameraSample {
    let d = decimation.max(1) as usize;
    let (w, h) = (frame.width() as usize / d, frame.height() as usize / d);
    let intrinsics = decimated(&frame.intrinsics, d as u32);
    let mut rgb8 = Vec::with_capacity(3 * w * h);
    let mut depth_mm = Vec::with_capacity(w * h);
    if d == 2 && w > 0 {
        halve(frame, w, h, &mut rgb8, &mut depth_mm);
    } else {
        decimate(frame, d, w, h, &mut rgb8, &mut depth_mm);
    }
    let boxes = scale_boxes(boxes, d as u32);
    CameraSample {
        intrinsics,
        world_from_camera: frame.pose.world_from_camera,
        rgb8,
        depth_mm,
        boxes,
    }
}

/// The camera model of a frame decimated by `d`: sample pixel i covers source pixels
/// [d i, d (i + 1)), so the focal lengths and the principal point divide by `d` exactly
/// (a width that `d` does not divide loses its last columns, not its scale).
pub fn decimated(k: &Intrinsics, d: u32) -> Intrinsics {
    let d = d.max(1);
    let s = 1.0 / d as f32;
    Intrinsics {
        width_px: k.width_px / d,
        height_px: k.height_px / d,
        fx_px: k.fx_px * s,
        fy_px: k.fy_px * s,
        cx_px: k.cx_px * s,
        cy_px: k.cy_px * s,
    }
}

/// The detector's boxes in the pixels of a frame decimated by `d` (lite mode's boxes too,
/// which come without a frame).
pub fn scale_boxes(boxes: &[Detection], d: u32) -> Vec<Detection> {
    let s = 1.0 / d.max(1) as f32;
    boxes
        .iter()
        .map(|b| Detection {
            bbox: PixelBox {
                u0: b.bbox.u0 * s,
                v0: b.bbox.v0 * s,
                u1: b.bbox.u1 * s,
                v1: b.bbox.v1 * s,
            },
            ..b.clone()
        })
        .collect()
}

/// The general decimation: one output row at a time, its blocks' colour sums and nearest
/// returns accumulated over the block's `d` source rows (slices, so the inner loops run
/// without bounds checks).
fn decimate(
    frame: &Frame,
    d: usize,
    w: usize,
    h: usize,
    rgb8: &mut Vec<u8>,
    depth_mm: &mut Vec<u16>,
) {
    let stride = frame.width() as usize;
    let area = (d * d) as u32;
    let mut sums = vec![[0u32; 3]; w];
    let mut nearest_m = vec![f32::INFINITY; w];
    for v in 0..h {
        sums.iter_mut().for_each(|s| *s = [0; 3]);
        nearest_m.iter_mut().for_each(|z| *z = f32::INFINITY);
        for row in v * d..(v + 1) * d {
            let colour = &frame.colour_rgba8[4 * row * stride..4 * (row * stride + w * d)];
            let depth = &frame.depth_m[row * stride..row * stride + w * d];
            let blocks = colour.chunks_exact(4 * d).zip(depth.chunks_exact(d));
            for ((sum, near), (rgba, z)) in sums.iter_mut().zip(&mut nearest_m).zip(blocks) {
                for px in rgba.chunks_exact(4) {
                    sum[0] += u32::from(px[0]);
                    sum[1] += u32::from(px[1]);
                    sum[2] += u32::from(px[2]);
                }
                for &z in z {
                    if z > 0.0 && z < *near {
                        *near = z;
                    }
                }
            }
        }
        for (sum, near) in sums.iter().zip(&nearest_m) {
            rgb8.extend(sum.map(|s| ((s + area / 2) / area) as u8));
            depth_mm.push(if near.is_finite() {
                depth_to_mm(*near)
            } else {
                0
            });
        }
    }
}

/// Decimation by 2 (the default), the blocks read two pixels at a time into output rows
/// sized beforehand.
fn halve(frame: &Frame, w: usize, h: usize, rgb8: &mut Vec<u8>, depth_mm: &mut Vec<u16>) {
    let stride = frame.width() as usize;
    let colour = &frame.colour_rgba8;
    let depth = &frame.depth_m;
    rgb8.resize(3 * w * h, 0);
    depth_mm.resize(w * h, 0);
    let or_far = |z: f32| if z > 0.0 { z } else { f32::INFINITY };
    let rows = rgb8
        .chunks_exact_mut(3 * w)
        .zip(depth_mm.chunks_exact_mut(w));
    for (v, (rgb_row, mm_row)) in rows.enumerate().take(h) {
        let (r0, r1) = (2 * v * stride, (2 * v + 1) * stride);
        let top = colour[4 * r0..4 * (r0 + 2 * w)].chunks_exact(8);
        let bottom = colour[4 * r1..4 * (r1 + 2 * w)].chunks_exact(8);
        let z_top = depth[r0..r0 + 2 * w].chunks_exact(2);
        let z_bottom = depth[r1..r1 + 2 * w].chunks_exact(2);
        let out = rgb_row.chunks_exact_mut(3).zip(mm_row.iter_mut());
        for ((((a, b), za), zb), (rgb, mm)) in top.zip(bottom).zip(z_top).zip(z_bottom).zip(out) {
            for c in 0..3 {
                let sum =
                    u16::from(a[c]) + u16::from(a[4 + c]) + u16::from(b[c]) + u16::from(b[4 + c]);
                rgb[c] = ((sum + 2) / 4) as u8;
            }
            let near = or_far(za[0])
                .min(or_far(za[1]))
                .min(or_far(zb[0]).min(or_far(zb[1])));
            *mm = if near.is_finite() {
                depth_to_mm(near)
            } else {
                0
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use heroic_robot::camera::CameraPose;

    fn frame(w: u32, h: u32) -> Frame {
        let n = (w * h) as usize;
        Frame {
            intrinsics: Intrinsics::PAPER.at_resolution(w, h),
            pose: CameraPose::from_yaw_decline(glam::Vec3::ZERO, 0.0, 0.0),
            colour_rgba8: (0..n)
                .flat_map(|i| [(i % 256) as u8, 10, 200, 255])
                .collect(),
            depth_m: (0..n).map(|i| 1.0 + i as f32 * 0.001).collect(),
            ids: vec![0; n],
        }
    }

    /// Decimation 1 is the frame itself, in RGB8 and millimetres.
    #[test]
    fn decimation_one_keeps_every_pixel() {
        let f = frame(8, 6);
        let s = camera_sample(&f, &[], 1);
        assert_eq!((s.width(), s.height()), (8, 6));
        assert_eq!(s.depth_mm, f.depth_mm());
        let rgb: Vec<u8> = f
            .colour_rgba8
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        assert_eq!(s.rgb8, rgb);
        assert_eq!(s.depth_le_bytes().len(), 2 * 48);
        assert_eq!(s.depth_le_bytes()[..2], s.depth_mm[0].to_le_bytes());
    }

    /// Halving keeps the field of view, averages colour, takes the nearest return (never
    /// a depth between two surfaces) and scales the boxes.
    #[test]
    fn halving_averages_colour_and_keeps_the_nearest_return() {
        let mut f = frame(4, 2);
        // The first block: depths 5 m, no return, 2 m, 9 m.
        f.depth_m[0] = 5.0;
        f.depth_m[1] = 0.0;
        f.depth_m[4] = 2.0;
        f.depth_m[5] = 9.0;
        let boxes = [Detection {
            label: "person".into(),
            bbox: PixelBox {
                u0: 2.0,
                v0: 0.0,
                u1: 4.0,
                v1: 2.0,
            },
            confidence: 0.5,
        }];
        let s = camera_sample(&f, &boxes, 2);
        assert_eq!((s.width(), s.height()), (2, 1));
        let fov = |k: &Intrinsics| (k.vertical_fov_rad(), k.horizontal_fov_rad());
        let (v, hz) = fov(&s.intrinsics);
        let (v0, h0) = fov(&f.intrinsics);
        assert!((v - v0).abs() < 1e-6 && (hz - h0).abs() < 1e-6);
        assert_eq!(s.depth_mm[0], 2000);
        // The red channel of the first block: pixels 0, 1, 4, 5 -> mean 2.5, rounded 3.
        assert_eq!(s.rgb8[0], 3);
        assert_eq!(&s.rgb8[1..3], &[10, 200]);
        assert_eq!(s.boxes[0].bbox.u0, 1.0);
        assert_eq!(s.boxes[0].bbox.u1, 2.0);
        assert_eq!(s.boxes[0].label, "person");
    }

    /// The fast halving is the general decimation by 2, pixel for pixel.
    #[test]
    fn halving_is_the_general_decimation() {
        let mut f = frame(64, 48);
        for (i, z) in f.depth_m.iter_mut().enumerate() {
            if i % 7 == 0 {
                *z = 0.0;
            } else if i % 5 == 0 {
                *z = 70.0;
            }
        }
        let (w, h) = (32, 24);
        let (mut rgb_a, mut depth_a, mut rgb_b, mut depth_b) = (vec![], vec![], vec![], vec![]);
        halve(&f, w, h, &mut rgb_a, &mut depth_a);
        decimate(&f, 2, w, h, &mut rgb_b, &mut depth_b);
        assert_eq!(rgb_a, rgb_b);
        assert_eq!(depth_a, depth_b);
        assert_eq!(camera_sample(&f, &[], 3).depth_mm.len(), 21 * 16);
    }

    /// A block with no return at all records no return.
    #[test]
    fn a_block_without_returns_is_zero() {
        let mut f = frame(2, 2);
        f.depth_m.iter_mut().for_each(|z| *z = 0.0);
        assert_eq!(camera_sample(&f, &[], 2).depth_mm, vec![0]);
    }
}
