//! The messages of a run: Foxglove's well-known types from the SDK (`/tf`, `/scene`, `/trail`) and
//! one protobuf message type per signal channel, whose schema is built when the run is known.
//!
//! A signal channel's fields (e.g. `/controller`'s, the law's declared terms) are known only at
//! run time, so its schema is a protobuf `FileDescriptorSet` built here with `prost-types` (the
//! SDK's own protobuf crates) and handed to the SDK as a custom [`Schema`] on a raw channel:
//! message `cybercar.<Topic>` with `google.protobuf.Timestamp timestamp = 1` and one `double` per
//! field, numbered in the channel's field order from 2. Values are SI (m, s, rad, m/s, m/s^2, N m), NaN where a signal
//! does not apply in the run.

use foxglove::messages::{
    Color, CubePrimitive, FrameTransform, LinePrimitive, Point3, Pose, PosesInFrame, Quaternion,
    SceneEntity, SceneUpdate, SpherePrimitive, Timestamp, Vector3,
};
use foxglove::Schema;
use prost::Message;
use prost_types::{
    field_descriptor_proto::{Label, Type},
    DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet,
};

use cybercar_sim::{RunLog, VehicleKind};

use super::LogError;

/// Frame of the world (the planned path's coordinates).
pub const WORLD_FRAME: &str = "world";
/// Frame attached to the vehicle (rear-axle centre for the car, wheel-axis centre for the AGV).
pub const BASE_FRAME: &str = "base_link";
/// Protobuf package of the signal channels' message types.
pub const PACKAGE: &str = "cybercar";

/// A log time, ns, as a protobuf timestamp (s and ns since the run's start).
pub fn stamp(ns: u64) -> Timestamp {
    // Runs are far shorter than 2^32 s; saturate rather than wrap if one were not.
    let sec = u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (ns % 1_000_000_000) as u32)
}

fn yaw_quaternion(yaw: f64) -> Quaternion {
    let (s, c) = (0.5 * yaw).sin_cos();
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: s,
        w: c,
    }
}

/// A pose at (x, y, z), m, turned by `yaw`, rad, about z.
pub fn pose(x: f64, y: f64, z: f64, yaw: f64) -> Pose {
    Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(yaw_quaternion(yaw)),
    }
}

fn rgba(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

/// The `/tf` message: `world` -> `base_link` at (x, y), m, heading `yaw`, rad.
pub fn transform(ns: u64, x: f64, y: f64, yaw: f64) -> FrameTransform {
    FrameTransform {
        timestamp: Some(stamp(ns)),
        parent_frame_id: WORLD_FRAME.to_string(),
        child_frame_id: BASE_FRAME.to_string(),
        translation: Some(Vector3 { x, y, z: 0.0 }),
        rotation: Some(yaw_quaternion(yaw)),
    }
}

/// Moves a `/tf` message to time `ns` and pose (x, y), m, `yaw`, rad, keeping its frame names:
/// the writer reuses one message rather than allocating the frame names for every sample.
pub fn move_transform(tf: &mut FrameTransform, ns: u64, x: f64, y: f64, yaw: f64) {
    tf.timestamp = Some(stamp(ns));
    tf.translation = Some(Vector3 { x, y, z: 0.0 });
    tf.rotation = Some(yaw_quaternion(yaw));
}

/// A `/trail` message: the driven poses so far, in `world`.
pub fn trail(ns: u64, poses: &[Pose]) -> PosesInFrame {
    PosesInFrame {
        timestamp: Some(stamp(ns)),
        frame_id: WORLD_FRAME.to_string(),
        poses: poses.to_vec(),
    }
}

fn entity(ns: u64, frame: &str, id: &str, frame_locked: bool) -> SceneEntity {
    SceneEntity {
        timestamp: Some(stamp(ns)),
        frame_id: frame.to_string(),
        id: id.to_string(),
        frame_locked,
        ..Default::default()
    }
}

/// The vehicle's box in `base_link`: (centre x, length, width, height), m. The papers give no body
/// sizes: a Cycab-like cybercar (about 1.9 m x 1.2 m, reference point on the rear axle) and a
/// small AGV (0.6 m x 0.5 m, reference point at the wheel-axis centre).
pub fn vehicle_box(kind: VehicleKind) -> (f64, f64, f64, f64) {
    match kind {
        VehicleKind::Car => (0.7, 1.9, 1.2, 1.5),
        VehicleKind::Agv => (0.0, 0.6, 0.5, 0.3),
    }
}

/// The `/scene` message: the planned path as a line strip and the waypoints as spheres (frame
/// `world`), and the vehicle as a cube in `base_link` (frame-locked, so it moves with `/tf`).
pub fn scene(log: &RunLog, ns: u64) -> SceneUpdate {
    let mut entities = Vec::new();
    if !log.planned_path.is_empty() {
        let mut path = entity(ns, WORLD_FRAME, "planned_path", false);
        path.lines = vec![LinePrimitive {
            r#type: foxglove::messages::line_primitive::Type::LineStrip as i32,
            pose: Some(pose(0.0, 0.0, 0.0, 0.0)),
            thickness: 3.0,
            scale_invariant: true,
            points: log
                .planned_path
                .iter()
                .map(|p| Point3 {
                    x: p[0],
                    y: p[1],
                    z: 0.0,
                })
                .collect(),
            color: rgba(0.2, 0.5, 1.0, 1.0),
            ..Default::default()
        }];
        entities.push(path);
    }
    if !log.waypoints.is_empty() {
        let mut wps = entity(ns, WORLD_FRAME, "waypoints", false);
        wps.spheres = log
            .waypoints
            .iter()
            .map(|w| SpherePrimitive {
                pose: Some(pose(w[0], w[1], 0.0, w[2])),
                size: Some(Vector3 {
                    x: 0.4,
                    y: 0.4,
                    z: 0.4,
                }),
                color: rgba(1.0, 0.8, 0.0, 1.0),
            })
            .collect();
        entities.push(wps);
    }
    let (cx, length, width, height) = vehicle_box(log.vehicle);
    let mut car = entity(ns, BASE_FRAME, "vehicle", true);
    car.cubes = vec![CubePrimitive {
        pose: Some(pose(cx, 0.0, 0.5 * height, 0.0)),
        size: Some(Vector3 {
            x: length,
            y: width,
            z: height,
        }),
        color: rgba(0.9, 0.2, 0.2, 0.8),
    }];
    entities.push(car);
    SceneUpdate {
        deletions: Vec::new(),
        entities,
    }
}

/// The message type name of a signal channel: `/state` -> `State`, `/a/b` -> `A_B`.
pub fn signal_message_name(topic: &str) -> String {
    topic
        .trim_start_matches('/')
        .split('/')
        .map(|part| {
            let mut c = part.chars();
            match c.next() {
                Some(f) => f.to_uppercase().chain(c).collect::<String>(),
                None => String::new(),
            }
        })
        .collect::<Vec<_>>()
        .join("_")
}

/// Whether `name` is a protobuf identifier (letters, digits, `_`; not starting with a digit).
fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// The schema and encoder of one signal channel.
#[derive(Clone, Debug)]
pub struct SignalSchema {
    /// Full message name, `cybercar.<Name>`.
    pub full_name: String,
    /// The field names, in wire order (numbers 2, 3, ...).
    pub fields: Vec<String>,
    /// The encoded fields after the timestamp with every value 0: each field's protobuf key
    /// (number, wire type 64-bit) and 8 value bytes. Built once, as a run logs tens of thousands
    /// of messages per channel; a message copies it and fills in the values.
    body: Vec<u8>,
    /// Where each field's 8 value bytes start in `body`, in wire order.
    value_at: Vec<usize>,
}

impl SignalSchema {
    /// The schema of `topic` with `fields`; a field or topic that is no protobuf identifier is a
    /// typed error naming it.
    pub fn new(topic: &str, fields: &[String]) -> Result<Self, LogError> {
        let name = signal_message_name(topic);
        if !is_identifier(&name) {
            return Err(LogError::BadName {
                topic: topic.to_string(),
                name,
            });
        }
        let mut seen = std::collections::BTreeSet::new();
        for f in fields {
            if !is_identifier(f) || f == "timestamp" || !seen.insert(f.as_str()) {
                return Err(LogError::BadName {
                    topic: topic.to_string(),
                    name: f.clone(),
                });
            }
        }
        let mut body = Vec::with_capacity(fields.len() * 10);
        let mut value_at = Vec::with_capacity(fields.len());
        for number in (2u32..).take(fields.len()) {
            prost::encoding::encode_key(number, prost::encoding::WireType::SixtyFourBit, &mut body);
            value_at.push(body.len());
            body.extend_from_slice(&0f64.to_le_bytes());
        }
        Ok(SignalSchema {
            full_name: format!("{PACKAGE}.{name}"),
            fields: fields.to_vec(),
            body,
            value_at,
        })
    }

    /// The `FileDescriptorSet` of the message type, with `google/protobuf/timestamp.proto`.
    pub fn descriptor_set(&self) -> FileDescriptorSet {
        let timestamp_file = timestamp_file();
        let short = self
            .full_name
            .rsplit('.')
            .next()
            .unwrap_or(&self.full_name)
            .to_string();
        let mut field = vec![FieldDescriptorProto {
            name: Some("timestamp".into()),
            number: Some(1),
            label: Some(Label::Optional as i32),
            r#type: Some(Type::Message as i32),
            type_name: Some(".google.protobuf.Timestamp".into()),
            json_name: Some("timestamp".into()),
            ..Default::default()
        }];
        for (i, f) in self.fields.iter().enumerate() {
            field.push(FieldDescriptorProto {
                name: Some(f.clone()),
                number: Some(i as i32 + 2),
                label: Some(Label::Optional as i32),
                r#type: Some(Type::Double as i32),
                json_name: Some(f.clone()),
                ..Default::default()
            });
        }
        let file = FileDescriptorProto {
            name: Some(format!("{PACKAGE}/{short}.proto")),
            package: Some(PACKAGE.into()),
            dependency: timestamp_file.name.iter().cloned().collect(),
            message_type: vec![DescriptorProto {
                name: Some(short),
                field,
                ..Default::default()
            }],
            syntax: Some("proto3".into()),
            ..Default::default()
        };
        FileDescriptorSet {
            file: vec![timestamp_file, file],
        }
    }

    /// The SDK schema: encoding `protobuf`, data the encoded descriptor set.
    pub fn schema(&self) -> Schema {
        Schema::new(
            self.full_name.clone(),
            "protobuf",
            self.descriptor_set().encode_to_vec(),
        )
    }

    /// Encodes one message: the timestamp, then every field (NaN included: not applicable).
    pub fn encode(&self, buf: &mut Vec<u8>, ns: u64, values: impl Iterator<Item = f64>) {
        buf.clear();
        let ts = prost_types::Timestamp {
            seconds: (ns / 1_000_000_000) as i64,
            nanos: (ns % 1_000_000_000) as i32,
        };
        prost::encoding::message::encode(1, &ts, buf);
        // Every field is written, zeros too: a reader sees each value the run logged.
        let start = buf.len();
        buf.extend_from_slice(&self.body);
        let body = &mut buf[start..];
        for (&at, v) in self.value_at.iter().zip(values) {
            if let Some(slot) = body.get_mut(at..at + 8) {
                slot.copy_from_slice(&v.to_le_bytes());
            }
        }
    }
}

/// `google/protobuf/timestamp.proto`: `Timestamp { int64 seconds = 1; int32 nanos = 2; }`.
fn timestamp_file() -> FileDescriptorProto {
    let field = |name: &str, number: i32, ty: Type| FieldDescriptorProto {
        name: Some(name.into()),
        number: Some(number),
        label: Some(Label::Optional as i32),
        r#type: Some(ty as i32),
        json_name: Some(name.into()),
        ..Default::default()
    };
    FileDescriptorProto {
        name: Some("google/protobuf/timestamp.proto".into()),
        package: Some("google.protobuf".into()),
        message_type: vec![DescriptorProto {
            name: Some("Timestamp".into()),
            field: vec![
                field("seconds", 1, Type::Int64),
                field("nanos", 2, Type::Int32),
            ],
            ..Default::default()
        }],
        syntax: Some("proto3".into()),
        ..Default::default()
    }
}
