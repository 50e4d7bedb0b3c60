//! `--mcap FILE`: a run as an MCAP file that Foxglove opens with no set-up.
//!
//! Channels (JSON messages, JSON Schema schemas; `log_time` = `publish_time` = simulated time in ns):
//! - `/tf` (`foxglove.FrameTransform`): `world` -> `base_link`, one per logged sample;
//! - `/scene` (`foxglove.SceneUpdate`): written once at the first sample: the planned path as a
//!   line strip and the waypoints as spheres (frame `world`), and the vehicle as a cube in
//!   `base_link` (frame-locked, so it moves with `/tf`);
//! - `/trail` (`foxglove.PosesInFrame`): the driven path so far, in `world`, at most
//!   [`McapOptions::max_trail_messages`] messages each holding the trail poses up to its time;
//! - one plain channel per [`RunLog`] channel (`/reference`, `/state`, `/command`, `/errors`,
//!   `/controller`): `{"timestamp": {"sec", "nsec"}, field: number, ...}` per logged sample, for the
//!   Plot panel.
//!
//! `--decimate N` keeps every N-th sample (and the last) on `/tf` and the plain channels.
//! The file is written under a temporary name and renamed when `finish()` has succeeded.

pub mod schemas;

use std::collections::BTreeMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use cybercar_sim::{RunLog, VehicleKind};
use serde_json::{json, Value};

use crate::output::{check, AtomicFile, Interrupted, OutputError};

/// Frame of the world (the planned path's coordinates).
pub const WORLD_FRAME: &str = "world";
/// Frame attached to the vehicle (rear-axle centre for the car, wheel-axis centre for the AGV).
pub const BASE_FRAME: &str = "base_link";

/// How much of a run goes into the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct McapOptions {
    /// Keep every `decimate`-th logged sample (and the last) on `/tf` and the plain channels; >= 1.
    pub decimate: usize,
    /// At most this many `/trail` messages (>= 1); the trail's spacing follows from it.
    pub max_trail_messages: usize,
}

impl Default for McapOptions {
    fn default() -> Self {
        McapOptions {
            decimate: 1,
            // 200 messages of up to 200 poses: about 20 000 poses in all, a few hundred kB zstd.
            max_trail_messages: 200,
        }
    }
}

/// What was written.
#[derive(Clone, Debug, PartialEq)]
pub struct McapSummary {
    /// The file written.
    pub path: PathBuf,
    /// Samples kept after decimation (messages per plain channel and on `/tf`).
    pub samples: usize,
    /// Messages on `/trail`.
    pub trail_messages: usize,
    /// All messages in the file.
    pub messages: u64,
    /// First and last log time, ns.
    pub time_range_ns: (u64, u64),
}

/// A run log that cannot be written as it is.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum LogError {
    /// The log has no samples.
    #[error("the run log has no samples")]
    Empty,
    /// A column does not have one value per logged instant.
    #[error("channel {topic} field {field} has {len} samples, expected {expected}")]
    ColumnLength {
        /// Topic.
        topic: String,
        /// Field.
        field: String,
        /// Its length.
        len: usize,
        /// `time.len()`.
        expected: usize,
    },
    /// Times must be finite, non-negative and ascending.
    #[error("log time {time} s at sample {index} is negative, not finite or not ascending")]
    BadTime {
        /// Sample index.
        index: usize,
        /// The time, s.
        time: f64,
    },
    /// A pose value that is not finite (the transform and trail need finite poses).
    #[error("channel {topic} field {field} is not finite ({value}) at t = {time} s")]
    NonFinite {
        /// Topic.
        topic: String,
        /// Field.
        field: String,
        /// Time of the sample, s.
        time: f64,
        /// The value.
        value: f64,
    },
    /// A field the writer needs is missing.
    #[error("the run log has no field {field} in channel {topic}")]
    MissingField {
        /// Topic.
        topic: String,
        /// Field (or the alternatives tried).
        field: String,
    },
    /// An option is out of range.
    #[error("invalid option: {0}")]
    Option(String),
}

/// Any failure writing the MCAP file; nothing is left at the target path after one.
#[derive(Debug, thiserror::Error)]
pub enum McapLogError {
    /// The log does not fit the contract.
    #[error(transparent)]
    Log(#[from] LogError),
    /// Creating or committing the file.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The MCAP writer.
    #[error("MCAP writer: {0}")]
    Mcap(#[from] mcap::McapError),
    /// Writing bytes.
    #[error("writing MCAP: {0}")]
    Io(#[from] std::io::Error),
    /// SIGINT arrived while writing.
    #[error(transparent)]
    Interrupted(#[from] Interrupted),
}

/// Checks the shape of a log: one value per instant in every column, ascending finite times.
/// Values may be NaN where a signal does not apply (e.g. path errors of an AGV run without a
/// path): plain channels carry them as JSON `null`.
pub fn validate(log: &RunLog) -> Result<(), LogError> {
    let n = log.time.len();
    if n == 0 {
        return Err(LogError::Empty);
    }
    let mut prev = f64::NEG_INFINITY;
    for (index, &time) in log.time.iter().enumerate() {
        if !time.is_finite() || time < 0.0 || time < prev {
            return Err(LogError::BadTime { index, time });
        }
        prev = time;
    }
    for ch in &log.channels {
        if ch.data.len() != ch.fields.len() {
            return Err(LogError::ColumnLength {
                topic: ch.topic.clone(),
                field: format!("({} fields, {} columns)", ch.fields.len(), ch.data.len()),
                len: ch.data.len(),
                expected: ch.fields.len(),
            });
        }
        for (field, col) in ch.fields.iter().zip(&ch.data) {
            if col.len() != n {
                return Err(LogError::ColumnLength {
                    topic: ch.topic.clone(),
                    field: field.clone(),
                    len: col.len(),
                    expected: n,
                });
            }
        }
    }
    Ok(())
}

/// Names the heading field may have in `/state`.
pub const HEADING_FIELDS: [&str; 3] = ["theta", "phi", "heading"];

/// The vehicle pose columns (x, y in m; heading in rad) from `/state`.
pub fn pose_columns(log: &RunLog) -> Result<[&[f64]; 3], LogError> {
    let missing = |field: &str| LogError::MissingField {
        topic: "/state".into(),
        field: field.into(),
    };
    let state = log.channel("/state").ok_or_else(|| missing("x"))?;
    let x = state.field("x").ok_or_else(|| missing("x"))?;
    let y = state.field("y").ok_or_else(|| missing("y"))?;
    let heading = HEADING_FIELDS
        .iter()
        .find_map(|f| state.field(f))
        .ok_or_else(|| missing(&HEADING_FIELDS.join(" | ")))?;
    Ok([x, y, heading])
}

/// The sample indices kept by decimation: every `decimate`-th, and always the last.
pub fn kept_indices(n: usize, decimate: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).step_by(decimate.max(1)).collect();
    if n > 0 && v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    v
}

/// Simulated time, s, as MCAP log time, ns (rounded to the nearest ns).
pub fn time_ns(t: f64) -> u64 {
    (t * 1e9).round() as u64
}

fn stamp(ns: u64) -> Value {
    json!({"sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000})
}

fn yaw_quaternion(yaw: f64) -> Value {
    let (s, c) = (0.5 * yaw).sin_cos();
    json!({"x": 0.0, "y": 0.0, "z": s, "w": c})
}

fn pose_json(x: f64, y: f64, z: f64, yaw: f64) -> Value {
    json!({"position": {"x": x, "y": y, "z": z}, "orientation": yaw_quaternion(yaw)})
}

fn rgba(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

fn entity(ns: u64, frame: &str, id: &str, frame_locked: bool) -> Value {
    json!({
        "timestamp": stamp(ns), "frame_id": frame, "id": id,
        "lifetime": {"sec": 0, "nsec": 0}, "frame_locked": frame_locked, "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "lines": [],
        "triangles": [], "texts": [], "models": []
    })
}

/// The vehicle's box in `base_link`: (centre x, length, width, height), m. The papers give no body
/// sizes: a Cycab-like cybercar (about 1.9 m x 1.2 m, reference point on the rear axle) and a
/// small AGV (0.6 m x 0.5 m, reference point at the wheel-axis centre).
fn vehicle_box(kind: VehicleKind) -> (f64, f64, f64, f64) {
    match kind {
        VehicleKind::Car => (0.7, 1.9, 1.2, 1.5),
        VehicleKind::Agv => (0.0, 0.6, 0.5, 0.3),
    }
}

/// The one `/scene` message: path, waypoints, vehicle.
fn scene_message(log: &RunLog, ns: u64) -> Value {
    let mut entities = Vec::new();
    if !log.planned_path.is_empty() {
        let mut path = entity(ns, WORLD_FRAME, "planned_path", false);
        let points: Vec<Value> = log
            .planned_path
            .iter()
            .map(|p| json!({"x": p[0], "y": p[1], "z": 0.0}))
            .collect();
        path["lines"] = json!([{
            "type": 0, "pose": pose_json(0.0, 0.0, 0.0, 0.0), "thickness": 3.0,
            "scale_invariant": true, "points": points, "color": rgba(0.2, 0.5, 1.0, 1.0),
            "colors": [], "indices": []
        }]);
        entities.push(path);
    }
    if !log.waypoints.is_empty() {
        let mut wps = entity(ns, WORLD_FRAME, "waypoints", false);
        wps["spheres"] = log
            .waypoints
            .iter()
            .map(|w| {
                json!({"pose": pose_json(w[0], w[1], 0.0, w[2]),
                       "size": {"x": 0.4, "y": 0.4, "z": 0.4}, "color": rgba(1.0, 0.8, 0.0, 1.0)})
            })
            .collect();
        entities.push(wps);
    }
    let (cx, length, width, height) = vehicle_box(log.vehicle);
    let mut car = entity(ns, BASE_FRAME, "vehicle", true);
    car["cubes"] = json!([{
        "pose": pose_json(cx, 0.0, 0.5 * height, 0.0),
        "size": {"x": length, "y": width, "z": height}, "color": rgba(0.9, 0.2, 0.2, 0.8)
    }]);
    entities.push(car);
    json!({"deletions": [], "entities": entities})
}

/// Encodes one plain-channel message without building a JSON tree (this runs once per sample
/// and channel): `{"timestamp":{...},"f1":v1,...}`.
fn encode_scalar(buf: &mut Vec<u8>, ns: u64, keys: &[Vec<u8>], values: impl Iterator<Item = f64>) {
    buf.clear();
    // Writing into a Vec cannot fail.
    let _ = write!(
        buf,
        "{{\"timestamp\":{{\"sec\":{},\"nsec\":{}}}",
        ns / 1_000_000_000,
        ns % 1_000_000_000
    );
    for (key, v) in keys.iter().zip(values) {
        buf.push(b',');
        buf.extend_from_slice(key);
        buf.push(b':');
        if v.is_finite() {
            let _ = serde_json::to_writer(&mut *buf, &v);
        } else {
            // Not applicable in this run (or not finite): JSON has no NaN.
            buf.extend_from_slice(b"null");
        }
    }
    buf.push(b'}');
}

struct Out<W: Write + std::io::Seek> {
    writer: mcap::Writer<W>,
    sequence: u32,
    messages: u64,
}

impl<W: Write + std::io::Seek> Out<W> {
    fn channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &Value,
    ) -> Result<u16, McapLogError> {
        let data = serde_json::to_vec(schema).map_err(std::io::Error::from)?;
        let schema_id = self.writer.add_schema(schema_name, "jsonschema", &data)?;
        Ok(self
            .writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())?)
    }

    fn write(&mut self, channel_id: u16, ns: u64, data: &[u8]) -> Result<(), McapLogError> {
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.messages += 1;
        self.writer.write_to_known_channel(&header, data)?;
        Ok(())
    }

    fn write_json(&mut self, channel_id: u16, ns: u64, msg: &Value) -> Result<(), McapLogError> {
        let data = serde_json::to_vec(msg).map_err(std::io::Error::from)?;
        self.write(channel_id, ns, &data)
    }
}

/// How often the writer polls the interrupt flag, in samples.
const CANCEL_POLL: usize = 1024;

/// Writes `log` to `target` as MCAP. On any error, or when `cancel` is raised, the temporary file
/// is removed and nothing appears at `target`.
pub fn write_run_mcap(
    log: &RunLog,
    target: &Path,
    opts: &McapOptions,
    cancel: &AtomicBool,
) -> Result<McapSummary, McapLogError> {
    if opts.decimate == 0 || opts.max_trail_messages == 0 {
        return Err(
            LogError::Option("decimate and max_trail_messages must be at least 1".into()).into(),
        );
    }
    validate(log)?;
    let [xs, ys, headings] = pose_columns(log)?;
    for (col, field) in [(xs, "x"), (ys, "y"), (headings, "heading")] {
        if let Some(k) = col.iter().position(|v| !v.is_finite()) {
            return Err(LogError::NonFinite {
                topic: "/state".into(),
                field: field.into(),
                time: log.time[k],
                value: col[k],
            }
            .into());
        }
    }
    check(cancel)?;

    let file = AtomicFile::create(target)?;
    let kept = kept_indices(log.time.len(), opts.decimate);
    // The writer borrows the temporary file; the block ends the borrow before the commit.
    let (messages, time_range_ns, trail_messages) = {
        let options = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(mcap::WriteOptions::DEFAULT_CHUNK_SIZE))
            .use_chunks(true);
        let mut out = Out {
            writer: options.create(BufWriter::new(file.file()))?,
            sequence: 0,
            messages: 0,
        };

        let tf = out.channel("/tf", schemas::FRAME_TRANSFORM, &schemas::frame_transform())?;
        let scene = out.channel("/scene", schemas::SCENE_UPDATE, &schemas::scene_update())?;
        let trail = out.channel(
            "/trail",
            schemas::POSES_IN_FRAME,
            &schemas::poses_in_frame(),
        )?;
        let mut plain = Vec::with_capacity(log.channels.len());
        for ch in &log.channels {
            let id = out.channel(
                &ch.topic,
                &schemas::scalar_schema_name(&ch.topic),
                &schemas::scalar_channel(&ch.topic, &ch.fields),
            )?;
            let keys: Vec<Vec<u8>> = ch
                .fields
                .iter()
                .map(|f| serde_json::to_vec(f).map_err(std::io::Error::from))
                .collect::<Result<_, _>>()?;
            plain.push((id, keys, ch));
        }

        let trail_stride = kept.len().div_ceil(opts.max_trail_messages);
        let trail_at = kept_indices(kept.len(), trail_stride);
        let mut trail_poses: Vec<Value> = Vec::with_capacity(trail_at.len());
        let mut next_trail = 0usize;

        let first_ns = time_ns(log.time[kept[0]]);
        out.write_json(scene, first_ns, &scene_message(log, first_ns))?;

        let mut buf = Vec::with_capacity(256);
        for (j, &k) in kept.iter().enumerate() {
            if j % CANCEL_POLL == 0 {
                check(cancel)?;
            }
            let ns = time_ns(log.time[k]);
            let (x, y, yaw) = (xs[k], ys[k], headings[k]);
            let transform = json!({
                "timestamp": stamp(ns), "parent_frame_id": WORLD_FRAME, "child_frame_id": BASE_FRAME,
                "translation": {"x": x, "y": y, "z": 0.0}, "rotation": yaw_quaternion(yaw)
            });
            out.write_json(tf, ns, &transform)?;
            for (id, keys, ch) in &plain {
                encode_scalar(&mut buf, ns, keys, ch.data.iter().map(|col| col[k]));
                out.write(*id, ns, &buf)?;
            }
            if trail_at.get(next_trail) == Some(&j) {
                trail_poses.push(pose_json(x, y, 0.0, yaw));
                let msg =
                    json!({"timestamp": stamp(ns), "frame_id": WORLD_FRAME, "poses": trail_poses});
                out.write_json(trail, ns, &msg)?;
                next_trail += 1;
            }
        }

        let mut meta = BTreeMap::new();
        meta.insert("scenario".to_string(), log.scenario.clone());
        meta.insert(
            "vehicle".to_string(),
            match log.vehicle {
                VehicleKind::Car => "car".to_string(),
                VehicleKind::Agv => "agv".to_string(),
            },
        );
        meta.insert("samples_logged".to_string(), log.time.len().to_string());
        meta.insert("decimate".to_string(), opts.decimate.to_string());
        out.writer.write_metadata(&mcap::records::Metadata {
            name: "cybercar.run".to_string(),
            metadata: meta,
        })?;

        check(cancel)?;
        let summary = out.writer.finish()?;
        let messages = out.messages;
        let time_range_ns = summary
            .stats
            .as_ref()
            .map(|s| (s.message_start_time, s.message_end_time))
            .unwrap_or((first_ns, time_ns(log.time[*kept.last().unwrap_or(&0)])));
        out.writer
            .into_inner()
            .into_inner()
            .map_err(|e| e.into_error())?;
        (messages, time_range_ns, trail_at.len())
    };
    let path = file.commit()?;
    Ok(McapSummary {
        path,
        samples: kept.len(),
        trail_messages,
        messages,
        time_range_ns,
    })
}

#[cfg(test)]
pub(crate) mod tests;
