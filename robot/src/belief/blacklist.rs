//! Sites the arrival gate rejected (paper, Sec. "Evidential Belief", Blacklist): a 6 m
//! footprint both robots honour. A site a robot could not get within 4 m of is UNREACHED
//! and is not blacklisted: it was never inspected.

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
