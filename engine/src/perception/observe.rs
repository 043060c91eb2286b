//! The boundary object: where each robot's camera is, and the [`Observation`] an agent is
//! handed from what its detector stage sensed there (pose, boxes, depth; nothing else).

use heroic_robot::camera::{CameraPose, Intrinsics};
use heroic_robot::perception::Observation;

use crate::perception::Sensed;
use crate::world::{Uav, Ugv};

/// Both robots' camera poses, UAV first: the UAV's gimballed camera and the UGV's body
/// camera where their bodies mount them.
pub fn camera_poses(uav: &Uav, ugv: &Ugv) -> [CameraPose; 2] {
    [uav.camera_pose(), ugv.camera_pose()]
}

/// The observation of a camera at `pose` that sensed `sensed`: its boxes and depth with the
/// paper's intrinsics. The verifier's verdict is not part of it (a tick carries it apart).
pub fn observe(pose: CameraPose, sensed: Sensed) -> Observation {
    Observation {
        pose,
        intrinsics: Intrinsics::PAPER,
        detections: sensed.detections,
        depth: sensed.depth,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use heroic_robot::perception::DepthImage;
    use std::sync::Arc;

    /// The observation carries the pose, boxes and depth as sensed, and the paper's camera.
    #[test]
    fn an_observation_is_what_was_sensed_where() {
        let pose = CameraPose::from_yaw_decline(Vec3::new(1.0, 2.0, 3.0), 0.5, 0.2);
        let depth = DepthImage {
            intrinsics: Intrinsics::PAPER.at_resolution(2, 1),
            pose,
            depth_m: Arc::from(&[1.0, 0.0][..]),
            sigma_k_per_m: 0.0,
        };
        let sensed = Sensed {
            detections: Vec::new(),
            depth: depth.clone(),
            verdict: None,
        };
        let observation = observe(pose, sensed);
        assert_eq!(observation.pose, pose);
        assert_eq!(observation.intrinsics, Intrinsics::PAPER);
        assert_eq!(observation.depth.depth_m, depth.depth_m);
        assert!(observation.detections.is_empty());
    }
}
