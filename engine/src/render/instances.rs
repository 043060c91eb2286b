//! Scene parts as GPU instances: one per solid or visible part, each carrying its entity's
//! id, its material colour and a bounding sphere for culling.

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};

use crate::scene::{Material, Scene, Shape};

/// The id the terrain writes into the id buffer.
pub const TERRAIN_ID: u32 = u32::MAX;
/// The id of "nothing" (sky, no return).
pub const SKY_ID: u32 = 0;

/// Which unit mesh an instance draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum MeshKind {
    /// The unit cube.
    Cube,
    /// The unit cylinder.
    Cylinder,
    /// The unit cylinder without end caps.
    OpenCylinder,
    /// The unit cone.
    Cone,
    /// The unit sphere.
    Sphere,
    /// The terrain (its vertices are in world coordinates).
    Terrain,
}

/// GPU layout of one instance (see `shaders/scene.wgsl`, `struct Instance`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuInstance {
    /// world_from_local, column-major.
    pub world_from_local: [[f32; 4]; 4],
    /// Normal matrix columns (R S^-1), padded.
    pub normal: [[f32; 4]; 3],
    /// Linear RGB colour, alpha unused.
    pub colour: [f32; 4],
    /// x = entity id.
    pub id: [u32; 4],
}

/// An instance and what culling needs to know of it.
#[derive(Clone, Copy, Debug)]
pub struct Instance {
    /// The mesh it draws.
    pub mesh: MeshKind,
    /// Bounding sphere centre, world frame.
    pub centre_m: Vec3,
    /// Bounding sphere radius, metres.
    pub radius_m: f32,
    /// For terrain: which chunk of [`super::mesh::terrain_chunks`] it draws.
    pub terrain_chunk: Option<usize>,
    /// Radius of the round cross-section (cylinders, cones, spheres), metres: what the
    /// level of detail is chosen by.
    pub round_radius_m: f32,
    /// What the GPU reads.
    pub gpu: GpuInstance,
}

fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A material's render colour (linear RGB): the map's palette, so a frame and a map of the
/// same scene read alike.
pub fn material_linear(m: Material) -> [f32; 4] {
    let [r, g, b, _] = m.colour_srgb();
    [srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b), 1.0]
}

fn gpu(
    world_from_local: Mat4,
    rotation: Mat3,
    scale: Vec3,
    colour: [f32; 4],
    id: u32,
) -> GpuInstance {
    let inv = Vec3::ONE / scale.max(Vec3::splat(1e-6));
    let normal = rotation * Mat3::from_diagonal(inv);
    GpuInstance {
        world_from_local: world_from_local.to_cols_array_2d(),
        normal: [
            normal.x_axis.extend(0.0).to_array(),
            normal.y_axis.extend(0.0).to_array(),
            normal.z_axis.extend(0.0).to_array(),
        ],
        colour,
        id: [id, 0, 0, 0],
    }
}

/// Every drawable part of `scene` as an instance, sorted by mesh (terrain first).
pub fn from_scene(scene: &Scene) -> Vec<Instance> {
    let mut out = Vec::new();
    let ground = gpu(
        Mat4::IDENTITY,
        Mat3::IDENTITY,
        Vec3::ONE,
        material_linear(Material::Ground),
        TERRAIN_ID,
    );
    for (c, chunk) in super::mesh::terrain_chunks(&scene.terrain)
        .into_iter()
        .enumerate()
    {
        let (centre_m, radius_m) = super::mesh::terrain_chunk_bounds(&scene.terrain, chunk);
        out.push(Instance {
            mesh: MeshKind::Terrain,
            centre_m,
            radius_m,
            terrain_chunk: Some(c),
            round_radius_m: 0.0,
            gpu: ground,
        });
    }
    for entity in &scene.entities {
        for part in &entity.parts {
            let (mesh, scale) = match part.shape {
                Shape::Cuboid { half_extents_m } => (MeshKind::Cube, half_extents_m),
                Shape::Cylinder {
                    radius_m,
                    half_height_m,
                } => (
                    if part.hidden_ends {
                        MeshKind::OpenCylinder
                    } else {
                        MeshKind::Cylinder
                    },
                    Vec3::new(radius_m, radius_m, half_height_m),
                ),
                Shape::Cone {
                    radius_m,
                    half_height_m,
                } => (MeshKind::Cone, Vec3::new(radius_m, radius_m, half_height_m)),
                Shape::Sphere { radius_m } => (MeshKind::Sphere, Vec3::splat(radius_m)),
            };
            let rotation = Mat3::from_quat(part.rotation);
            let world_from_local =
                Mat4::from_scale_rotation_translation(scale, part.rotation, part.centre_m);
            out.push(Instance {
                mesh,
                centre_m: part.centre_m,
                radius_m: scale.length(),
                terrain_chunk: None,
                round_radius_m: scale.x.max(scale.y),
                gpu: gpu(
                    world_from_local,
                    rotation,
                    scale,
                    material_linear(part.material),
                    entity.id,
                ),
            });
        }
    }
    out.sort_by_key(|i| match i.mesh {
        MeshKind::Terrain => 0,
        MeshKind::Cube => 1,
        MeshKind::Cylinder => 2,
        MeshKind::OpenCylinder => 3,
        MeshKind::Cone => 4,
        MeshKind::Sphere => 5,
    });
    out
}
