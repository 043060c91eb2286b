//! The invariants a hand-edited scene must keep ([`Scene::validate`]): finite numbers,
//! positive and bounded sizes, a search disk and spawn on the terrain, unique ids, targets
//! that exist. The first broken one is reported, naming the field.

use std::fmt::Display;

use glam::{Vec2, Vec3};

use super::terrain::MAX_HALF_EXTENT_M;
use super::{Entity, Part, Scene, FORMAT_VERSION};
use crate::error::{EngineError, Result};

/// The error for `field` of the scene from `context`: `value` broke the rule `reason`.
fn bad(context: &str, field: String, value: &dyn Display, reason: &str) -> Result<()> {
    Err(EngineError::invalid(context, field, value, reason))
}

impl Scene {
    /// Checks the invariants a hand-edited scene must keep: finite numbers, positive and
    /// bounded sizes, a search disk and spawn on the terrain, unique ids, targets that
    /// exist. `context` names the source in errors.
    pub fn validate(&self, context: &str) -> Result<()> {
        self.validate_header(context)?;
        self.terrain.validate(context)?;
        self.validate_on_terrain(context)?;
        let mut ids: Vec<u32> = Vec::with_capacity(self.entities.len());
        for (i, e) in self.entities.iter().enumerate() {
            validate_entity(context, i, e)?;
            ids.push(e.id);
        }
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return bad(context, "entities[].id".into(), &w[0], "ids must be unique");
        }
        if self.truth.target_ids.is_empty() {
            return bad(
                context,
                "truth.target_ids".into(),
                &"[]",
                "a scene needs at least one target",
            );
        }
        for id in self.truth.target_ids.iter().chain([&self.truth.primary_id]) {
            if self.entity(*id).is_none() {
                return bad(
                    context,
                    "truth.target_ids".into(),
                    id,
                    "no entity has this id",
                );
            }
        }
        Ok(())
    }

    /// The format version, the search disk and the spawn.
    fn validate_header(&self, context: &str) -> Result<()> {
        if self.format_version != FORMAT_VERSION {
            return bad(
                context,
                "format_version".into(),
                &self.format_version,
                &format!("this build reads version {FORMAT_VERSION}"),
            );
        }
        let r = self.search_disk.radius_m;
        if !(r.is_finite() && r > 0.0) {
            return bad(
                context,
                "search_disk.radius_m".into(),
                &r,
                "must be a positive number",
            );
        }
        if !self.search_disk.centre_m.is_finite() {
            return bad(
                context,
                "search_disk.centre_m".into(),
                &self.search_disk.centre_m,
                "must be finite",
            );
        }
        for (name, v) in [
            ("spawn.ugv_m", self.spawn.ugv_m),
            ("spawn.uav_m", self.spawn.uav_m),
        ] {
            if !v.is_finite() {
                return bad(context, name.into(), &v, "must be finite");
            }
        }
        Ok(())
    }

    /// The search disk and the spawn lie on the terrain square (the robots plan and
    /// drive over it; a disk far off it sends them on routes of no end).
    fn validate_on_terrain(&self, context: &str) -> Result<()> {
        let half = self.terrain.half_extent_m;
        let disk = &self.search_disk;
        if (disk.centre_m.abs() + Vec2::splat(disk.radius_m)).max_element() > half {
            return bad(
                context,
                "search_disk".into(),
                &format!("centre {} radius {}", disk.centre_m, disk.radius_m),
                &format!("must lie on the terrain (within {half} m of the origin on x and y)"),
            );
        }
        for (name, v) in [
            ("spawn.ugv_m", self.spawn.ugv_m),
            ("spawn.uav_m", self.spawn.uav_m),
        ] {
            if v.abs().max_element() > half {
                return bad(
                    context,
                    name.into(),
                    &v,
                    &format!("must lie on the terrain (within {half} m of the origin on x and y)"),
                );
            }
        }
        Ok(())
    }
}

/// Entity `i`: its id, placement, visible fraction and parts.
fn validate_entity(context: &str, i: usize, e: &Entity) -> Result<()> {
    let at = format!("entities[{i}] ('{}')", e.label);
    if e.id == 0 {
        return bad(
            context,
            format!("{at}.id"),
            &e.id,
            "ids start at 1 (0 means nothing)",
        );
    }
    if !(e.position_m.is_finite() && e.yaw_rad.is_finite() && e.size_m.is_finite()) {
        return bad(
            context,
            format!("{at}.position_m"),
            &e.position_m,
            "must be finite",
        );
    }
    if e.position_m.abs().max_element() > MAX_COORDINATE_M
        || e.size_m.abs().max_element() > MAX_COORDINATE_M
    {
        return bad(
            context,
            format!("{at}.position_m"),
            &format!("{} (size {})", e.position_m, e.size_m),
            &format!("position and size must be within {MAX_COORDINATE_M} m"),
        );
    }
    if let Some(nu) = e.visible_fraction {
        if !(nu > 0.0 && nu <= 1.0) {
            return bad(
                context,
                format!("{at}.visible_fraction"),
                &nu,
                "must be in (0, 1]",
            );
        }
    }
    for (k, p) in e.parts.iter().enumerate() {
        if !part_is_valid(p) {
            return bad(
                context,
                format!("{at}.parts[{k}]"),
                &format!("{:?}", p.shape),
                &format!(
                    "needs a centre within {MAX_COORDINATE_M} m, a unit rotation and sizes \
                     above 0 and at most {MAX_PART_HALF_EXTENT_M} m"
                ),
            );
        }
    }
    Ok(())
}

/// The largest coordinate, and entity size, a scene may hold, metres: twice the largest
/// terrain's half side (the physics works in f32 and fails on sizes near its limit).
const MAX_COORDINATE_M: f32 = 2.0 * MAX_HALF_EXTENT_M;

/// The largest half extent of a part, metres.
const MAX_PART_HALF_EXTENT_M: f32 = MAX_HALF_EXTENT_M;

/// Whether a part has a centre within [`MAX_COORDINATE_M`], a unit rotation and sizes
/// above 0 and at most [`MAX_PART_HALF_EXTENT_M`] (a size that is not a number is not
/// positive).
fn part_is_valid(p: &Part) -> bool {
    let half = p.shape.half_extents_m();
    p.centre_m.is_finite()
        && p.centre_m.abs().max_element() <= MAX_COORDINATE_M
        && p.rotation.is_finite()
        && (p.rotation.length() - 1.0).abs() < 1e-3
        && half.cmpgt(Vec3::ZERO).all()
        && half.cmple(Vec3::splat(MAX_PART_HALF_EXTENT_M)).all()
}

#[cfg(test)]
mod tests {
    use glam::Quat;

    use super::*;
    use crate::scene::{Material, Shape};

    fn part(shape: Shape) -> Part {
        Part {
            shape,
            centre_m: Vec3::new(1.0, 2.0, 0.5),
            rotation: Quat::IDENTITY,
            material: Material::Stone,
            solid: true,
            hidden_ends: false,
        }
    }

    #[test]
    fn a_part_needs_positive_sizes_on_every_axis() {
        let ok = [
            Shape::Cuboid {
                half_extents_m: Vec3::new(0.1, 0.2, 0.3),
            },
            Shape::Cylinder {
                radius_m: 0.2,
                half_height_m: 1.0,
            },
            Shape::Cone {
                radius_m: 0.2,
                half_height_m: 1.0,
            },
            Shape::Sphere { radius_m: 0.5 },
        ];
        for shape in ok {
            assert!(part_is_valid(&part(shape)), "{shape:?}");
        }
        let broken = [
            Shape::Cuboid {
                half_extents_m: Vec3::new(0.1, 0.0, 0.3),
            },
            Shape::Cuboid {
                half_extents_m: Vec3::new(f32::NAN, 0.2, 0.3),
            },
            Shape::Cylinder {
                radius_m: f32::NAN,
                half_height_m: 1.0,
            },
            Shape::Cone {
                radius_m: 0.2,
                half_height_m: -1.0,
            },
            Shape::Sphere { radius_m: 0.0 },
        ];
        for shape in broken {
            assert!(!part_is_valid(&part(shape)), "{shape:?}");
        }
    }

    #[test]
    fn a_part_needs_a_unit_rotation_and_a_finite_centre() {
        let sphere = Shape::Sphere { radius_m: 0.5 };
        let mut p = part(sphere);
        p.rotation = Quat::from_xyzw(0.0, 0.0, 0.0, 2.0);
        assert!(!part_is_valid(&p));
        let mut p = part(sphere);
        p.centre_m.z = f32::INFINITY;
        assert!(!part_is_valid(&p));
    }
}
