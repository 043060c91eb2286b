//! The detector stage per mode: full (render both cameras, detect on the frames, sense
//! depth, verify on the robot's own frame) or lite (the same calibration from geometry).

use std::sync::Arc;

use glam::{Vec2, Vec3};

use heroic_robot::camera::{pixel_ray_camera, CameraPose, Intrinsics};
use heroic_robot::perception::{DepthImage, Detection, Verdict};

use crate::error::Result;
use crate::paper;
use crate::perception::calibration::Vocabulary;
use crate::perception::verifier::VerifierRates;
use crate::perception::{
    sense, CalibratedVerifier, ClassMap, DepthNoise, Detector, LiteCatalog, LiteDetector,
    RenderedDetector, Verifier,
};
use crate::render::{Frame, Gpu, RenderConfig, Renderer};
use crate::rng::Rng;
use crate::scene::Scene;
use crate::world::{FrameCast, World};

/// Full (rendered) or lite (analytic) perception.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The wgpu renderer and the rendered-frame detector.
    Full,
    /// The lite detector on geometry.
    Lite,
}

/// What one robot's detector stage produced this frame.
pub struct Sensed {
    /// The detector's boxes.
    pub detections: Vec<Detection>,
    /// The depth image.
    pub depth: DepthImage,
    /// The verifier's answer, if one was asked.
    pub verdict: Option<Verdict>,
}

pub(crate) enum Stage {
    Full {
        renderer: Box<Renderer>,
        detectors: [RenderedDetector; 2],
        verifiers: [CalibratedVerifier; 2],
        noise: DepthNoise,
        frames: u64,
        last: Vec<Frame>,
    },
    Lite {
        detectors: [LiteDetector; 2],
        rng: Rng,
        targets: Vec<(u32, Vec3, f32, f32, f32)>,
        confusers: Vec<Vec3>,
        intrinsics: Intrinsics,
        /// Each robot's depth at the pose it was last computed at, and its memory.
        depth: Box<[LiteDepth; 2]>,
    },
}

impl Stage {
    pub(crate) fn new(
        mode: Mode,
        scene: &Scene,
        gpu: Option<&Gpu>,
        seed: u64,
        goal: &str,
    ) -> Result<Self> {
        let vocabulary = Vocabulary::builtin()?;
        let rng = |name: &str| Rng::new(seed, name);
        Ok(match mode {
            Mode::Full => {
                let owned;
                let gpu = match gpu {
                    Some(g) => g,
                    None => {
                        owned = Gpu::headless()?;
                        &owned
                    }
                };
                let renderer =
                    Renderer::new(&gpu.device, &gpu.queue, scene, RenderConfig::default())?;
                let classes = ClassMap::from_scene(scene);
                let det =
                    |n: &str| RenderedDetector::new(classes.clone(), vocabulary.clone(), rng(n));
                let ver = |n: &str| {
                    CalibratedVerifier::new(
                        classes.clone(),
                        vocabulary.clone(),
                        VerifierRates::default(),
                        rng(n),
                    )
                };
                Stage::Full {
                    renderer: Box::new(renderer),
                    detectors: [det("detector/uav"), det("detector/ugv")],
                    verifiers: [ver("verifier/uav"), ver("verifier/ugv")],
                    noise: DepthNoise::default(),
                    frames: 0,
                    last: Vec::new(),
                }
            }
            Mode::Lite => {
                let catalog = LiteCatalog::new(scene, &vocabulary);
                let det = |n: &str| LiteDetector::new(catalog.clone(), vocabulary.clone(), rng(n));
                let targets = scene
                    .targets()
                    .map(|e| {
                        (
                            e.id,
                            e.position_m,
                            e.height_m(),
                            e.height_m() * e.visible_fraction.unwrap_or(1.0),
                            0.5 * e.size_m.x.max(e.size_m.y),
                        )
                    })
                    .collect();
                let confusers = scene
                    .entities
                    .iter()
                    .filter(|e| vocabulary.confusers(goal).contains(&e.label))
                    .map(|e| e.position_m)
                    .collect();
                Stage::Lite {
                    detectors: [det("lite/uav"), det("lite/ugv")],
                    rng: rng("lite/verifier"),
                    targets,
                    confusers,
                    intrinsics: Intrinsics::PAPER,
                    depth: Box::default(),
                }
            }
        })
    }

    /// Runs both robots' detector stage; `verify[i]` asks robot i's verifier about a point,
    /// `read_range_m[i]` is how far robot i's belief reads depth outside its boxes (lite
    /// depth leaves farther returns out; full depth is the sensor's to its own range).
    pub(crate) fn sense(
        &mut self,
        world: &World,
        poses: [CameraPose; 2],
        goal: &str,
        verify: [Option<Vec3>; 2],
        read_range_m: [f32; 2],
    ) -> Result<[Sensed; 2]> {
        match self {
            Stage::Full {
                renderer,
                detectors,
                verifiers,
                noise,
                frames,
                last,
            } => {
                let rendered = renderer.render(&poses)?;
                let mut out = Vec::with_capacity(2);
                for (i, frame) in rendered.iter().enumerate() {
                    *frames += 1;
                    let detections = detectors[i].detect(frame, goal);
                    let depth = sense(frame, noise, *frames);
                    let verdict = verify[i].map(|p| verifiers[i].verify(frame, p, goal));
                    out.push(Sensed {
                        detections,
                        depth,
                        verdict,
                    });
                }
                *last = rendered;
                let b = out.pop();
                let a = out.pop();
                match (a, b) {
                    (Some(a), Some(b)) => Ok([a, b]),
                    _ => Err(crate::error::EngineError::Gpu(
                        "renderer returned too few frames".into(),
                    )),
                }
            }
            Stage::Lite {
                detectors,
                rng,
                targets,
                confusers,
                intrinsics,
                depth,
            } => {
                let k = *intrinsics;
                let mut mk = |i: usize, detectors: &mut [LiteDetector; 2], rng: &mut Rng| {
                    let pose = poses[i];
                    let detections = detectors[i].detect(world, &pose, &k, goal);
                    let depth = lite_depth(
                        world,
                        &pose,
                        &k,
                        read_range_m[i],
                        &detections,
                        &mut depth[i],
                    );
                    let verdict = verify[i]
                        .map(|p| lite_verify(world, &pose, &k, p, targets, confusers, rng));
                    Sensed {
                        detections,
                        depth,
                        verdict,
                    }
                };
                let a = mk(0, detectors, rng);
                let b = mk(1, detectors, rng);
                Ok([a, b])
            }
        }
    }

    /// Full or lite.
    pub(crate) fn mode(&self) -> Mode {
        match self {
            Stage::Full { .. } => Mode::Full,
            Stage::Lite { .. } => Mode::Lite,
        }
    }

    /// The last rendered frames (full mode), for the console and recorder.
    pub(crate) fn last_frames(&self) -> &[Frame] {
        match self {
            Stage::Full { last, .. } => last,
            Stage::Lite { .. } => &[],
        }
    }
}

/// Lite mode's depth resolution: one ray per 53x53 camera pixels. The belief reads every
/// pixel of so coarse an image (its strides are in camera pixels), so each ray cast is
/// used; this is lite's simplification, the full stack senses all 640x480.
pub const LITE_DEPTH_PX: (u32, u32) = (12, 9);

/// Returns this far beyond a belief's read range are still cast, metres (a margin over
/// the rounding of the belief's own range test).
const READ_RANGE_MARGIN_M: f32 = 1.0;

/// One robot's lite depth: what it saw at the pose it was last computed at, and the
/// memory its frames reuse.
#[derive(Default)]
pub(crate) struct LiteDepth {
    memo: Option<DepthMemo>,
    /// Each pixel's ray through the camera (unnormalized) and its length.
    pixels: Vec<(Vec3, f32)>,
    /// Each pixel's unit ray and limit.
    rays: Vec<(Vec3, f32)>,
    depth: Vec<f32>,
    cast: FrameCast,
    /// The intrinsics and each pixel's ray through them in the camera frame.
    camera_rays: Option<(Intrinsics, Vec<Vec3>)>,
}

/// One robot's lite depth at the pose it was last computed at: every pixel's return within
/// the read range, and the full-range returns of pixels that have sat behind a box. The
/// world is static, so a camera that has not moved sees exactly this again (a hovering
/// UAV, a robot holding at a site).
pub(crate) struct DepthMemo {
    pose: CameraPose,
    read_range_m: f32,
    near: Vec<f32>,
    far: Vec<Option<f32>>,
}

/// Lite mode's depth: a coarse image by ray casts against the world's solid primitives
/// and terrain (walls, rubble and stems occlude as they do), so negative evidence and the
/// height map see what the camera could. The lite detector's boxes are in the full image's
/// pixels.
///
/// Only what the belief reads is cast: returns within `read_range_m` everywhere, and to the
/// sensor's full range behind the detections' boxes (their back-projection); elsewhere a
/// farther return is left out, as no return. The belief's behaviour is the same as with
/// every return (`Belief::integrate` reads nothing else), and rays toward the sky or from
/// a UAV far above stop early.
fn lite_depth(
    world: &World,
    pose: &CameraPose,
    full: &Intrinsics,
    read_range_m: f32,
    detections: &[Detection],
    memory: &mut LiteDepth,
) -> DepthImage {
    let k = full.at_resolution(LITE_DEPTH_PX.0, LITE_DEPTH_PX.1);
    let (w, h) = (k.width_px as usize, k.height_px as usize);
    let eye = pose.position_m();
    let m = pose.world_from_camera.matrix3;
    // Each pixel's ray in the camera frame, worked out once for these intrinsics.
    let (_, camera_rays) = match &mut memory.camera_rays {
        Some(known) if known.0 == k => known,
        stale => stale.insert((
            k,
            (0..w * h)
                .map(|p| {
                    let (u, v) = ((p % w) as f32, (p / w) as f32);
                    pixel_ray_camera(&k, Vec2::new(u + 0.5, v + 0.5))
                })
                .collect(),
        )),
    };
    let camera_rays = &*camera_rays;
    let ray = |p: usize| {
        let d_cam = camera_rays.get(p).copied().unwrap_or(Vec3::Z);
        let d = Vec3::from(m * glam::Vec3A::from(d_cam));
        (d, d.length())
    };
    // z-depth: the range along the unnormalized ray whose z component is 1.
    let cast = |p: usize, limit_m: f32| {
        let (d, len) = ray(p);
        world
            .range_fast(eye, d / len, (80.0 * len).min(limit_m))
            .map_or(0.0, |range_m| range_m / len)
    };
    let read_m = if read_range_m.is_finite() && read_range_m > 0.0 {
        read_range_m + READ_RANGE_MARGIN_M
    } else {
        f32::INFINITY
    };
    let LiteDepth {
        memo,
        pixels,
        rays,
        depth,
        cast: frame,
        ..
    } = memory;
    let memo = match memo {
        Some(m) if m.pose == *pose && m.read_range_m == read_m => m,
        stale => {
            pixels.clear();
            pixels.extend((0..w * h).map(ray));
            rays.clear();
            rays.extend(
                pixels
                    .iter()
                    .map(|(d, len)| (*d / *len, (80.0 * len).min(read_m))),
            );
            let ranges = world.ranges_fast_frame_with(pose, &k, rays, frame);
            // The last memo's allocations, refilled.
            let (mut near, mut far) = stale.take().map(|m| (m.near, m.far)).unwrap_or_default();
            near.clear();
            near.extend(
                ranges
                    .iter()
                    .zip(pixels.iter())
                    .map(|(range_m, (_, len))| range_m.map_or(0.0, |r| r / len)),
            );
            far.clear();
            far.resize(w * h, None);
            stale.insert(DepthMemo {
                pose: *pose,
                read_range_m: read_m,
                near,
                far,
            })
        }
    };
    depth.clone_from(&memo.near);
    let (sx, sy) = (
        w as f32 / full.width_px as f32,
        h as f32 / full.height_px as f32,
    );
    let pixel = |x: f32, n: usize| ((x.max(0.0)) as usize).min(n - 1);
    for det in detections.iter().filter(|d| d.bbox.is_valid()) {
        let b = det.bbox;
        for v in pixel(b.v0 * sy, h)..=pixel(b.v1 * sy, h) {
            for u in pixel(b.u0 * sx, w)..=pixel(b.u1 * sx, w) {
                let p = v * w + u;
                // A return within the read range is the nearest at any range.
                if memo.near[p] == 0.0 {
                    depth[p] = *memo.far[p].get_or_insert_with(|| cast(p, f32::INFINITY));
                }
            }
        }
    }
    DepthImage {
        intrinsics: k,
        pose: *pose,
        depth_m: Arc::from(&depth[..]),
        sigma_k_per_m: 0.0,
    }
}

/// Lite mode's verifier: the calibrated rates applied to what geometry says is there.
fn lite_verify(
    world: &World,
    pose: &CameraPose,
    k: &Intrinsics,
    p: Vec3,
    targets: &[(u32, Vec3, f32, f32, f32)],
    confusers: &[Vec3],
    rng: &mut Rng,
) -> Verdict {
    let rates = VerifierRates::default();
    let eye = pose.position_m();
    for (id, base, height, visible_h, half_size) in targets {
        if base.truncate().distance(p.truncate()) > half_size.max(1.5) {
            continue;
        }
        let top = *base + Vec3::Z * (height - 0.1);
        if !world.line_of_sight_fast(eye, top, Some(*id)) {
            return Verdict::Unsure;
        }
        let px = k.pixel_extent(*visible_h, eye.distance(*base).max(0.1));
        if px < paper::PX_MIN {
            return Verdict::Unsure;
        }
        return if rng.chance(rates.true_confirm) {
            Verdict::Confirmed
        } else {
            Verdict::Rejected
        };
    }
    if confusers
        .iter()
        .any(|c| c.truncate().distance(p.truncate()) < 1.5)
        && rng.chance(rates.fooled)
    {
        return Verdict::Confirmed;
    }
    Verdict::Rejected
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Tier;
    use heroic_robot::perception::PixelBox;

    /// Lite depth cast to a read range keeps every return within it exactly, leaves out
    /// only farther ones, and keeps every return behind a box.
    #[test]
    fn lite_depth_leaves_out_only_returns_beyond_the_read_range() {
        let (_, world) = crate::world::test_world(Tier::Standard, 1);
        let k = Intrinsics::PAPER;
        let ground = world.ground_height_m(Vec2::ZERO);
        let box_px = Detection {
            label: "person".into(),
            bbox: PixelBox {
                u0: 0.0,
                v0: 0.0,
                u1: 200.0,
                v1: 150.0,
            },
            confidence: 0.9,
        };
        let (mut limited_out, mut kept_behind_box) = (0, 0);
        for (eye, yaw, decline) in [
            (Vec3::new(0.0, 0.0, ground + 0.7), 0.3, 0.0),
            (Vec3::new(5.0, -8.0, ground + 0.7), 2.0, 0.2),
            (Vec3::new(0.0, 0.0, ground + 25.0), 0.0, 1.2),
        ] {
            let pose = CameraPose::from_yaw_decline(eye, yaw, decline);
            let full = lite_depth(
                &world,
                &pose,
                &k,
                f32::INFINITY,
                &[],
                &mut LiteDepth::default(),
            );
            let near = lite_depth(&world, &pose, &k, 15.0, &[], &mut LiteDepth::default());
            let boxed = lite_depth(
                &world,
                &pose,
                &k,
                15.0,
                std::slice::from_ref(&box_px),
                &mut LiteDepth::default(),
            );
            let w = full.width() as usize;
            for (p, ((f, n), b)) in full
                .depth_m
                .iter()
                .zip(near.depth_m.iter())
                .zip(boxed.depth_m.iter())
                .enumerate()
            {
                let (u, v) = ((p % w) as u32, (p / w) as u32);
                let range = full
                    .point_at(u, v)
                    .map_or(f32::INFINITY, |q| q.distance(eye));
                if range <= 15.0 + READ_RANGE_MARGIN_M {
                    assert_eq!(f, n, "pixel {p} at {range} m");
                } else {
                    assert_eq!(*n, 0.0, "pixel {p} at {range} m");
                    limited_out += usize::from(*f > 0.0);
                }
                // The box covers the image's top-left quarter (3x3 of the 12x9 pixels).
                if u < 4 && v < 3 {
                    assert_eq!(f, b, "pixel {p} behind the box");
                    kept_behind_box += usize::from(*f > 0.0 && *n == 0.0);
                } else {
                    assert_eq!(n, b, "pixel {p} outside the box");
                }
            }
        }
        assert!(limited_out > 10, "far returns left out: {limited_out}");
        assert!(
            kept_behind_box > 0,
            "far returns kept behind the box: {kept_behind_box}"
        );
    }

    /// A camera that has not moved gets its image again, box pixels included.
    #[test]
    fn a_still_camera_reuses_its_depth() {
        let (_, world) = crate::world::test_world(Tier::Disaster, 2);
        let k = Intrinsics::PAPER;
        let eye = Vec3::new(3.0, 4.0, world.ground_height_m(Vec2::new(3.0, 4.0)) + 0.7);
        let pose = CameraPose::from_yaw_decline(eye, 1.0, 0.1);
        let det = Detection {
            label: "person".into(),
            bbox: PixelBox {
                u0: 300.0,
                v0: 100.0,
                u1: 420.0,
                v1: 300.0,
            },
            confidence: 0.8,
        };
        let mut memo = LiteDepth::default();
        let first = lite_depth(&world, &pose, &k, 13.8, &[], &mut memo);
        let again = lite_depth(
            &world,
            &pose,
            &k,
            13.8,
            std::slice::from_ref(&det),
            &mut memo,
        );
        let fresh = lite_depth(
            &world,
            &pose,
            &k,
            13.8,
            std::slice::from_ref(&det),
            &mut LiteDepth::default(),
        );
        assert_eq!(again.depth_m, fresh.depth_m);
        let moved = CameraPose::from_yaw_decline(eye + Vec3::X, 1.0, 0.1);
        let elsewhere = lite_depth(&world, &moved, &k, 13.8, &[], &mut memo);
        let elsewhere_fresh = lite_depth(&world, &moved, &k, 13.8, &[], &mut LiteDepth::default());
        assert_eq!(elsewhere.depth_m, elsewhere_fresh.depth_m);
        assert_ne!(first.depth_m, elsewhere.depth_m);
    }
}
