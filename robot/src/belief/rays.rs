//! Positive evidence as bearing rays (paper, Sec. "Evidential Belief"): rays from the
//! camera through each goal detection's box centre are associated across frames and poses
//! and triangulated. A track is committable only from at least 2 poses at least 5 m apart
//! with a triangulation uncertainty sigma <= 4 m; a single ray never is.

use glam::{Mat3, Vec3};

use crate::paper;

/// Bearing noise assumed for triangulation uncertainty, radians (about 1.1 deg).
pub const BEARING_SIGMA_RAD: f32 = 0.02;
/// A ray joins a track whose estimate lies within this distance of it, metres.
pub const GATE_M: f32 = 4.0;
/// Rays kept per track (the most recent).
pub const MAX_RAYS: usize = 32;

/// One ray of a track.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackRay {
    /// Camera position, world frame.
    pub origin_m: Vec3,
    /// Unit direction.
    pub direction: Vec3,
    /// The detection's confidence.
    pub confidence: f32,
    /// The depth-at-box point, when there was one (for association only).
    pub depth_point_m: Option<Vec3>,
    /// The detection box's height, pixels: below px_min the ray is not evidence for
    /// commitment (paper, Sec. "Arrival Gate").
    pub box_height_px: f32,
    /// Sim time it was seen, seconds.
    pub t_s: f32,
}

/// A cluster of rays believed to be one object.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// Stable id within this tracker.
    pub id: u32,
    /// Its rays, oldest first.
    pub rays: Vec<TrackRay>,
    /// Triangulated position, if the rays are not all parallel.
    pub estimate_m: Option<Vec3>,
    /// Triangulation uncertainty, metres (infinite for fewer than two usable rays).
    pub sigma_m: f32,
    /// Largest distance between two of its observer positions, metres.
    pub baseline_m: f32,
    /// Last time a ray joined, seconds.
    pub last_seen_s: f32,
    /// A track of the ablation without the ray belief ([`RayTracker::single_view`]): its
    /// estimate is its latest ray's own depth point, committable from one view.
    pub single_view: bool,
}

impl Track {
    /// Whether the track is committable: >= 2 poses >= 5 m apart, sigma <= 4 m.
    pub fn committable(&self) -> bool {
        if self.single_view {
            return self.estimate_m.is_some();
        }
        self.rays.len() >= paper::TRACK_MIN_POSES
            && self.baseline_m >= paper::TRACK_MIN_BASELINE_M
            && self.sigma_m <= paper::TRACK_MAX_SIGMA_M
            && self.estimate_m.is_some()
    }

    /// Where the track is thought to be: the triangulation, else the mean depth point.
    pub fn position_m(&self) -> Option<Vec3> {
        self.estimate_m.or_else(|| {
            let (sum, n) = self
                .rays
                .iter()
                .filter_map(|r| r.depth_point_m)
                .fold((Vec3::ZERO, 0usize), |(sum, n), p| (sum + p, n + 1));
            (n > 0).then(|| sum / n as f32)
        })
    }

    /// Rays admitted as close-range evidence: box at least px_min tall and seen from
    /// within `range_m` of the track.
    pub fn close_rays(&self, range_m: f32) -> impl Iterator<Item = &TrackRay> {
        let p = self.position_m();
        self.rays.iter().filter(move |r| {
            r.box_height_px >= paper::PX_MIN
                && p.is_some_and(|p| p.truncate().distance(r.origin_m.truncate()) <= range_m)
        })
    }

    /// Whether at least two close-range rays come from poses at least `min_apart_m` apart
    /// since `since_s` (gate condition ii).
    pub fn close_support(&self, range_m: f32, since_s: f32, min_apart_m: f32) -> bool {
        let rays: Vec<&TrackRay> = self
            .close_rays(range_m)
            .filter(|r| r.t_s >= since_s)
            .collect();
        rays.iter().enumerate().any(|(i, a)| {
            rays[i + 1..]
                .iter()
                .any(|b| a.origin_m.distance(b.origin_m) >= min_apart_m)
        })
    }

    /// Mean confidence of its rays.
    pub fn mean_confidence(&self) -> f32 {
        if self.rays.is_empty() {
            return 0.0;
        }
        self.rays.iter().map(|r| r.confidence).sum::<f32>() / self.rays.len() as f32
    }

    fn retriangulate(&mut self) {
        let (estimate, sigma) = if self.single_view {
            (self.rays.last().and_then(|r| r.depth_point_m), 0.0)
        } else {
            triangulate(&self.rays)
        };
        self.estimate_m = estimate;
        self.sigma_m = sigma;
        let mut baseline = 0.0_f32;
        for (i, a) in self.rays.iter().enumerate() {
            for b in &self.rays[i + 1..] {
                baseline = baseline.max(a.origin_m.distance(b.origin_m));
            }
        }
        self.baseline_m = baseline;
    }
}

/// Least-squares intersection of rays, p = argmin sum |(I - d d^T)(p - o)|^2, with its
/// uncertainty from bearing noise at each ray's range plus the residual spread.
pub fn triangulate(rays: &[TrackRay]) -> (Option<Vec3>, f32) {
    if rays.len() < 2 {
        return (None, f32::INFINITY);
    }
    let dirs = || rays.iter().map(|r| (r, r.direction.normalize_or_zero()));
    let mut a = Mat3::ZERO;
    let mut b = Vec3::ZERO;
    for (r, d) in dirs() {
        let m = Mat3::IDENTITY - Mat3::from_cols(d * d.x, d * d.y, d * d.z);
        a += m;
        b += m * r.origin_m;
    }
    if a.determinant().abs() < 1e-4 {
        return (None, f32::INFINITY);
    }
    let p = a.inverse() * b;
    if !p.is_finite() {
        return (None, f32::INFINITY);
    }
    // Information from each ray: (I - d d^T) / (sigma_theta r)^2.
    let mut info = Mat3::ZERO;
    let mut residual2 = 0.0;
    for (r, d) in dirs() {
        let to = p - r.origin_m;
        let range = to.dot(d).max(0.5);
        let m = Mat3::IDENTITY - Mat3::from_cols(d * d.x, d * d.y, d * d.z);
        info += m * (1.0 / (BEARING_SIGMA_RAD * range).powi(2));
        residual2 += (m * to).length_squared();
    }
    if info.determinant().abs() < 1e-12 {
        return (Some(p), f32::INFINITY);
    }
    let cov = info.inverse();
    // Planar uncertainty: the larger eigenvalue of the x-y block.
    let (sxx, syy, sxy) = (cov.x_axis.x, cov.y_axis.y, cov.y_axis.x);
    let tr = sxx + syy;
    let det = sxx * syy - sxy * sxy;
    let lambda = 0.5 * tr + (0.25 * tr * tr - det).max(0.0).sqrt();
    let spread = residual2 / (rays.len() as f32 - 1.0).max(1.0);
    let sigma = (lambda.max(0.0) + spread).sqrt();
    (
        Some(p),
        if sigma.is_finite() {
            sigma
        } else {
            f32::INFINITY
        },
    )
}

/// Closest-approach distance of two rays, and the distances along each, metres.
fn ray_ray(a: &TrackRay, b: &TrackRay) -> Option<(f32, f32, f32)> {
    let w = a.origin_m - b.origin_m;
    let (da, db) = (a.direction, b.direction);
    let k = da.dot(db);
    let denom = 1.0 - k * k;
    if denom < 1e-6 {
        return None;
    }
    let ta = (k * db.dot(w) - da.dot(w)) / denom;
    let tb = (db.dot(w) - k * da.dot(w)) / denom;
    let gap = (a.origin_m + da * ta).distance(b.origin_m + db * tb);
    Some((gap, ta, tb))
}

/// Distance from a point to a ray (to its origin for points behind it).
fn point_ray(p: Vec3, r: &TrackRay) -> f32 {
    let t = (p - r.origin_m).dot(r.direction).max(0.0);
    p.distance(r.origin_m + r.direction * t)
}

/// The tracker of goal-class rays.
#[derive(Clone, Debug, Default)]
pub struct RayTracker {
    tracks: Vec<Track>,
    next_id: u32,
    single_view: bool,
}

impl RayTracker {
    /// An empty tracker.
    pub fn new() -> Self {
        Self::default()
    }

    /// The tracker of the ablation without the ray belief: a detection is placed at its
    /// own depth point (single view, no triangulation), joins the track within [`GATE_M`]
    /// of that point (which then stands at the newest sighting's point), and a track is
    /// committable from its first ray with a depth return. Rays without a depth point are
    /// dropped.
    pub fn single_view() -> Self {
        Self {
            single_view: true,
            ..Self::default()
        }
    }

    /// Whether this is the ablation's single-view tracker.
    pub fn is_single_view(&self) -> bool {
        self.single_view
    }

    /// The tracks, in creation order.
    pub fn tracks(&self) -> &[Track] {
        &self.tracks
    }

    /// The tracks whose estimate lies within `radius_m` of `site_m` in the plane, in
    /// creation order (tracks with no estimate yet are left out).
    pub fn tracks_near(&self, site_m: glam::Vec2, radius_m: f32) -> impl Iterator<Item = &Track> {
        self.tracks.iter().filter(move |tr| {
            tr.position_m()
                .is_some_and(|p| p.truncate().distance(site_m) < radius_m)
        })
    }

    /// Adds a ray: joins the nearest track within the gate, or starts a new one. Returns
    /// the track id, or `None` for a malformed ray.
    pub fn add(&mut self, ray: TrackRay) -> Option<u32> {
        let dir = ray.direction.try_normalize()?;
        if !ray.origin_m.is_finite() || !ray.confidence.is_finite() || !ray.t_s.is_finite() {
            return None;
        }
        let ray = TrackRay {
            direction: dir,
            depth_point_m: ray.depth_point_m.filter(|p| p.is_finite()),
            ..ray
        };
        if self.single_view && ray.depth_point_m.is_none() {
            return None;
        }
        let mut best: Option<(usize, f32)> = None;
        for (i, t) in self.tracks.iter().enumerate() {
            let d = if self.single_view {
                match (t.estimate_m, ray.depth_point_m) {
                    (Some(p), Some(q)) => p.distance(q),
                    _ => f32::INFINITY,
                }
            } else if let Some(p) = t.estimate_m {
                point_ray(p, &ray)
            } else {
                // Against a track of parallel or single rays: the closest approach to its
                // latest ray, in front of both, or its depth point.
                let Some(last) = t.rays.last() else { continue };
                match ray_ray(last, &ray) {
                    Some((gap, ta, tb)) if ta > 1.0 && tb > 1.0 && ta < 150.0 && tb < 150.0 => gap,
                    _ => match (t.position_m(), ray.depth_point_m) {
                        (Some(p), Some(q)) => p.distance(q),
                        _ => f32::INFINITY,
                    },
                }
            };
            let gate = GATE_M.max(if t.sigma_m.is_finite() {
                2.0 * t.sigma_m
            } else {
                0.0
            });
            if d < gate && best.is_none_or(|(_, bd)| d < bd) {
                best = Some((i, d));
            }
        }
        let id = match best.and_then(|(i, _)| self.tracks.get_mut(i)) {
            Some(track) => {
                track.rays.push(ray);
                if track.rays.len() > MAX_RAYS {
                    track.rays.remove(0);
                }
                track.last_seen_s = ray.t_s;
                track.retriangulate();
                track.id
            }
            None => {
                let id = self.next_id;
                self.next_id += 1;
                let mut track = Track {
                    id,
                    rays: vec![ray],
                    estimate_m: None,
                    sigma_m: f32::INFINITY,
                    baseline_m: 0.0,
                    last_seen_s: ray.t_s,
                    single_view: self.single_view,
                };
                if self.single_view {
                    track.retriangulate();
                }
                self.tracks.push(track);
                id
            }
        };
        Some(id)
    }

    /// Removes the tracks whose position lies within `radius_m` of `p` (planar).
    pub fn forget_near(&mut self, p: glam::Vec2, radius_m: f32) {
        self.tracks.retain(|t| {
            t.position_m()
                .is_none_or(|q| q.truncate().distance(p) > radius_m)
        });
    }
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::*;

    /// A ray from `origin` at the point `target`, seen at `t_s`.
    fn ray_at(origin: Vec3, target: Vec3, t_s: f32) -> TrackRay {
        TrackRay {
            origin_m: origin,
            direction: (target - origin).normalize(),
            confidence: 0.9,
            depth_point_m: Some(target),
            box_height_px: 40.0,
            t_s,
        }
    }

    #[test]
    fn tracks_near_a_site_are_those_whose_estimate_lies_within_the_radius() {
        let target = Vec3::new(4.0, 3.0, 0.5);
        let mut tracker = RayTracker::new();
        tracker.add(ray_at(Vec3::new(-6.0, 3.0, 1.0), target, 0.0));
        tracker.add(ray_at(Vec3::new(4.0, -7.0, 1.0), target, 1.0));
        let estimate = tracker.tracks()[0].position_m().unwrap().truncate();
        let near = |site: Vec2, r: f32| tracker.tracks_near(site, r).count();
        assert_eq!(near(estimate, 0.5), 1);
        assert_eq!(near(estimate + Vec2::new(2.0, 0.0), 1.9), 0);
        assert_eq!(near(estimate + Vec2::new(2.0, 0.0), 2.1), 1);
    }

    /// The ablation without the ray belief: one ray with a depth point is a committable
    /// track at that point (the paper's tracker needs two poses 5 m apart); a far ray's
    /// wrong depth is taken as it is.
    #[test]
    fn a_single_view_tracker_commits_on_one_depth_point() {
        let origin = Vec3::new(0.0, 0.0, 20.0);
        let seen_at = Vec3::new(30.0, 0.0, 0.5);
        let mut paper = RayTracker::new();
        paper.add(ray_at(origin, seen_at, 0.0));
        assert!(!paper.tracks()[0].committable());
        let mut single = RayTracker::single_view();
        single.add(ray_at(origin, seen_at, 0.0));
        let track = &single.tracks()[0];
        assert!(track.committable());
        assert_eq!(track.position_m(), Some(seen_at));
        // A second sighting 10 m off is another track; rays with no depth are dropped.
        single.add(ray_at(origin, seen_at + Vec3::new(0.0, 10.0, 0.0), 1.0));
        assert_eq!(single.tracks().len(), 2);
        let no_depth = TrackRay {
            depth_point_m: None,
            ..ray_at(origin, seen_at, 2.0)
        };
        assert!(single.add(no_depth).is_none());
    }
}
