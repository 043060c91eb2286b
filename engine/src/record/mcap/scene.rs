//! `foxglove.SceneUpdate` and the primitives this recorder draws with (Foxglove's field
//! names; every primitive list of `foxglove.SceneEntity` is written, empty where unused).

use serde::Serialize;

use super::foxglove::{Color, Duration, Pose, Time, Vector3};

/// `foxglove.SceneUpdate`: entities to add or replace (by id), and deletions.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SceneUpdate {
    /// Deletions (none here: entities are replaced by id).
    pub deletions: Vec<serde_json::Value>,
    /// Entities.
    pub entities: Vec<SceneEntity>,
}

/// `foxglove.KeyValuePair`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct KeyValuePair {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// `foxglove.SceneEntity`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SceneEntity {
    /// When.
    pub timestamp: Time,
    /// The frame its primitives' poses are in.
    pub frame_id: String,
    /// Identifier: a later entity with the same id replaces it.
    pub id: String,
    /// How long it shows; zero = until replaced.
    pub lifetime: Duration,
    /// Whether it moves with its frame after it was sent.
    pub frame_locked: bool,
    /// Key-value pairs.
    pub metadata: Vec<KeyValuePair>,
    /// Arrows.
    pub arrows: Vec<ArrowPrimitive>,
    /// Cubes.
    pub cubes: Vec<CubePrimitive>,
    /// Spheres.
    pub spheres: Vec<CubePrimitive>,
    /// Cylinders.
    pub cylinders: Vec<CylinderPrimitive>,
    /// Lines.
    pub lines: Vec<LinePrimitive>,
    /// Triangle lists.
    pub triangles: Vec<TriangleListPrimitive>,
    /// Texts.
    pub texts: Vec<TextPrimitive>,
    /// Models (none).
    pub models: Vec<serde_json::Value>,
}

/// `foxglove.ArrowPrimitive`: along +x of its pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ArrowPrimitive {
    /// The tail and direction.
    pub pose: Pose,
    /// Shaft length, metres.
    pub shaft_length: f32,
    /// Shaft diameter, metres.
    pub shaft_diameter: f32,
    /// Head length, metres.
    pub head_length: f32,
    /// Head diameter, metres.
    pub head_diameter: f32,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CubePrimitive` (also `foxglove.SpherePrimitive`: the same fields).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CubePrimitive {
    /// The centre.
    pub pose: Pose,
    /// Size along each axis, metres.
    pub size: Vector3,
    /// Colour.
    pub color: Color,
}

/// `foxglove.CylinderPrimitive`: along +z of its pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CylinderPrimitive {
    /// The centre.
    pub pose: Pose,
    /// Bounding box size, metres.
    pub size: Vector3,
    /// Bottom radius as a fraction of the box.
    pub bottom_scale: f32,
    /// Top radius as a fraction of the box.
    pub top_scale: f32,
    /// Colour.
    pub color: Color,
}

/// `foxglove.LinePrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinePrimitive {
    /// `foxglove.LineType`: 0 line strip, 1 line loop, 2 line list.
    #[serde(rename = "type")]
    pub kind: u8,
    /// The points' frame offset.
    pub pose: Pose,
    /// Thickness, metres (or pixels when `scale_invariant`).
    pub thickness: f32,
    /// Thickness in pixels.
    pub scale_invariant: bool,
    /// The points.
    pub points: Vec<Vector3>,
    /// Colour.
    pub color: Color,
    /// Per-point colours (empty: `color`).
    pub colors: Vec<Color>,
    /// Indices into `points` (empty: in order).
    pub indices: Vec<u32>,
}

/// `foxglove.TriangleListPrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TriangleListPrimitive {
    /// The points' frame offset.
    pub pose: Pose,
    /// Vertices.
    pub points: Vec<Vector3>,
    /// Colour of the whole (when `colors` is empty).
    pub color: Color,
    /// Per-vertex colours.
    pub colors: Vec<Color>,
    /// Triangles as indices into `points`, three each.
    pub indices: Vec<u32>,
}

/// `foxglove.TextPrimitive`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TextPrimitive {
    /// Where.
    pub pose: Pose,
    /// Always facing the viewer.
    pub billboard: bool,
    /// Font size (pixels when `scale_invariant`).
    pub font_size: f32,
    /// Font size in pixels.
    pub scale_invariant: bool,
    /// Colour.
    pub color: Color,
    /// The text.
    pub text: String,
}
