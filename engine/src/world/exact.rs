//! Exact ray casts by parry: against the objects' colliders and the terrain's triangle
//! mesh ([`World::cast_ray`], [`World::line_of_sight`]). The mesh is built on the first
//! cast; the bodies and batch sensing never need it.

use glam::{Vec2, Vec3};
use rapier3d::parry::query::RayCast;
use rapier3d::parry::shape::TriMesh;
use rapier3d::prelude::{Pose, Ray};

use super::{RayHit, World};
use crate::error::{EngineError, Result};
use crate::scene::Terrain;

/// Terrain triangles are laid on this grid, metres.
pub const TERRAIN_CELL_M: f32 = 2.0;

impl World {
    fn terrain_mesh(&self) -> Option<&TriMesh> {
        self.terrain_mesh
            .get_or_init(|| match terrain_mesh(&self.terrain) {
                Ok(mesh) => Some(mesh),
                Err(e) => {
                    log::error!("world: {e}; exact ray casts see no terrain");
                    None
                }
            })
            .as_ref()
    }

    /// Casts a ray from `origin_m` along `direction` (normalized here) up to `max_m`, by
    /// parry against the colliders and the terrain's triangle mesh.
    pub fn cast_ray(&self, origin_m: Vec3, direction: Vec3, max_m: f32) -> Option<RayHit> {
        let dir = direction.try_normalize()?;
        if !origin_m.is_finite() || !max_m.is_finite() {
            return None;
        }
        let ray = Ray::new(origin_m, dir);
        let ground = self
            .terrain_mesh()
            .and_then(|mesh| mesh.cast_ray_and_get_normal(&Pose::IDENTITY, &ray, max_m, true));
        let limit = ground.map_or(max_m, |g| g.time_of_impact);
        let object = self
            .physics
            .query_pipeline()
            .cast_ray_and_get_normal(&ray, limit, true);
        let (hit, entity_id) = match (object, ground) {
            (Some((handle, hit)), _) => (hit, self.entity_of(handle)),
            (None, Some(hit)) => (hit, None),
            (None, None) => return None,
        };
        Some(RayHit {
            distance_m: hit.time_of_impact,
            point_m: origin_m + dir * hit.time_of_impact,
            normal: hit.normal,
            entity_id,
        })
    }

    /// Whether `to_m` is visible from `from_m`: nothing solid in between, except the
    /// entity `target` itself (whose own surface may be hit first).
    pub fn line_of_sight(&self, from_m: Vec3, to_m: Vec3, target: Option<u32>) -> bool {
        sight(from_m, to_m, target, |o, d, max| self.cast_ray(o, d, max))
    }
}

/// Line of sight by a given ray cast: nothing hit before `to_m`, or only `target` itself.
fn sight(
    from_m: Vec3,
    to_m: Vec3,
    target: Option<u32>,
    cast: impl Fn(Vec3, Vec3, f32) -> Option<RayHit>,
) -> bool {
    let d = to_m - from_m;
    let length = d.length();
    if length < 1e-4 {
        return true;
    }
    match cast(from_m, d / length, length - 1e-3) {
        None => true,
        Some(hit) => target.is_some() && hit.entity_id == target,
    }
}

/// The terrain as a triangle mesh on a [`TERRAIN_CELL_M`] grid (the renderer's terrain
/// chunks use the same grid).
fn terrain_mesh(terrain: &Terrain) -> Result<TriMesh> {
    let half = terrain.half_extent_m;
    let n = ((2.0 * half / TERRAIN_CELL_M).ceil() as u32).max(1);
    let step = 2.0 * half / n as f32;
    let mut vertices = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
    for j in 0..=n {
        for i in 0..=n {
            let p = Vec2::new(-half + i as f32 * step, -half + j as f32 * step);
            vertices.push(p.extend(terrain.height_at(p)));
        }
    }
    let mut indices = Vec::with_capacity((2 * n * n) as usize);
    let at = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            indices.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            indices.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    TriMesh::new(vertices, indices).map_err(|e| EngineError::World(format!("terrain mesh: {e:?}")))
}
