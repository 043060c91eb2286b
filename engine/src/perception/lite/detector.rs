//! The lite detector: the same calibration computed from geometry, without rendering.
//! Visibility comes from parry ray casts to points along each candidate's height; the
//! pixel extent from the camera model. It reads the scene on the world's side of the
//! detector boundary, exactly where the renderer would, and draws from the rendered
//! detector's pools: the calibration's response on every named object in view, and a
//! background phantom on any object in view (the [`LiteCatalog`]'s named and unnamed
//! parts), as far as the renderer draws.

use glam::{Vec2, Vec3};

use super::catalog::{Entry, Index, LiteCatalog};
use crate::camera::project_camera;
use crate::camera::Intrinsics;
use crate::perception::calibration::{self, Vocabulary, BACKGROUND_PHANTOM_RATE};
use crate::perception::rendered::{BACKGROUND_MIN_PX, MIN_SEGMENT_PIXELS};
use crate::perception::{Detection, PixelBox};
use crate::render::{CameraPose, RenderConfig};
use crate::rng::Rng;
use crate::world::{Sight, World};

/// Sample points up each candidate's height.
const HEIGHT_SAMPLES: usize = 6;

/// The calibrated detector on geometry.
pub struct LiteDetector {
    catalog: LiteCatalog,
    vocabulary: Vocabulary,
    rng: Rng,
    /// Candidates farther than this are not considered, metres (the renderer's range).
    pub max_range_m: f32,
    scratch: Vec<u32>,
    /// The last frame's visible boxes (catalog entry, box) and the camera they were seen
    /// from: the world is static, so a camera that has not moved sees the same boxes, and
    /// only the calibration's draws are made again.
    seen: Option<Box<Seen>>,
}

/// Whether a frame's sight lines try the last blocker first (what a detector does) or
/// are each cast in full (what the tests compare it with).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shadows {
    Kept,
    #[cfg_attr(not(test), expect(dead_code, reason = "the tests' full casts"))]
    Cast,
}

/// Which part of the catalog a frame's visibility is computed for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    /// The objects the vocabulary names (every frame).
    Named,
    /// The rest (only for a background phantom).
    Unnamed,
}

/// What a camera saw of the catalog's named part: each visible entry's box.
struct Seen {
    pose: CameraPose,
    intrinsics: Intrinsics,
    max_range_m: f32,
    boxes: Vec<(u32, PixelBox)>,
}

impl LiteDetector {
    /// A lite detector over `catalog`.
    pub fn new(catalog: LiteCatalog, vocabulary: Vocabulary, rng: Rng) -> Self {
        Self {
            catalog,
            vocabulary,
            rng,
            max_range_m: RenderConfig::default().max_range_m,
            scratch: Vec::new(),
            seen: None,
        }
    }

    /// Detects from `pose` for goal `goal`, with visibility from `world`'s ray casts
    /// (`world` is the scene's, static: a camera that has not moved since the last call
    /// reuses what it saw then).
    pub fn detect(
        &mut self,
        world: &World,
        pose: &CameraPose,
        intrinsics: &Intrinsics,
        goal: &str,
    ) -> Vec<Detection> {
        let mut out = Vec::new();
        if !pose.is_valid() {
            log::warn!("lite detector: camera pose rejected");
            return out;
        }
        let image = (intrinsics.width_px as f32, intrinsics.height_px as f32);
        let seen = match self.seen.take() {
            Some(seen)
                if seen.pose == *pose
                    && seen.intrinsics == *intrinsics
                    && seen.max_range_m == self.max_range_m =>
            {
                seen
            }
            stale => {
                // The last frame's allocation, refilled.
                let mut boxes = stale.map(|s| s.boxes).unwrap_or_default();
                self.visible_boxes(
                    Part::Named,
                    world,
                    pose,
                    intrinsics,
                    Shadows::Kept,
                    &mut boxes,
                );
                Box::new(Seen {
                    pose: *pose,
                    intrinsics: *intrinsics,
                    max_range_m: self.max_range_m,
                    boxes,
                })
            }
        };
        // The rendered detector's pools: the calibration's response on each named object
        // in view (a segment of at least MIN_SEGMENT_PIXELS there: here its box's area),
        // then perhaps one background phantom on any object in view, not of the goal
        // class, at least BACKGROUND_MIN_PX tall, in instance id order.
        let mut others: Vec<(u32, PixelBox)> = Vec::new();
        for &(k, tight) in &seen.boxes {
            let Some(e) = self.catalog.named.entries.get(k as usize) else {
                continue;
            };
            if e.label != goal && tight.height_px() >= BACKGROUND_MIN_PX {
                others.push((e.id, tight));
            }
            if tight.width_px() * tight.height_px() < MIN_SEGMENT_PIXELS {
                continue;
            }
            calibration::respond(
                &self.vocabulary,
                &mut self.rng,
                goal,
                &e.label,
                tight,
                image,
                &mut out,
            );
        }
        self.seen = Some(seen);
        if self.rng.chance(BACKGROUND_PHANTOM_RATE) {
            let mut unnamed = Vec::new();
            self.visible_boxes(
                Part::Unnamed,
                world,
                pose,
                intrinsics,
                Shadows::Kept,
                &mut unnamed,
            );
            others.extend(unnamed.into_iter().filter_map(|(k, tight)| {
                let e = self.catalog.unnamed.entries.get(k as usize)?;
                (tight.height_px() >= BACKGROUND_MIN_PX).then_some((e.id, tight))
            }));
            others.sort_by_key(|(id, _)| *id);
            if let Some(&(_, tight)) = self.rng.pick(&others) {
                out.push(calibration::phantom_on(&mut self.rng, goal, tight, image));
            }
        }
        out
    }

    /// The instance id and visible box of every named catalog object (goal classes,
    /// confusers, context) in view from `pose`: what the detector answers for, before the
    /// calibration's draws (the lite verifier's frame, and the evaluation's truth for lite
    /// mode; no random draw is made). The boxes of the last [`Self::detect`] are reused
    /// when it was called from the same camera, as the verifier's call is.
    pub fn visible_objects(
        &mut self,
        world: &World,
        pose: &CameraPose,
        intrinsics: &Intrinsics,
    ) -> Vec<(u32, PixelBox)> {
        let same_camera = |s: &&Seen| {
            s.pose == *pose && s.intrinsics == *intrinsics && s.max_range_m == self.max_range_m
        };
        let mut boxes = Vec::new();
        match self.seen.as_deref().filter(same_camera) {
            Some(seen) => boxes.clone_from(&seen.boxes),
            None if pose.is_valid() => self.visible_boxes(
                Part::Named,
                world,
                pose,
                intrinsics,
                Shadows::Kept,
                &mut boxes,
            ),
            None => {}
        }
        boxes
            .into_iter()
            .filter_map(|(k, b)| Some((self.catalog.named.entries.get(k as usize)?.id, b)))
            .collect()
    }

    /// Each candidate's visible box from `pose` in catalog `part`, into `boxes` (its index
    /// there, its box): the projection of the visible slab of its bounds, where any of it
    /// is visible and big enough to report.
    fn visible_boxes(
        &mut self,
        part: Part,
        world: &World,
        pose: &CameraPose,
        intrinsics: &Intrinsics,
        shadows: Shadows,
        boxes: &mut Vec<(u32, PixelBox)>,
    ) {
        boxes.clear();
        let eye = pose.position_m();
        let image = (intrinsics.width_px as f32, intrinsics.height_px as f32);
        // Every point of this frame is projected through the same inverse pose.
        let camera_from_world = pose.camera_from_world();
        let project = |p: Vec3| project_camera(intrinsics, camera_from_world.transform_point3(p));
        let index: &Index = match part {
            Part::Named => &self.catalog.named,
            Part::Unnamed => &self.catalog.unnamed,
        };
        let mut candidates = std::mem::take(&mut self.scratch);
        index.near(eye.truncate(), self.max_range_m, &mut candidates);
        let mut blocker = None;
        for &k in &candidates {
            let Some(e) = index.entries.get(k as usize) else {
                continue;
            };
            if !may_show(&project, intrinsics, e, image) {
                continue;
            }
            let look = Look {
                world,
                eye,
                image,
                shadows,
            };
            let Some((lowest, highest)) = visible_samples(look, &project, e, &mut blocker) else {
                continue;
            };
            let step = e.height_m / HEIGHT_SAMPLES as f32;
            // The sample's height minus half a step, in the same float operations as
            // ever, so boxes (and event logs) stay bit for bit what they were.
            let z_lo = step * (lowest as f32 + 0.5) - 0.5 * step;
            let z_hi = step * (highest as f32 + 0.5) + 0.5 * step;
            // The box is the projection of the visible slab of the object's bounds: its
            // height from the side, its footprint from above.
            let (tight, _) = box_of(&project, e, z_lo, z_hi, image);
            if !tight.is_valid() {
                continue;
            }
            boxes.push((k, tight));
        }
        self.scratch = candidates;
    }
}

/// What one frame's sight lines need: the world, the eye (world frame, metres), the image
/// size in pixels and whether the last blocker is tried first.
#[derive(Clone, Copy)]
struct Look<'a> {
    world: &'a World,
    eye: Vec3,
    image: (f32, f32),
    shadows: Shadows,
}

/// Whether an entry could give a box worth casting for: its centre projects near the
/// image, and it is not too small to report even if wholly visible.
fn may_show(
    project: &impl Fn(Vec3) -> Option<(Vec2, f32)>,
    intrinsics: &Intrinsics,
    e: &Entry,
    image: (f32, f32),
) -> bool {
    let centre = e.base_m + Vec3::Z * (0.5 * e.height_m);
    let Some((c_px, z)) = project(centre) else {
        return false;
    };
    let margin = intrinsics.fx_px * (e.half_width_m + e.height_m) / z;
    if c_px.x < -margin
        || c_px.y < -margin
        || c_px.x > image.0 + margin
        || c_px.y > image.1 + margin
    {
        return false;
    }
    // Too small to report even if wholly visible: no box it could give reaches the
    // calibration's smallest, so its visibility is not cast (the visible slab's box
    // lies inside the whole object's when every corner is in front of the camera).
    let (whole, all_in_front) = box_of(project, e, 0.0, e.height_m, image);
    !(all_in_front && whole.height_px() < calibration::MIN_BOX_PX - 0.01)
}

/// The lowest and highest visible of an entry's samples up its axis (`None`: none is),
/// from `look`'s eye: the visible part of its height, the lowest visible sample from
/// below, the highest from above (the ones between do not change it, so they are not
/// cast). `blocker` is the last primitive that blocked a sight line from this eye.
fn visible_samples(
    look: Look<'_>,
    project: &impl Fn(Vec3) -> Option<(Vec2, f32)>,
    e: &Entry,
    blocker: &mut Option<u32>,
) -> Option<(usize, usize)> {
    let Look {
        world,
        eye,
        image,
        shadows,
    } = look;
    let step = e.height_m / HEIGHT_SAMPLES as f32;
    let point = |s: usize| e.base_m + Vec3::Z * (step * (s as f32 + 0.5));
    // The last primitive that blocked a sight line from this eye is tried first
    // (one wall hides many samples and objects), where it lies clear of this
    // object: then it blocks a line it meets, as the cast would find.
    let (bottom, top) = (point(0), point(HEIGHT_SAMPLES - 1));
    let shadow_of = |b: Option<u32>| {
        b.filter(|_| shadows == Shadows::Kept)
            .filter(|p| world.clear_of(*p, e.id, bottom, top))
    };
    let mut shadow = shadow_of(*blocker);
    let mut visible = |s: usize| {
        let p = point(s);
        let on_image = project(p)
            .is_some_and(|(px, _)| px.x >= 0.0 && px.y >= 0.0 && px.x < image.0 && px.y < image.1);
        if !on_image || shadow.is_some_and(|b| world.sight_blocked_by(b, eye, p)) {
            return false;
        }
        match world.sight_fast(eye, p, Some(e.id)) {
            Sight::Clear => true,
            Sight::Terrain => false,
            Sight::Object { primitive } => {
                *blocker = Some(primitive);
                shadow = shadow_of(*blocker);
                false
            }
        }
    };
    let lowest = (0..HEIGHT_SAMPLES).find(|s| visible(*s))?;
    let highest = (lowest + 1..HEIGHT_SAMPLES)
        .rev()
        .find(|s| visible(*s))
        .unwrap_or(lowest);
    Some((lowest, highest))
}

/// The image box of the corners in front of the camera of an entry's bounds between
/// heights `z_lo` and `z_hi` above its base, clamped to the image, and whether every corner
/// was in front.
fn box_of(
    project: &impl Fn(Vec3) -> Option<(Vec2, f32)>,
    e: &Entry,
    z_lo: f32,
    z_hi: f32,
    image: (f32, f32),
) -> (PixelBox, bool) {
    let (mut lo, mut hi) = (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY));
    let mut all_in_front = true;
    let w = e.half_width_m;
    for (dx, dy, z) in [
        (-w, -w, z_lo),
        (w, -w, z_lo),
        (-w, w, z_lo),
        (w, w, z_lo),
        (-w, -w, z_hi),
        (w, -w, z_hi),
        (-w, w, z_hi),
        (w, w, z_hi),
    ] {
        match project(e.base_m + Vec3::new(dx, dy, z)) {
            Some((px, _)) => {
                lo = lo.min(px);
                hi = hi.max(px);
            }
            None => all_in_front = false,
        }
    }
    let clamped = PixelBox {
        u0: lo.x.max(0.0),
        v0: lo.y.max(0.0),
        u1: hi.x.min(image.0),
        v1: hi.y.min(image.1),
    };
    (clamped, all_in_front)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Tier;

    /// A camera that has not moved is answered from the boxes it saw: the same detections
    /// (calibration draws included) as a detector that looks afresh every frame.
    #[test]
    fn a_still_camera_detects_what_a_fresh_look_would() {
        let (scene, world) = crate::world::test_world(Tier::Disaster, 2);
        let Ok(vocabulary) = Vocabulary::builtin() else {
            panic!("vocabulary");
        };
        let catalog = LiteCatalog::new(&scene, &vocabulary);
        let rng = || Rng::new(7, "lite test");
        let mut remembering = LiteDetector::new(catalog.clone(), vocabulary.clone(), rng());
        let mut fresh = LiteDetector::new(catalog, vocabulary, rng());
        let Some(target) = scene.primary_target() else {
            panic!("target");
        };
        let goal = target.label.clone();
        let k = Intrinsics::PAPER;
        let mut seen = 0;
        for n in 0..12 {
            let yaw = n as f32 * 0.5;
            let from = target.position_xy() - Vec2::from_angle(yaw) * (4.0 + n as f32);
            let eye = from.extend(world.ground_height_m(from) + 0.7);
            let pose = CameraPose::from_yaw_decline(eye, yaw, 0.1);
            for _ in 0..3 {
                let a = remembering.detect(&world, &pose, &k, &goal);
                fresh.seen = None;
                assert_eq!(a, fresh.detect(&world, &pose, &k, &goal), "pose {n}");
                seen += a.len();
            }
        }
        assert!(seen > 10, "{seen} detections");
    }

    /// Trying the last blocker first changes no box: every tier, cameras low and high,
    /// the same boxes as casting every sight line in full.
    #[test]
    fn the_shadow_of_the_last_blocker_hides_what_a_full_cast_hides() {
        let Ok(vocabulary) = Vocabulary::builtin() else {
            panic!("vocabulary");
        };
        let k = Intrinsics::PAPER;
        let mut rng = Rng::new(8, "shadow test");
        for tier in Tier::ALL {
            let (scene, world) = crate::world::test_world(tier, 4);
            let mut detector = LiteDetector::new(
                LiteCatalog::new(&scene, &vocabulary),
                vocabulary.clone(),
                rng.clone(),
            );
            let (mut kept, mut cast) = (Vec::new(), Vec::new());
            let mut seen = 0;
            for n in 0..60 {
                let xy = rng.in_disk(scene.search_disk.radius_m) + scene.search_disk.centre_m;
                let up = if n % 3 == 0 {
                    rng.range(6.0, 25.0)
                } else {
                    0.7
                };
                let eye = xy.extend(world.ground_height_m(xy) + up);
                let decline = if up > 1.0 {
                    rng.range(0.3, 1.2)
                } else {
                    rng.range(-0.1, 0.2)
                };
                let pose = CameraPose::from_yaw_decline(
                    eye,
                    rng.range(-std::f32::consts::PI, std::f32::consts::PI),
                    decline,
                );
                for part in [Part::Named, Part::Unnamed] {
                    detector.visible_boxes(part, &world, &pose, &k, Shadows::Kept, &mut kept);
                    detector.visible_boxes(part, &world, &pose, &k, Shadows::Cast, &mut cast);
                    assert_eq!(kept, cast, "{tier}: pose {n} {part:?}");
                    seen += kept.len();
                }
            }
            assert!(seen > 20, "{tier}: {seen} boxes");
        }
    }
}
