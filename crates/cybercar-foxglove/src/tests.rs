//! The writer against synthetic run logs, read back with the `mcap` crate's reader.
use super::messages::{BASE_FRAME, WORLD_FRAME};
use super::*;
use crate::synthetic::synthetic_log;
use serde_json::{json, Value};
use std::collections::BTreeMap as Map;
use std::sync::atomic::Ordering;

/// Per topic: schema name, schema encoding, message encoding, log times, decoded messages.
type Topic = (String, String, String, Vec<u64>, Vec<Value>);

struct Read {
    topics: Map<String, Topic>,
}

/// Decodes protobuf messages as JSON by their schema's `FileDescriptorSet`: the test reads the
/// file as a reader with no knowledge of the writer's types would. Singular fields the wire omits
/// (proto3 defaults) read as 0, false or "", repeated ones as [].
struct Decoder {
    messages: Map<String, prost_types::DescriptorProto>,
}

impl Decoder {
    fn new(fds_bytes: &[u8]) -> Self {
        use prost::Message;
        let fds = prost_types::FileDescriptorSet::decode(fds_bytes).unwrap();
        let mut messages = Map::new();
        fn add(
            prefix: &str,
            d: &prost_types::DescriptorProto,
            out: &mut Map<String, prost_types::DescriptorProto>,
        ) {
            let name = format!("{prefix}.{}", d.name());
            for n in &d.nested_type {
                add(&name, n, out);
            }
            out.insert(name, d.clone());
        }
        for f in &fds.file {
            for d in &f.message_type {
                add(&format!(".{}", f.package()), d, &mut messages);
            }
        }
        Decoder { messages }
    }

    fn varint(b: &mut &[u8]) -> u64 {
        prost::encoding::decode_varint(b).unwrap()
    }

    fn decode(&self, type_name: &str, mut b: &[u8]) -> Value {
        use prost_types::field_descriptor_proto::{Label, Type};
        let d = &self.messages[type_name];
        let mut obj = serde_json::Map::new();
        for f in &d.field {
            let repeated = f.label() == Label::Repeated;
            let default = match f.r#type() {
                _ if repeated => json!([]),
                Type::Message => continue,
                Type::String => json!(""),
                Type::Bool => json!(false),
                _ => json!(0),
            };
            obj.insert(f.name().to_string(), default);
        }
        while !b.is_empty() {
            let key = Self::varint(&mut b);
            let (number, wire) = ((key >> 3) as i32, key & 7);
            let f = d
                .field
                .iter()
                .find(|f| f.number() == number)
                .expect("field in schema");
            let scalar = |b: &mut &[u8], ty: Type| -> Value {
                match ty {
                    Type::Double => {
                        let v = f64::from_le_bytes(b[..8].try_into().unwrap());
                        *b = &b[8..];
                        // NaN has no JSON form: kept as a string to compare.
                        if v.is_finite() {
                            json!(v)
                        } else {
                            json!(v.to_string())
                        }
                    }
                    Type::Float => {
                        let v = f32::from_le_bytes(b[..4].try_into().unwrap());
                        *b = &b[4..];
                        json!(v)
                    }
                    Type::Fixed32 => {
                        let v = u32::from_le_bytes(b[..4].try_into().unwrap());
                        *b = &b[4..];
                        json!(v)
                    }
                    Type::Bool => json!(Self::varint(b) != 0),
                    Type::Int64 | Type::Int32 | Type::Enum => json!(Self::varint(b) as i64),
                    _ => json!(Self::varint(b)),
                }
            };
            let value = match (wire, f.r#type()) {
                (2, Type::Message) | (2, Type::String) | (2, Type::Bytes) => {
                    let len = Self::varint(&mut b) as usize;
                    let (body, rest) = b.split_at(len);
                    b = rest;
                    match f.r#type() {
                        Type::Message => vec![self.decode(f.type_name(), body)],
                        _ => vec![json!(String::from_utf8(body.to_vec()).unwrap())],
                    }
                }
                (2, ty) => {
                    // Packed repeated scalars.
                    let len = Self::varint(&mut b) as usize;
                    let (mut body, rest) = b.split_at(len);
                    b = rest;
                    let mut v = Vec::new();
                    while !body.is_empty() {
                        v.push(scalar(&mut body, ty));
                    }
                    v
                }
                (_, ty) => vec![scalar(&mut b, ty)],
            };
            let slot = obj.entry(f.name().to_string()).or_insert(json!([]));
            if f.label() == Label::Repeated {
                slot.as_array_mut().unwrap().extend(value);
            } else {
                *slot = value.into_iter().next().unwrap();
            }
        }
        Value::Object(obj)
    }
}

fn read_back(path: &Path) -> Read {
    let bytes = std::fs::read(path).unwrap();
    let mut topics: Map<String, Topic> = Map::new();
    let mut decoders: Map<String, Decoder> = Map::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let decoder = decoders
            .entry(schema.name.clone())
            .or_insert_with(|| Decoder::new(&schema.data));
        let e = topics.entry(m.channel.topic.clone()).or_insert_with(|| {
            (
                schema.name.clone(),
                schema.encoding.clone(),
                m.channel.message_encoding.clone(),
                vec![],
                vec![],
            )
        });
        e.3.push(m.log_time);
        e.4.push(decoder.decode(&format!(".{}", schema.name), &m.data));
    }
    Read { topics }
}

fn dir_entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn every_channel_has_its_schema_and_one_message_per_sample() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let log = synthetic_log(1001, 0.01);
    let flag = AtomicBool::new(false);
    let s = write_run_mcap(&log, &path, &McapOptions::default(), &flag).unwrap();
    assert_eq!(s.samples, 1001);
    assert_eq!(dir_entries(dir.path()), vec!["run.mcap".to_string()]);
    let r = read_back(&path);
    let names: Vec<(&str, &str)> = r
        .topics
        .iter()
        .map(|(t, v)| (t.as_str(), v.0.as_str()))
        .collect();
    assert_eq!(
        names,
        vec![
            ("/errors", "cybercar.Errors"),
            ("/reference", "cybercar.Reference"),
            ("/scene", "foxglove.SceneUpdate"),
            ("/state", "cybercar.State"),
            ("/tf", "foxglove.FrameTransform"),
            ("/trail", "foxglove.PosesInFrame"),
        ]
    );
    for (topic, (_, schema_enc, msg_enc, times, _)) in &r.topics {
        assert_eq!(schema_enc, "protobuf", "{topic}");
        assert_eq!(msg_enc, "protobuf", "{topic}");
        assert!(times.windows(2).all(|w| w[0] <= w[1]), "{topic} ascending");
    }
    for topic in ["/tf", "/state", "/reference", "/errors"] {
        let times = &r.topics[topic].3;
        assert_eq!(times.len(), 1001, "{topic}");
        assert_eq!(times[0], 0);
        // 1000 steps of 0.01 s: 10 s, exact to the nanosecond after rounding.
        assert_eq!(*times.last().unwrap(), 10_000_000_000);
    }
    assert_eq!(r.topics["/scene"].3.len(), 1);
    let trail = &r.topics["/trail"];
    assert!(
        trail.3.len() <= 200 && trail.3.len() >= 100,
        "{}",
        trail.3.len()
    );
    // The trail grows by one pose per message and ends at the last sample.
    let last = trail.4.last().unwrap();
    assert_eq!(last["poses"].as_array().unwrap().len(), trail.3.len());
    assert_eq!(*trail.3.last().unwrap(), 10_000_000_000);
    assert_eq!(s.messages, 1001 * 4 + 1 + trail.3.len() as u64);
    assert_eq!(s.time_range_ns, (0, 10_000_000_000));
}

#[test]
fn messages_carry_the_logged_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let log = synthetic_log(101, 0.05);
    write_run_mcap(
        &log,
        &path,
        &McapOptions::default(),
        &AtomicBool::new(false),
    )
    .unwrap();
    let r = read_back(&path);
    let k = 37;
    let state = &r.topics["/state"].4[k];
    assert_eq!(
        state["x"].as_f64().unwrap(),
        log.channel("/state").unwrap().data[0][k]
    );
    // 37 * 0.05 = 1.85 s.
    assert_eq!(
        state["timestamp"],
        json!({"seconds": 1, "nanos": 850_000_000})
    );
    let tf = &r.topics["/tf"].4[k];
    assert_eq!(tf["parent_frame_id"], WORLD_FRAME);
    assert_eq!(tf["child_frame_id"], BASE_FRAME);
    let yaw = log.channel("/state").unwrap().data[2][k];
    let qz = tf["rotation"]["z"].as_f64().unwrap();
    let qw = tf["rotation"]["w"].as_f64().unwrap();
    // atan2 of the half-angle parts recovers the yaw to rounding (1e-12 rad).
    assert!((2.0 * qz.atan2(qw) - yaw).abs() < 1e-12);
    let scene = &r.topics["/scene"].4[0];
    let ids: Vec<&str> = scene["entities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, vec!["planned_path", "waypoints", "vehicle"]);
    assert_eq!(scene["entities"][0]["lines"][0]["type"], 0);
    assert_eq!(
        scene["entities"][0]["lines"][0]["points"]
            .as_array()
            .unwrap()
            .len(),
        101
    );
    assert_eq!(scene["entities"][2]["frame_id"], BASE_FRAME);
    assert_eq!(scene["entities"][2]["frame_locked"], true);
}

#[test]
fn decimation_keeps_every_nth_sample_and_the_last() {
    assert_eq!(kept_indices(10, 3), vec![0, 3, 6, 9]);
    assert_eq!(kept_indices(11, 3), vec![0, 3, 6, 9, 10]);
    assert_eq!(kept_indices(1, 5), vec![0]);
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full.mcap");
    let small = dir.path().join("small.mcap");
    let log = synthetic_log(5001, 0.001);
    let flag = AtomicBool::new(false);
    write_run_mcap(&log, &full, &McapOptions::default(), &flag).unwrap();
    let opts = McapOptions {
        decimate: 10,
        ..McapOptions::default()
    };
    let s = write_run_mcap(&log, &small, &opts, &flag).unwrap();
    assert_eq!(s.samples, 501);
    let r = read_back(&small);
    assert_eq!(r.topics["/tf"].3.len(), 501);
    assert_eq!(*r.topics["/tf"].3.last().unwrap(), 5_000_000_000);
    let (a, b) = (
        std::fs::metadata(&full).unwrap().len(),
        std::fs::metadata(&small).unwrap().len(),
    );
    assert!(b * 3 < a, "decimated file {b} B should be far below {a} B");
}

#[test]
fn a_raised_interrupt_flag_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let flag = AtomicBool::new(false);
    flag.store(true, Ordering::SeqCst);
    let e = write_run_mcap(
        &synthetic_log(100, 0.01),
        &path,
        &McapOptions::default(),
        &flag,
    )
    .unwrap_err();
    assert!(matches!(e, McapLogError::Interrupted(_)));
    assert!(dir_entries(dir.path()).is_empty());
}

#[test]
fn a_non_finite_pose_is_an_error_naming_it_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut log = synthetic_log(100, 0.01);
    log.channels[1].data[1][42] = f64::NAN;
    let e = write_run_mcap(
        &log,
        &path,
        &McapOptions::default(),
        &AtomicBool::new(false),
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("/state") && msg.contains(" y ") && msg.contains("0.42"),
        "{msg}"
    );
    assert!(dir_entries(dir.path()).is_empty());
}

#[test]
fn a_value_that_does_not_apply_is_nan() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut log = synthetic_log(100, 0.01);
    log.channels[2].data[1] = vec![f64::NAN; 100];
    write_run_mcap(
        &log,
        &path,
        &McapOptions::default(),
        &AtomicBool::new(false),
    )
    .unwrap();
    let r = read_back(&path);
    let errors = &r.topics["/errors"].4;
    assert_eq!(errors.len(), 100);
    assert!(errors.iter().all(|m| m["y_e"] == "NaN" && m["x_e"] == 0.01));
}

#[test]
fn malformed_logs_are_typed_errors() {
    let mut log = synthetic_log(10, 0.1);
    log.channels[0].data[3].pop();
    assert_eq!(
        validate(&log),
        Err(LogError::ColumnLength {
            topic: "/reference".into(),
            field: "v".into(),
            len: 9,
            expected: 10
        })
    );
    let mut log = synthetic_log(10, 0.1);
    log.time[5] = 0.1;
    assert_eq!(
        validate(&log),
        Err(LogError::BadTime {
            index: 5,
            time: 0.1
        })
    );
    let mut log = synthetic_log(10, 0.1);
    log.channels.retain(|c| c.topic != "/state");
    assert!(matches!(
        pose_columns(&log),
        Err(LogError::MissingField { .. })
    ));
    let empty = synthetic_log(0, 0.1);
    assert_eq!(validate(&empty), Err(LogError::Empty));
}

#[test]
fn a_field_that_cannot_name_a_protobuf_field_is_a_typed_error_and_leaves_no_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut log = synthetic_log(10, 0.1);
    log.channels[2].fields[1] = "y-e".into();
    let e = write_run_mcap(
        &log,
        &path,
        &McapOptions::default(),
        &AtomicBool::new(false),
    )
    .unwrap_err();
    assert!(
        matches!(&e, McapLogError::Log(LogError::BadName { topic, name }) if topic == "/errors" && name == "y-e"),
        "{e}"
    );
    assert!(dir_entries(dir.path()).is_empty());
}

#[test]
fn signal_schemas_name_the_topic_and_number_the_fields_in_order() {
    let s = messages::SignalSchema::new("/errors", &["x_e".into(), "y_e".into()]).unwrap();
    assert_eq!(s.full_name, "cybercar.Errors");
    let fds = s.descriptor_set();
    let names: Vec<&str> = fds.file.iter().map(|f| f.name()).collect();
    assert_eq!(
        names,
        ["google/protobuf/timestamp.proto", "cybercar/Errors.proto"]
    );
    let fields: Vec<(&str, i32)> = fds.file[1].message_type[0]
        .field
        .iter()
        .map(|f| (f.name(), f.number()))
        .collect();
    assert_eq!(fields, [("timestamp", 1), ("x_e", 2), ("y_e", 3)]);
    assert_eq!(messages::signal_message_name("/a/b"), "A_B");
}

#[test]
fn write_mcap_into_memory_gives_the_files_bytes() {
    let log = synthetic_log(300, 0.01);
    let flag = AtomicBool::new(false);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let from_file = write_run_mcap(&log, &path, &McapOptions::default(), &flag).unwrap();
    let (cursor, in_memory) = write_mcap(
        &log,
        std::io::Cursor::new(Vec::new()),
        &McapOptions::default(),
        &flag,
    )
    .unwrap();
    assert_eq!(in_memory, from_file);
    assert_eq!(cursor.into_inner(), std::fs::read(&path).unwrap());
}

#[test]
fn a_target_that_is_not_a_regular_file_is_refused_not_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let flag = AtomicBool::new(false);
    for target in [sub.as_path(), Path::new("/dev/null")] {
        let e = write_run_mcap(
            &synthetic_log(10, 0.1),
            target,
            &McapOptions::default(),
            &flag,
        )
        .unwrap_err();
        assert!(matches!(e, McapLogError::NotAFile { .. }), "{e}");
    }
    assert!(sub.is_dir());
    assert_eq!(dir_entries(dir.path()), vec!["sub".to_string()]);
}

#[test]
fn a_missing_directory_is_a_file_error_naming_the_target() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("no/such/run.mcap");
    let e = write_run_mcap(
        &synthetic_log(10, 0.1),
        &target,
        &McapOptions::default(),
        &AtomicBool::new(false),
    )
    .unwrap_err();
    assert!(matches!(e, McapLogError::File { .. }), "{e}");
    assert!(e.to_string().contains("no/such/run.mcap"), "{e}");
}

#[test]
fn a_port_in_use_is_a_bind_error_naming_it() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = taken.local_addr().unwrap().port();
    let log = synthetic_log(10, 0.1);
    let run = live::prepare(&log, &McapOptions::default()).unwrap();
    let e = live::LiveServer::start(&run, &live::LiveOptions { port, speed: 1.0 })
        .err()
        .unwrap();
    assert!(
        matches!(e, live::LiveError::Bind { port: p, .. } if p == port),
        "{e}"
    );
    assert!(e.to_string().contains(&format!("127.0.0.1:{port}")), "{e}");
}

#[test]
fn a_bound_server_reports_its_url_and_stops_on_cancel() {
    let log = synthetic_log(10, 0.1);
    let run = live::prepare(&log, &McapOptions::default()).unwrap();
    let server = live::LiveServer::start(
        &run,
        &live::LiveOptions {
            port: 0,
            speed: 0.0,
        },
    )
    .unwrap();
    let port = server.port();
    assert_ne!(port, 0, "port 0 picks a free port");
    assert_eq!(server.url(), format!("ws://127.0.0.1:{port}"));
    assert!(server.banner().contains(&server.url()));
    // No client subscribes: a raised cancel flag ends the wait.
    let e = server.run(&AtomicBool::new(true)).err().unwrap();
    assert!(matches!(e, live::LiveError::Interrupted(_)), "{e}");
}

#[test]
fn signal_messages_decode_field_by_field_past_one_byte_keys() {
    // 20 fields: numbers 2..=21, so keys from 16 on take two bytes.
    let fields: Vec<String> = (0..20).map(|i| format!("f{i}")).collect();
    let s = messages::SignalSchema::new("/wide", &fields).unwrap();
    let values: Vec<f64> = (0..20).map(|i| i as f64 * 0.5 - 3.25).collect();
    let mut buf = vec![0xAA; 7]; // stale bytes: encode clears the buffer first
    let ns = 12_345_678_901;
    s.encode(&mut buf, ns, values.iter().copied());
    let mut rest: &[u8] = &buf;
    let (number, wire) = prost::encoding::decode_key(&mut rest).unwrap();
    assert_eq!(
        (number, wire),
        (1, prost::encoding::WireType::LengthDelimited)
    );
    let len = prost::encoding::decode_varint(&mut rest).unwrap() as usize;
    let ts = <prost_types::Timestamp as prost::Message>::decode(&rest[..len]).unwrap();
    assert_eq!((ts.seconds, ts.nanos), (12, 345_678_901));
    rest = &rest[len..];
    for (i, v) in values.iter().enumerate() {
        let (number, wire) = prost::encoding::decode_key(&mut rest).unwrap();
        assert_eq!(
            (number, wire),
            (i as u32 + 2, prost::encoding::WireType::SixtyFourBit)
        );
        let (bytes, tail) = rest.split_at(8);
        assert_eq!(f64::from_le_bytes(bytes.try_into().unwrap()), *v);
        rest = tail;
    }
    assert!(rest.is_empty());
}
