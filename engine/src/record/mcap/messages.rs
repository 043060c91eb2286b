//! The mission as Foxglove messages: what [`crate::record::sample`] reads off the mission,
//! in Foxglove's frames (`world` z-up, x east, y north; `uav` and `ugv` the bodies, x
//! forward; `uav/camera` and `ugv/camera` the optical frames, x right, y down, z forward).

use glam::{Affine3A, Quat, Vec2, Vec3};

use heroic_robot::camera::Intrinsics;
use heroic_robot::perception::Detection;

use super::foxglove::*;
use super::scene::*;
use crate::error::Result;
use crate::mission::Event;
use crate::record::camera::CameraSample;
use crate::record::sample::{BeliefSample, RobotSample, SceneMesh};

/// The world frame's id.
pub const WORLD: &str = "world";

/// Robot `robot`'s optical frame id (`uav/camera`).
pub fn camera_frame(robot: &str) -> String {
    format!("{robot}/camera")
}

/// A rejected message, a bearing ray or a blacklisted site: red.
const RED: Color = Color {
    r: 0.9,
    g: 0.2,
    b: 0.2,
    a: 1.0,
};

/// Each robot's colour, UAV first.
const ROBOT_COLOURS: [Color; 2] = [
    Color {
        r: 0.2,
        g: 0.5,
        b: 1.0,
        a: 1.0,
    },
    Color {
        r: 1.0,
        g: 0.6,
        b: 0.1,
        a: 1.0,
    },
];

/// The scene, static, as one triangle list in the world frame.
pub fn scene(mesh: &SceneMesh) -> SceneUpdate {
    let triangles = TriangleListPrimitive {
        pose: Pose::identity(),
        points: mesh
            .positions_m
            .iter()
            .map(|p| Vec3::from(*p).into())
            .collect(),
        color: Color::srgb8([200, 200, 200]),
        colors: mesh.colours_srgb.iter().map(|c| Color::srgb8(*c)).collect(),
        indices: mesh.triangles.iter().flatten().copied().collect(),
    };
    SceneUpdate {
        entities: vec![SceneEntity {
            frame_id: WORLD.into(),
            id: "scene".into(),
            triangles: vec![triangles],
            ..SceneEntity::default()
        }],
        ..SceneUpdate::default()
    }
}

/// The robot's body in the world: at its position, turned by its heading about +z.
pub fn world_from_body(robot: &RobotSample) -> Affine3A {
    Affine3A::from_rotation_translation(Quat::from_rotation_z(robot.heading_rad), robot.position_m)
}

fn transform(t_s: f32, parent: &str, child: &str, parent_from_child: &Affine3A) -> FrameTransform {
    let pose = Pose::of(parent_from_child);
    FrameTransform {
        timestamp: Time::sim(t_s),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: pose.position,
        rotation: pose.orientation,
    }
}

/// world -> body and body -> camera of each robot, UAV first.
pub fn transforms(t_s: f32, robots: &[RobotSample]) -> Vec<FrameTransform> {
    let mut out = Vec::with_capacity(2 * robots.len());
    for robot in robots {
        let world_from_body = world_from_body(robot);
        let body_from_camera = world_from_body.inverse() * robot.camera.world_from_camera;
        out.push(transform(t_s, WORLD, robot.name, &world_from_body));
        out.push(transform(
            t_s,
            robot.name,
            &camera_frame(robot.name),
            &body_from_camera,
        ));
    }
    out
}

/// Each robot's marker in its own body frame (a box, a heading arrow, its role and
/// reflex state above it).
pub fn robot_markers(t_s: f32, robots: &[RobotSample]) -> SceneUpdate {
    let entities = robots
        .iter()
        .zip(ROBOT_COLOURS)
        .map(|(robot, color)| {
            let size = if robot.name == "uav" {
                Vec3::new(0.8, 0.8, 0.25)
            } else {
                Vec3::new(1.2, 0.8, 0.6)
            };
            let status = &robot.status;
            SceneEntity {
                timestamp: Time::sim(t_s),
                frame_id: robot.name.into(),
                id: robot.name.into(),
                frame_locked: true,
                cubes: vec![CubePrimitive {
                    pose: Pose::identity(),
                    size: size.into(),
                    color,
                }],
                arrows: vec![ArrowPrimitive {
                    pose: Pose::identity(),
                    shaft_length: 1.2,
                    shaft_diameter: 0.1,
                    head_length: 0.4,
                    head_diameter: 0.3,
                    color,
                }],
                texts: vec![TextPrimitive {
                    pose: Pose::at(Vec3::new(0.0, 0.0, 1.2)),
                    billboard: true,
                    font_size: 14.0,
                    scale_invariant: true,
                    color,
                    text: format!(
                        "{} ({:?}, {})",
                        robot.name, status.role, status.reflex_state
                    )
                    .to_lowercase(),
                }],
                ..SceneEntity::default()
            }
        })
        .collect();
    SceneUpdate {
        entities,
        ..SceneUpdate::default()
    }
}

/// Each robot's path so far (world frame), as a line strip, UAV first.
pub fn trajectories(t_s: f32, paths_m: &[Vec<Vec3>; 2]) -> SceneUpdate {
    let names = ["uav/trajectory", "ugv/trajectory"];
    let entities = paths_m
        .iter()
        .zip(names)
        .zip(ROBOT_COLOURS)
        .map(|((path, id), color)| SceneEntity {
            timestamp: Time::sim(t_s),
            frame_id: WORLD.into(),
            id: id.into(),
            lines: vec![LinePrimitive {
                kind: 0,
                pose: Pose::identity(),
                thickness: 2.0,
                scale_invariant: true,
                points: path.iter().map(|p| (*p).into()).collect(),
                color,
                colors: Vec::new(),
                indices: Vec::new(),
            }],
            ..SceneEntity::default()
        })
        .collect();
    SceneUpdate {
        entities,
        ..SceneUpdate::default()
    }
}

/// The pinhole model `k` of robot `robot`'s camera (no distortion).
pub fn calibration(t_s: f32, robot: &str, k: &Intrinsics) -> CameraCalibration {
    let (fx, fy, cx, cy) = (k.fx_px, k.fy_px, k.cx_px, k.cy_px);
    CameraCalibration {
        timestamp: Time::sim(t_s),
        frame_id: camera_frame(robot),
        width: k.width_px,
        height: k.height_px,
        distortion_model: "plumb_bob".into(),
        d: vec![0.0; 5],
        k: [fx, 0.0, cx, 0.0, fy, cy, 0.0, 0.0, 1.0],
        r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        p: [fx, 0.0, cx, 0.0, 0.0, fy, cy, 0.0, 0.0, 0.0, 1.0, 0.0],
    }
}

/// `frame`'s depth as a `16UC1` image: little-endian millimetres, 0 = no return or beyond
/// 65.535 m.
pub fn depth_image(t_s: f32, robot: &str, frame: &CameraSample) -> RawImage {
    let bytes = frame.depth_le_bytes();
    RawImage {
        timestamp: Time::sim(t_s),
        frame_id: camera_frame(robot),
        width: frame.width(),
        height: frame.height(),
        encoding: "16UC1".into(),
        step: 2 * frame.width(),
        data: base64(&bytes),
    }
}

/// `frame`'s colour as a PNG (RGB, fast compression).
pub fn colour_image(t_s: f32, robot: &str, frame: &CameraSample) -> Result<CompressedImage> {
    let bytes = frame.colour_png()?;
    Ok(CompressedImage {
        timestamp: Time::sim(t_s),
        frame_id: camera_frame(robot),
        data: base64(&bytes),
        format: "png".into(),
    })
}

/// The detector's boxes as outlines with "label confidence" above each.
pub fn annotations(t_s: f32, detections: &[Detection], goal: &str) -> ImageAnnotations {
    let timestamp = Time::sim(t_s);
    let clear = Color::srgb8([0, 0, 0]).alpha(0.0);
    let colour = |d: &Detection| {
        if d.label == goal {
            Color::srgb8([40, 230, 80])
        } else {
            Color::srgb8([240, 240, 60])
        }
    };
    let points = detections
        .iter()
        .map(|d| {
            let b = &d.bbox;
            let corner = |x: f32, y: f32| Vector2 { x, y };
            PointsAnnotation {
                timestamp,
                kind: 2,
                points: vec![
                    corner(b.u0, b.v0),
                    corner(b.u1, b.v0),
                    corner(b.u1, b.v1),
                    corner(b.u0, b.v1),
                ],
                outline_color: colour(d),
                outline_colors: Vec::new(),
                fill_color: clear,
                thickness: 2.0,
            }
        })
        .collect();
    let texts = detections
        .iter()
        .map(|d| TextAnnotation {
            timestamp,
            position: Vector2 {
                x: d.bbox.u0,
                y: (d.bbox.v0 - 2.0).max(12.0),
            },
            text: format!("{} {:.2}", d.label, d.confidence),
            font_size: 12.0,
            text_color: colour(d),
            background_color: Color::srgb8([0, 0, 0]).alpha(0.6),
        })
        .collect();
    ImageAnnotations {
        circles: Vec::new(),
        points,
        texts,
    }
}

/// The posterior P(c) as a grid at height `z_m` (f32 field `posterior`; rows from the
/// south edge, as Foxglove's grids run along +y).
pub fn posterior_grid(t_s: f32, belief: &BeliefSample, z_m: f32) -> Grid {
    let side = belief.side;
    // The sample is north up (row 0 northern): reverse the rows.
    let bytes: Vec<u8> = (0..side)
        .rev()
        .flat_map(|row| belief.posterior.get(row * side..(row + 1) * side))
        .flatten()
        .flat_map(|p| p.to_le_bytes())
        .collect();
    Grid {
        timestamp: Time::sim(t_s),
        frame_id: WORLD.into(),
        pose: Pose::at(belief.origin_m.extend(z_m)),
        column_count: side as u32,
        cell_size: Vector2 {
            x: belief.cell_m,
            y: belief.cell_m,
        },
        row_stride: 4 * side as u32,
        cell_stride: 4,
        fields: vec![PackedElementField {
            name: "posterior".into(),
            offset: 0,
            kind: 7,
        }],
        data: base64(&bytes),
    }
}

/// How far a bearing ray is drawn, metres.
pub const RAY_LENGTH_M: f32 = 40.0;

/// Robot `robot`'s bearing rays (lines [`RAY_LENGTH_M`] long, opacity = confidence),
/// leads (spheres), blacklisted sites (red cubes) and hold (a cylinder), at height `z_m`.
pub fn belief_markers(t_s: f32, robot: &str, belief: &BeliefSample, z_m: f32) -> SceneUpdate {
    let at = |p: Vec2| p.extend(z_m);
    let colour = if robot == "uav" {
        ROBOT_COLOURS[0]
    } else {
        ROBOT_COLOURS[1]
    };
    let rays = LinePrimitive {
        kind: 2,
        pose: Pose::identity(),
        thickness: 1.5,
        scale_invariant: true,
        points: belief
            .rays
            .iter()
            .flat_map(|(o, d, _)| [at(*o).into(), at(*o + *d * RAY_LENGTH_M).into()])
            .collect(),
        color: colour,
        colors: belief
            .rays
            .iter()
            .flat_map(|(_, _, c)| [colour.alpha(c.clamp(0.1, 1.0)); 2])
            .collect(),
        indices: Vec::new(),
    };
    let marker = |p: Vec2, size: f32, color: Color| CubePrimitive {
        pose: Pose::at(at(p)),
        size: Vec3::splat(size).into(),
        color,
    };
    SceneUpdate {
        entities: vec![SceneEntity {
            timestamp: Time::sim(t_s),
            frame_id: WORLD.into(),
            id: format!("{robot}/belief"),
            lines: vec![rays],
            spheres: belief
                .leads_m
                .iter()
                .map(|p| marker(*p, 1.5, colour))
                .collect(),
            cubes: belief
                .blacklist_m
                .iter()
                .map(|p| marker(*p, 1.0, RED.alpha(0.8)))
                .collect(),
            cylinders: belief
                .hold_m
                .iter()
                .map(|p| CylinderPrimitive {
                    pose: Pose::at(at(*p)),
                    size: Vec3::new(3.0, 3.0, 0.2).into(),
                    bottom_scale: 1.0,
                    top_scale: 1.0,
                    color: colour.alpha(0.5),
                })
                .collect(),
            ..SceneEntity::default()
        }],
        ..SceneUpdate::default()
    }
}

/// An event as a log line: its `Display` text, the robot (or "operator", "mission") as the
/// name; detector counts at debug level, refusals and warnings at warning level.
pub fn log(event: &Event) -> Log {
    use heroic_robot::protocol::Sender;
    let (level, name) = match event {
        Event::Message { from, .. } => (2, from.name()),
        Event::Rejected { to, .. } => (3, to.name()),
        Event::OperatorWarning { .. } => (3, Sender::Operator.name()),
        Event::Detections { robot, .. } => (1, robot.name()),
        Event::Verified { robot, .. } | Event::Agent { robot, .. } => (2, robot.name()),
        Event::VictimFound { .. } => (2, "mission"),
        Event::Outcome { success, .. } => (if *success { 2 } else { 3 }, "mission"),
    };
    Log {
        timestamp: Time::sim(event.t_s()),
        level,
        message: event.to_string(),
        name: name.into(),
        file: String::new(),
        line: 0,
    }
}
