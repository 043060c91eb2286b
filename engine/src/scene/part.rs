//! The primitives entities are made of: a [`Shape`] placed in the world frame as a
//! [`Part`], with its surface [`Material`].

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// Surface material: the renderer's colour per class.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Material {
    /// Grass and soil.
    Ground,
    /// A dirt trail.
    Dirt,
    /// Concrete walls and slabs.
    Concrete,
    /// Brick or plaster walls.
    Brick,
    /// Timber: barns, sheds, huts, doors.
    Wood,
    /// Sheet metal: roofs, containers.
    Metal,
    /// Roof tiles.
    Roof,
    /// Broken masonry.
    Rubble,
    /// Tree bark.
    Bark,
    /// Leaves and needles.
    Foliage,
    /// A person's clothing and skin.
    Person,
    /// Fabric (backpacks, tents).
    Fabric,
    /// Vehicle paint.
    Paint,
    /// Paper.
    Paper,
    /// Stone (rocks, statues).
    Stone,
    /// Straw (hay bales, scarecrows).
    Straw,
    /// Smoke (not solid).
    Smoke,
}

impl Material {
    /// The material's colour (sRGB, opaque), shared by maps and rendered frames.
    pub fn colour_srgb(self) -> [u8; 4] {
        let [r, g, b] = match self {
            Material::Ground => [96, 128, 72],
            Material::Dirt => [150, 120, 80],
            Material::Concrete => [170, 170, 165],
            Material::Brick => [165, 90, 70],
            Material::Wood => [140, 100, 60],
            Material::Metal => [120, 130, 145],
            Material::Roof => [110, 60, 55],
            Material::Rubble => [125, 115, 100],
            Material::Bark => [90, 65, 40],
            Material::Foliage => [40, 95, 45],
            Material::Person => [255, 60, 60],
            Material::Fabric => [220, 50, 160],
            Material::Paint => [70, 110, 200],
            Material::Paper => [245, 245, 235],
            Material::Stone => [140, 140, 150],
            Material::Straw => [220, 190, 90],
            Material::Smoke => [200, 200, 200],
        };
        [r, g, b, 255]
    }
}

/// A primitive solid. Cylinders and cones have their axis along local +z, the cone's
/// apex at +z.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Shape {
    /// A box with the given half extents along local x, y, z.
    Cuboid {
        /// Half extents, metres.
        half_extents_m: Vec3,
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius, metres.
        radius_m: f32,
        /// Half height, metres.
        half_height_m: f32,
    },
    /// A cone along local z, apex up.
    Cone {
        /// Base radius, metres.
        radius_m: f32,
        /// Half height, metres.
        half_height_m: f32,
    },
    /// A sphere.
    Sphere {
        /// Radius, metres.
        radius_m: f32,
    },
}

impl Shape {
    /// Half its extents along its local x, y and z axes, metres: a box's half extents, a
    /// cylinder's or a cone's (radius, radius, half height), a sphere's radius on every
    /// axis.
    pub fn half_extents_m(&self) -> Vec3 {
        match *self {
            Shape::Cuboid { half_extents_m } => half_extents_m,
            Shape::Cylinder {
                radius_m,
                half_height_m,
            }
            | Shape::Cone {
                radius_m,
                half_height_m,
            } => Vec3::new(radius_m, radius_m, half_height_m),
            Shape::Sphere { radius_m } => Vec3::splat(radius_m),
        }
    }
}

fn is_true(b: &bool) -> bool {
    *b
}

fn yes() -> bool {
    true
}

fn is_false(b: &bool) -> bool {
    !*b
}

/// One primitive of an entity, placed in the world frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Part {
    /// The primitive.
    pub shape: Shape,
    /// Centre of the primitive in the world frame, metres.
    pub centre_m: Vec3,
    /// Orientation `world_from_part`.
    pub rotation: Quat,
    /// Surface material.
    pub material: Material,
    /// Whether it blocks motion and sight (smoke and trail decals do not).
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub solid: bool,
    /// A cylinder whose end caps are always hidden inside other geometry (a stem between
    /// the ground and its crown): renderers may leave the caps out.
    #[serde(default, skip_serializing_if = "is_false")]
    pub hidden_ends: bool,
}

impl Part {
    /// The axis-aligned bounds (min, max) of the part in the world frame.
    pub fn world_aabb(&self) -> (Vec3, Vec3) {
        let half = self.shape.half_extents_m();
        if let Shape::Sphere { .. } = self.shape {
            return (self.centre_m - half, self.centre_m + half);
        }
        let m = glam::Mat3::from_quat(self.rotation);
        let extent = m.x_axis.abs() * half.x + m.y_axis.abs() * half.y + m.z_axis.abs() * half.z;
        (self.centre_m - extent, self.centre_m + extent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(shape: Shape, rotation: Quat) -> Part {
        Part {
            shape,
            centre_m: Vec3::new(1.0, -2.0, 3.0),
            rotation,
            material: Material::Concrete,
            solid: true,
            hidden_ends: false,
        }
    }

    #[test]
    fn half_extents_follow_the_local_axes() {
        let h = Vec3::new(0.5, 1.0, 1.5);
        assert_eq!(Shape::Cuboid { half_extents_m: h }.half_extents_m(), h);
        let round = Vec3::new(0.3, 0.3, 2.0);
        for shape in [
            Shape::Cylinder {
                radius_m: 0.3,
                half_height_m: 2.0,
            },
            Shape::Cone {
                radius_m: 0.3,
                half_height_m: 2.0,
            },
        ] {
            assert_eq!(shape.half_extents_m(), round, "{shape:?}");
        }
        assert_eq!(
            Shape::Sphere { radius_m: 0.7 }.half_extents_m(),
            Vec3::splat(0.7)
        );
    }

    #[test]
    fn a_part_lying_on_its_side_swaps_its_bounds() {
        let shape = Shape::Cylinder {
            radius_m: 0.3,
            half_height_m: 2.0,
        };
        let lying = part(shape, Quat::from_rotation_y(std::f32::consts::FRAC_PI_2));
        let (lo, hi) = lying.world_aabb();
        let half = 0.5 * (hi - lo);
        assert!(half.distance(Vec3::new(2.0, 0.3, 0.3)) < 1e-5, "{half}");
        assert!((0.5 * (lo + hi)).distance(lying.centre_m) < 1e-5);
        // A sphere's bounds ignore its rotation.
        let ball = part(Shape::Sphere { radius_m: 0.7 }, Quat::from_rotation_z(0.4));
        assert_eq!(
            ball.world_aabb(),
            (
                ball.centre_m - Vec3::splat(0.7),
                ball.centre_m + Vec3::splat(0.7)
            )
        );
    }
}
