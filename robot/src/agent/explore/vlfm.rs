//! VLFM's value map (Yokoyama et al. 2024; paper, Sec. "Comparison Methods", VLFM): the
//! same frontiers as frontier exploration, ranked by a value. VLFM's image-text similarity
//! is replaced, as the paper discloses, by goal-class detection mass near the frontier
//! (the robot's own posterior, lifted above the prior by its goal rays) plus a
//! class-affinity table over the context objects it has detected
//! (`assets/vlfm_affinity.toml`: a proxy, deliberately generous, since it encodes the scene
//! generator's own placement priors).

use glam::Vec2;

use super::frontier::Frontier;
use crate::agent::cue_prior::CueTable;
use crate::agent::tuning::{
    VLFM_AFFINITY_WEIGHT, VLFM_DETECTION_WEIGHT, VLFM_MASS_FULL, VLFM_VALUE_RADIUS_M,
};
use crate::belief::{ContextObject, LogOddsGrid};

const AFFINITY_TOML: &str = include_str!("../../../../assets/vlfm_affinity.toml");

/// The affinities of goal class `class` (label, affinity 0-1) from the shipped table; none
/// for a class it does not list or when it cannot be read.
pub fn affinities(class: &str) -> Vec<(String, f32)> {
    match CueTable::parse(AFFINITY_TOML, "assets/vlfm_affinity.toml") {
        Ok(table) => table.prior(class),
        Err(e) => {
            log::warn!("vlfm: no affinity table: {e}");
            Vec::new()
        }
    }
}

/// Goal-class detection mass within `radius_m` of `p`: over the disk's cells there, the
/// posterior sigma(L) above the prior's 0.5 (only goal rays' ridges lift a cell above it;
/// negative evidence lowers it), summed.
pub fn detection_mass(grid: &LogOddsGrid, p: Vec2, radius_m: f32) -> f32 {
    let reach = radius_m.ceil() as i32;
    let mut mass = 0.0;
    for dj in -reach..=reach {
        for di in -reach..=reach {
            let q = p + Vec2::new(di as f32, dj as f32);
            if q.distance(p) > radius_m {
                continue;
            }
            let Some(l) = grid.cell_of(q).and_then(|k| grid.log_odds().get(k)) else {
                continue;
            };
            if *l > 0.0 {
                mass += 1.0 / (1.0 + (-l).exp()) - 0.5;
            }
        }
    }
    mass
}

/// The best affinity near `p`: over the context objects within `radius_m`, the affinity
/// of their label fading linearly with distance; 0 for none.
pub fn affinity_near(
    objects: &[ContextObject],
    affinity: &[(String, f32)],
    p: Vec2,
    radius_m: f32,
) -> f32 {
    objects
        .iter()
        .filter_map(|o| {
            let (_, a) = affinity.iter().find(|(l, _)| *l == o.label)?;
            let d = o.position_m.distance(p);
            (d < radius_m).then(|| a * (1.0 - d / radius_m))
        })
        .fold(0.0, f32::max)
}

/// The value map's value of frontier `f`, added to its utility: the saturated detection
/// mass and the best affinity near it, each weighted.
pub fn value(
    f: &Frontier,
    grid: &LogOddsGrid,
    objects: &[ContextObject],
    affinity: &[(String, f32)],
) -> f32 {
    let r = VLFM_VALUE_RADIUS_M;
    let mass = (detection_mass(grid, f.point_m, r) / VLFM_MASS_FULL).min(1.0);
    VLFM_DETECTION_WEIGHT * mass
        + VLFM_AFFINITY_WEIGHT * affinity_near(objects, affinity, f.point_m, r)
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::super::frontier::{choose, UtilityWeights};
    use super::*;

    fn frontier(x: f32, y: f32) -> Frontier {
        Frontier {
            point_m: Vec2::new(x, y),
            cluster: 0,
            blocks: 4,
            cluster_blocks: 4,
            gain: 0.5,
        }
    }

    const WEIGHTS: UtilityWeights = UtilityWeights {
        gain: 1.0,
        travel_per_m: 0.01,
        claim_penalty: 0.5,
        claim_radius_m: 20.0,
    };

    #[test]
    fn the_table_is_keyed_by_goal_class() {
        let person = affinities("person");
        for label in [
            "rubble",
            "collapsed house",
            "open door",
            "smoke",
            "backpack",
        ] {
            assert!(
                person.iter().any(|(l, a)| l == label && *a > 0.5),
                "{label}"
            );
        }
        assert!(person.iter().all(|(_, a)| *a > 0.0 && *a <= 1.0));
        assert!(affinities("hut").is_empty());
        assert!(affinities("church").is_empty());
    }

    #[test]
    fn vlfm_prefers_the_frontier_next_to_goal_mass_or_an_affine_object() {
        // Two frontiers: the nearer one wins on plain utility.
        let near = frontier(-10.0, 0.0);
        let far = frontier(25.0, 0.0);
        let both = [near, far];
        let at = Vec2::ZERO;
        let empty = LogOddsGrid::new(Vec2::ZERO, 40.0);
        let plain = |f: &Frontier| value(f, &empty, &[], &[]);
        assert_eq!(choose(&both, at, None, &WEIGHTS, &plain), Some(0));

        // Goal rays crossing near the far one lift the posterior there: it wins.
        let mut grid = LogOddsGrid::new(Vec2::ZERO, 40.0);
        for k in 0..4 {
            let origin = Vec3::new(25.0 - 8.0, -6.0 + 4.0 * k as f32, 2.0);
            let towards = Vec3::new(25.0, 0.0, 0.0) - origin;
            grid.ridge(origin, towards.normalize(), 0.6);
        }
        assert!(
            detection_mass(&grid, far.point_m, 12.0) > detection_mass(&grid, near.point_m, 12.0)
        );
        let goal_mass = |f: &Frontier| value(f, &grid, &[], &[]);
        assert_eq!(choose(&both, at, None, &WEIGHTS, &goal_mass), Some(1));

        // Rubble by the far one, for a person: it wins; for a hut (no affinity) it does not.
        let rubble = ContextObject {
            label: "rubble".into(),
            position_m: Vec2::new(27.0, 3.0),
            count: 3,
            last_seen_s: 5.0,
        };
        let objects = [rubble];
        let person = affinities("person");
        let affine = |f: &Frontier| value(f, &empty, &objects, &person);
        assert_eq!(choose(&both, at, None, &WEIGHTS, &affine), Some(1));
        let hut = affinities("hut");
        let unaffine = |f: &Frontier| value(f, &empty, &objects, &hut);
        assert_eq!(choose(&both, at, None, &WEIGHTS, &unaffine), Some(0));
    }
}
