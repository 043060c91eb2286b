//! The generators' toolkit: local frames, primitive constructors, walls with openings,
//! and a builder that hands out ids and keeps placements apart.

use std::f32::consts::FRAC_PI_2;

use glam::{Quat, Vec2, Vec3};

use super::{
    Entity, EntityKind, GroundTruth, Material, Part, Scene, SearchDisk, Shape, Spawn, Terrain,
    Tier, FORMAT_VERSION,
};
use crate::rng::Rng;

/// How far walls and foundations reach below the ground, so gentle terrain leaves no gaps.
pub(crate) const FOUNDATION_SINK_M: f32 = 0.3;

/// A local frame on the ground: origin (world) and yaw about +z.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Frame {
    pub origin: Vec3,
    pub yaw: f32,
}

impl Frame {
    pub fn rot(&self) -> Quat {
        Quat::from_rotation_z(self.yaw)
    }

    pub fn point(&self, local: Vec3) -> Vec3 {
        self.origin + self.rot() * local
    }

    fn part(&self, shape: Shape, centre: Vec3, local_rot: Quat, material: Material) -> Part {
        Part {
            shape,
            centre_m: self.point(centre),
            rotation: (self.rot() * local_rot).normalize(),
            material,
            solid: true,
            hidden_ends: false,
        }
    }

    /// A box centred at `centre` (local) with half extents `half`, axis-aligned in the frame.
    pub fn cuboid(&self, centre: Vec3, half: Vec3, material: Material) -> Part {
        self.cuboid_rot(centre, half, Quat::IDENTITY, material)
    }

    /// A box with an extra local rotation.
    pub fn cuboid_rot(
        &self,
        centre: Vec3,
        half: Vec3,
        local_rot: Quat,
        material: Material,
    ) -> Part {
        self.part(
            Shape::Cuboid {
                half_extents_m: half,
            },
            centre,
            local_rot,
            material,
        )
    }

    /// A vertical cylinder.
    pub fn cylinder(
        &self,
        centre: Vec3,
        radius: f32,
        half_height: f32,
        material: Material,
    ) -> Part {
        self.cylinder_rot(centre, radius, half_height, Quat::IDENTITY, material)
    }

    /// A cylinder lying along the frame's x or y axis.
    pub fn cylinder_along(
        &self,
        axis: Along,
        centre: Vec3,
        radius: f32,
        half_length: f32,
        material: Material,
    ) -> Part {
        let local_rot = match axis {
            Along::X => Quat::from_rotation_y(FRAC_PI_2),
            Along::Y => Quat::from_rotation_x(FRAC_PI_2),
        };
        self.cylinder_rot(centre, radius, half_length, local_rot, material)
    }

    /// A cylinder whose axis, local z, is turned by `local_rot` in the frame.
    fn cylinder_rot(
        &self,
        centre: Vec3,
        radius: f32,
        half_height: f32,
        local_rot: Quat,
        material: Material,
    ) -> Part {
        let shape = Shape::Cylinder {
            radius_m: radius,
            half_height_m: half_height,
        };
        self.part(shape, centre, local_rot, material)
    }

    /// An upright cone, apex up.
    pub fn cone(&self, centre: Vec3, radius: f32, half_height: f32, material: Material) -> Part {
        self.part(
            Shape::Cone {
                radius_m: radius,
                half_height_m: half_height,
            },
            centre,
            Quat::IDENTITY,
            material,
        )
    }

    /// A sphere.
    pub fn sphere(&self, centre: Vec3, radius: f32, material: Material) -> Part {
        self.part(
            Shape::Sphere { radius_m: radius },
            centre,
            Quat::IDENTITY,
            material,
        )
    }
}

/// A frame axis a lying cylinder runs along ([`Frame::cylinder_along`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Along {
    /// The frame's x axis.
    X,
    /// The frame's y axis.
    Y,
}

/// A hole in a wall: centred `offset_m` along the wall, from `bottom_m` to `top_m`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Opening {
    pub offset_m: f32,
    pub width_m: f32,
    pub bottom_m: f32,
    pub top_m: f32,
}

impl Opening {
    /// A doorway from the floor.
    pub fn door(offset_m: f32, width_m: f32, height_m: f32) -> Self {
        Self {
            offset_m,
            width_m,
            bottom_m: 0.0,
            top_m: height_m,
        }
    }

    /// A window.
    pub fn window(offset_m: f32, width_m: f32, bottom_m: f32, top_m: f32) -> Self {
        Self {
            offset_m,
            width_m,
            bottom_m,
            top_m,
        }
    }
}

/// A straight wall from `a` to `b` (local planar), `height` tall from the frame's ground,
/// with openings. Pieces that touch the ground reach [`FOUNDATION_SINK_M`] below it.
pub(crate) fn wall(
    frame: &Frame,
    a: Vec2,
    b: Vec2,
    height: f32,
    thickness: f32,
    openings: &[Opening],
    material: Material,
) -> Vec<Part> {
    let length = a.distance(b);
    if length < 1e-3 || height <= 0.0 {
        return Vec::new();
    }
    let dir = (b - a) / length;
    let yaw = dir.y.atan2(dir.x);
    let local_rot = Quat::from_rotation_z(yaw);
    let mut parts = Vec::new();
    let mut piece = |from: f32, to: f32, bottom: f32, top: f32| {
        let (from, to) = (from.max(0.0), to.min(length));
        let bottom = if bottom <= 1e-3 {
            -FOUNDATION_SINK_M
        } else {
            bottom
        };
        if to - from < 0.05 || top - bottom < 0.05 {
            return;
        }
        let mid = a + dir * (0.5 * (from + to));
        parts.push(frame.cuboid_rot(
            Vec3::new(mid.x, mid.y, 0.5 * (bottom + top)),
            Vec3::new(0.5 * (to - from), 0.5 * thickness, 0.5 * (top - bottom)),
            local_rot,
            material,
        ));
    };
    let mut sorted: Vec<Opening> = openings.to_vec();
    sorted.sort_by(|p, q| p.offset_m.total_cmp(&q.offset_m));
    let mut cursor = 0.0;
    for o in &sorted {
        let start = o.offset_m - 0.5 * o.width_m;
        let end = o.offset_m + 0.5 * o.width_m;
        piece(cursor, start, 0.0, height);
        piece(start, end, 0.0, o.bottom_m);
        piece(start, end, o.top_m, height);
        cursor = end;
    }
    piece(cursor, length, 0.0, height);
    parts
}

/// A rectangular slab (floor, roof plane) between two local corners at height `z`.
pub(crate) fn slab(
    frame: &Frame,
    min: Vec2,
    max: Vec2,
    z: f32,
    thickness: f32,
    material: Material,
) -> Part {
    let c = 0.5 * (min + max);
    let h = 0.5 * (max - min);
    frame.cuboid(
        Vec3::new(c.x, c.y, z),
        Vec3::new(h.x, h.y, 0.5 * thickness),
        material,
    )
}

/// A gable roof over a `length` x `width` footprint (ridge along local x), eaves at
/// `eave_z`, ridge at `ridge_z`.
pub(crate) fn gable_roof(
    frame: &Frame,
    length: f32,
    width: f32,
    eave_z: f32,
    ridge_z: f32,
    material: Material,
) -> Vec<Part> {
    let rise = (ridge_z - eave_z).max(0.1);
    let run = 0.5 * width + 0.3;
    let slope_len = (rise * rise + run * run).sqrt();
    let angle = rise.atan2(run);
    let t = 0.2;
    [-1.0_f32, 1.0]
        .into_iter()
        .map(|side| {
            let centre = Vec3::new(0.0, side * 0.5 * run, eave_z + 0.5 * rise);
            frame.cuboid_rot(
                centre,
                Vec3::new(0.5 * length + 0.3, 0.5 * slope_len, 0.5 * t),
                Quat::from_rotation_x(side * angle),
                material,
            )
        })
        .collect()
}

/// Hands out entity ids and keeps placements apart.
pub(crate) struct Builder {
    pub rng: Rng,
    pub terrain: Terrain,
    pub disk: SearchDisk,
    pub entities: Vec<Entity>,
    occupied: Vec<(Vec2, f32)>,
}

impl Builder {
    pub fn new(rng: Rng, terrain: Terrain, disk: SearchDisk) -> Self {
        Self {
            rng,
            terrain,
            disk,
            entities: Vec::new(),
            occupied: Vec::new(),
        }
    }

    /// Ground height at a point.
    pub fn ground(&self, p: Vec2) -> f32 {
        self.terrain.height_at(p)
    }

    /// The lowest ground under a footprint of `radius` around `p` (for foundations).
    pub fn ground_min(&self, p: Vec2, radius: f32) -> f32 {
        [Vec2::ZERO, Vec2::X, -Vec2::X, Vec2::Y, -Vec2::Y]
            .into_iter()
            .map(|d| self.ground(p + d * radius))
            .fold(f32::INFINITY, f32::min)
    }

    /// A frame on the ground at `p`.
    pub fn frame(&self, p: Vec2, yaw: f32) -> Frame {
        Frame {
            origin: p.extend(self.ground(p)),
            yaw,
        }
    }

    /// A frame at the lowest ground of a footprint (buildings).
    pub fn frame_low(&self, p: Vec2, yaw: f32, radius: f32) -> Frame {
        Frame {
            origin: p.extend(self.ground_min(p, radius)),
            yaw,
        }
    }

    /// Adds an entity; returns its id.
    pub fn add(
        &mut self,
        label: &str,
        kind: EntityKind,
        frame: &Frame,
        size_m: Vec3,
        visible_fraction: Option<f32>,
        parts: Vec<Part>,
    ) -> u32 {
        let id = self.entities.len() as u32 + 1;
        self.entities.push(Entity {
            id,
            label: label.to_string(),
            kind,
            position_m: frame.origin,
            yaw_rad: frame.yaw,
            size_m,
            visible_fraction,
            parts,
        });
        id
    }

    /// Marks a disc as taken.
    pub fn occupy(&mut self, p: Vec2, radius: f32) {
        self.occupied.push((p, radius));
    }

    /// Whether a disc is free of earlier placements.
    pub fn is_free(&self, p: Vec2, radius: f32) -> bool {
        self.occupied
            .iter()
            .all(|(q, r)| q.distance(p) >= r + radius)
    }

    /// A free spot of `radius` in the annulus [r_min, r_max] around `centre`, inside the
    /// search disk; `None` after `tries` attempts.
    pub fn free_spot(&mut self, centre: Vec2, r_min: f32, r_max: f32, radius: f32) -> Option<Vec2> {
        for _ in 0..400 {
            let a = self.rng.angle();
            let lo2 = r_min * r_min;
            let hi2 = r_max * r_max;
            let r = (lo2 + (hi2 - lo2) * self.rng.unit()).sqrt();
            let p = centre + Vec2::new(a.cos(), a.sin()) * r;
            if self.disk.contains(p) && self.is_free(p, radius) {
                return Some(p);
            }
        }
        None
    }

    /// A free spot anywhere in the disk out to `frac` of its radius.
    pub fn free_spot_in_disk(&mut self, frac: f32, radius: f32) -> Option<Vec2> {
        let c = self.disk.centre_m;
        let r = self.disk.radius_m * frac;
        self.free_spot(c, 0.0, r, radius)
    }

    /// Finishes the scene.
    pub fn finish(
        self,
        tier: Tier,
        seed: u64,
        mission: String,
        spawn: Spawn,
        truth: GroundTruth,
    ) -> Scene {
        Scene {
            format_version: FORMAT_VERSION,
            tier,
            seed,
            mission,
            search_disk: self.disk,
            spawn,
            terrain: self.terrain,
            entities: self.entities,
            truth,
        }
    }
}
