//! Sight lines for batch sensing by the fast casts: what a line meets first ([`Sight`],
//! [`World::sight_fast`]), whether it is clear ([`World::line_of_sight_fast`]), and the
//! shadow-ray shortcut of trying a known blocker first ([`World::sight_blocked_by`],
//! [`World::clear_of`]).

use glam::Vec3;

use crate::world::World;

/// What a sight line meets first ([`World::sight_fast`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Sight {
    /// Nothing before its end but the target.
    Clear,
    /// The terrain, and no object.
    Terrain,
    /// An object's primitive (the terrain may come before it).
    Object {
        /// The primitive, for [`World::sight_blocked_by`].
        primitive: u32,
    },
}

impl World {
    /// Line of sight for batch sensing: what [`World::cast_ray_fast`] says of the sight
    /// line, as [`World::line_of_sight`] reads a cast.
    pub fn line_of_sight_fast(&self, from_m: Vec3, to_m: Vec3, target: Option<u32>) -> bool {
        self.sight_fast(from_m, to_m, target) == Sight::Clear
    }

    /// What the sight line from `from_m` to `to_m` meets first by
    /// [`World::cast_ray_fast`] (`target` itself does not block it). The terrain is not
    /// marched where another object is met first: a terrain hit short of it would block
    /// the line just the same, so an object is named whenever one blocks it (and the
    /// terrain may lie before it).
    pub(crate) fn sight_fast(&self, from_m: Vec3, to_m: Vec3, target: Option<u32>) -> Sight {
        let Some((dir, max_m, limit_m)) = self.sight_ray(from_m, to_m) else {
            return Sight::Clear;
        };
        match self.occluders.cast(from_m, dir, limit_m) {
            Some(hit) if Some(hit.entity_id) != target => Sight::Object {
                primitive: hit.primitive,
            },
            // Nothing, or the target itself: seen unless the terrain comes first.
            object => match self.terrain_hit(from_m, dir, object.map_or(max_m, |h| h.distance_m)) {
                Some(_) => Sight::Terrain,
                None => Sight::Clear,
            },
        }
    }

    /// Whether the bounds of object primitive `primitive` lie clear (by a centimetre) of
    /// the bounds of `target`'s primitives and of the points `a_m` and `b_m`: the test
    /// [`World::sight_blocked_by`] asks for.
    pub(crate) fn clear_of(&self, primitive: u32, target: u32, a_m: Vec3, b_m: Vec3) -> bool {
        let Some((lo, hi)) = self.occluders.bounds(primitive) else {
            return false;
        };
        let (mut t_lo, mut t_hi) = (a_m.min(b_m), a_m.max(b_m));
        if let Some((e_lo, e_hi)) = self.occluders.entity_bounds(target) {
            (t_lo, t_hi) = (t_lo.min(e_lo), t_hi.max(e_hi));
        }
        let (t_lo, t_hi) = (t_lo - Vec3::splat(0.01), t_hi + Vec3::splat(0.01));
        (0..3).any(|k| hi[k] < t_lo[k] || lo[k] > t_hi[k])
    }

    /// Whether object primitive `primitive` blocks the sight line from `from_m` to
    /// `to_m`: it meets the line before its end, by the cast's own tests. When the
    /// primitive is [`World::clear_of`] the target and `to_m`, this is what
    /// [`World::sight_fast`] would find, without the cast: the cast meets the primitive
    /// there or something else before it, and a plane between the two bounds has the eye
    /// and that hit on one side, the target on the other, so the target is not met first.
    /// (A blocker found for one sight line is tried on the next, as shadow rays do.)
    pub(crate) fn sight_blocked_by(&self, primitive: u32, from_m: Vec3, to_m: Vec3) -> bool {
        self.sight_ray(from_m, to_m)
            .is_some_and(|(dir, _, limit_m)| self.occluders.meets(primitive, from_m, dir, limit_m))
    }

    /// The sight line from `from_m` to `to_m` as [`World::cast_ray_fast`] casts it for
    /// [`World::line_of_sight`]'s reading: its unit direction, how far it looks (a
    /// millimetre short of its end) and how far objects are looked for; `None` for a line
    /// too short or not finite, which nothing blocks.
    fn sight_ray(&self, from_m: Vec3, to_m: Vec3) -> Option<(Vec3, f32, f32)> {
        let d = to_m - from_m;
        let length = d.length();
        if length < 1e-4 {
            return None;
        }
        let max_m = length - 1e-3;
        let dir = (d / length).try_normalize()?;
        if !from_m.is_finite() || !max_m.is_finite() || !dir.is_finite() {
            return None;
        }
        Some((dir, max_m, self.object_limit(from_m, dir, max_m)))
    }
}
