//! A cybercar run through Foxglove's SDK: an MCAP file that Foxglove opens with no set-up
//! ([`write_run_mcap`], [`write_mcap`]), or served live over Foxglove's WebSocket protocol
//! ([`live`]). The CLI (`run --mcap`, `--live`) and the Python bindings (`simulate(..., mcap=,
//! live=)`) both use it; the core and the simulator do not depend on it.
//!
//! Channels (protobuf messages and schemas; `log_time` = `publish_time` = simulated time in ns):
//! - `/tf` (`foxglove.FrameTransform`): `world` -> `base_link`, one per kept sample;
//! - `/scene` (`foxglove.SceneUpdate`): once at the first sample: the planned path as a line strip
//!   and the waypoints as spheres (frame `world`), and the vehicle as a cube in `base_link`
//!   (frame-locked, so it moves with `/tf`);
//! - `/trail` (`foxglove.PosesInFrame`): the driven path so far, in `world`, at most
//!   [`McapOptions::max_trail_messages`] messages each holding the trail poses up to its time;
//! - one signal channel per [`RunLog`] channel (`/reference`, `/state`, `/command`, `/errors`,
//!   `/controller`): message `cybercar.<Topic>` with a `timestamp` and one `double` per field (the
//!   log's field names, SI units), its schema built at run time ([`messages::SignalSchema`]), for
//!   the Plot panel;
//! - on a geographic route, `/fix` (`foxglove.LocationFix`, each kept sample) and `/route`
//!   (`foxglove.GeoJSON`, once) for the Map panel ([`geo`]).
//!
//! `decimate` = N keeps every N-th sample (and the last) on `/tf` and the signal channels.
//! [`write_run_mcap`] writes the file under a temporary name and renames it once the writer has
//! closed it without error; an I/O error anywhere in the writing fails the run and leaves nothing.

pub mod geo;
pub mod live;
pub mod messages;
pub mod synthetic;

use std::collections::BTreeMap;
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use cybercar_sim::{RunLog, VehicleKind};
use foxglove::messages::{FrameTransform, Pose, PosesInFrame, SceneUpdate};
use foxglove::{Channel, Context, McapCompression, McapWriteOptions, PartialMetadata, RawChannel};

/// The work was stopped (the caller's cancel flag was raised) before its output was complete;
/// nothing was written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("interrupted: no output written")]
pub struct Interrupted;

/// `Err(Interrupted)` once `flag` is raised.
pub fn check(flag: &AtomicBool) -> Result<(), Interrupted> {
    if flag.load(Ordering::Relaxed) {
        Err(Interrupted)
    } else {
        Ok(())
    }
}

/// How much of a run goes into the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct McapOptions {
    /// Keep every `decimate`-th logged sample (and the last) on `/tf` and the signal channels; >= 1.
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
    /// Samples kept after decimation (messages per signal channel and on `/tf`).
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
    /// A topic or field name that cannot name a protobuf message or field.
    #[error("channel {topic}: {name:?} is not a valid message or field name (letters, digits, _)")]
    BadName {
        /// Topic.
        topic: String,
        /// The offending name.
        name: String,
    },
}

/// Any failure writing the MCAP file; nothing is left at the target path after one.
#[derive(Debug, thiserror::Error)]
pub enum McapLogError {
    /// The log does not fit the contract.
    #[error(transparent)]
    Log(#[from] LogError),
    /// The target exists and is not a regular file (a directory, a FIFO, a device): it is never
    /// replaced.
    #[error("{path} exists and is not a regular file: not replaced")]
    NotAFile {
        /// The target path.
        path: PathBuf,
    },
    /// Creating the temporary file next to the target, or renaming it onto the target.
    #[error("cannot write {path}: {source}")]
    File {
        /// The target path.
        path: PathBuf,
        /// Cause.
        source: io::Error,
    },
    /// The SDK's MCAP writer.
    #[error("MCAP writer: {0}")]
    Mcap(#[from] foxglove::FoxgloveError),
    /// Writing bytes.
    #[error("writing MCAP: {0}")]
    Io(#[from] std::io::Error),
    /// The cancel flag was raised while writing.
    #[error(transparent)]
    Interrupted(#[from] Interrupted),
}

/// Checks the shape of a log: one value per instant in every column, ascending finite times.
/// Values may be NaN where a signal does not apply (e.g. path errors of an AGV run without a
/// path): signal channels carry them as NaN.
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

/// A run checked and laid out for publishing: which samples go out, where the trail grows.
pub struct Prepared<'a> {
    log: &'a RunLog,
    /// Kept sample indices (into `log.time`).
    kept: Vec<usize>,
    /// Positions in `kept` at which a `/trail` message goes out.
    trail_at: Vec<usize>,
    /// x, y (m) and heading (rad) columns.
    pose: [&'a [f64]; 3],
    /// The schema of each signal channel, in `log.channels` order.
    signals: Vec<messages::SignalSchema>,
}

impl<'a> Prepared<'a> {
    /// Checks `log` against the contract (shape, finite poses, valid names) and `opts`.
    pub fn new(log: &'a RunLog, opts: &McapOptions) -> Result<Self, LogError> {
        if opts.decimate == 0 || opts.max_trail_messages == 0 {
            return Err(LogError::Option(
                "decimate and max_trail_messages must be at least 1".into(),
            ));
        }
        validate(log)?;
        let pose = pose_columns(log)?;
        for (col, field) in [(pose[0], "x"), (pose[1], "y"), (pose[2], "heading")] {
            if let Some(k) = col.iter().position(|v| !v.is_finite()) {
                return Err(LogError::NonFinite {
                    topic: "/state".into(),
                    field: field.into(),
                    time: log.time[k],
                    value: col[k],
                });
            }
        }
        let signals = log
            .channels
            .iter()
            .map(|ch| messages::SignalSchema::new(&ch.topic, &ch.fields))
            .collect::<Result<Vec<_>, _>>()?;
        let kept = kept_indices(log.time.len(), opts.decimate);
        let trail_stride = kept.len().div_ceil(opts.max_trail_messages);
        let trail_at = kept_indices(kept.len(), trail_stride);
        Ok(Prepared {
            log,
            kept,
            trail_at,
            pose,
            signals,
        })
    }

    /// Log time of the first kept sample, ns.
    pub fn first_ns(&self) -> u64 {
        time_ns(self.log.time[self.kept[0]])
    }

    /// Log time of the last kept sample, ns.
    pub fn last_ns(&self) -> u64 {
        time_ns(self.log.time[*self.kept.last().unwrap_or(&0)])
    }

    /// The messages [`publish`] sends: the scene, one per kept sample on `/tf` and each signal
    /// channel, and the trail's.
    pub fn message_count(&self) -> u64 {
        let geo = self.log.geo.as_ref().map_or(0, |_| 1 + self.kept.len());
        1 + (self.kept.len() * (1 + self.signals.len()) + self.trail_at.len() + geo) as u64
    }

    /// The `/scene` message, stamped at the first kept sample.
    pub fn scene(&self) -> SceneUpdate {
        messages::scene(self.log, self.first_ns())
    }
}

/// The channels of a run on one SDK context.
pub struct RunChannels {
    tf: Channel<FrameTransform>,
    scene: Arc<Channel<SceneUpdate>>,
    trail: Channel<PosesInFrame>,
    signals: Vec<Arc<RawChannel>>,
    geo: Option<geo::GeoChannels>,
}

impl RunChannels {
    /// Creates `/tf`, `/scene`, `/trail` and one signal channel per log channel on `ctx` (and
    /// `/fix`, `/route` for a geographic route).
    pub fn new(ctx: &Arc<Context>, run: &Prepared<'_>) -> Result<Self, McapLogError> {
        let signals = run
            .log
            .channels
            .iter()
            .zip(&run.signals)
            .map(|(ch, schema)| {
                ctx.channel_builder(ch.topic.as_str())
                    .message_encoding("protobuf")
                    .schema(schema.schema())
                    .build_raw()
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(RunChannels {
            tf: ctx.channel_builder("/tf").build(),
            scene: Arc::new(ctx.channel_builder("/scene").build()),
            trail: ctx.channel_builder("/trail").build(),
            signals,
            geo: run.log.geo.as_ref().map(|_| geo::GeoChannels::new(ctx)),
        })
    }

    /// The `/scene` channel (the live view sends the scene to each client that subscribes).
    pub fn scene_channel(&self) -> Arc<Channel<SceneUpdate>> {
        Arc::clone(&self.scene)
    }
}

/// Logs every message of `run` on `channels` in log-time order. Before each kept sample `j`
/// (log time `ns`) calls `before(j, ns)`, which may wait (the live view's pacing) or stop the
/// publishing with `Interrupted`.
pub fn publish(
    run: &Prepared<'_>,
    channels: &RunChannels,
    mut before: impl FnMut(usize, u64) -> Result<(), Interrupted>,
) -> Result<(), Interrupted> {
    let log = run.log;
    let [xs, ys, headings] = run.pose;
    let first_ns = run.first_ns();
    before(0, first_ns)?;
    channels
        .scene
        .log_with_meta(&run.scene(), PartialMetadata::with_log_time(first_ns));
    let geo = channels.geo.as_ref().zip(log.geo.as_ref());
    if let Some((g, route)) = geo {
        g.log_route(route, first_ns);
    }
    let mut trail_poses: Vec<Pose> = Vec::with_capacity(run.trail_at.len());
    let mut next_trail = 0usize;
    let mut buf = Vec::with_capacity(256);
    let mut tf = messages::transform(first_ns, 0.0, 0.0, 0.0);
    for (j, &k) in run.kept.iter().enumerate() {
        let ns = time_ns(log.time[k]);
        if j > 0 {
            before(j, ns)?;
        }
        let (x, y, yaw) = (xs[k], ys[k], headings[k]);
        messages::move_transform(&mut tf, ns, x, y, yaw);
        channels.tf.log_with_time(&tf, ns);
        if let Some((g, route)) = geo {
            g.log_fix(route, ns, x, y, yaw);
        }
        for ((raw, schema), ch) in channels.signals.iter().zip(&run.signals).zip(&log.channels) {
            schema.encode(&mut buf, ns, ch.data.iter().map(|col| col[k]));
            raw.log_with_meta(&buf, PartialMetadata::with_log_time(ns));
        }
        if run.trail_at.get(next_trail) == Some(&j) {
            trail_poses.push(messages::pose(x, y, 0.0, yaw));
            channels
                .trail
                .log_with_time(&messages::trail(ns, &trail_poses), ns);
            next_trail += 1;
        }
    }
    Ok(())
}

/// A writer that remembers its first I/O error: the SDK's sink logs a failed write as a warning
/// and goes on, so the file's writer checks this after closing.
struct Latch<W> {
    inner: W,
    error: Arc<Mutex<Option<io::Error>>>,
}

impl<W> Latch<W> {
    fn keep<T>(&self, r: io::Result<T>) -> io::Result<T> {
        if let Err(e) = &r {
            let mut slot = self.error.lock().unwrap_or_else(|p| p.into_inner());
            if slot.is_none() {
                *slot = Some(io::Error::new(e.kind(), e.to_string()));
            }
        }
        r
    }
}

impl<W: Write> Write for Latch<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = self.inner.write(buf);
        self.keep(r)
    }
    fn flush(&mut self) -> io::Result<()> {
        let r = self.inner.flush();
        self.keep(r)
    }
}

impl<W: Seek> Seek for Latch<W> {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        let r = self.inner.seek(pos);
        self.keep(r)
    }
}

/// How often the writer polls the interrupt flag, in samples.
const CANCEL_POLL: usize = 1024;

/// The SDK writer's options: chunked, zstd level 1, one thread.
fn write_options() -> McapWriteOptions {
    McapWriteOptions::new()
        .compression(Some(McapCompression::Zstd))
        .chunk_size(Some(McapWriteOptions::DEFAULT_CHUNK_SIZE))
        // zstd level 1: on solea-a 12% less CPU than the default level 3 for a file 1.4% larger
        // (5.70 MB against 5.62 MB); the doubles of the signals hardly compress further.
        .compression_level(1)
        // One thread: zstd's worker pool locks a mutex for every record streamed into it, which
        // cost more than it saved on solea-a's 86 127 small messages.
        .compression_threads(0)
        .use_chunks(true)
}

/// Writes `log` as MCAP through the SDK's writer (zstd chunks) into `sink`, from its current
/// position; returns the sink (flushed) and what was written. Polls `cancel` and stops with
/// [`McapLogError::Interrupted`] once it is raised; after any error the sink holds a partial
/// file, which the caller discards.
pub fn write_mcap<W: Write + Seek + Send + 'static>(
    log: &RunLog,
    sink: W,
    opts: &McapOptions,
    cancel: &AtomicBool,
) -> Result<(W, McapSummary), McapLogError> {
    let run = Prepared::new(log, opts)?;
    check(cancel)?;
    let error = Arc::new(Mutex::new(None));
    let sink = Latch {
        inner: sink,
        error: Arc::clone(&error),
    };
    let ctx = Context::new();
    let writer = ctx.mcap_writer_with_options(write_options()).create(sink)?;
    let channels = RunChannels::new(&ctx, &run)?;
    publish(&run, &channels, |j, _| {
        if j % CANCEL_POLL == 0 {
            check(cancel)
        } else {
            Ok(())
        }
    })?;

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
    writer.write_metadata("cybercar.run", meta)?;
    check(cancel)?;
    let mut sink = writer.close()?;
    sink.flush()?;
    if let Some(e) = error.lock().unwrap_or_else(|p| p.into_inner()).take() {
        return Err(McapLogError::Io(e));
    }
    Ok((
        sink.inner,
        McapSummary {
            samples: run.kept.len(),
            trail_messages: run.trail_at.len(),
            messages: run.message_count(),
            time_range_ns: (run.first_ns(), run.last_ns()),
        },
    ))
}

/// Writes `log` to the file `target` as MCAP ([`write_mcap`]), under a hidden temporary name in
/// the same directory, renamed onto `target` once complete. On any error, or when `cancel` is
/// raised, the temporary file is removed and nothing appears at `target`; a `target` that exists
/// and is not a regular file is refused, never replaced.
pub fn write_run_mcap(
    log: &RunLog,
    target: &Path,
    opts: &McapOptions,
    cancel: &AtomicBool,
) -> Result<McapSummary, McapLogError> {
    if let Ok(meta) = std::fs::metadata(target) {
        if !meta.is_file() {
            return Err(McapLogError::NotAFile {
                path: target.to_path_buf(),
            });
        }
    }
    let file_error = |source: io::Error| McapLogError::File {
        path: target.to_path_buf(),
        source,
    };
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    // A fixed-length temporary name (fits NAME_MAX whatever the target's name); an ordinary
    // file once renamed (0644 less the umask), not the temporary file's private 0600.
    builder.prefix(".cybercar-").suffix(".mcap.tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o644));
    }
    let tmp = builder.tempfile_in(dir).map_err(file_error)?;
    let sink = BufWriter::new(tmp.as_file().try_clone().map_err(file_error)?);
    let (sink, summary) = write_mcap(log, sink, opts, cancel)?;
    sink.into_inner()
        .map_err(|e| e.into_error())?
        .sync_all()
        .map_err(file_error)?;
    tmp.persist(target).map_err(|e| file_error(e.error))?;
    Ok(summary)
}

#[cfg(test)]
pub(crate) mod tests;
