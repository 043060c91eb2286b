//! Unit meshes for the primitive shapes (at two levels of detail) and the terrain mesh.
//!
//! Unit shapes span [-1, 1] on every axis so an instance's scale is the shape's half
//! extents; cylinders and cones stand on local z with the cone's apex at +z.

use bytemuck::{Pod, Zeroable};
use glam::{Vec2, Vec3};

use crate::scene::Terrain;

/// One vertex: position and normal in the mesh's local frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Vertex {
    /// Position, local frame.
    pub position: [f32; 3],
    /// Unit normal, local frame.
    pub normal: [f32; 3],
}

/// A mesh under construction.
#[derive(Default)]
pub struct MeshData {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle indices into `vertices`, counter-clockwise seen from outside.
    pub indices: Vec<u32>,
}

impl MeshData {
    fn vertex(&mut self, p: Vec3, n: Vec3) -> u32 {
        self.vertices.push(Vertex {
            position: p.to_array(),
            normal: n.normalize_or_zero().to_array(),
        });
        self.vertices.len() as u32 - 1
    }

    fn tri(&mut self, a: u32, b: u32, c: u32) {
        self.indices.extend([a, b, c]);
    }

    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.tri(a, b, c);
        self.tri(a, c, d);
    }

    /// Triangle count.
    pub fn triangles(&self) -> usize {
        self.indices.len() / 3
    }
}

/// The unit cube [-1, 1]^3 with flat faces.
pub fn cube() -> MeshData {
    let mut m = MeshData::default();
    for axis in 0..3 {
        for sign in [-1.0_f32, 1.0] {
            let n = Vec3::from_array({
                let mut a = [0.0; 3];
                a[axis] = sign;
                a
            });
            let u = Vec3::from_array({
                let mut a = [0.0; 3];
                a[(axis + 1) % 3] = 1.0;
                a
            });
            let v = n.cross(u);
            let corners = [-u - v, u - v, u + v, -u + v].map(|c| m.vertex(n + c, n));
            m.quad(corners[0], corners[1], corners[2], corners[3]);
        }
    }
    m
}

/// The unit cylinder (radius 1, z in [-1, 1]) with `segments` sides and caps.
pub fn cylinder(segments: u32) -> MeshData {
    cylinder_with(segments, true)
}

/// The unit cylinder's side alone (for stems whose ends are hidden).
pub fn open_cylinder(segments: u32) -> MeshData {
    cylinder_with(segments, false)
}

fn cylinder_with(segments: u32, caps: bool) -> MeshData {
    let mut m = MeshData::default();
    let ring = |k: u32| {
        let a = k as f32 / segments as f32 * std::f32::consts::TAU;
        Vec2::new(a.cos(), a.sin())
    };
    for k in 0..segments {
        let (p, q) = (ring(k), ring(k + 1));
        let a = m.vertex(p.extend(-1.0), p.extend(0.0));
        let b = m.vertex(q.extend(-1.0), q.extend(0.0));
        let c = m.vertex(q.extend(1.0), q.extend(0.0));
        let d = m.vertex(p.extend(1.0), p.extend(0.0));
        m.quad(a, b, c, d);
    }
    let ends: &[(f32, f32)] = if caps {
        &[(1.0, 1.0), (-1.0, -1.0)]
    } else {
        &[]
    };
    for &(z, sign) in ends {
        let n = Vec3::Z * sign;
        let centre = m.vertex(Vec3::new(0.0, 0.0, z), n);
        for k in 0..segments {
            let (p, q) = (ring(k), ring(k + 1));
            let a = m.vertex(p.extend(z), n);
            let b = m.vertex(q.extend(z), n);
            if sign > 0.0 {
                m.tri(centre, a, b);
            } else {
                m.tri(centre, b, a);
            }
        }
    }
    m
}

/// The unit cone (base radius 1 at z = -1, apex at z = +1) with `segments` sides and a base.
pub fn cone(segments: u32) -> MeshData {
    let mut m = MeshData::default();
    let ring = |k: f32| {
        let a = k / segments as f32 * std::f32::consts::TAU;
        Vec2::new(a.cos(), a.sin())
    };
    // Side normal: slope of the unit cone (rise 2 over run 1).
    let side = |d: Vec2| (d * 2.0).extend(1.0);
    for k in 0..segments {
        let (p, q) = (ring(k as f32), ring(k as f32 + 1.0));
        let mid = ring(k as f32 + 0.5);
        let a = m.vertex(p.extend(-1.0), side(p));
        let b = m.vertex(q.extend(-1.0), side(q));
        let apex = m.vertex(Vec3::Z, side(mid));
        m.tri(a, b, apex);
    }
    let centre = m.vertex(-Vec3::Z, -Vec3::Z);
    for k in 0..segments {
        let (p, q) = (ring(k as f32), ring(k as f32 + 1.0));
        let a = m.vertex(p.extend(-1.0), -Vec3::Z);
        let b = m.vertex(q.extend(-1.0), -Vec3::Z);
        m.tri(centre, b, a);
    }
    m
}

/// The unit sphere with `rings` latitude bands and `segments` longitudes.
pub fn sphere(segments: u32, rings: u32) -> MeshData {
    let mut m = MeshData::default();
    let mut grid = Vec::with_capacity(((rings + 1) * (segments + 1)) as usize);
    for r in 0..=rings {
        let theta = r as f32 / rings as f32 * std::f32::consts::PI;
        for s in 0..=segments {
            let phi = s as f32 / segments as f32 * std::f32::consts::TAU;
            let p = Vec3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            grid.push(m.vertex(p, p));
        }
    }
    let at = |r: u32, s: u32| grid[(r * (segments + 1) + s) as usize];
    for r in 0..rings {
        for s in 0..segments {
            m.quad(at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s + 1));
        }
    }
    m
}

/// Terrain triangles are laid on this grid (the physics trimesh uses the same one, so
/// rendered depth and ray casts agree), metres.
pub const TERRAIN_CELL_M: f32 = 2.0;

/// Terrain chunks are this many cells on a side: frustum culling works per chunk.
pub const TERRAIN_CHUNK_CELLS: u32 = 8;

/// One square of terrain: its grid cells [i0, i1) x [j0, j1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TerrainChunk {
    /// First and one-past-last cell column.
    pub i: (u32, u32),
    /// First and one-past-last cell row.
    pub j: (u32, u32),
}

/// The terrain grid: cells per side and cell size.
pub fn terrain_grid(terrain: &Terrain) -> (u32, f32) {
    let half = terrain.half_extent_m;
    let n = ((2.0 * half / TERRAIN_CELL_M).ceil() as u32).max(1);
    (n, 2.0 * half / n as f32)
}

/// The chunks covering the terrain grid.
pub fn terrain_chunks(terrain: &Terrain) -> Vec<TerrainChunk> {
    let (n, _) = terrain_grid(terrain);
    let mut chunks = Vec::new();
    for j0 in (0..n).step_by(TERRAIN_CHUNK_CELLS as usize) {
        for i0 in (0..n).step_by(TERRAIN_CHUNK_CELLS as usize) {
            chunks.push(TerrainChunk {
                i: (i0, (i0 + TERRAIN_CHUNK_CELLS).min(n)),
                j: (j0, (j0 + TERRAIN_CHUNK_CELLS).min(n)),
            });
        }
    }
    chunks
}

/// The world position of grid vertex (i, j).
pub fn terrain_vertex(terrain: &Terrain, i: u32, j: u32) -> Vec3 {
    let (_, step) = terrain_grid(terrain);
    let half = terrain.half_extent_m;
    let p = Vec2::new(-half + i as f32 * step, -half + j as f32 * step);
    p.extend(terrain.height_at(p))
}

/// A chunk's mesh, in world coordinates; each quad splits along its (i, j)-(i+1, j+1)
/// diagonal like the physics trimesh.
pub fn terrain_chunk_mesh(terrain: &Terrain, chunk: TerrainChunk) -> MeshData {
    let mut m = MeshData::default();
    let cols = chunk.i.1 - chunk.i.0 + 1;
    for j in chunk.j.0..=chunk.j.1 {
        for i in chunk.i.0..=chunk.i.1 {
            let p = terrain_vertex(terrain, i, j);
            let g = terrain.gradient_at(p.truncate());
            m.vertex(p, Vec3::new(-g.x, -g.y, 1.0));
        }
    }
    let at = |i: u32, j: u32| (j - chunk.j.0) * cols + (i - chunk.i.0);
    for j in chunk.j.0..chunk.j.1 {
        for i in chunk.i.0..chunk.i.1 {
            m.quad(at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
        }
    }
    m
}

/// A chunk's bounding sphere (centre, radius), world frame.
pub fn terrain_chunk_bounds(terrain: &Terrain, chunk: TerrainChunk) -> (Vec3, f32) {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for j in chunk.j.0..=chunk.j.1 {
        for i in chunk.i.0..=chunk.i.1 {
            let p = terrain_vertex(terrain, i, j);
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    (0.5 * (lo + hi), 0.5 * (hi - lo).length())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle winds counter-clockwise seen from outside (its normal points away
    /// from the centre) for the closed unit shapes.
    #[test]
    fn closed_shapes_wind_outward() {
        for (name, mesh) in [
            ("cube", cube()),
            ("cylinder", cylinder(12)),
            ("cone", cone(12)),
            ("sphere", sphere(12, 8)),
        ] {
            for t in mesh.indices.chunks(3) {
                let p = |i: u32| Vec3::from_array(mesh.vertices[i as usize].position);
                let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
                let n = (b - a).cross(c - a);
                if n.length() < 1e-6 {
                    continue;
                }
                let centroid = (a + b + c) / 3.0;
                assert!(
                    n.dot(centroid) > -1e-4,
                    "{name}: inward triangle at {centroid}"
                );
            }
        }
    }
}
