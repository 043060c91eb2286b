//! The scene's geometry on the GPU, uploaded once: every unit mesh at each level of detail
//! and every terrain chunk in one vertex and one index buffer (a [`MeshRange`] per mesh
//! slot), and the instances in one storage buffer. Also which mesh slot an instance draws.

use super::instances::{self, Instance, MeshKind};
use super::mesh;
use crate::scene::Scene;

/// Levels of detail of the round shapes: segments around, by on-screen radius.
const LOD_SEGMENTS: [u32; 3] = [24, 12, 6];

/// The unit meshes, in upload order: the cube, then each round shape at each level; the
/// terrain chunks follow them.
const MESH_SLOTS: [(MeshKind, usize); 13] = [
    (MeshKind::Cube, 0),
    (MeshKind::OpenCylinder, 0),
    (MeshKind::OpenCylinder, 1),
    (MeshKind::OpenCylinder, 2),
    (MeshKind::Cylinder, 0),
    (MeshKind::Cylinder, 1),
    (MeshKind::Cylinder, 2),
    (MeshKind::Cone, 0),
    (MeshKind::Cone, 1),
    (MeshKind::Cone, 2),
    (MeshKind::Sphere, 0),
    (MeshKind::Sphere, 1),
    (MeshKind::Sphere, 2),
];

/// The mesh slot an instance draws at a level of detail. Slots are in draw order: near
/// occluders (sorted front to back within each slot) first, so early depth tests reject
/// what they hide, and the terrain, which everything stands on, last.
pub(super) fn slot_of(inst: &Instance, lod: usize) -> usize {
    if let Some(chunk) = inst.terrain_chunk {
        return MESH_SLOTS.len() + chunk;
    }
    let lod = if inst.mesh == MeshKind::Cube {
        0
    } else {
        lod.min(2)
    };
    MESH_SLOTS
        .iter()
        .position(|s| *s == (inst.mesh, lod))
        .unwrap_or(0)
}

/// Where one mesh slot's triangles lie in the shared buffers.
#[derive(Clone, Copy, Debug)]
pub(super) struct MeshRange {
    /// Its first vertex in the vertex buffer.
    pub base_vertex: i32,
    /// Its first index in the index buffer.
    pub first_index: u32,
    /// Its index count (three per triangle).
    pub index_count: u32,
}

impl MeshRange {
    /// Triangles of one instance of this mesh.
    pub fn triangles(&self) -> usize {
        self.index_count as usize / 3
    }
}

/// A scene's meshes and instances, resident on the device.
pub(super) struct Geometry {
    /// Every mesh's vertices.
    pub vertices: wgpu::Buffer,
    /// Every mesh's indices.
    pub indices: wgpu::Buffer,
    /// Per mesh slot, its range in the two buffers.
    pub meshes: Vec<MeshRange>,
    /// The instances, as culling sees them.
    pub instances: Vec<Instance>,
    /// The instances, as the shader reads them (binding 1).
    pub instance_buffer: wgpu::Buffer,
}

impl Geometry {
    /// Builds the unit meshes and `scene`'s terrain chunks and instances, and uploads them.
    pub fn upload(device: &wgpu::Device, scene: &Scene) -> Self {
        let mut all_vertices: Vec<mesh::Vertex> = Vec::new();
        let mut all_indices: Vec<u32> = Vec::new();
        let mut meshes = Vec::with_capacity(MESH_SLOTS.len());
        let unit = MESH_SLOTS.iter().map(|(kind, lod)| {
            let n = LOD_SEGMENTS[*lod];
            match kind {
                MeshKind::Cube | MeshKind::Terrain => mesh::cube(),
                MeshKind::Cylinder => mesh::cylinder(n),
                MeshKind::OpenCylinder => mesh::open_cylinder(n),
                MeshKind::Cone => mesh::cone(n),
                MeshKind::Sphere => mesh::sphere(n, (n / 2 + 2).max(5)),
            }
        });
        let chunks = mesh::terrain_chunks(&scene.terrain)
            .into_iter()
            .map(|c| mesh::terrain_chunk_mesh(&scene.terrain, c));
        for data in unit.chain(chunks) {
            meshes.push(MeshRange {
                base_vertex: all_vertices.len() as i32,
                first_index: all_indices.len() as u32,
                index_count: data.indices.len() as u32,
            });
            all_vertices.extend(data.vertices);
            all_indices.extend(data.indices);
        }
        let vertices = buffer_init(
            device,
            "vertices",
            bytemuck::cast_slice(&all_vertices),
            wgpu::BufferUsages::VERTEX,
        );
        let indices = buffer_init(
            device,
            "indices",
            bytemuck::cast_slice(&all_indices),
            wgpu::BufferUsages::INDEX,
        );
        let instances = instances::from_scene(scene);
        let gpu_instances: Vec<instances::GpuInstance> = instances.iter().map(|i| i.gpu).collect();
        let instance_buffer = buffer_init(
            device,
            "instances",
            bytemuck::cast_slice(&gpu_instances),
            wgpu::BufferUsages::STORAGE,
        );
        Self {
            vertices,
            indices,
            meshes,
            instances,
            instance_buffer,
        }
    }

    /// Triangles of every instance, drawn at full detail (what an unculled frame costs).
    pub fn full_detail_triangles(&self) -> usize {
        self.instances
            .iter()
            .map(|i| {
                self.meshes
                    .get(slot_of(i, 0))
                    .map_or(0, MeshRange::triangles)
            })
            .sum()
    }
}

/// A buffer holding `contents`, zero-padded to at least 4 bytes and wgpu's copy alignment.
fn buffer_init(
    device: &wgpu::Device,
    label: &str,
    contents: &[u8],
    usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    let mut padded = contents.to_vec();
    let size = padded
        .len()
        .max(4)
        .next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT as usize);
    padded.resize(size, 0);
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: &padded,
        usage,
    })
}

#[cfg(test)]
mod tests {
    use bytemuck::Zeroable;
    use glam::Vec3;

    use super::*;

    fn instance(mesh: MeshKind, terrain_chunk: Option<usize>) -> Instance {
        Instance {
            mesh,
            centre_m: Vec3::ZERO,
            radius_m: 1.0,
            terrain_chunk,
            round_radius_m: 1.0,
            gpu: instances::GpuInstance::zeroed(),
        }
    }

    #[test]
    fn each_shape_and_level_has_its_own_slot_and_terrain_comes_last() {
        assert_eq!(slot_of(&instance(MeshKind::Cube, None), 2), 0);
        assert_eq!(slot_of(&instance(MeshKind::OpenCylinder, None), 0), 1);
        assert_eq!(slot_of(&instance(MeshKind::Cylinder, None), 1), 5);
        assert_eq!(slot_of(&instance(MeshKind::Sphere, None), 9), 12);
        let terrain = instance(MeshKind::Terrain, Some(3));
        assert_eq!(slot_of(&terrain, 0), MESH_SLOTS.len() + 3);
    }
}
