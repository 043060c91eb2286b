//! Foxglove's well-known message types as this recorder writes them, JSON-encoded: the field
//! names and numbering of Foxglove's published schemas (`foxglove.FrameTransform` and so
//! on), each type with the fields the schema lists. Byte fields are base64 text, enums
//! their numbers, times `{sec, nsec}`. [`super::schema`] holds the JSON schemas.

use base64::Engine;
use glam::{Affine3A, Quat, Vec3};
use serde::Serialize;

/// A time, `{sec, nsec}` (here sim time since the mission start).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: u32,
    /// Nanoseconds past `sec`.
    pub nsec: u32,
}

/// Sim time `t_s` in nanoseconds, rounded to the millisecond (sim steps are tenths of a
/// second; the rounding keeps 0.1 s from reading 100000001 ns).
pub fn sim_time_ns(t_s: f32) -> u64 {
    (f64::from(t_s.max(0.0)) * 1e3).round() as u64 * 1_000_000
}

impl Time {
    /// Sim time `t_s`, as [`sim_time_ns`].
    pub fn sim(t_s: f32) -> Self {
        let ns = sim_time_ns(t_s);
        Self {
            sec: (ns / 1_000_000_000) as u32,
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// A duration, `{sec, nsec}`; zero = forever (a scene entity's lifetime).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Duration {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds past `sec`.
    pub nsec: u32,
}

/// `foxglove.Vector3` (also `foxglove.Point3`: the same fields).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Vector3 {
    /// x.
    pub x: f32,
    /// y.
    pub y: f32,
    /// z.
    pub z: f32,
}

impl From<Vec3> for Vector3 {
    fn from(v: Vec3) -> Self {
        Self {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}

/// `foxglove.Vector2` (also `foxglove.Point2`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Vector2 {
    /// x.
    pub x: f32,
    /// y.
    pub y: f32,
}

/// `foxglove.Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Quaternion {
    /// x.
    pub x: f32,
    /// y.
    pub y: f32,
    /// z.
    pub z: f32,
    /// w.
    pub w: f32,
}

impl From<Quat> for Quaternion {
    fn from(q: Quat) -> Self {
        Self {
            x: q.x,
            y: q.y,
            z: q.z,
            w: q.w,
        }
    }
}

/// `foxglove.Pose`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Pose {
    /// Position.
    pub position: Vector3,
    /// Orientation.
    pub orientation: Quaternion,
}

impl Pose {
    /// The identity.
    pub fn identity() -> Self {
        Self::at(Vec3::ZERO)
    }

    /// A translation only.
    pub fn at(position_m: Vec3) -> Self {
        Self {
            position: position_m.into(),
            orientation: Quat::IDENTITY.into(),
        }
    }

    /// `parent_from_child` as a pose in the parent frame.
    pub fn of(parent_from_child: &Affine3A) -> Self {
        let (_, rotation, translation) = parent_from_child.to_scale_rotation_translation();
        Self {
            position: translation.into(),
            orientation: rotation.normalize().into(),
        }
    }
}

/// `foxglove.Color`, channels in 0..=1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Color {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
    /// Alpha.
    pub a: f32,
}

impl Color {
    /// An sRGB colour from 8-bit channels, opaque.
    pub fn srgb8([r, g, b]: [u8; 3]) -> Self {
        let f = |c: u8| (f32::from(c) / 255.0 * 1000.0).round() / 1000.0;
        Self {
            r: f(r),
            g: f(g),
            b: f(b),
            a: 1.0,
        }
    }

    /// The same colour with alpha `a`.
    pub fn alpha(self, a: f32) -> Self {
        Self { a, ..self }
    }
}

/// Bytes as base64 text (Foxglove's JSON form of a `bytes` field).
pub fn base64(bytes: &[u8]) -> String {
    base64::engine::general_purpose::STANDARD.encode(bytes)
}

/// `foxglove.FrameTransform`: `child_frame_id`'s pose in `parent_frame_id`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FrameTransform {
    /// When.
    pub timestamp: Time,
    /// The parent frame.
    pub parent_frame_id: String,
    /// The child frame.
    pub child_frame_id: String,
    /// The child's origin in the parent frame.
    pub translation: Vector3,
    /// The child's rotation in the parent frame.
    pub rotation: Quaternion,
}

/// `foxglove.Log`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Log {
    /// When.
    pub timestamp: Time,
    /// `foxglove.LogLevel`: 1 debug, 2 info, 3 warning, 4 error, 5 fatal.
    pub level: u8,
    /// The text.
    pub message: String,
    /// Who (here the robot, the operator or "mission").
    pub name: String,
    /// Source file (empty).
    pub file: String,
    /// Source line (0).
    pub line: u32,
}

/// `foxglove.CameraCalibration` (pinhole, no distortion).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CameraCalibration {
    /// When.
    pub timestamp: Time,
    /// The camera's optical frame (x right, y down, z forward).
    pub frame_id: String,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// "plumb_bob".
    pub distortion_model: String,
    /// Distortion coefficients (all zero).
    #[serde(rename = "D")]
    pub d: Vec<f32>,
    /// Intrinsic matrix, 3x3 row-major.
    #[serde(rename = "K")]
    pub k: [f32; 9],
    /// Rectification (the identity).
    #[serde(rename = "R")]
    pub r: [f32; 9],
    /// Projection, 3x4 row-major.
    #[serde(rename = "P")]
    pub p: [f32; 12],
}

/// `foxglove.RawImage`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RawImage {
    /// When.
    pub timestamp: Time,
    /// The camera's optical frame.
    pub frame_id: String,
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Pixel encoding ("16UC1": little-endian u16).
    pub encoding: String,
    /// Bytes per row.
    pub step: u32,
    /// The pixels, base64.
    pub data: String,
}

/// `foxglove.CompressedImage`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompressedImage {
    /// When.
    pub timestamp: Time,
    /// The camera's optical frame.
    pub frame_id: String,
    /// The encoded image, base64.
    pub data: String,
    /// "png".
    pub format: String,
}

/// `foxglove.PointsAnnotation` (type 2 = LINE_LOOP).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PointsAnnotation {
    /// When.
    pub timestamp: Time,
    /// `foxglove.PointsAnnotationType`: 1 points, 2 line loop, 3 line strip, 4 line list.
    #[serde(rename = "type")]
    pub kind: u8,
    /// Pixel coordinates (origin at the top-left corner of the top-left pixel).
    pub points: Vec<Vector2>,
    /// Outline colour.
    pub outline_color: Color,
    /// Per-point outline colours (empty: `outline_color`).
    pub outline_colors: Vec<Color>,
    /// Fill colour.
    pub fill_color: Color,
    /// Line thickness, pixels.
    pub thickness: f32,
}

/// `foxglove.TextAnnotation`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TextAnnotation {
    /// When.
    pub timestamp: Time,
    /// Bottom-left of the text, pixels.
    pub position: Vector2,
    /// The text.
    pub text: String,
    /// Font size, pixels.
    pub font_size: f32,
    /// Text colour.
    pub text_color: Color,
    /// Background colour.
    pub background_color: Color,
}

/// `foxglove.ImageAnnotations` (no circles here).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ImageAnnotations {
    /// Circles (none).
    pub circles: Vec<serde_json::Value>,
    /// Boxes as closed outlines.
    pub points: Vec<PointsAnnotation>,
    /// Labels.
    pub texts: Vec<TextAnnotation>,
}

/// `foxglove.PackedElementField`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PackedElementField {
    /// Name.
    pub name: String,
    /// Byte offset in a cell.
    pub offset: u32,
    /// `foxglove.NumericType` (7 = FLOAT32).
    #[serde(rename = "type")]
    pub kind: u8,
}

/// `foxglove.Grid`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Grid {
    /// When.
    pub timestamp: Time,
    /// The frame of `pose`.
    pub frame_id: String,
    /// The grid's corner (cell (0, 0)'s outer corner); cells along +x and +y from it.
    pub pose: Pose,
    /// Columns.
    pub column_count: u32,
    /// Cell size, metres.
    pub cell_size: Vector2,
    /// Bytes per row.
    pub row_stride: u32,
    /// Bytes per cell.
    pub cell_stride: u32,
    /// The fields of a cell.
    pub fields: Vec<PackedElementField>,
    /// The cells, row-major from the row at `pose` (y-major), base64.
    pub data: String,
}
