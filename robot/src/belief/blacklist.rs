//! Sites the arrival gate rejected (paper, Sec. "Evidential Belief", Blacklist): a 6 m
//! footprint (read as 6 m across: [`paper::BLACKLIST_RADIUS_M`]) both robots honour. A
//! site a robot could not get within 4 m of is UNREACHED and is not blacklisted: it was
//! never inspected.

use glam::Vec2;

use crate::paper;

/// The blacklist.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Blacklist {
    sites: Vec<Vec2>,
}

impl Blacklist {
    /// An empty blacklist.
    pub fn new() -> Self {
        Self::default()
    }

    /// Blacklists the site at `p`. Non-finite points are ignored.
    pub fn add(&mut self, p: Vec2) {
        if p.is_finite() && !self.contains(p) {
            self.sites.push(p);
        }
    }

    /// Whether `p` lies in a blacklisted footprint.
    pub fn contains(&self, p: Vec2) -> bool {
        self.sites
            .iter()
            .any(|s| s.distance(p) <= paper::BLACKLIST_RADIUS_M)
    }

    /// The blacklisted sites.
    pub fn sites(&self) -> &[Vec2] {
        &self.sites
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The footprint is 6 m across: it does not reach the triage grid's neighbouring sites
    /// 6 m away, nor a track 5.7 m from the rejected site.
    #[test]
    fn a_footprint_is_six_metres_across() {
        let mut b = Blacklist::new();
        b.add(Vec2::new(12.0, -12.0));
        assert!(b.contains(Vec2::new(12.0, -12.0)));
        assert!(b.contains(Vec2::new(14.9, -12.0)));
        assert!(!b.contains(Vec2::new(11.7, -6.3)), "a track 5.7 m away");
        for n in [Vec2::new(18.0, -12.0), Vec2::new(12.0, -6.0)] {
            assert!(!b.contains(n), "the neighbouring grid site {n}");
        }
    }
}
