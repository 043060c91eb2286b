//! A body's memory of the last ground heights it asked for ([`GroundMemo`]).

use glam::Vec2;

use crate::world::World;

/// The last two ground heights a body asked for, by point: a body asks of the point it
/// moved to on one step again on the next, and a hovering UAV of the same points all
/// along; the terrain is a pure function, so the memory answers exactly.
#[derive(Clone, Copy, Debug)]
pub(crate) struct GroundMemo {
    slots: [(Vec2, f32); 2],
    /// The slot the next new point replaces (not the one last asked for).
    evict: usize,
}

impl Default for GroundMemo {
    fn default() -> Self {
        Self {
            // NaN points are never equal to any asked for.
            slots: [(Vec2::NAN, 0.0); 2],
            evict: 0,
        }
    }
}

impl GroundMemo {
    /// [`World::ground_height_m`] at `p`.
    pub(crate) fn height_m(&mut self, world: &World, p: Vec2) -> f32 {
        if let Some(k) = self.slots.iter().position(|(q, _)| *q == p) {
            self.evict = 1 - k;
            return self.slots[k].1;
        }
        let h = world.ground_height_m(p);
        self.slots[self.evict] = (p, h);
        self.evict = 1 - self.evict;
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A body's remembered ground heights are the world's, whatever the order of asking:
    /// repeats, alternations, new points, the origin and its negative zero.
    #[test]
    fn remembered_ground_heights_are_the_worlds() {
        let (_, world) = crate::world::test_world(crate::scene::Tier::Hiker, 3);
        let mut rng = crate::rng::Rng::new(4, "ground memo");
        let mut memo = GroundMemo::default();
        let mut points = vec![Vec2::ZERO, Vec2::new(-0.0, 0.0), Vec2::new(3.0, -7.5)];
        for _ in 0..40 {
            points.push(Vec2::new(rng.range(-60.0, 60.0), rng.range(-60.0, 60.0)));
        }
        let mut remembered = 0;
        for _ in 0..2000 {
            let p = points[rng
                .range_usize(0, points.len() - 1)
                .min(rng.range_usize(0, 3))];
            remembered += usize::from(memo.slots.iter().any(|(q, _)| *q == p));
            let h = memo.height_m(&world, p);
            assert_eq!(h.to_bits(), world.ground_height_m(p).to_bits(), "{p}");
        }
        assert!(remembered > 500, "{remembered} answered from memory");
    }
}
