//! The calibration report's statistics, each a small pure function of what was measured:
//! eta(px) in pixel-extent bins, medians, a detection's match to the object it was drawn
//! on, and a bearing ray's closest approach to a target's body (3D, to its box; planar,
//! the ray's ground track to its footprint).

use glam::{Vec2, Vec3};

use crate::perception::PixelBox;

/// Lower edges of the eta(px) bins, pixels of true (visible) extent: <10, 10-20, 20-30,
/// 30-50 and >=50 px.
pub const ETA_BIN_EDGES_PX: [f32; 5] = [0.0, 10.0, 20.0, 30.0, 50.0];

/// How far a detector's loose box may reach past the tight box it was drawn from, as a
/// share of the tight box's extent per side (the calibration loosens by up to 30%).
const LOOSE_SHARE: f32 = 0.3;
/// And in pixels per side (the calibration adds |N(0, 1)| px of jitter: 5 px is 5 sigma).
const LOOSE_SLACK_PX: f32 = 5.0;

/// Goal objects in view and how many of them drew a goal-class detection, per bin.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EtaBins {
    /// Goal objects in view (one per object per frame), per bin.
    pub in_view: [u32; 5],
    /// Of which a goal-class detection was on the object, per bin.
    pub detected: [u32; 5],
}

impl EtaBins {
    /// The bin of a true pixel extent `px` (negative or NaN extents go in the first).
    pub fn bin_of(px: f32) -> usize {
        ETA_BIN_EDGES_PX
            .iter()
            .rposition(|edge| px >= *edge)
            .unwrap_or(0)
    }

    /// The bin's name: "<10", "10-20", ..., ">=50" px.
    pub fn label(bin: usize) -> String {
        match (ETA_BIN_EDGES_PX.get(bin), ETA_BIN_EDGES_PX.get(bin + 1)) {
            (Some(0.0), Some(hi)) => format!("<{hi}"),
            (Some(lo), Some(hi)) => format!("{lo}-{hi}"),
            (Some(lo), None) => format!(">={lo}"),
            _ => "?".into(),
        }
    }

    /// Counts one goal object in view of extent `px`, detected or not.
    pub fn add(&mut self, px: f32, detected: bool) {
        let b = Self::bin_of(px);
        self.in_view[b] += 1;
        self.detected[b] += u32::from(detected);
    }

    /// The detection rate of a bin, `None` where no goal object was in view.
    pub fn rate(&self, bin: usize) -> Option<f32> {
        let n = *self.in_view.get(bin)?;
        (n > 0).then(|| self.detected[bin] as f32 / n as f32)
    }

    /// Adds another tally's counts.
    pub fn merge(&mut self, other: &EtaBins) {
        for b in 0..ETA_BIN_EDGES_PX.len() {
            self.in_view[b] += other.in_view[b];
            self.detected[b] += other.detected[b];
        }
    }
}

/// The median of `xs` (the upper one of an even count), `None` for none; NaNs sort last.
pub fn median(xs: &[f32]) -> Option<f32> {
    let mut sorted = xs.to_vec();
    sorted.sort_by(f32::total_cmp);
    sorted.get(sorted.len() / 2).copied()
}

/// Whether detection box `loose` could have been drawn from the tight box `tight` by the
/// calibration's loosening: it holds the tight box and reaches past it on no side by more
/// than the loosening can (clipping to the image only shrinks it).
pub fn drawn_from(tight: PixelBox, loose: PixelBox) -> bool {
    let (w, h) = (tight.width_px(), tight.height_px());
    let reach_u = LOOSE_SHARE * w + LOOSE_SLACK_PX;
    let reach_v = LOOSE_SHARE * h + LOOSE_SLACK_PX;
    let eps = 0.01;
    loose.u0 <= tight.u0 + eps
        && loose.v0 <= tight.v0 + eps
        && loose.u1 >= tight.u1 - eps
        && loose.v1 >= tight.v1 - eps
        && loose.u0 >= tight.u0 - reach_u
        && loose.u1 <= tight.u1 + reach_u
        && loose.v0 >= tight.v0 - reach_v
        && loose.v1 <= tight.v1 + reach_v
}

/// A target's body as the statistics measure distance to it: an upright box on its base,
/// turned by its heading. A person's is nearly its axis; a church's is the building.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetBox {
    /// Base centre, world frame, metres.
    pub base_m: Vec3,
    /// Heading about +z, radians.
    pub yaw_rad: f32,
    /// Half extents along its local x and y, metres.
    pub half_xy_m: Vec2,
    /// Height, metres.
    pub height_m: f32,
}

impl TargetBox {
    /// `p` (world frame) in the box's frame: origin at the base centre, axes its own.
    fn local(&self, p: Vec3) -> Vec3 {
        let d = p - self.base_m;
        let xy = Vec2::from_angle(-self.yaw_rad).rotate(d.truncate());
        xy.extend(d.z)
    }

    /// The distance from world point `p` to the box, metres (0 inside).
    pub fn distance_m(&self, p: Vec3) -> f32 {
        let q = self.local(p);
        let half = self.half_xy_m.abs().extend(0.5 * self.height_m.abs());
        let centred = q - Vec3::Z * half.z;
        (centred.abs() - half).max(Vec3::ZERO).length()
    }

    /// The planar distance from `p_xy` (world frame) to the box's footprint, metres.
    pub fn planar_distance_m(&self, p_xy: Vec2) -> f32 {
        let q = self.local(p_xy.extend(self.base_m.z)).truncate();
        (q.abs() - self.half_xy_m.abs()).max(Vec2::ZERO).length()
    }
}

/// The smallest value of a convex `f` on [0, `t_max`], by golden-section search (to well
/// under a millimetre on the ranges here).
fn convex_min(f: impl Fn(f32) -> f32, t_max: f32) -> f32 {
    let g = 0.5 * (5f32.sqrt() - 1.0);
    let (mut a, mut b) = (0.0f32, t_max.max(0.0));
    for _ in 0..80 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if f(c) <= f(d) {
            b = d;
        } else {
            a = c;
        }
    }
    f(0.5 * (a + b)).min(f(0.0))
}

/// The 3D closest approach, metres, of the ray from `origin_m` along `direction` (t >= 0)
/// to `target` (0 where the ray passes through its box); NaN for a zero direction.
pub fn ray_to_box_m(origin_m: Vec3, direction: Vec3, target: &TargetBox) -> f32 {
    let d = direction.normalize_or_zero();
    if d == Vec3::ZERO {
        return f32::NAN;
    }
    // The distance to a convex body along a line is convex; past the body's far side it
    // only grows.
    let reach = target.distance_m(origin_m)
        + 2.0 * (target.half_xy_m.length() + target.height_m.abs())
        + 1.0;
    convex_min(|t| target.distance_m(origin_m + d * t), reach)
}

/// The planar closest approach, metres, of the ray's ground track (the ray from
/// `origin_m` along `direction`, t >= 0, dropped onto the xy plane) to `target`'s
/// footprint; a vertical ray's track is its foot.
pub fn ray_planar_m(origin_m: Vec3, direction: Vec3, target: &TargetBox) -> f32 {
    let o = origin_m.truncate();
    let d = direction.truncate().normalize_or_zero();
    let reach = target.planar_distance_m(o) + 2.0 * target.half_xy_m.length() + 1.0;
    convex_min(|t| target.planar_distance_m(o + d * t), reach)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pb(u0: f32, v0: f32, u1: f32, v1: f32) -> PixelBox {
        PixelBox { u0, v0, u1, v1 }
    }

    #[test]
    fn bins_split_at_their_edges_and_rates_count() {
        assert_eq!(EtaBins::bin_of(3.0), 0);
        assert_eq!(EtaBins::bin_of(10.0), 1);
        assert_eq!(EtaBins::bin_of(29.9), 2);
        assert_eq!(EtaBins::bin_of(30.0), 3);
        assert_eq!(EtaBins::bin_of(400.0), 4);
        assert_eq!(EtaBins::bin_of(f32::NAN), 0);
        assert_eq!(EtaBins::label(0), "<10");
        assert_eq!(EtaBins::label(2), "20-30");
        assert_eq!(EtaBins::label(4), ">=50");
        let mut bins = EtaBins::default();
        for k in 0..4 {
            bins.add(35.0, k != 0);
        }
        bins.add(5.0, false);
        assert_eq!(bins.rate(3), Some(0.75));
        assert_eq!(bins.rate(0), Some(0.0));
        assert_eq!(bins.rate(1), None);
        let mut twice = bins;
        twice.merge(&bins);
        assert_eq!(twice.in_view[3], 8);
        assert_eq!(twice.rate(3), Some(0.75));
    }

    #[test]
    fn medians_take_the_middle() {
        assert_eq!(median(&[]), None);
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), Some(3.0));
    }

    #[test]
    fn a_loose_box_matches_the_tight_box_it_could_come_from() {
        let tight = pb(100.0, 100.0, 120.0, 140.0);
        assert!(drawn_from(tight, tight));
        assert!(drawn_from(tight, pb(95.0, 90.0, 126.0, 150.0)));
        // Misses part of the object.
        assert!(!drawn_from(tight, pb(105.0, 100.0, 120.0, 140.0)));
        // Far bigger than loosening makes it.
        assert!(!drawn_from(tight, pb(0.0, 0.0, 300.0, 300.0)));
    }

    #[test]
    fn closest_approach_of_known_rays_to_known_targets() {
        // A thin 2 m post at (5, 3): a ray along +x at height 1 passes it at 3 m.
        let post = TargetBox {
            base_m: Vec3::new(5.0, 3.0, 0.0),
            yaw_rad: 0.0,
            half_xy_m: Vec2::ZERO,
            height_m: 2.0,
        };
        let o = Vec3::new(0.0, 0.0, 1.0);
        assert!((ray_to_box_m(o, Vec3::X, &post) - 3.0).abs() < 1e-3);
        // From above its top: the distance to the top point.
        let high = Vec3::new(0.0, 0.0, 6.0);
        let want = Vec2::new(3.0, 4.0).length();
        assert!((ray_to_box_m(high, Vec3::X, &post) - want).abs() < 1e-3);
        // Behind the ray's origin: the distance to the origin.
        let back = TargetBox {
            base_m: Vec3::new(-4.0, 0.0, 0.0),
            ..post
        };
        assert!((ray_to_box_m(o, Vec3::X, &back) - 4.0).abs() < 1e-3);
        // Aimed at it from afar: through it.
        let eye = Vec3::new(-30.0, 10.0, 20.0);
        assert!(ray_to_box_m(eye, post.base_m + Vec3::Z - eye, &post) < 1e-3);
        // A 24 x 8 m building turned 90 degrees: a ray straight down 5 m off its centre
        // along world x lands inside its footprint (its long side now runs along y) ...
        let church = TargetBox {
            base_m: Vec3::ZERO,
            yaw_rad: std::f32::consts::FRAC_PI_2,
            half_xy_m: Vec2::new(12.0, 4.0),
            height_m: 15.0,
        };
        let down = -Vec3::Z;
        assert!(ray_to_box_m(Vec3::new(0.0, 5.0, 25.0), down, &church) < 1e-3);
        // ... and 6 m off along x it misses the wall by 2 m.
        assert!((ray_to_box_m(Vec3::new(6.0, 0.0, 25.0), down, &church) - 2.0).abs() < 1e-3);
        assert!((church.planar_distance_m(Vec2::new(6.0, 0.0)) - 2.0).abs() < 1e-4);
        assert!((church.distance_m(Vec3::new(0.0, 0.0, 20.0)) - 5.0).abs() < 1e-4);
        // Planar: the ground track along +x passes the post at 3 m; a vertical ray is its
        // foot.
        let slanted = Vec3::new(1.0, 0.0, -0.5);
        assert!((ray_planar_m(o, slanted, &post) - 3.0).abs() < 1e-3);
        let foot = TargetBox {
            base_m: Vec3::new(3.0, 4.0, 0.0),
            ..post
        };
        assert!((ray_planar_m(o, down, &foot) - 5.0).abs() < 1e-4);
        assert!(ray_to_box_m(o, Vec3::ZERO, &post).is_nan());
    }
}
