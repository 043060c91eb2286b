//! The solid primitives of the fast casts in their own frames, and their closed-form
//! ray intersections: slabs for boxes and bounds, quadrics for spheres, cylinders and
//! cones.

use glam::{Mat3, Vec3};

use super::PARALLEL;
use crate::scene::{Part, Shape};

/// One solid primitive in its own frame.
#[derive(Clone, Copy, Debug)]
pub(super) struct Primitive {
    centre_m: Vec3,
    /// The rotation from the world frame into its own.
    pub(super) part_from_world: Mat3,
    kind: Kind,
    /// The entity it belongs to.
    pub(super) entity_id: u32,
    /// The lower corner of its bounds, world frame, metres.
    pub(super) min_m: Vec3,
    /// The upper corner of its bounds, world frame, metres.
    pub(super) max_m: Vec3,
}

#[derive(Clone, Copy, Debug)]
enum Kind {
    Cuboid { half_m: Vec3 },
    Cylinder { radius_m: f32, half_height_m: f32 },
    Cone { radius_m: f32, half_height_m: f32 },
    Sphere { radius_m: f32 },
}

/// Whether the ray meets the box within `[0, max_t]` (`inv` is the direction's reciprocal).
/// Plain comparisons, not `min`/`max`: a NaN bound (a zero direction component on a face)
/// never narrows the interval, so the test passes and the exact test decides.
#[inline]
pub(super) fn slab(origin: Vec3, inv: Vec3, lo: Vec3, hi: Vec3, max_t: f32) -> bool {
    let (mut near, mut far) = (0.0f32, max_t);
    for k in 0..3 {
        let a = (lo[k] - origin[k]) * inv[k];
        let b = (hi[k] - origin[k]) * inv[k];
        let (a, b) = if a < b { (a, b) } else { (b, a) };
        if a > near {
            near = a;
        }
        if b < far {
            far = b;
        }
    }
    near <= far
}

impl Primitive {
    /// The primitive of a solid part of entity `entity_id`; `None` where its bounds are
    /// not finite.
    pub(super) fn of_part(part: &Part, entity_id: u32) -> Option<Self> {
        let kind = match part.shape {
            Shape::Cuboid { half_extents_m } => Kind::Cuboid {
                half_m: half_extents_m,
            },
            Shape::Cylinder {
                radius_m,
                half_height_m,
            } => Kind::Cylinder {
                radius_m,
                half_height_m,
            },
            Shape::Cone {
                radius_m,
                half_height_m,
            } => Kind::Cone {
                radius_m,
                half_height_m,
            },
            Shape::Sphere { radius_m } => Kind::Sphere { radius_m },
        };
        let (min_m, max_m) = part.world_aabb();
        if !(min_m.is_finite() && max_m.is_finite()) {
            return None;
        }
        Some(Primitive {
            centre_m: part.centre_m,
            part_from_world: Mat3::from_quat(part.rotation.inverse()),
            kind,
            entity_id,
            min_m,
            max_m,
        })
    }

    /// The exact hit of the unit ray with this primitive, if any: its distance and the
    /// outward normal in the primitive's own frame.
    #[inline]
    pub(super) fn intersect(&self, origin_m: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        self.intersect_local(self.local_origin(origin_m), dir)
    }

    /// `origin_m` in the primitive's frame (for [`Primitive::intersect_local`]: many rays
    /// from one eye share it).
    #[inline]
    pub(super) fn local_origin(&self, origin_m: Vec3) -> Vec3 {
        self.part_from_world * (origin_m - self.centre_m)
    }

    /// [`Primitive::intersect`] from the origin `o` in the primitive's frame.
    #[inline]
    pub(super) fn intersect_local(&self, o: Vec3, dir: Vec3) -> Option<(f32, Vec3)> {
        let d = self.part_from_world * dir;
        match self.kind {
            Kind::Cuboid { half_m } => cuboid(o, d, half_m),
            Kind::Sphere { radius_m } => sphere(o, d, radius_m),
            Kind::Cylinder {
                radius_m,
                half_height_m,
            } => cylinder(o, d, radius_m, half_height_m),
            Kind::Cone {
                radius_m,
                half_height_m,
            } => cone(o, d, radius_m, half_height_m),
        }
    }
}

/// A box of half extents `h` about the origin; (t, normal), t = 0 from inside.
fn cuboid(o: Vec3, d: Vec3, h: Vec3) -> Option<(f32, Vec3)> {
    let (mut near, mut far) = (f32::NEG_INFINITY, f32::INFINITY);
    let mut axis = 0;
    for k in 0..3 {
        if d[k].abs() < PARALLEL {
            if o[k].abs() > h[k] {
                return None;
            }
            continue;
        }
        let a = (-h[k] - o[k]) / d[k];
        let b = (h[k] - o[k]) / d[k];
        let (a, b) = (a.min(b), a.max(b));
        if a > near {
            near = a;
            axis = k;
        }
        far = far.min(b);
    }
    if near > far || far < 0.0 {
        return None;
    }
    if near < 0.0 {
        return Some((0.0, -d));
    }
    let mut n = Vec3::ZERO;
    n[axis] = -d[axis].signum();
    Some((near, n))
}

/// A sphere of radius `r` about the origin.
fn sphere(o: Vec3, d: Vec3, r: f32) -> Option<(f32, Vec3)> {
    let c = o.length_squared() - r * r;
    if c <= 0.0 {
        return Some((0.0, -d));
    }
    let b = o.dot(d);
    let disc = b * b - c;
    if disc < 0.0 || b > 0.0 {
        return None;
    }
    let t = -b - disc.sqrt();
    (t >= 0.0).then(|| (t, (o + d * t) / r))
}

/// A cylinder of radius `r` along z from `-hh` to `hh`.
fn cylinder(o: Vec3, d: Vec3, r: f32, hh: f32) -> Option<(f32, Vec3)> {
    let radial = o.truncate().length_squared() - r * r;
    if radial <= 0.0 && o.z.abs() <= hh {
        return Some((0.0, -d));
    }
    let mut best: Option<(f32, Vec3)> = None;
    let mut keep = |t: f32, n: Vec3| {
        if t >= 0.0 && best.is_none_or(|(b, _)| t < b) {
            best = Some((t, n));
        }
    };
    let a = d.truncate().length_squared();
    if a > PARALLEL {
        let b = o.truncate().dot(d.truncate());
        let disc = b * b - a * radial;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            let p = o + d * t;
            if p.z.abs() <= hh {
                keep(t, (p.truncate() / r).extend(0.0));
            }
        }
    }
    if d.z.abs() > PARALLEL {
        for cap in [-hh, hh] {
            let t = (cap - o.z) / d.z;
            let p = o + d * t;
            if p.truncate().length_squared() <= r * r {
                keep(t, Vec3::Z * cap.signum());
            }
        }
    }
    best
}

/// A cone along z: base of radius `r` at `-hh`, apex at `hh`.
fn cone(o: Vec3, d: Vec3, r: f32, hh: f32) -> Option<(f32, Vec3)> {
    if hh <= 0.0 {
        return None;
    }
    let k2 = (r / (2.0 * hh)).powi(2);
    // w = hh - z: the distance below the apex, where the radius is sqrt(k2) * w.
    let w = hh - o.z;
    let dw = -d.z;
    let c = o.truncate().length_squared() - k2 * w * w;
    if c <= 0.0 && (0.0..=2.0 * hh).contains(&w) {
        return Some((0.0, -d));
    }
    let mut best: Option<(f32, Vec3)> = None;
    let mut keep = |t: f32, n: Vec3| {
        if t >= 0.0 && best.is_none_or(|(b, _)| t < b) {
            best = Some((t, n));
        }
    };
    let a = d.truncate().length_squared() - k2 * dw * dw;
    let b = o.truncate().dot(d.truncate()) - k2 * w * dw;
    let mut side = |t: f32| {
        let p = o + d * t;
        let wp = hh - p.z;
        if (0.0..=2.0 * hh).contains(&wp) {
            let n = Vec3::new(p.x, p.y, k2 * wp).normalize_or_zero();
            keep(t, n);
        }
    };
    if a.abs() > PARALLEL {
        let disc = b * b - a * c;
        if disc >= 0.0 {
            let s = disc.sqrt();
            side((-b - s) / a);
            side((-b + s) / a);
        }
    } else if b.abs() > PARALLEL {
        side(-c / (2.0 * b));
    }
    if d.z.abs() > PARALLEL {
        let t = (-hh - o.z) / d.z;
        let p = o + d * t;
        if p.truncate().length_squared() <= r * r {
            keep(t, -Vec3::Z);
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_is_met_on_its_near_face() {
        let (t, n) = cuboid(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, Vec3::ONE).unwrap_or_default();
        assert!((t - 4.0).abs() < 1e-6 && n == -Vec3::X, "{t} {n}");
        assert!(cuboid(Vec3::new(-5.0, 2.0, 0.0), Vec3::X, Vec3::ONE).is_none());
        assert_eq!(
            cuboid(Vec3::ZERO, Vec3::X, Vec3::ONE).map(|h| h.0),
            Some(0.0)
        );
    }

    #[test]
    fn a_cylinder_is_met_on_its_side_and_caps() {
        let side = cylinder(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 1.0, 2.0).unwrap_or_default();
        assert!((side.0 - 4.0).abs() < 1e-6, "{side:?}");
        let cap = cylinder(Vec3::new(0.5, 0.0, 5.0), -Vec3::Z, 1.0, 2.0).unwrap_or_default();
        assert!((cap.0 - 3.0).abs() < 1e-6 && cap.1 == Vec3::Z, "{cap:?}");
        assert!(cylinder(Vec3::new(-5.0, 0.0, 2.5), Vec3::X, 1.0, 2.0).is_none());
    }

    #[test]
    fn a_cone_narrows_toward_its_apex() {
        // Radius 1 at z = -1, 0.5 at z = 0, 0 at z = 1.
        let mid = cone(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 1.0, 1.0).unwrap_or_default();
        assert!((mid.0 - 4.5).abs() < 1e-5, "{mid:?}");
        let base = cone(Vec3::new(0.9, 0.0, -5.0), Vec3::Z, 1.0, 1.0).unwrap_or_default();
        assert!(
            (base.0 - 4.0).abs() < 1e-5 && base.1 == -Vec3::Z,
            "{base:?}"
        );
        assert!(cone(Vec3::new(-5.0, 0.0, 0.9), Vec3::X + Vec3::Y * 0.5, 1.0, 1.0).is_none());
        let top = cone(Vec3::new(0.0, 0.0, 5.0), -Vec3::Z, 1.0, 1.0).unwrap_or_default();
        assert!((top.0 - 4.0).abs() < 1e-4, "{top:?}");
    }

    #[test]
    fn a_sphere_behind_the_ray_is_missed() {
        assert!(sphere(Vec3::new(5.0, 0.0, 0.0), Vec3::X, 1.0).is_none());
        let hit = sphere(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, 1.0).unwrap_or_default();
        assert!((hit.0 - 4.0).abs() < 1e-6 && hit.1 == -Vec3::X);
    }
}
