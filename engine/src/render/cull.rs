//! What one camera draws: frustum culling of the instances' bounding spheres, the level of
//! detail of round shapes by their on-screen size, and the front-to-back order within each
//! mesh slot, as a visible list and the draw ranges over it.

use super::camera::{self, CameraPose};
use super::geometry::slot_of;
use super::instances::Instance;
use super::RenderConfig;

/// On-screen radius (pixels) above which each level of detail is used. A polygon of n
/// sides misses its circle by r (1 - cos(pi / n)); these bounds keep that under 1% of the
/// range (the renderer's depth contract) and under a pixel at the silhouette.
const LOD_MIN_PX: [f32; 3] = [64.0, 16.0, 0.0];

/// The level of detail of a round shape of `radius_m` whose nearest point is `z_m` ahead
/// of a camera of focal length `fy_px`.
fn lod_for(fy_px: f32, radius_m: f32, z_m: f32) -> usize {
    let px = fy_px * radius_m / z_m.max(camera::NEAR_M);
    LOD_MIN_PX.iter().position(|min| px >= *min).unwrap_or(2)
}

/// One indexed draw: `count` visible instances of mesh slot `mesh_slot`, from `start` in
/// the visible list.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct DrawRange {
    /// The mesh slot drawn.
    pub mesh_slot: usize,
    /// First entry in the visible list.
    pub start: u32,
    /// Entries drawn.
    pub count: u32,
}

/// The culling pass's reusable lists (kept between frames for their capacity).
#[derive(Debug, Default)]
pub(super) struct Culler {
    /// Per mesh slot, (depth bits << 32 | instance index) of this frame's visible instances.
    visible_by_mesh: Vec<Vec<u64>>,
    /// This frame's visible instance indices in draw order.
    visible: Vec<u32>,
}

impl Culler {
    /// A culler for `mesh_slots` mesh slots.
    pub fn new(mesh_slots: usize) -> Self {
        Self {
            visible_by_mesh: vec![Vec::new(); mesh_slots],
            visible: Vec::new(),
        }
    }

    /// The last [`Culler::cull`]'s visible instance indices, in draw order.
    pub fn visible(&self) -> &[u32] {
        &self.visible
    }

    /// Culls `instances` for a camera at `pose` and picks levels of detail; keeps the
    /// visible instances (front to back within each mesh slot) and returns the draw ranges
    /// over them, in draw order.
    pub fn cull(
        &mut self,
        config: &RenderConfig,
        instances: &[Instance],
        pose: &CameraPose,
    ) -> Vec<DrawRange> {
        for list in &mut self.visible_by_mesh {
            list.clear();
        }
        self.sort_into_slots(config, instances, pose);
        self.visible.clear();
        let mut ranges = Vec::new();
        for (slot, list) in self.visible_by_mesh.iter_mut().enumerate() {
            if list.is_empty() {
                continue;
            }
            // Non-negative f32 bits sort like the floats: front to back.
            list.sort_unstable();
            ranges.push(DrawRange {
                mesh_slot: slot,
                start: self.visible.len() as u32,
                count: list.len() as u32,
            });
            self.visible
                .extend(list.iter().map(|key| (*key & 0xFFFF_FFFF) as u32));
        }
        ranges
    }

    /// Files every instance inside the frustum under its mesh slot, keyed by its depth.
    fn sort_into_slots(
        &mut self,
        config: &RenderConfig,
        instances: &[Instance],
        pose: &CameraPose,
    ) {
        let k = config.intrinsics;
        let camera_from_world = pose.camera_from_world();
        let x_min = -k.cx_px / k.fx_px;
        let x_max = (k.width_px as f32 - k.cx_px) / k.fx_px;
        let y_min = -k.cy_px / k.fy_px;
        let y_max = (k.height_px as f32 - k.cy_px) / k.fy_px;
        let norm = |s: f32| (1.0 + s * s).sqrt();
        for (index, inst) in instances.iter().enumerate() {
            let r = inst.radius_m;
            let (lod, z) = if r.is_finite() {
                let p = camera_from_world.transform_point3(inst.centre_m);
                if config.frustum_culling {
                    let outside = p.z + r < camera::NEAR_M
                        || p.z - r > config.max_range_m
                        || (p.x - x_min * p.z) / norm(x_min) < -r
                        || (x_max * p.z - p.x) / norm(x_max) < -r
                        || (p.y - y_min * p.z) / norm(y_min) < -r
                        || (y_max * p.z - p.y) / norm(y_max) < -r;
                    if outside {
                        continue;
                    }
                }
                let lod = if config.level_of_detail {
                    lod_for(k.fy_px, inst.round_radius_m, p.z - r)
                } else {
                    0
                };
                (lod, p.z)
            } else {
                (0, f32::INFINITY)
            };
            if let Some(list) = self.visible_by_mesh.get_mut(slot_of(inst, lod)) {
                list.push(((z.max(0.0).to_bits() as u64) << 32) | index as u64);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use bytemuck::Zeroable;
    use glam::Vec3;

    use super::*;
    use crate::render::instances::{GpuInstance, MeshKind};

    fn sphere_at(centre_m: Vec3, radius_m: f32) -> Instance {
        Instance {
            mesh: MeshKind::Sphere,
            centre_m,
            radius_m,
            terrain_chunk: None,
            round_radius_m: radius_m,
            gpu: GpuInstance::zeroed(),
        }
    }

    /// A camera at the origin looking along +x (level, heading east).
    fn pose() -> CameraPose {
        CameraPose::from_yaw_decline(Vec3::ZERO, 0.0, 0.0)
    }

    #[test]
    fn the_level_of_detail_follows_the_on_screen_radius() {
        assert_eq!(lod_for(100.0, 1.0, 1.0), 0);
        assert_eq!(lod_for(100.0, 1.0, 5.0), 1);
        assert_eq!(lod_for(100.0, 1.0, 50.0), 2);
        // Nearer than the near plane counts as at the near plane.
        assert_eq!(lod_for(100.0, 1.0, -3.0), 0);
    }

    #[test]
    fn what_is_behind_or_beyond_range_is_culled_and_the_rest_sorted_front_to_back() {
        let config = RenderConfig::default();
        let instances = [
            sphere_at(Vec3::new(-10.0, 0.0, 0.0), 1.0),
            sphere_at(Vec3::new(30.0, 0.0, 0.0), 0.5),
            sphere_at(Vec3::new(20.0, 0.0, 0.0), 0.5),
            sphere_at(Vec3::new(5000.0, 0.0, 0.0), 1.0),
        ];
        let mut culler = Culler::new(16);
        let ranges = culler.cull(&config, &instances, &pose());
        let drawn: u32 = ranges.iter().map(|r| r.count).sum();
        assert_eq!(drawn, 2, "{ranges:?}");
        assert_eq!(culler.visible(), &[2, 1]);

        let everything = RenderConfig {
            frustum_culling: false,
            level_of_detail: false,
            ..config
        };
        let ranges = culler.cull(&everything, &instances, &pose());
        assert_eq!(ranges.len(), 1, "one mesh slot at full detail: {ranges:?}");
        assert_eq!(
            culler.visible(),
            &[0, 2, 1, 3],
            "behind the camera sorts as depth 0"
        );
    }
}
