//! The calibration report (issue 15, Sec. 4): the detector statistics the paper states
//! (Sec. "Observation Model"), measured on frames along real HEROIC missions in either
//! perception mode. Each reflex tick the mission's sensing is tapped from outside: both
//! robots' camera poses and detections, and (full mode) the frames it rendered; the depth
//! the robots were handed is rebuilt from the same inputs (the depth sensor's noise is a
//! pure function of the frame; lite depth of the pose, the read range and the boxes).
//! Truth is the evaluation's: the instance ids per pixel in full mode, the lite catalog in
//! lite mode.

use std::time::Instant;

use heroic_robot::camera::{CameraPose, Intrinsics};
use heroic_robot::perception::{backproject, DepthImage, Detection, PixelBox};

use super::calibrate_stats::{drawn_from, median, ray_planar_m, ray_to_box_m, EtaBins, TargetBox};
use super::pool::run_queued;
use crate::agent::Method;
use crate::error::Result;
use crate::mission::{Mission, MissionConfig, Mode};
use crate::perception::lite::{lite_depth, LiteDepth};
use crate::perception::{camera_poses, segments, sense, DepthNoise, Frame, Gpu};
use crate::perception::{LiteCatalog, LiteDetector, Vocabulary};
use crate::rng::Rng;
use crate::scene::{Entity, Scene, Tier};
use crate::world::World;

/// True goal detections count toward the depth error only beyond this slant range, metres
/// (the paper: "beyond a range of 10 m").
pub const FAR_RANGE_M: f32 = 10.0;

/// What one mode's missions measured.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CalibrationStats {
    /// Missions run.
    pub missions: u32,
    /// Robot frames tapped (two per reflex tick).
    pub frames: u64,
    /// Simulated seconds, summed over the missions.
    pub sim_s: f32,
    /// eta(px): goal objects in view and detected, by true pixel extent.
    pub eta: EtaBins,
    /// Goal-class detections.
    pub goal_detections: u32,
    /// Of which on no true target.
    pub phantoms: u32,
    /// Planar distance of true goal detections' depth points to the target's position, for
    /// detections from farther than [`FAR_RANGE_M`] from it, metres.
    pub far_depth_error_m: Vec<f32>,
    /// True goal detections beyond [`FAR_RANGE_M`] whose box had no depth.
    pub far_without_depth: u32,
    /// 3D closest approach of true goal detections' bearing rays to the vertical axis
    /// through the target's position (the scorer's point), metres.
    pub ray_axis_m: Vec<f32>,
    /// The same to the target's body (its upright box; 0 where the ray passes through).
    pub ray_body_m: Vec<f32>,
    /// Planar closest approach of those rays' ground tracks to the target's position, m.
    pub ray_planar_m: Vec<f32>,
    /// Wall seconds the missions took (summed over the workers' missions).
    pub wall_s: f64,
}

impl CalibrationStats {
    /// Goal-class phantoms per mission.
    pub fn phantoms_per_mission(&self) -> f32 {
        self.phantoms as f32 / self.missions.max(1) as f32
    }

    /// Goal-class phantoms per simulated minute.
    pub fn phantoms_per_minute(&self) -> f32 {
        60.0 * self.phantoms as f32 / self.sim_s.max(1e-3)
    }

    /// The median far-range depth error, metres.
    pub fn median_far_depth_error_m(&self) -> Option<f32> {
        median(&self.far_depth_error_m)
    }

    /// The median 3D closest approach of bearing rays to the target's axis, metres.
    pub fn median_ray_axis_m(&self) -> Option<f32> {
        median(&self.ray_axis_m)
    }

    /// The median 3D closest approach of bearing rays to the target's body, metres.
    pub fn median_ray_body_m(&self) -> Option<f32> {
        median(&self.ray_body_m)
    }

    /// The median planar closest approach of bearing rays, metres.
    pub fn median_ray_planar_m(&self) -> Option<f32> {
        median(&self.ray_planar_m)
    }

    /// Adds another run's measurements.
    pub fn merge(&mut self, other: &CalibrationStats) {
        self.missions += other.missions;
        self.frames += other.frames;
        self.sim_s += other.sim_s;
        self.eta.merge(&other.eta);
        self.goal_detections += other.goal_detections;
        self.phantoms += other.phantoms;
        self.far_depth_error_m
            .extend_from_slice(&other.far_depth_error_m);
        self.far_without_depth += other.far_without_depth;
        self.ray_axis_m.extend_from_slice(&other.ray_axis_m);
        self.ray_body_m.extend_from_slice(&other.ray_body_m);
        self.ray_planar_m.extend_from_slice(&other.ray_planar_m);
        self.wall_s += other.wall_s;
    }

    /// Scores one robot frame: the goal objects in view (`objects`: instance id and true
    /// visible box), the detections on it and the depth the robot was handed.
    pub fn add_frame(&mut self, scene: &Scene, goal: &str, frame: &TappedFrame<'_>) {
        self.frames += 1;
        let goal_objects: Vec<(&Entity, PixelBox)> = frame
            .objects
            .iter()
            .filter_map(|(id, b)| Some((scene.entity(*id)?, *b)))
            .filter(|(e, _)| e.label == goal)
            .collect();
        let goal_dets: Vec<&Detection> = frame
            .detections
            .iter()
            .filter(|d| d.label == goal)
            .collect();
        for (_, tight) in &goal_objects {
            let seen = goal_dets.iter().any(|d| drawn_from(*tight, d.bbox));
            self.eta.add(tight.height_px(), seen);
        }
        let is_target = |e: &Entity| scene.truth.target_ids.contains(&e.id);
        for d in goal_dets {
            self.goal_detections += 1;
            // The target it was drawn on: the tightest goal object it could come from.
            let on = goal_objects
                .iter()
                .filter(|(e, tight)| is_target(e) && drawn_from(*tight, d.bbox))
                .min_by(|a, b| area(a.1).total_cmp(&area(b.1)));
            match on {
                Some((target, _)) => self.add_true(target, d, frame.depth),
                None => self.phantoms += 1,
            }
        }
    }

    /// A true goal detection of `target`: its bearing ray and (far) depth point.
    fn add_true(&mut self, target: &Entity, d: &Detection, depth: &DepthImage) {
        let Some(bearing) = backproject(d, &Intrinsics::PAPER, depth) else {
            return;
        };
        let body = TargetBox {
            base_m: target.position_m,
            yaw_rad: target.yaw_rad,
            half_xy_m: 0.5 * target.size_m.truncate(),
            height_m: target.height_m(),
        };
        // The scorer's point: the vertical axis through the target's position.
        let axis = TargetBox {
            half_xy_m: glam::Vec2::ZERO,
            ..body
        };
        let (o, d) = (bearing.origin_m, bearing.direction);
        self.ray_axis_m.push(ray_to_box_m(o, d, &axis));
        self.ray_body_m.push(ray_to_box_m(o, d, &body));
        self.ray_planar_m.push(ray_planar_m(o, d, &axis));
        if axis.distance_m(o) > FAR_RANGE_M {
            match bearing.point_m {
                Some(p) => self
                    .far_depth_error_m
                    .push(axis.planar_distance_m(p.truncate())),
                None => self.far_without_depth += 1,
            }
        }
    }
}

fn area(b: PixelBox) -> f32 {
    b.width_px() * b.height_px()
}

/// One robot frame as the report reads it.
pub struct TappedFrame<'a> {
    /// Every object in view that the truth knows: instance id and visible box.
    pub objects: &'a [(u32, PixelBox)],
    /// The detector's output.
    pub detections: &'a [Detection],
    /// The depth image the robot was handed.
    pub depth: &'a DepthImage,
}

/// How the report runs its missions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CalibrationRun {
    /// The method whose missions are tapped.
    pub method: Method,
    /// Each mission stops at this simulated time if it has not ended, seconds.
    pub sim_cap_s: f32,
    /// Worker threads for lite missions (full missions run one at a time on the GPU).
    pub workers: usize,
}

/// Measures `mode` on `tier`'s `seeds`; full mode renders on `gpu` (or a new device).
pub fn calibrate(
    tier: Tier,
    seeds: &[u64],
    mode: Mode,
    run: CalibrationRun,
    gpu: Option<&Gpu>,
) -> Result<CalibrationStats> {
    let one = |seed: &u64| mission_stats(Scene::generate(tier, *seed)?, mode, run, gpu);
    let results = match mode {
        Mode::Lite => run_queued(seeds, run.workers, one),
        Mode::Full => seeds.iter().map(one).collect(),
    };
    let mut stats = CalibrationStats::default();
    for r in results {
        stats.merge(&r?);
    }
    Ok(stats)
}

/// One mission's measurements, tapped each reflex tick until it ends or reaches the cap.
fn mission_stats(
    scene: Scene,
    mode: Mode,
    run: CalibrationRun,
    gpu: Option<&Gpu>,
) -> Result<CalibrationStats> {
    let started = Instant::now();
    let config = MissionConfig {
        method: run.method,
        ..MissionConfig::default()
    };
    let period_steps = ((config.reflex_period_s / config.dt_s).round() as u64).max(1);
    let mut truth = Truth::new(&scene, mode)?;
    let mut mission = Mission::new(scene.clone(), config, mode, gpu)?;
    let goal = mission.goal().to_string();
    let mut stats = CalibrationStats {
        missions: 1,
        ..CalibrationStats::default()
    };
    let (mut steps, mut ticks, mut events) = (0u64, 0u64, Vec::new());
    let read_range = |m: &Mission| m.agents().map(|a| a.depth_read_range_m());
    let mut read_range_m = read_range(&mission);
    while !mission.done() && mission.t_s() < run.sim_cap_s {
        mission.step(&mut events)?;
        events.clear();
        steps += 1;
        if steps.is_multiple_of(period_steps) {
            ticks += 1;
            let poses = camera_poses(mission.uav(), mission.ugv());
            let detections = mission.last_detections();
            for i in 0..2 {
                let tapped = truth.frame(
                    &mission,
                    i,
                    ticks,
                    &poses[i],
                    read_range_m[i],
                    detections[i],
                );
                let Some((objects, depth)) = tapped else {
                    continue;
                };
                let frame = TappedFrame {
                    objects: &objects,
                    detections: detections[i],
                    depth: &depth,
                };
                stats.add_frame(&scene, &goal, &frame);
            }
        }
        read_range_m = read_range(&mission);
    }
    stats.sim_s = mission.t_s();
    stats.wall_s = started.elapsed().as_secs_f64();
    Ok(stats)
}

/// Where the report's truth and depth come from, per mode.
enum Truth {
    /// The mission's rendered frames (instance ids per pixel) and the depth sensor.
    Full { noise: DepthNoise },
    /// The lite catalog on the scene's world, and each robot's lite depth.
    Lite {
        world: Box<World>,
        detector: Box<LiteDetector>,
        depth: Box<[LiteDepth; 2]>,
    },
}

impl Truth {
    fn new(scene: &Scene, mode: Mode) -> Result<Self> {
        Ok(match mode {
            Mode::Full => Self::Full {
                noise: DepthNoise::default(),
            },
            Mode::Lite => {
                let vocabulary = Vocabulary::builtin()?;
                let catalog = LiteCatalog::new(scene, &vocabulary);
                Self::Lite {
                    world: Box::new(World::from_scene(scene)?),
                    detector: Box::new(LiteDetector::new(
                        catalog,
                        vocabulary,
                        Rng::new(0, "calibration truth"),
                    )),
                    depth: Box::default(),
                }
            }
        })
    }

    /// Robot `i`'s objects in view and depth at reflex tick `tick` (1-based); `None` where
    /// full mode left no frame.
    fn frame(
        &mut self,
        mission: &Mission,
        i: usize,
        tick: u64,
        pose: &CameraPose,
        read_range_m: f32,
        detections: &[Detection],
    ) -> Option<(Vec<(u32, PixelBox)>, DepthImage)> {
        match self {
            Self::Full { noise } => {
                let frame = mission.last_frames().get(i)?;
                // The stage numbers frames 1, 2, ... UAV then UGV each tick.
                let depth = sense(frame, noise, 2 * (tick - 1) + i as u64 + 1);
                Some((full_objects(frame), depth))
            }
            Self::Lite {
                world,
                detector,
                depth,
            } => {
                let k = Intrinsics::PAPER;
                let objects = detector.visible_objects(world, pose, &k);
                let d = lite_depth(world, pose, &k, read_range_m, detections, &mut depth[i]);
                Some((objects, d))
            }
        }
    }
}

/// Every instance in a rendered frame with its tight box, as the detector saw it.
fn full_objects(frame: &Frame) -> Vec<(u32, PixelBox)> {
    segments(frame, 0)
        .iter()
        .map(|s| {
            let b = PixelBox {
                u0: s.u0 as f32,
                v0: s.v0 as f32,
                u1: s.u1 as f32,
                v1: s.v1 as f32,
            };
            (s.id, b)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small lite run: every statistic finite and in a plausible range, and the counts
    /// consistent with each other.
    #[test]
    fn a_small_lite_run_gives_plausible_statistics() {
        let run = CalibrationRun {
            method: Method::Heroic,
            sim_cap_s: 200.0,
            workers: 2,
        };
        let mut all = CalibrationStats::default();
        for tier in [Tier::Standard, Tier::Disaster] {
            let Ok(stats) = calibrate(tier, &[0, 1], Mode::Lite, run, None) else {
                panic!("{tier}: calibration failed");
            };
            assert_eq!(stats.missions, 2);
            assert!(stats.sim_s > 0.0 && stats.sim_s <= 2.0 * 200.0 + 1.0);
            // Two robot frames a reflex second.
            assert!(
                stats.frames as f32 >= 1.9 * stats.sim_s,
                "{tier}: {stats:?}"
            );
            assert!(stats.phantoms <= stats.goal_detections);
            all.merge(&stats);
        }
        let in_view: u32 = all.eta.in_view.iter().sum();
        assert!(in_view > 50, "{in_view} goal objects in view");
        for b in 0..5 {
            if let Some(r) = all.eta.rate(b) {
                assert!((0.0..=1.0).contains(&r));
            }
        }
        // Reliable when large, near chance when small (the calibration's eta).
        let big = all.eta.rate(4).unwrap_or(0.0);
        assert!(big > 0.8, "eta >= 50 px: {big}");
        let phantoms = all.phantoms_per_mission();
        assert!(phantoms.is_finite() && phantoms > 0.5 && phantoms < 200.0);
        let ray = all.median_ray_axis_m().unwrap_or(f32::NAN);
        assert!(ray.is_finite() && (0.0..20.0).contains(&ray), "ray {ray}");
        let body = all.median_ray_body_m().unwrap_or(f32::NAN);
        assert!(body <= ray + 1e-3, "body {body} ray {ray}");
        let depth = all.median_far_depth_error_m().unwrap_or(f32::NAN);
        assert!(
            depth.is_finite() && (0.0..100.0).contains(&depth),
            "depth {depth}"
        );
        assert_eq!(all.ray_axis_m.len(), all.ray_planar_m.len());
    }
}
