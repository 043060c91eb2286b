//! The JSON schemas (encoding "jsonschema") of the Foxglove types the recorder writes,
//! written here after Foxglove's published definitions: the same titles, field names, types,
//! enum numbers and base64 byte fields (`contentEncoding`), with short descriptions of our
//! own.

use serde_json::{json, Map, Value};

/// Every schema the recorder uses, by name (`foxglove.FrameTransform`, ...).
pub fn all() -> Vec<(&'static str, Value)> {
    vec![
        ("foxglove.FrameTransform", frame_transform()),
        ("foxglove.SceneUpdate", scene_update()),
        ("foxglove.CameraCalibration", camera_calibration()),
        ("foxglove.RawImage", raw_image()),
        ("foxglove.CompressedImage", compressed_image()),
        ("foxglove.ImageAnnotations", image_annotations()),
        ("foxglove.Grid", grid()),
        ("foxglove.Log", log()),
    ]
}

fn object(title: &str, description: &str, fields: Vec<(&str, Value)>) -> Value {
    let properties: Map<String, Value> = fields
        .into_iter()
        .map(|(name, v)| (name.to_string(), v))
        .collect();
    let mut v = json!({ "type": "object", "properties": properties });
    if !title.is_empty() {
        v["title"] = json!(title);
    }
    if !description.is_empty() {
        v["description"] = json!(description);
    }
    v
}

fn top(title: &str, description: &str, fields: Vec<(&str, Value)>) -> Value {
    object(title, description, fields)
}

fn number() -> Value {
    json!({ "type": "number" })
}

fn integer() -> Value {
    json!({ "type": "integer", "minimum": 0 })
}

fn string() -> Value {
    json!({ "type": "string" })
}

fn boolean() -> Value {
    json!({ "type": "boolean" })
}

fn bytes() -> Value {
    json!({ "type": "string", "contentEncoding": "base64" })
}

fn array(items: Value) -> Value {
    json!({ "type": "array", "items": items })
}

fn fixed(items: Value, n: usize) -> Value {
    json!({ "type": "array", "items": items, "minItems": n, "maxItems": n })
}

fn enumeration(title: &str, values: &[(&str, u8)]) -> Value {
    let one_of: Vec<Value> = values
        .iter()
        .map(|(name, k)| json!({ "title": name, "const": k }))
        .collect();
    json!({ "title": title, "oneOf": one_of })
}

fn time() -> Value {
    let mut v = object(
        "",
        "sim time since the mission start",
        vec![("sec", integer()), ("nsec", integer())],
    );
    v["title"] = json!("time");
    v["properties"]["nsec"]["maximum"] = json!(999_999_999);
    v
}

fn duration() -> Value {
    let mut v = object(
        "",
        "",
        vec![("sec", json!({ "type": "integer" })), ("nsec", integer())],
    );
    v["title"] = json!("duration");
    v
}

fn xyz(title: &str) -> Value {
    object(
        title,
        "",
        vec![("x", number()), ("y", number()), ("z", number())],
    )
}

fn xy(title: &str) -> Value {
    object(title, "", vec![("x", number()), ("y", number())])
}

fn quaternion() -> Value {
    object(
        "foxglove.Quaternion",
        "",
        vec![
            ("x", number()),
            ("y", number()),
            ("z", number()),
            ("w", number()),
        ],
    )
}

fn pose() -> Value {
    object(
        "foxglove.Pose",
        "",
        vec![
            ("position", xyz("foxglove.Vector3")),
            ("orientation", quaternion()),
        ],
    )
}

fn color() -> Value {
    object(
        "foxglove.Color",
        "channels in 0..1",
        vec![
            ("r", number()),
            ("g", number()),
            ("b", number()),
            ("a", number()),
        ],
    )
}

fn frame_transform() -> Value {
    top(
        "foxglove.FrameTransform",
        "A transform between two reference frames in 3D space",
        vec![
            ("timestamp", time()),
            ("parent_frame_id", string()),
            ("child_frame_id", string()),
            ("translation", xyz("foxglove.Vector3")),
            ("rotation", quaternion()),
        ],
    )
}

fn log() -> Value {
    let level = enumeration(
        "foxglove.LogLevel",
        &[
            ("UNKNOWN", 0),
            ("DEBUG", 1),
            ("INFO", 2),
            ("WARNING", 3),
            ("ERROR", 4),
            ("FATAL", 5),
        ],
    );
    top(
        "foxglove.Log",
        "A log message",
        vec![
            ("timestamp", time()),
            ("level", level),
            ("message", string()),
            ("name", string()),
            ("file", string()),
            ("line", integer()),
        ],
    )
}

fn camera_calibration() -> Value {
    top(
        "foxglove.CameraCalibration",
        "Camera calibration parameters",
        vec![
            ("timestamp", time()),
            ("frame_id", string()),
            ("width", integer()),
            ("height", integer()),
            ("distortion_model", string()),
            ("D", array(number())),
            ("K", fixed(number(), 9)),
            ("R", fixed(number(), 9)),
            ("P", fixed(number(), 12)),
        ],
    )
}

fn raw_image() -> Value {
    top(
        "foxglove.RawImage",
        "A raw image",
        vec![
            ("timestamp", time()),
            ("frame_id", string()),
            ("width", integer()),
            ("height", integer()),
            ("encoding", string()),
            ("step", integer()),
            ("data", bytes()),
        ],
    )
}

fn compressed_image() -> Value {
    top(
        "foxglove.CompressedImage",
        "A compressed image",
        vec![
            ("timestamp", time()),
            ("frame_id", string()),
            ("data", bytes()),
            ("format", string()),
        ],
    )
}

fn image_annotations() -> Value {
    let circle = object(
        "foxglove.CircleAnnotation",
        "",
        vec![
            ("timestamp", time()),
            ("position", xy("foxglove.Point2")),
            ("diameter", number()),
            ("thickness", number()),
            ("fill_color", color()),
            ("outline_color", color()),
        ],
    );
    let kind = enumeration(
        "foxglove.PointsAnnotationType",
        &[
            ("UNKNOWN", 0),
            ("POINTS", 1),
            ("LINE_LOOP", 2),
            ("LINE_STRIP", 3),
            ("LINE_LIST", 4),
        ],
    );
    let points = object(
        "foxglove.PointsAnnotation",
        "",
        vec![
            ("timestamp", time()),
            ("type", kind),
            ("points", array(xy("foxglove.Point2"))),
            ("outline_color", color()),
            ("outline_colors", array(color())),
            ("fill_color", color()),
            ("thickness", number()),
        ],
    );
    let text = object(
        "foxglove.TextAnnotation",
        "",
        vec![
            ("timestamp", time()),
            ("position", xy("foxglove.Point2")),
            ("text", string()),
            ("font_size", number()),
            ("text_color", color()),
            ("background_color", color()),
        ],
    );
    top(
        "foxglove.ImageAnnotations",
        "Array of annotations for a 2D image",
        vec![
            ("circles", array(circle)),
            ("points", array(points)),
            ("texts", array(text)),
        ],
    )
}

fn grid() -> Value {
    let numeric = enumeration(
        "foxglove.NumericType",
        &[
            ("UNKNOWN", 0),
            ("UINT8", 1),
            ("INT8", 2),
            ("UINT16", 3),
            ("INT16", 4),
            ("UINT32", 5),
            ("INT32", 6),
            ("FLOAT32", 7),
            ("FLOAT64", 8),
        ],
    );
    let field = object(
        "foxglove.PackedElementField",
        "",
        vec![("name", string()), ("offset", integer()), ("type", numeric)],
    );
    top(
        "foxglove.Grid",
        "A 2D grid of data",
        vec![
            ("timestamp", time()),
            ("frame_id", string()),
            ("pose", pose()),
            ("column_count", integer()),
            ("cell_size", xy("foxglove.Vector2")),
            ("row_stride", integer()),
            ("cell_stride", integer()),
            ("fields", array(field)),
            ("data", bytes()),
        ],
    )
}

fn scene_update() -> Value {
    let posed = |title: &str, mut fields: Vec<(&'static str, Value)>| {
        fields.insert(0, ("pose", pose()));
        object(title, "", fields)
    };
    let sized = |title: &str| {
        posed(
            title,
            vec![("size", xyz("foxglove.Vector3")), ("color", color())],
        )
    };
    let arrow = posed(
        "foxglove.ArrowPrimitive",
        vec![
            ("shaft_length", number()),
            ("shaft_diameter", number()),
            ("head_length", number()),
            ("head_diameter", number()),
            ("color", color()),
        ],
    );
    let cylinder = posed(
        "foxglove.CylinderPrimitive",
        vec![
            ("size", xyz("foxglove.Vector3")),
            ("bottom_scale", number()),
            ("top_scale", number()),
            ("color", color()),
        ],
    );
    let line_type = enumeration(
        "foxglove.LineType",
        &[("LINE_STRIP", 0), ("LINE_LOOP", 1), ("LINE_LIST", 2)],
    );
    let line = object(
        "foxglove.LinePrimitive",
        "",
        vec![
            ("type", line_type),
            ("pose", pose()),
            ("thickness", number()),
            ("scale_invariant", boolean()),
            ("points", array(xyz("foxglove.Point3"))),
            ("color", color()),
            ("colors", array(color())),
            ("indices", array(integer())),
        ],
    );
    let triangles = posed(
        "foxglove.TriangleListPrimitive",
        vec![
            ("points", array(xyz("foxglove.Point3"))),
            ("color", color()),
            ("colors", array(color())),
            ("indices", array(integer())),
        ],
    );
    let text = posed(
        "foxglove.TextPrimitive",
        vec![
            ("billboard", boolean()),
            ("font_size", number()),
            ("scale_invariant", boolean()),
            ("color", color()),
            ("text", string()),
        ],
    );
    let model = posed(
        "foxglove.ModelPrimitive",
        vec![
            ("scale", xyz("foxglove.Vector3")),
            ("color", color()),
            ("override_color", boolean()),
            ("url", string()),
            ("media_type", string()),
            ("data", bytes()),
        ],
    );
    let key_value = object(
        "foxglove.KeyValuePair",
        "",
        vec![("key", string()), ("value", string())],
    );
    let entity = object(
        "foxglove.SceneEntity",
        "",
        vec![
            ("timestamp", time()),
            ("frame_id", string()),
            ("id", string()),
            ("lifetime", duration()),
            ("frame_locked", boolean()),
            ("metadata", array(key_value)),
            ("arrows", array(arrow)),
            ("cubes", array(sized("foxglove.CubePrimitive"))),
            ("spheres", array(sized("foxglove.SpherePrimitive"))),
            ("cylinders", array(cylinder)),
            ("lines", array(line)),
            ("triangles", array(triangles)),
            ("texts", array(text)),
            ("models", array(model)),
        ],
    );
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        "",
        vec![
            ("timestamp", time()),
            (
                "type",
                enumeration(
                    "foxglove.SceneEntityDeletionType",
                    &[("MATCHING_ID", 0), ("ALL", 1)],
                ),
            ),
            ("id", string()),
        ],
    );
    top(
        "foxglove.SceneUpdate",
        "An update to the entities displayed in a 3D scene",
        vec![("deletions", array(deletion)), ("entities", array(entity))],
    )
}
