//! The live view: a run served over Foxglove's WebSocket protocol by the SDK's `WebSocketServer`,
//! with the channels of the MCAP file ([`super::publish`]), paced by simulated time.
//! [`LiveServer::start`] binds the port (so that the caller can show the URL), [`LiveServer::run`]
//! publishes.
//!
//! The simulation runs first (it takes tens of ms); its log is then published at `speed` times
//! real time (0: as fast as the clients take it, every message queued for them), with the
//! simulated time broadcast (`Capability::Time`) as the server's clock. Publishing starts once a
//! client has subscribed to a channel (and [`SETTLE`] more, so that the rest of its subscriptions
//! arrive); a client that subscribes to `/scene` later gets the scene at once.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use foxglove::messages::SceneUpdate;
use foxglove::websocket::{Capability, ChannelView, Client, ServerListener};
use foxglove::{Channel, Context, PartialMetadata, WebSocketServer};

use super::{check, publish, Interrupted, McapLogError, McapOptions, Prepared, RunChannels};

/// Where and how fast to serve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveOptions {
    /// TCP port on 127.0.0.1 (0: any free port).
    pub port: u16,
    /// Simulated seconds per wall-clock second; 0 publishes without waiting.
    pub speed: f64,
}

/// A live view that could not be served.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// The port is taken (or not ours to bind).
    #[error("cannot listen on 127.0.0.1:{port}: {source}")]
    Bind {
        /// The port asked for.
        port: u16,
        /// Cause.
        source: std::io::Error,
    },
    /// The speed is negative or not finite.
    #[error("speed {0}: must be a finite number >= 0 (0: as fast as clients take it)")]
    Speed(f64),
    /// The log cannot be published, or the SDK failed.
    #[error(transparent)]
    Log(#[from] McapLogError),
    /// A stop signal arrived.
    #[error(transparent)]
    Interrupted(#[from] Interrupted),
}

/// What was served.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiveSummary {
    /// The port served on.
    pub port: u16,
    /// Messages published.
    pub messages: u64,
    /// Wall-clock time of the publishing, s.
    pub wall_s: f64,
}

/// Wall time after the first subscription before publishing starts, so that a client's other
/// subscriptions (Foxglove sends one per panel topic, milliseconds apart) see the first sample.
pub const SETTLE: Duration = Duration::from_millis(250);
/// Wall time between two broadcasts of the simulated time (the server's control queue holds
/// them; one per sample would flood it at 1 kHz).
const TIME_EVERY: Duration = Duration::from_millis(20);
/// Wall time given to the clients' queues to drain after the last message, before stopping (the
/// server drops what a client has not yet been sent when it stops): this, plus
/// [`DRAIN_PER_MESSAGE`] for each message of the run (with `--speed 0` the whole run may still be
/// queued; a local client reads a message in well under 10 us).
const DRAIN: Duration = Duration::from_millis(500);
/// See [`DRAIN`].
const DRAIN_PER_MESSAGE: Duration = Duration::from_micros(10);
/// How often waiting loops look at the stop flag.
const POLL: Duration = Duration::from_millis(20);

/// Raises `subscribed` at the first subscription, and sends the scene to a client that
/// subscribes to `/scene` (it is published once, at the first sample).
struct Listener {
    subscribed: Arc<AtomicBool>,
    started: Arc<AtomicBool>,
    scene: Arc<Channel<SceneUpdate>>,
    scene_msg: SceneUpdate,
    scene_ns: u64,
}

impl ServerListener for Listener {
    fn on_subscribe(&self, client: Client, channel: ChannelView) {
        self.subscribed.store(true, Ordering::SeqCst);
        if channel.topic() == "/scene" && self.started.load(Ordering::SeqCst) {
            self.scene.log_with_meta_to_sink(
                &self.scene_msg,
                PartialMetadata::with_log_time(self.scene_ns),
                client.sink_id(),
            );
        }
    }
}

/// Sleeps until `until`, looking at `cancel` every [`POLL`].
fn sleep_until(until: Instant, cancel: &AtomicBool) -> Result<(), Interrupted> {
    loop {
        check(cancel)?;
        let now = Instant::now();
        if now >= until {
            return Ok(());
        }
        std::thread::sleep((until - now).min(POLL));
    }
}

/// A live view bound to its port, not yet publishing.
pub struct LiveServer<'r, 'a> {
    run: &'r Prepared<'a>,
    speed: f64,
    /// The context the channels live in: dropping it would close them.
    ctx: Arc<Context>,
    channels: RunChannels,
    server: foxglove::WebSocketServerHandle,
    subscribed: Arc<AtomicBool>,
    started: Arc<AtomicBool>,
}

impl<'r, 'a> LiveServer<'r, 'a> {
    /// Binds 127.0.0.1:`opts.port` and advertises the channels of `run`; nothing is published
    /// until [`LiveServer::run`]. A port in use is [`LiveError::Bind`] naming it.
    pub fn start(run: &'r Prepared<'a>, opts: &LiveOptions) -> Result<Self, LiveError> {
        if !opts.speed.is_finite() || opts.speed < 0.0 {
            return Err(LiveError::Speed(opts.speed));
        }
        let ctx = Context::new();
        let channels = RunChannels::new(&ctx, run)?;
        let subscribed = Arc::new(AtomicBool::new(false));
        let started = Arc::new(AtomicBool::new(false));
        let listener = Listener {
            subscribed: Arc::clone(&subscribed),
            started: Arc::clone(&started),
            scene: channels.scene_channel(),
            scene_msg: run.scene(),
            scene_ns: run.first_ns(),
        };
        let messages = run.message_count();
        let server = WebSocketServer::new()
            .context(&ctx)
            .name(format!("cybercar {}", run.log.scenario))
            .bind("127.0.0.1", opts.port)
            .capabilities([Capability::Time])
            .listener(Arc::new(listener))
            // Room for the whole run: with speed 0 nothing is dropped for a client that reads
            // slower than the run is published.
            .message_backlog_size(
                usize::try_from(messages)
                    .unwrap_or(usize::MAX)
                    .saturating_add(1024),
            )
            .start_blocking()
            .map_err(|e| match e {
                foxglove::FoxgloveError::Bind(source) => LiveError::Bind {
                    port: opts.port,
                    source,
                },
                e => LiveError::Log(McapLogError::Mcap(e)),
            })?;
        Ok(LiveServer {
            run,
            speed: opts.speed,
            ctx,
            channels,
            server,
            subscribed,
            started,
        })
    }

    /// The port served on (the one asked for, or the free one picked for port 0).
    pub fn port(&self) -> u16 {
        self.server.port()
    }

    /// The WebSocket URL, `ws://127.0.0.1:PORT`.
    pub fn url(&self) -> String {
        format!("ws://127.0.0.1:{}", self.port())
    }

    /// One line telling how to open the view in Foxglove (its app link included).
    pub fn banner(&self) -> String {
        let url = self.url();
        format!(
            "live view: {url} (Foxglove: Open connection > Foxglove WebSocket > {url}, or open \
             {}); waiting for a client to subscribe (Ctrl-C to stop)",
            self.server.app_url()
        )
    }

    /// Waits for a client to subscribe, publishes the run at the server's speed and returns
    /// once it has been published and the clients' queues have had time to drain; or, once
    /// `cancel` is raised, `Interrupted`. The server is stopped either way.
    pub fn run(self, cancel: &AtomicBool) -> Result<LiveSummary, LiveError> {
        let LiveServer {
            run,
            speed,
            ctx,
            channels,
            server,
            subscribed,
            started,
        } = self;
        let port = server.port();
        let messages = run.message_count();
        let result = (|| {
            while !subscribed.load(Ordering::SeqCst) {
                check(cancel)?;
                std::thread::sleep(POLL);
            }
            sleep_until(Instant::now() + SETTLE, cancel)?;
            started.store(true, Ordering::SeqCst);
            let start = Instant::now();
            let t0 = run.first_ns();
            let mut last_time = None::<Instant>;
            publish(run, &channels, |_, ns| {
                if speed > 0.0 {
                    let sim_s = (ns - t0) as f64 * 1e-9;
                    sleep_until(start + Duration::from_secs_f64(sim_s / speed), cancel)?;
                } else {
                    check(cancel)?;
                }
                let now = Instant::now();
                if last_time.is_none_or(|t| now - t >= TIME_EVERY) {
                    server.broadcast_time(ns);
                    last_time = Some(now);
                }
                Ok(())
            })?;
            server.broadcast_time(run.last_ns());
            let wall_s = start.elapsed().as_secs_f64();
            let drain = DRAIN + DRAIN_PER_MESSAGE * u32::try_from(messages).unwrap_or(u32::MAX);
            sleep_until(Instant::now() + drain, cancel)?;
            Ok::<_, Interrupted>(wall_s)
        })();
        server.stop().wait_blocking();
        drop(ctx);
        let wall_s = result?;
        Ok(LiveSummary {
            port,
            messages,
            wall_s,
        })
    }
}

/// The run of `log` laid out for the live view (`opts` as for the MCAP file: decimation, trail).
pub fn prepare<'a>(
    log: &'a cybercar_sim::RunLog,
    opts: &McapOptions,
) -> Result<Prepared<'a>, McapLogError> {
    Ok(Prepared::new(log, opts)?)
}
