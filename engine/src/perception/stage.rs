//! The sensing stage the mission calls once a reflex tick for both robots, per mode: full
//! (render both cameras, detect on the frames, sense depth, verify on the robot's own
//! frame) or lite (the same calibration from geometry: [`crate::perception::lite`]).

use std::sync::Arc;

use glam::Vec3;

use heroic_robot::camera::{CameraPose, Intrinsics};
use heroic_robot::perception::{DepthImage, Detection, Verdict};

use crate::error::{EngineError, Result};
use crate::perception::calibration::Vocabulary;
use crate::perception::lite::{lite_depth, LiteCatalog, LiteDepth, LiteDetector, LiteVerifier};
use crate::perception::verifier::VerifierRates;
use crate::perception::{
    sense, CalibratedVerifier, ClassMap, DepthNoise, Detector, RenderedDetector, Verifier,
};
use crate::render::{Frame, Gpu, RenderConfig, Renderer};
use crate::rng::Rng;
use crate::scene::Scene;
use crate::world::World;

/// Full (rendered) or lite (analytic) perception.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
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

/// Both robots' detector stage, UAV first: one per mission, its streams seeded by it.
pub enum SensingStage {
    /// Rendered frames.
    Full(Box<FullSensing>),
    /// Geometry.
    Lite(Box<LiteSensing>),
}

/// The full stage: the renderer, and each robot's rendered-frame detector and verifier.
pub struct FullSensing {
    renderer: Renderer,
    detectors: [RenderedDetector; 2],
    verifiers: [Box<dyn Verifier + Send>; 2],
    noise: DepthNoise,
    /// The depth noise's stream key (each frame's noise is keyed by it and the frame's
    /// number, so two scenes never share a noise field).
    noise_key: u64,
    frames: u64,
    /// Shared, so a recorder's encoder thread can take them without a copy.
    last: Vec<Arc<Frame>>,
}

/// The lite stage: each robot's lite detector and depth, and the shared lite verifier.
pub struct LiteSensing {
    detectors: [LiteDetector; 2],
    verifier: LiteVerifier,
    intrinsics: Intrinsics,
    /// Each robot's depth at the pose it was last computed at, and its memory.
    depth: [LiteDepth; 2],
    /// Each robot's camera at its last frame: the frame a verifier request made on it
    /// is about.
    last_pose: [Option<CameraPose>; 2],
}

impl SensingStage {
    /// Puts `verifiers` (UAV first) in place of the calibrated ones: a vision model
    /// ([`crate::perception::vlm::VlmVerifier`]) or a replay's recorded verdicts. Full mode
    /// only: lite mode has no frames to show a model.
    pub fn set_verifiers(&mut self, verifiers: [Box<dyn Verifier + Send>; 2]) -> Result<()> {
        match self {
            Self::Full(full) => {
                full.verifiers = verifiers;
                Ok(())
            }
            Self::Lite(_) => Err(EngineError::Planner(
                "a vision-model verifier needs full mode's rendered frames (not --lite)".into(),
            )),
        }
    }

    /// The stage for `mode` on `scene`, its streams drawn from `seed`, looking for `goal`;
    /// full mode renders on `gpu` (or a new headless device).
    pub fn new(
        mode: Mode,
        scene: &Scene,
        gpu: Option<&Gpu>,
        seed: u64,
        goal: &str,
    ) -> Result<Self> {
        let vocabulary = Vocabulary::builtin()?;
        Ok(match mode {
            Mode::Full => Self::Full(Box::new(FullSensing::new(scene, gpu, seed, vocabulary)?)),
            Mode::Lite => Self::Lite(Box::new(LiteSensing::new(scene, seed, vocabulary, goal))),
        })
    }

    /// Runs both robots' detector stage from their camera `poses`; `verify[i]` asks robot
    /// i's verifier about a point, `read_range_m[i]` is how far robot i's belief reads
    /// depth outside its boxes (lite depth leaves farther returns out; full depth is the
    /// sensor's to its own range).
    pub fn sense(
        &mut self,
        world: &World,
        poses: [CameraPose; 2],
        goal: &str,
        verify: [Option<Vec3>; 2],
        read_range_m: [f32; 2],
    ) -> Result<[Sensed; 2]> {
        match self {
            Self::Full(full) => full.sense(poses, goal, verify),
            Self::Lite(lite) => {
                let uav = lite.sense_one(0, world, &poses[0], goal, verify[0], read_range_m[0]);
                let ugv = lite.sense_one(1, world, &poses[1], goal, verify[1], read_range_m[1]);
                Ok([uav, ugv])
            }
        }
    }

    /// Full or lite.
    pub fn mode(&self) -> Mode {
        match self {
            Self::Full(_) => Mode::Full,
            Self::Lite(_) => Mode::Lite,
        }
    }

    /// The last rendered frames (full mode), for the console and recorder (shared: a
    /// recorder's thread may hold one while the mission renders the next).
    pub fn last_frames(&self) -> &[Arc<Frame>] {
        match self {
            Self::Full(full) => &full.last,
            Self::Lite(_) => &[],
        }
    }
}

impl FullSensing {
    fn new(scene: &Scene, gpu: Option<&Gpu>, seed: u64, vocabulary: Vocabulary) -> Result<Self> {
        let rng = |name: &str| Rng::new(seed, name);
        let owned;
        let gpu = match gpu {
            Some(g) => g,
            None => {
                owned = Gpu::headless()?;
                &owned
            }
        };
        let renderer = Renderer::new(&gpu.device, &gpu.queue, scene, RenderConfig::default())?;
        let classes = ClassMap::from_scene(scene);
        let det = |n: &str| RenderedDetector::new(classes.clone(), vocabulary.clone(), rng(n));
        let ver = |n: &str| -> Box<dyn Verifier + Send> {
            Box::new(CalibratedVerifier::new(
                classes.clone(),
                vocabulary.clone(),
                VerifierRates::default(),
                rng(n),
            ))
        };
        Ok(Self {
            renderer,
            detectors: [det("detector/uav"), det("detector/ugv")],
            verifiers: [ver("verifier/uav"), ver("verifier/ugv")],
            noise: DepthNoise::default(),
            noise_key: rng("depth noise").next_u64(),
            frames: 0,
            last: Vec::new(),
        })
    }

    fn sense(
        &mut self,
        poses: [CameraPose; 2],
        goal: &str,
        verify: [Option<Vec3>; 2],
    ) -> Result<[Sensed; 2]> {
        // A request is about the frame the robot asked it on, its last one (the verifier
        // is shown the frame the agent saw, not the next).
        let mut verdicts = [None; 2];
        for (i, v) in verdicts.iter_mut().enumerate() {
            let asked_on = self.last.get(i);
            *v = verify[i]
                .zip(asked_on)
                .map(|(p, f)| self.verifiers[i].verify(f, p, goal));
        }
        let rendered = self.renderer.render(&poses)?;
        let mut out = Vec::with_capacity(2);
        for (i, frame) in rendered.iter().enumerate() {
            self.frames += 1;
            let detections = self.detectors[i].detect(frame, goal);
            let depth = sense(frame, &self.noise, self.noise_key ^ self.frames);
            let verdict = verdicts[i];
            out.push(Sensed {
                detections,
                depth,
                verdict,
            });
        }
        self.last = rendered.into_iter().map(Arc::new).collect();
        let b = out.pop();
        let a = out.pop();
        match (a, b) {
            (Some(a), Some(b)) => Ok([a, b]),
            _ => Err(EngineError::Gpu("renderer returned too few frames".into())),
        }
    }
}

impl LiteSensing {
    fn new(scene: &Scene, seed: u64, vocabulary: Vocabulary, goal: &str) -> Self {
        let rng = |name: &str| Rng::new(seed, name);
        let catalog = LiteCatalog::new(scene, &vocabulary);
        let det = |n: &str| LiteDetector::new(catalog.clone(), vocabulary.clone(), rng(n));
        Self {
            detectors: [det("lite/uav"), det("lite/ugv")],
            verifier: LiteVerifier::new(scene, &vocabulary, goal, rng("lite/verifier")),
            intrinsics: Intrinsics::PAPER,
            depth: Default::default(),
            last_pose: [None; 2],
        }
    }

    /// Robot `i`'s detections, depth and verdict from `pose`.
    fn sense_one(
        &mut self,
        i: usize,
        world: &World,
        pose: &CameraPose,
        goal: &str,
        verify: Option<Vec3>,
        read_range_m: f32,
    ) -> Sensed {
        let k = self.intrinsics;
        // A request is about the frame the robot asked it on, its last one (whose boxes
        // the detector still holds).
        let asked_on = self.last_pose[i];
        let verdict = verify.zip(asked_on).map(|(p, at)| {
            let visible = self.detectors[i].visible_objects(world, &at, &k);
            self.verifier.verify(&at, &k, p, &visible)
        });
        self.last_pose[i] = Some(*pose);
        let detections = self.detectors[i].detect(world, pose, &k, goal);
        let depth = lite_depth(
            world,
            pose,
            &k,
            read_range_m,
            &detections,
            &mut self.depth[i],
        );
        Sensed {
            detections,
            depth,
            verdict,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Tier;
    use crate::world::test_world;
    use glam::Vec2;

    /// The verifier answers about the frame a request was made on, the one the agent saw,
    /// not the next (regression: it judged the next frame, so a robot that had turned or
    /// walked on since asking got "unsure" about a site its own frame had shown).
    #[test]
    fn a_request_is_answered_about_the_frame_it_was_asked_on() {
        let (scene, world) = test_world(Tier::Standard, 0);
        let target = scene.primary_target().expect("a target");
        let (goal, at) = (target.label.clone(), target.position_xy());
        let eye = (at + Vec2::new(6.0, 0.0)).extend(target.position_m.z + 1.2);
        let facing = CameraPose::from_yaw_decline(eye, std::f32::consts::PI, 0.0);
        let away = CameraPose::from_yaw_decline(eye, 0.0, 0.0);
        let uav = CameraPose::from_yaw_decline(Vec3::new(0.0, 0.0, 30.0), 0.0, 1.2);
        let point = at.extend(target.position_m.z + 1.0);
        // Two frames, the request made on the first and answered at the second.
        let answer = |first: CameraPose, second: CameraPose| {
            let mut stage = SensingStage::new(Mode::Lite, &scene, None, 7, &goal).expect("lite");
            let range = [30.0; 2];
            let none = [None, None];
            stage
                .sense(&world, [uav, first], &goal, none, range)
                .expect("first");
            let asked = [None, Some(point)];
            let [_, ugv] = stage
                .sense(&world, [uav, second], &goal, asked, range)
                .expect("second");
            ugv.verdict
        };
        // Asked while facing the target, answered after turning away: about the target.
        let seen = answer(facing, away);
        assert!(
            matches!(seen, Some(Verdict::Confirmed | Verdict::Rejected)),
            "{seen:?}"
        );
        // Asked while facing away: the asked frame does not show the point.
        assert_eq!(answer(away, facing), Some(Verdict::Unsure));
    }
}
