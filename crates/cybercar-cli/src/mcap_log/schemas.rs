//! JSON Schemas of the Foxglove well-known message types the log uses, written from the field
//! tables of the Foxglove schema documentation, and of the plain scalar channels.
//!
//! Foxglove recognises a JSON channel by its schema *name* (`foxglove.FrameTransform`, ...); the
//! schema *data* is a JSON Schema describing the message, used by readers to know the fields.

use serde_json::{json, Map, Value};

/// Schema name of the transform messages on `/tf`.
pub const FRAME_TRANSFORM: &str = "foxglove.FrameTransform";
/// Schema name of the scene messages on `/scene`.
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
/// Schema name of the trail messages on `/trail`.
pub const POSES_IN_FRAME: &str = "foxglove.PosesInFrame";

fn number(desc: &str) -> Value {
    json!({"type": "number", "description": desc})
}

fn string(desc: &str) -> Value {
    json!({"type": "string", "description": desc})
}

/// `time`: seconds and nanoseconds since the start of the run.
fn time(desc: &str) -> Value {
    json!({
        "type": "object", "title": "time", "description": desc,
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
        },
        "required": ["sec", "nsec"]
    })
}

fn duration(desc: &str) -> Value {
    json!({
        "type": "object", "title": "duration", "description": desc,
        "properties": {
            "sec": {"type": "integer"},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
        },
        "required": ["sec", "nsec"]
    })
}

fn vector3(title: &str, desc: &str) -> Value {
    json!({
        "type": "object", "title": title, "description": desc,
        "properties": {"x": number("x component"), "y": number("y component"), "z": number("z component")},
        "required": ["x", "y", "z"]
    })
}

fn quaternion(desc: &str) -> Value {
    json!({
        "type": "object", "title": "foxglove.Quaternion", "description": desc,
        "properties": {
            "x": number("x value"), "y": number("y value"), "z": number("z value"), "w": number("w value")
        },
        "required": ["x", "y", "z", "w"]
    })
}

fn pose(desc: &str) -> Value {
    json!({
        "type": "object", "title": "foxglove.Pose", "description": desc,
        "properties": {
            "position": vector3("foxglove.Vector3", "Point denoting position in 3D space"),
            "orientation": quaternion("Quaternion denoting orientation in 3D space")
        },
        "required": ["position", "orientation"]
    })
}

fn color(desc: &str) -> Value {
    let unit = |d: &str| json!({"type": "number", "minimum": 0, "maximum": 1, "description": d});
    json!({
        "type": "object", "title": "foxglove.Color", "description": desc,
        "properties": {"r": unit("Red value between 0 and 1"), "g": unit("Green value between 0 and 1"),
                       "b": unit("Blue value between 0 and 1"), "a": unit("Alpha value between 0 and 1")},
        "required": ["r", "g", "b", "a"]
    })
}

fn array(items: Value, desc: &str) -> Value {
    json!({"type": "array", "items": items, "description": desc})
}

/// Primitive kinds the log never fills: arrays of objects, kept so the entity has every field.
fn unused_primitives(desc: &str) -> Value {
    array(json!({"type": "object"}), desc)
}

/// `foxglove.FrameTransform`.
pub fn frame_transform() -> Value {
    json!({
        "title": FRAME_TRANSFORM,
        "description": "A transform between two reference frames in 3D space",
        "type": "object",
        "properties": {
            "timestamp": time("Timestamp of transform"),
            "parent_frame_id": string("Name of the parent frame"),
            "child_frame_id": string("Name of the child frame"),
            "translation": vector3("foxglove.Vector3", "Translation component of the transform"),
            "rotation": quaternion("Rotation component of the transform")
        },
        "required": ["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"]
    })
}

/// `foxglove.PosesInFrame`.
pub fn poses_in_frame() -> Value {
    json!({
        "title": POSES_IN_FRAME,
        "description": "An array of timestamped poses for an object or reference frame in 3D space",
        "type": "object",
        "properties": {
            "timestamp": time("Timestamp of pose"),
            "frame_id": string("Frame of reference for pose position and orientation"),
            "poses": array(pose("Pose in 3D space"), "Poses in 3D space")
        },
        "required": ["timestamp", "frame_id", "poses"]
    })
}

fn line_primitive() -> Value {
    json!({
        "title": "foxglove.LinePrimitive",
        "description": "A primitive representing a series of points connected by lines",
        "type": "object",
        "properties": {
            "type": {
                "title": "foxglove.LineType", "description": "Drawing primitive to use for lines",
                "oneOf": [
                    {"title": "LINE_STRIP", "const": 0, "description": "Connected line segments: 0-1, 1-2, ..., (n-1)-n"},
                    {"title": "LINE_LOOP", "const": 1, "description": "Closed polygon: 0-1, 1-2, ..., (n-1)-n, n-0"},
                    {"title": "LINE_LIST", "const": 2, "description": "Individual line segments: 0-1, 2-3, 4-5, ..."}
                ]
            },
            "pose": pose("Origin of lines relative to reference frame"),
            "thickness": number("Line thickness"),
            "scale_invariant": {"type": "boolean", "description": "Whether thickness is in screen pixels (true) or world units (false)"},
            "points": array(vector3("foxglove.Point3", "A point in 3D space"), "Points along the line"),
            "color": color("Solid color to use for the whole line"),
            "colors": array(color("Per-point color"), "Per-point colors"),
            "indices": array(json!({"type": "integer", "minimum": 0}), "Indices into the points and colors attribute arrays")
        },
        "required": ["type", "pose", "thickness", "scale_invariant", "points", "color", "colors", "indices"]
    })
}

fn sized_primitive(title: &str, desc: &str) -> Value {
    json!({
        "title": title, "description": desc, "type": "object",
        "properties": {
            "pose": pose("Position of the center and orientation"),
            "size": vector3("foxglove.Vector3", "Size along each axis"),
            "color": color("Color")
        },
        "required": ["pose", "size", "color"]
    })
}

fn scene_entity() -> Value {
    json!({
        "title": "foxglove.SceneEntity",
        "description": "A visual element in a 3D scene",
        "type": "object",
        "properties": {
            "timestamp": time("Timestamp of the entity"),
            "frame_id": string("Frame of reference"),
            "id": string("Identifier for the entity"),
            "lifetime": duration("Time after which the entity is removed; zero keeps it until replaced"),
            "frame_locked": {"type": "boolean", "description": "Whether the entity follows frame_id as it moves"},
            "metadata": array(json!({
                "title": "foxglove.KeyValuePair", "type": "object",
                "properties": {"key": string("Key"), "value": string("Value")},
                "required": ["key", "value"]
            }), "Additional user-provided metadata"),
            "arrows": unused_primitives("Arrow primitives"),
            "cubes": array(sized_primitive("foxglove.CubePrimitive", "A primitive representing a cube or rectangular prism"), "Cube primitives"),
            "spheres": array(sized_primitive("foxglove.SpherePrimitive", "A primitive representing a sphere or ellipsoid"), "Sphere primitives"),
            "cylinders": unused_primitives("Cylinder primitives"),
            "lines": array(line_primitive(), "Line primitives"),
            "triangles": unused_primitives("Triangle list primitives"),
            "texts": unused_primitives("Text primitives"),
            "models": unused_primitives("Model primitives")
        },
        "required": ["timestamp", "frame_id", "id", "lifetime", "frame_locked", "metadata", "arrows", "cubes",
                     "spheres", "cylinders", "lines", "triangles", "texts", "models"]
    })
}

/// `foxglove.SceneUpdate`.
pub fn scene_update() -> Value {
    json!({
        "title": SCENE_UPDATE,
        "description": "An update to the entities displayed in a 3D scene",
        "type": "object",
        "properties": {
            "deletions": array(json!({
                "title": "foxglove.SceneEntityDeletion", "type": "object",
                "properties": {
                    "timestamp": time("Timestamp of the deletion"),
                    "type": {"title": "foxglove.SceneEntityDeletionType", "oneOf": [
                        {"title": "MATCHING_ID", "const": 0}, {"title": "ALL", "const": 1}
                    ]},
                    "id": string("Identifier which must match if type is MATCHING_ID")
                },
                "required": ["timestamp", "type", "id"]
            }), "Scene entities to delete"),
            "entities": array(scene_entity(), "Scene entities to add or replace")
        },
        "required": ["deletions", "entities"]
    })
}

/// The schema name of a plain scalar channel: `/state` -> `cybercar.State`.
pub fn scalar_schema_name(topic: &str) -> String {
    let parts: Vec<String> = topic
        .trim_start_matches('/')
        .split('/')
        .map(|p| {
            let mut c = p.chars();
            match c.next() {
                Some(first) => first.to_uppercase().chain(c).collect(),
                None => String::new(),
            }
        })
        .collect();
    format!("cybercar.{}", parts.join("."))
}

/// Schema of a plain scalar channel: a timestamp and one number per field.
pub fn scalar_channel(topic: &str, fields: &[String]) -> Value {
    let mut props = Map::new();
    props.insert("timestamp".into(), time("Simulated time of the sample"));
    for f in fields {
        props.insert(
            f.clone(),
            json!({"type": ["number", "null"],
                   "description": format!("{topic} field {f} (SI units; null where it does not apply)")}),
        );
    }
    let mut required = vec![Value::from("timestamp")];
    required.extend(fields.iter().map(|f| Value::from(f.as_str())));
    json!({
        "title": scalar_schema_name(topic),
        "description": format!("Signals of {topic}, one message per logged sample (SI units)"),
        "type": "object",
        "properties": props,
        "required": required,
        "additionalProperties": false
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schema_titles_are_the_foxglove_names() {
        assert_eq!(frame_transform()["title"], FRAME_TRANSFORM);
        assert_eq!(scene_update()["title"], SCENE_UPDATE);
        assert_eq!(poses_in_frame()["title"], POSES_IN_FRAME);
    }

    #[test]
    fn scalar_schema_names_follow_the_topic() {
        assert_eq!(scalar_schema_name("/state"), "cybercar.State");
        assert_eq!(scalar_schema_name("/a/b"), "cybercar.A.B");
        let s = scalar_channel("/errors", &["x_e".into(), "y_e".into()]);
        assert_eq!(s["required"], json!(["timestamp", "x_e", "y_e"]));
        assert_eq!(s["properties"]["y_e"]["type"], json!(["number", "null"]));
    }
}
