//! The terrain march of the fast casts: conservative steps along a ray over the terrain's
//! raster, never farther than the height gap allows given the terrain's steepest slope (as
//! sphere tracing does for distance fields), one ray at a time or interleaved over
//! [`MARCH_LANES`] rays.

use glam::Vec3;

use crate::world::World;

/// Steps a terrain march takes at most (then the ray is taken to miss).
const MARCH_STEPS: u32 = 64;

/// Rays marched together over the terrain.
const MARCH_LANES: usize = 8;

/// One ray of an interleaved terrain march.
#[derive(Clone, Copy)]
struct Lane {
    dir: Vec3,
    max_m: f32,
    /// The drop toward the terrain per metre along the ray, at its steepest slope.
    closing: f32,
    t: f32,
    steps: u32,
}

/// The outcome of one step of a terrain march.
enum Step {
    /// Go on from this t.
    On(f32),
    /// Done: the hit, or none.
    Done(Option<f32>),
}

impl World {
    /// Where a ray meets the terrain (its 1 m raster): conservative steps along the ray
    /// (never farther than the height gap allows given the terrain's steepest slope), as
    /// sphere tracing does for distance fields, from where the ray drops below the
    /// terrain's highest point.
    pub(super) fn terrain_hit(&self, origin_m: Vec3, dir: Vec3, max_m: f32) -> Option<f32> {
        let (closing, mut t) = self.march_start(origin_m, dir)?;
        for _ in 0..MARCH_STEPS {
            match self.march_step(origin_m, dir, max_m, closing, t) {
                Step::On(next) => t = next,
                Step::Done(found) => return found,
            }
        }
        None
    }

    /// [`World::terrain_hit`] for many rays from one origin (`None`: no ray), the same
    /// steps ray by ray, interleaved over [`MARCH_LANES`] rays at a time so that one ray's
    /// lookups and divisions overlap another's.
    pub(super) fn terrain_hits(
        &self,
        origin_m: Vec3,
        rays: &[Option<(Vec3, f32)>],
        out: &mut Vec<Option<f32>>,
    ) {
        out.clear();
        out.resize(rays.len(), None);
        for (chunk, hits) in rays.chunks(MARCH_LANES).zip(out.chunks_mut(MARCH_LANES)) {
            let mut lanes: [Option<Lane>; MARCH_LANES] = [None; MARCH_LANES];
            for (lane, ray) in lanes.iter_mut().zip(chunk) {
                *lane = ray.and_then(|(dir, max_m)| {
                    let (closing, t) = self.march_start(origin_m, dir)?;
                    Some(Lane {
                        dir,
                        max_m,
                        closing,
                        t,
                        steps: 0,
                    })
                });
            }
            while lanes.iter().any(Option::is_some) {
                for (slot, hit) in lanes.iter_mut().zip(hits.iter_mut()) {
                    let Some(lane) = slot else {
                        continue;
                    };
                    match self.march_step(origin_m, lane.dir, lane.max_m, lane.closing, lane.t) {
                        Step::On(next) if lane.steps + 1 < MARCH_STEPS => {
                            lane.t = next;
                            lane.steps += 1;
                        }
                        Step::On(_) => *slot = None,
                        Step::Done(found) => {
                            *hit = found;
                            *slot = None;
                        }
                    }
                }
            }
        }
    }

    /// Where a march along the unit ray `dir` starts: the closing speed on the terrain
    /// (the drop per metre given its steepest slope) and the first t; `None` when the ray
    /// can never meet it.
    fn march_start(&self, origin_m: Vec3, dir: Vec3) -> Option<(f32, f32)> {
        let closing = -dir.z + self.max_slope * dir.truncate().length();
        if closing <= 1e-6 {
            return None;
        }
        let t = if origin_m.z > self.ground.top_m {
            if dir.z >= 0.0 {
                return None;
            }
            (self.ground.top_m - origin_m.z) / dir.z
        } else {
            0.0
        };
        Some((closing, t))
    }

    /// One step of a terrain march at `t`.
    #[inline]
    fn march_step(&self, origin_m: Vec3, dir: Vec3, max_m: f32, closing: f32, t: f32) -> Step {
        if t > max_m {
            return Step::Done(None);
        }
        let p = origin_m + dir * t;
        let gap = p.z - self.ground.height_at(p.truncate());
        if gap < 0.005 {
            let half = self.terrain.half_extent_m;
            let inside = p.x.abs() <= half && p.y.abs() <= half;
            return Step::Done(inside.then_some(t));
        }
        Step::On(t + gap / closing)
    }
}
