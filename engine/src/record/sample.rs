//! What every recording sink logs, read off a running mission once: the scene as one
//! triangle mesh (static), the robots' bodies and cameras, and each robot's belief as a
//! grid picture with its rays, leads, blacklist and hold. Units and frames as the engine's:
//! metres, radians, world frame z-up; cameras x right, y down, z forward.

use glam::{Mat4, Vec2, Vec3};

use heroic_robot::agent::{Agent, AgentStatus};
use heroic_robot::camera::CameraPose;

use crate::mission::Mission;
use crate::perception::camera_poses;
use crate::render::instances::{self, MeshKind};
use crate::render::mesh;
use crate::scene::Scene;

/// The robots' names as entity-path segments and message-log labels, UAV first.
pub const ROBOTS: [&str; 2] = ["uav", "ugv"];

/// The scene as one indexed triangle mesh, world frame.
#[derive(Clone, Debug, Default)]
pub struct SceneMesh {
    /// Vertex positions, metres.
    pub positions_m: Vec<[f32; 3]>,
    /// Unit vertex normals.
    pub normals: Vec<[f32; 3]>,
    /// sRGB vertex colours.
    pub colours_srgb: Vec<[u8; 3]>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// Segments around of the round shapes in [`scene_mesh`] (the renderer's middle level).
const ROUND_SEGMENTS: u32 = 12;

/// Every drawable part of `scene` and its terrain as one mesh, coloured as the renderer
/// colours them.
pub fn scene_mesh(scene: &Scene) -> SceneMesh {
    let mut out = SceneMesh::default();
    let chunks = mesh::terrain_chunks(&scene.terrain);
    for instance in instances::from_scene(scene) {
        let data = match (instance.mesh, instance.terrain_chunk) {
            (MeshKind::Terrain, Some(c)) => match chunks.get(c) {
                Some(chunk) => mesh::terrain_chunk_mesh(&scene.terrain, *chunk),
                None => continue,
            },
            (MeshKind::Cube | MeshKind::Terrain, _) => mesh::cube(),
            (MeshKind::Cylinder, _) => mesh::cylinder(ROUND_SEGMENTS),
            (MeshKind::OpenCylinder, _) => mesh::open_cylinder(ROUND_SEGMENTS),
            (MeshKind::Cone, _) => mesh::cone(ROUND_SEGMENTS),
            (MeshKind::Sphere, _) => mesh::sphere(ROUND_SEGMENTS, ROUND_SEGMENTS / 2 + 2),
        };
        let world_from_local = Mat4::from_cols_array_2d(&instance.gpu.world_from_local);
        let normal_cols = instance.gpu.normal;
        let normal_from_local = glam::Mat3::from_cols(
            Vec3::from_slice(&normal_cols[0][..3]),
            Vec3::from_slice(&normal_cols[1][..3]),
            Vec3::from_slice(&normal_cols[2][..3]),
        );
        let colour = linear_to_srgb(instance.gpu.colour);
        let base = out.positions_m.len() as u32;
        for v in &data.vertices {
            let p = world_from_local.transform_point3(Vec3::from(v.position));
            let n = (normal_from_local * Vec3::from(v.normal)).normalize_or_zero();
            out.positions_m.push(p.to_array());
            out.normals.push(n.to_array());
            out.colours_srgb.push(colour);
        }
        for t in data.indices.chunks_exact(3) {
            out.triangles.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    out
}

fn linear_to_srgb(c: [f32; 4]) -> [u8; 3] {
    let one = |x: f32| {
        let s = if x <= 0.003_130_8 {
            12.92 * x
        } else {
            1.055 * x.powf(1.0 / 2.4) - 0.055
        };
        (s.clamp(0.0, 1.0) * 255.0).round() as u8
    };
    [one(c[0]), one(c[1]), one(c[2])]
}

/// One robot's body and camera now.
#[derive(Clone, Debug)]
pub struct RobotSample {
    /// "uav" or "ugv".
    pub name: &'static str,
    /// Body position, world frame, metres.
    pub position_m: Vec3,
    /// Heading about +z from +x, radians.
    pub heading_rad: f32,
    /// Its camera.
    pub camera: CameraPose,
    /// The agent's status (role, reflex state, goal, hold).
    pub status: AgentStatus,
}

/// Both robots, UAV first.
pub fn robots(mission: &Mission) -> [RobotSample; 2] {
    let cameras = camera_poses(mission.uav(), mission.ugv());
    let agents = mission.agents();
    let bodies = [
        (mission.uav().position_m, mission.uav().yaw_rad),
        (mission.ugv().position_m, mission.ugv().heading_rad),
    ];
    std::array::from_fn(|i| RobotSample {
        name: ROBOTS[i],
        position_m: bodies[i].0,
        heading_rad: bodies[i].1,
        camera: cameras[i],
        status: AgentStatus::of(agents[i]),
    })
}

/// One robot's belief: the grid over the search disk as a picture (north up: row 0 is the
/// grid's northern row) and what lies on it.
#[derive(Clone, Debug)]
pub struct BeliefSample {
    /// Cells per side.
    pub side: usize,
    /// The grid's south-west corner, world frame, metres.
    pub origin_m: Vec2,
    /// Cell size, metres.
    pub cell_m: f32,
    /// Posterior P(c) per cell, north up; 0 outside the disk.
    pub posterior: Vec<f32>,
    /// Log-odds per cell, north up; NaN where never observed (and outside the disk).
    pub log_odds: Vec<f32>,
    /// Bearing rays of every track: (origin, unit planar direction, confidence).
    pub rays: Vec<(Vec2, Vec2, f32)>,
    /// Committable leads (triangulated estimates), metres.
    pub leads_m: Vec<Vec2>,
    /// Blacklisted sites, metres.
    pub blacklist_m: Vec<Vec2>,
    /// The committed target while holding, metres.
    pub hold_m: Option<Vec2>,
}

/// `agent`'s belief.
pub fn belief(agent: &Agent) -> BeliefSample {
    let belief = &agent.belief;
    let grid = &belief.grid;
    let side = grid.side();
    let cell_m = if side > 1 {
        grid.cell_centre(1).x - grid.cell_centre(0).x
    } else {
        1.0
    };
    let (posterior, inside, observed, log_odds) = (
        grid.posterior(),
        grid.inside(),
        grid.observed(),
        grid.log_odds(),
    );
    // North up: picture row 0 is grid row side-1.
    let mut posterior_north_up = Vec::with_capacity(side * side);
    let mut log_odds_north_up = Vec::with_capacity(side * side);
    for row in 0..side {
        let j = side - 1 - row;
        for k in j * side..(j + 1) * side {
            posterior_north_up.push(if inside[k] { posterior[k] } else { 0.0 });
            log_odds_north_up.push(if inside[k] && (observed[k] || log_odds[k] != 0.0) {
                log_odds[k]
            } else {
                f32::NAN
            });
        }
    }
    BeliefSample {
        side,
        origin_m: grid.cell_centre(0) - Vec2::splat(0.5 * cell_m),
        cell_m,
        posterior: posterior_north_up,
        log_odds: log_odds_north_up,
        rays: bearing_rays(belief),
        leads_m: belief
            .leads()
            .iter()
            .filter_map(|t| t.position_m().map(|p| p.truncate()))
            .collect(),
        blacklist_m: belief.blacklist.sites().to_vec(),
        hold_m: agent.committed_m(),
    }
}

/// Whether the mission's last step ran the reflex (1 Hz): the steps whose sensing
/// refreshed [`Mission::last_frames`] and [`Mission::last_detections`].
pub fn reflex_ticked(mission: &Mission) -> bool {
    mission.step_index() > 0
        && mission
            .step_index()
            .is_multiple_of(mission.reflex_period_steps())
}

/// Every track's bearing rays, planar: (origin, unit direction, confidence); rays that
/// point straight up or down are left out.
pub fn bearing_rays(belief: &heroic_robot::belief::Belief) -> Vec<(Vec2, Vec2, f32)> {
    belief
        .rays
        .tracks()
        .iter()
        .flat_map(|t| t.rays.iter())
        .filter_map(|r| {
            let d = r.direction.truncate();
            (d.length_squared() > 1e-6)
                .then(|| (r.origin_m.truncate(), d.normalize(), r.confidence))
        })
        .collect()
}
