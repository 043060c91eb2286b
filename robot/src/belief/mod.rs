//! The evidential belief each robot keeps (paper, Sec. "Evidential Belief"): bearing rays
//! for positive evidence ([`rays`]), a log-odds grid for negative evidence and the ridge
//! ([`grid`]), the blacklist, a context tracker for non-goal classes, and a height map
//! from depth for routing. It is built only from [`Observation`]s.

pub mod blacklist;
pub mod context;
pub mod grid;
pub mod height_map;
pub mod rays;

use glam::{Vec2, Vec3};

pub use blacklist::Blacklist;
pub use context::{ContextObject, ContextTracker};
pub use grid::LogOddsGrid;
pub use height_map::{CellState, HeightMap};
pub use rays::{RayTracker, Track, TrackRay};

use crate::paper;
use crate::perception::{backproject, Observation, PixelBox};

/// Camera pixels between negative-evidence samples, in each axis (in the camera image's
/// pixels; a coarser depth image is sampled proportionally denser in its own pixels).
pub const NEGATIVE_STRIDE: u32 = 2;
/// Camera pixels between height-map samples, in each axis (as [`NEGATIVE_STRIDE`]).
pub const HEIGHT_MAP_STRIDE: u32 = 4;
/// Height-map range from the camera, metres: a UAV hovering 25 m up sees the ground round
/// a site at 25-40 m (the stereo error there, 0.8-2 m a return, is fused away over frames:
/// [`HeightMap`]).
pub const HEIGHT_MAP_RANGE_M: f32 = 40.0;

/// The farthest range at which [`Belief::integrate`] reads a depth return other than
/// those behind its detections' boxes, metres, given its negative-evidence radius: the
/// negative evidence reads to that radius, the height map to [`HEIGHT_MAP_RANGE_M`]. A
/// depth sensor may leave the farther returns out and the belief is none the wiser.
pub fn depth_read_range_m(sensing_radius_m: f32) -> f32 {
    sensing_radius_m.max(HEIGHT_MAP_RANGE_M)
}

/// A stride of `camera_px` camera pixels in the observation's depth image's own pixels
/// (at least 1): a full-resolution depth image keeps it, a coarse one is sampled whole.
fn depth_stride(camera_px: u32, obs: &Observation) -> u32 {
    let scale = obs.depth.width() as f32 / obs.intrinsics.width_px.max(1) as f32;
    ((camera_px as f32 * scale).round() as u32).max(1)
}

/// What one observation changed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Integrated {
    /// Goal rays added to the tracker.
    pub goal_rays: usize,
    /// Goal detections too small for commitment evidence (box below px_min).
    pub below_px_min: usize,
    /// Context detections added.
    pub context: usize,
    /// Cells given negative evidence.
    pub negative_cells: usize,
    /// Detections rejected as malformed.
    pub rejected: usize,
}

/// One robot's belief.
#[derive(Clone, Debug)]
pub struct Belief {
    /// Negative evidence, ridges and the posterior.
    pub grid: LogOddsGrid,
    /// Goal-class ray tracks.
    pub rays: RayTracker,
    /// Rejected sites.
    pub blacklist: Blacklist,
    /// Non-goal classes.
    pub context: ContextTracker,
    /// Heights from depth.
    pub height_map: HeightMap,
    /// Whether depth goes into `height_map` (a robot that never plans a ground route
    /// keeps none).
    pub keeps_height_map: bool,
    /// Half the goal class's smaller horizontal extent, metres (0 for small objects): a
    /// goal detection's depth return off the object's near face is moved this far on along
    /// the ray, toward its centre.
    pub goal_half_depth_m: f32,
    /// The goal's visible height h nu, metres: the miss model reads the detector's curve
    /// at the pixel extent a goal this tall would have (the agent keeps it at its law's).
    pub goal_visible_height_m: f32,
}

impl Belief {
    /// A belief over the search disk (centre, radius R_s), which the operator supplies.
    pub fn new(disk_centre_m: Vec2, disk_radius_m: f32) -> Self {
        Self {
            grid: LogOddsGrid::new(disk_centre_m, disk_radius_m),
            rays: RayTracker::new(),
            blacklist: Blacklist::new(),
            context: ContextTracker::new(),
            height_map: HeightMap::new(disk_centre_m, disk_radius_m + 20.0),
            keeps_height_map: true,
            goal_half_depth_m: 0.0,
            goal_visible_height_m: 1.7,
        }
    }

    /// Folds one observation in: goal detections become rays (and ridges), others context
    /// objects; the depth gives negative evidence out to `sensing_radius_m` and heights
    /// (where the belief keeps a height map).
    pub fn integrate(
        &mut self,
        obs: &Observation,
        goal: &str,
        sensing_radius_m: f32,
        t_s: f32,
    ) -> Integrated {
        let mut out = Integrated::default();
        if !obs.pose.is_valid() || !t_s.is_finite() {
            log::warn!("belief: observation rejected (bad pose or time)");
            out.rejected = obs.detections.len();
            return out;
        }
        for det in &obs.detections {
            if !det.bbox.is_valid() || !det.confidence.is_finite() {
                out.rejected += 1;
                log::warn!("belief: detection with a malformed box rejected");
                continue;
            }
            let Some(bearing) = backproject(det, &obs.intrinsics, &obs.depth) else {
                out.rejected += 1;
                continue;
            };
            if det.label == goal {
                if det.bbox.height_px() < paper::PX_MIN {
                    out.below_px_min += 1;
                }
                // The ridge is the ray belief's pull along a bearing; the ablation without
                // the ray belief keeps only the single-view depth points.
                if !self.rays.is_single_view() {
                    self.grid
                        .ridge(bearing.origin_m, bearing.direction, det.confidence);
                }
                let centre = |p: Vec3| {
                    p + bearing.direction.truncate().normalize_or_zero().extend(0.0)
                        * self.goal_half_depth_m
                };
                let added = self.rays.add(TrackRay {
                    origin_m: bearing.origin_m,
                    direction: bearing.direction,
                    confidence: det.confidence,
                    depth_point_m: bearing.point_m.map(centre),
                    box_height_px: det.bbox.height_px(),
                    t_s,
                });
                out.goal_rays += usize::from(added.is_some());
            } else if let Some(p) = bearing.point_m {
                self.context.add(&det.label, p.truncate(), t_s);
                out.context += 1;
            }
        }
        let to_depth = obs.depth.width() as f32 / obs.intrinsics.width_px.max(1) as f32;
        let goal_boxes: Vec<PixelBox> = obs
            .detections
            .iter()
            .filter(|d| d.label == goal && d.bbox.is_valid())
            .map(|d| PixelBox {
                u0: d.bbox.u0 * to_depth,
                v0: d.bbox.v0 * to_depth,
                u1: d.bbox.u1 * to_depth,
                v1: d.bbox.v1 * to_depth,
            })
            .collect();
        out.negative_cells = self.grid.observe(
            &obs.depth,
            sensing_radius_m,
            depth_stride(NEGATIVE_STRIDE, obs),
            (self.goal_visible_height_m, obs.intrinsics.fy_px),
            &goal_boxes,
        );
        if self.keeps_height_map {
            self.height_map.integrate(
                &obs.depth,
                HEIGHT_MAP_RANGE_M,
                depth_stride(HEIGHT_MAP_STRIDE, obs),
            );
        }
        out
    }

    /// Committable tracks outside the blacklist, most confident first: the leads.
    pub fn leads(&self) -> Vec<&Track> {
        let mut leads: Vec<&Track> = self
            .rays
            .tracks()
            .iter()
            .filter(|t| t.committable())
            .filter(|t| {
                t.position_m()
                    .is_some_and(|p| !self.blacklist.contains(p.truncate()))
            })
            .collect();
        leads.sort_by(|a, b| {
            b.mean_confidence()
                .total_cmp(&a.mean_confidence())
                .then(a.id.cmp(&b.id))
        });
        leads
    }

    /// Rejects a site: blacklists it and drops its tracks.
    pub fn reject_site(&mut self, p: Vec2) {
        self.blacklist.add(p);
        self.rays.forget_near(p, paper::BLACKLIST_RADIUS_M);
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::Vec3;
    use proptest::prelude::*;

    use super::*;
    use crate::camera::CameraPose;
    use crate::camera::Intrinsics;
    use crate::perception::{DepthImage, Detection, PixelBox};

    fn ray_to(origin: Vec3, target: Vec3, noise: Vec3) -> TrackRay {
        TrackRay {
            origin_m: origin,
            direction: (target - origin).normalize() + noise,
            confidence: 0.5,
            depth_point_m: None,
            box_height_px: 40.0,
            t_s: 0.0,
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Rays from several poses at least 5 m apart triangulate to the point within the
        /// stated uncertainty (3 sigma, plus bearing noise).
        #[test]
        fn triangulation_recovers_the_point(
            tx in -30.0f32..30.0, ty in -30.0f32..30.0,
            poses in prop::collection::vec((-40.0f32..40.0, -40.0f32..40.0, 0.5f32..25.0), 2..6),
            noise in prop::collection::vec((-0.01f32..0.01, -0.01f32..0.01, -0.01f32..0.01), 6),
        ) {
            let target = Vec3::new(tx, ty, 0.8);
            let rays: Vec<TrackRay> = poses
                .iter()
                .zip(&noise)
                .map(|((x, y, z), (a, b, c))| ray_to(Vec3::new(*x, *y, *z), target, Vec3::new(*a, *b, *c)))
                .filter(|r| r.origin_m.distance(target) > 3.0)
                .collect();
            prop_assume!(rays.len() >= 2);
            let (p, sigma) = rays::triangulate(&rays);
            if let Some(p) = p {
                if sigma.is_finite() {
                    prop_assert!(p.truncate().distance(target.truncate()) <= 3.0 * sigma + 0.5,
                        "error {} vs sigma {}", p.distance(target), sigma);
                }
            }
        }

        /// However strong, rays from one pose never make a committable track.
        #[test]
        fn a_single_pose_is_never_committable(conf in 0.0f32..1.0, n in 1usize..40, x in -20.0f32..20.0, y in -20.0f32..20.0) {
            let mut tracker = RayTracker::new();
            let origin = Vec3::new(0.0, 0.0, 10.0);
            for k in 0..n {
                let jitter = Vec3::new(0.0, 0.001 * k as f32, 0.0);
                tracker.add(TrackRay { confidence: conf, ..ray_to(origin + jitter, Vec3::new(x, y, 0.0), Vec3::ZERO) });
            }
            prop_assert!(tracker.tracks().iter().all(|t| !t.committable()));
        }

        /// Blacklisted sites never come back as leads.
        #[test]
        fn blacklisted_sites_never_lead(tx in -20.0f32..20.0, ty in -20.0f32..20.0, off in 0.0f32..(paper::BLACKLIST_RADIUS_M - 0.1)) {
            let mut belief = Belief::new(Vec2::ZERO, 40.0);
            let target = Vec3::new(tx, ty, 0.5);
            for (x, y) in [(-25.0, 0.0), (0.0, -25.0), (25.0, 5.0)] {
                belief.rays.add(ray_to(Vec3::new(x, y, 1.0), target, Vec3::ZERO));
            }
            prop_assert!(!belief.leads().is_empty());
            belief.blacklist.add(target.truncate() + Vec2::new(off, 0.0));
            prop_assert!(belief.leads().is_empty());
            // New evidence at the same site stays out too.
            belief.rays.add(ray_to(Vec3::new(-20.0, 20.0, 1.0), target, Vec3::ZERO));
            prop_assert!(belief.leads().is_empty());
        }
    }

    /// A rejected site shuts its own footprint, not a target tracked 5.2 m from it
    /// (regression: with a 6 m radius the farmer of lite farm seed 124, tracked 5.2 m
    /// from a rejected sighting and committable, never led;
    /// tests/regression_blacklist_footprint.rs).
    #[test]
    fn a_track_beside_a_rejected_site_still_leads() {
        let mut belief = Belief::new(Vec2::ZERO, 40.0);
        let target = Vec3::new(0.0, 0.0, 0.5);
        for (x, y) in [(-25.0, 0.0), (0.0, -25.0), (25.0, 5.0)] {
            belief
                .rays
                .add(ray_to(Vec3::new(x, y, 1.0), target, Vec3::ZERO));
        }
        belief.reject_site(Vec2::new(5.2, 0.0));
        let leads = belief.leads();
        assert_eq!(leads.len(), 1, "the track 5.2 m away was dropped");
        let p = leads[0]
            .position_m()
            .expect("a triangulated lead")
            .truncate();
        assert!(p.distance(target.truncate()) < 0.5, "{p}");
        // At the rejected site itself, the same evidence is shut out.
        belief.reject_site(Vec2::new(1.0, 0.0));
        assert!(belief.leads().is_empty());
    }

    /// A flat-ground depth image seen from `pose` (z-depth of the plane z = 0).
    fn ground_depth(pose: CameraPose) -> DepthImage {
        let k = Intrinsics::PAPER.at_resolution(160, 120);
        let mut depth = vec![0.0; (k.width_px * k.height_px) as usize];
        for v in 0..k.height_px {
            for u in 0..k.width_px {
                let ray = pose.ray_world(&k, Vec2::new(u as f32 + 0.5, v as f32 + 0.5));
                if ray.z < -1e-3 {
                    let t = -pose.position_m().z / ray.z;
                    let p = pose.position_m() + ray * t;
                    let z = pose.camera_from_world().transform_point3(p).z;
                    depth[(v * k.width_px + u) as usize] = z;
                }
            }
        }
        DepthImage {
            intrinsics: k,
            pose,
            depth_m: Arc::from(depth),
            sigma_k_per_m: 0.0,
        }
    }

    #[test]
    fn looking_lowers_the_posterior_there_and_raises_the_unobserved_share() {
        let mut grid = LogOddsGrid::new(Vec2::ZERO, 30.0);
        let before = grid.posterior();
        let pose = CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 2.0), 0.0, 0.5);
        let n = grid.observe(&ground_depth(pose), 15.0, 1, (1.7, 600.0), &[]);
        assert!(n > 20, "{n} cells");
        let after = grid.posterior();
        let looked = grid.cell_of(Vec2::new(5.0, 0.0)).unwrap();
        let behind = grid.cell_of(Vec2::new(-10.0, 0.0)).unwrap();
        assert!(after[looked] < before[looked]);
        assert!(after[behind] > before[behind]);
        assert!(grid.unobserved_share() > 0.9);
        assert!(grid.log_odds().iter().all(|l| l.is_finite()));
    }

    /// Cells seen inside a goal detection's box get no miss (paper: a miss is a cell
    /// observed "with no goal detection"; regression: the boxes were ignored).
    #[test]
    fn a_goal_box_is_no_miss() {
        let pose = CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 2.0), 0.0, 0.5);
        let depth = ground_depth(pose);
        let whole = PixelBox {
            u0: 0.0,
            v0: 0.0,
            u1: depth.width() as f32,
            v1: depth.height() as f32,
        };
        let mut grid = LogOddsGrid::new(Vec2::ZERO, 30.0);
        assert_eq!(grid.observe(&depth, 15.0, 1, (1.7, 600.0), &[whole]), 0);
        let left = PixelBox {
            u1: 0.5 * depth.width() as f32,
            ..whole
        };
        let some = grid.observe(&depth, 15.0, 1, (1.7, 600.0), &[left]);
        let all = LogOddsGrid::new(Vec2::ZERO, 30.0).observe(&depth, 15.0, 1, (1.7, 600.0), &[]);
        assert!(some > 0 && some < all, "{some} of {all}");
    }

    #[test]
    fn malformed_input_is_rejected_and_never_leaves_a_nan() {
        let mut belief = Belief::new(Vec2::ZERO, 30.0);
        let pose = CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 2.0), 0.0, 0.5);
        let mut depth = ground_depth(pose);
        // Depth holes and garbage.
        let mut d: Vec<f32> = depth.depth_m.to_vec();
        for (i, x) in d.iter_mut().enumerate() {
            if i % 3 == 0 {
                *x = f32::NAN;
            } else if i % 5 == 0 {
                *x = f32::INFINITY;
            } else if i % 7 == 0 {
                *x = 0.0;
            }
        }
        depth.depth_m = Arc::from(d);
        let bad_boxes = [
            PixelBox {
                u0: 10.0,
                v0: 10.0,
                u1: 10.0,
                v1: 30.0,
            },
            PixelBox {
                u0: f32::NAN,
                v0: 0.0,
                u1: 5.0,
                v1: 5.0,
            },
            PixelBox {
                u0: 50.0,
                v0: 50.0,
                u1: 40.0,
                v1: 60.0,
            },
        ];
        let detections = bad_boxes
            .iter()
            .map(|b| Detection {
                label: "person".into(),
                bbox: *b,
                confidence: 0.9,
            })
            .chain([Detection {
                label: "person".into(),
                bbox: PixelBox {
                    u0: 70.0,
                    v0: 60.0,
                    u1: 80.0,
                    v1: 90.0,
                },
                confidence: f32::NAN,
            }])
            .collect();
        let obs = Observation {
            pose,
            intrinsics: depth.intrinsics,
            detections,
            depth: depth.clone(),
        };
        let r = belief.integrate(&obs, "person", 15.0, 1.0);
        assert_eq!(r.rejected, 4);
        // A NaN pose.
        let mut nan_pose = pose;
        nan_pose.world_from_camera.translation.x = f32::NAN;
        let obs = Observation {
            pose: nan_pose,
            intrinsics: depth.intrinsics,
            detections: Vec::new(),
            depth: DepthImage {
                pose: nan_pose,
                ..depth
            },
        };
        belief.integrate(&obs, "person", 15.0, 2.0);
        // Bad rays.
        assert!(belief
            .rays
            .add(TrackRay {
                origin_m: Vec3::NAN,
                direction: Vec3::X,
                confidence: 0.5,
                depth_point_m: None,
                box_height_px: 40.0,
                t_s: 0.0
            })
            .is_none());
        assert!(belief
            .rays
            .add(TrackRay {
                origin_m: Vec3::ZERO,
                direction: Vec3::ZERO,
                confidence: 0.5,
                depth_point_m: None,
                box_height_px: 40.0,
                t_s: 0.0
            })
            .is_none());
        belief.grid.ridge(Vec3::NAN, Vec3::X, 0.5);
        belief.blacklist.add(Vec2::NAN);
        assert!(belief.grid.log_odds().iter().all(|l| l.is_finite()));
        assert!(belief.grid.posterior().iter().all(|p| p.is_finite()));
        assert!(belief
            .rays
            .tracks()
            .iter()
            .all(|t| t.rays.iter().all(|r| r.origin_m.is_finite())));
    }

    #[test]
    fn the_ridge_is_capped_and_pulls_along_the_bearing() {
        let mut grid = LogOddsGrid::new(Vec2::ZERO, 50.0);
        for _ in 0..100 {
            grid.ridge(Vec3::new(-30.0, 0.0, 1.0), Vec3::X, 0.9);
        }
        let on = grid.cell_of(Vec2::new(0.0, 0.0)).unwrap();
        let off = grid.cell_of(Vec2::new(0.0, 20.0)).unwrap();
        assert!((grid.log_odds()[on] - grid::RIDGE_CAP).abs() < 1e-4);
        assert!(grid.log_odds()[off].abs() < 1e-6);
        let near = grid.cell_of(Vec2::new(-29.0, 0.0)).unwrap();
        assert_eq!(grid.log_odds()[near], 0.0, "the ridge starts 3 m out");
    }
}
