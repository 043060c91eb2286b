//! Common random numbers (paper, Sec. "Evaluation Protocol": every comparison is paired on
//! seeds): every random stream of a mission is keyed by (tier, seed, stream name) alone,
//! never by the method or an ablation, so two methods on one scene meet the same detector
//! draws, the same phantoms, the same channel and the same keys. An ablation that changes
//! nothing then changes no event.

use crate::mission::Fnv1a;
use crate::scene::Scene;

/// The key every stream of a mission on `scene` is drawn from: a hash of its tier and
/// seed. Each stream is then `Rng::new(key, name)` with its own name ("channel",
/// "detector/uav", ...).
pub fn stream_key(scene: &Scene) -> u64 {
    let mut h = Fnv1a::default();
    h.write(b"heroic streams/");
    h.write(scene.tier.to_string().as_bytes());
    h.write(b"/");
    h.write(&scene.seed.to_le_bytes());
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Tier;

    /// The key depends on the tier and the seed, and on nothing a method could change.
    #[test]
    fn the_key_is_the_tier_and_seed_alone() {
        let scene = |tier, seed| Scene::generate(tier, seed).map(|s| stream_key(&s)).ok();
        let a = scene(Tier::Standard, 4);
        assert!(a.is_some());
        assert_eq!(a, scene(Tier::Standard, 4));
        assert_ne!(a, scene(Tier::Standard, 5));
        assert_ne!(a, scene(Tier::Forest, 4));
    }
}
