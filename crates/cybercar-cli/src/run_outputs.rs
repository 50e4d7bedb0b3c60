//! The viewing outputs of `cybercar run`: `--mcap FILE`, `--signals FILE`, `--figures DIR`,
//! `--decimate N`, `--live [--port P] [--speed X]`, and a simulation loop that stops on Ctrl-C
//! (SIGINT) so that no output is written after it.
//!
//! `--mcap -` or `--signals -` (one of them) writes that output to stdout, the bytes the file
//! would hold; the metrics then go to stderr so that stdout holds only the file.

use std::fs::File;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};

use cybercar_sim::plan::Plan;
use cybercar_sim::runner::Simulation;
use cybercar_sim::{RunLog, Scenario};

use crate::output::{check, interrupt_flag};

/// The output flags of `cybercar run`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct OutputArgs {
    /// Write the run as an MCAP file that Foxglove opens (protobuf: /tf, /scene, /trail and the
    /// signal channels /reference, /state, /command, /errors, /controller); `-`: to stdout (the
    /// metrics then go to stderr).
    #[arg(long, value_name = "FILE")]
    pub mcap: Option<PathBuf>,
    /// Write the papers' figures as PNG files into DIR (created if missing).
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// Write the run's logged signals as JSON: `{"scenario", "vehicle", "time": [s], "channels":
    /// [{"topic", "fields", "data": [[per field]]}], "planned_path", "waypoints", "metrics"}`
    /// (every sample, SI units; null where a signal does not apply); `-`: to stdout (the metrics
    /// then go to stderr).
    #[arg(long, value_name = "FILE")]
    pub signals: Option<PathBuf>,
    /// Keep every N-th logged sample (and the last) in the MCAP file and the live view.
    #[arg(long, value_name = "N", default_value_t = 1,
          value_parser = clap::value_parser!(u64).range(1..))]
    pub decimate: u64,
    /// Serve the run live over Foxglove's WebSocket protocol (ws://127.0.0.1:PORT), with the
    /// channels of the MCAP file, once a client subscribes.
    #[arg(long)]
    pub live: bool,
    /// The live view's port on 127.0.0.1 (0: any free port).
    #[arg(long, value_name = "PORT", default_value_t = 8765, requires = "live")]
    pub port: u16,
    /// The live view's pace: simulated seconds per wall-clock second (0: as fast as clients take it).
    #[arg(long, value_name = "X", default_value_t = 1.0, requires = "live",
          value_parser = parse_speed)]
    pub speed: f64,
}

/// The path that names stdout.
const STDOUT: &str = "-";

/// Whether `path` is `-` (stdout).
fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == STDOUT
}

impl OutputArgs {
    /// Whether an output goes to stdout (`--mcap -` or `--signals -`): the metrics then go to
    /// stderr.
    pub fn uses_stdout(&self) -> bool {
        [&self.mcap, &self.signals]
            .into_iter()
            .flatten()
            .any(|p| is_stdout(p))
    }
}

/// `--speed`: a finite number >= 0.
fn parse_speed(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err(format!("{s:?} is not a finite number >= 0")),
    }
}

/// Control steps between two looks at the SIGINT flag.
const POLL_STEPS: u64 = 4096;

/// Runs the scenario to its end like `runner::run`, but stops with `Interrupted` once SIGINT
/// has arrived. A scenario the simulator rejects is an input error.
pub fn simulate(scenario: &Scenario) -> anyhow::Result<RunLog> {
    let plan = Plan::for_scenario(scenario).map_err(crate::InputError::from_display)?;
    let mut sim =
        Simulation::new(scenario, plan.as_ref()).map_err(crate::InputError::from_display)?;
    let flag = interrupt_flag();
    let mut k = 0u64;
    while sim.step() {
        k += 1;
        if k.is_multiple_of(POLL_STEPS) {
            check(flag)?;
        }
    }
    check(flag)?;
    let log = sim.finish();
    // A run that overflowed (NaN or infinite state, log or metric) is the input's fault.
    cybercar_sim::finite::check_run(scenario, &log).map_err(crate::InputError::from_display)?;
    Ok(log)
}

/// An unusable output path (a missing directory, a file where a directory is wanted, a read-only
/// place) is the user's input: one line, exit 2. Other failures keep their chain (exit 1).
fn figure_error(dir: &std::path::Path, e: crate::figures::FigureError) -> anyhow::Error {
    use crate::figures::FigureError;
    match e {
        FigureError::Dir { .. } | FigureError::Output(_) => {
            crate::InputError::from_display(format!("--figures {}: {e}", dir.display()))
        }
        FigureError::Interrupted(i) => anyhow::Error::new(i),
        e => anyhow::Error::new(e).context(format!("--figures {}", dir.display())),
    }
}

/// As [`figure_error`], for `--mcap`.
fn mcap_error(path: &Path, e: crate::mcap_log::McapLogError) -> anyhow::Error {
    use crate::mcap_log::McapLogError;
    match e {
        McapLogError::NotAFile { .. } | McapLogError::File { .. } => {
            crate::InputError::from_display(format!("--mcap {}: {e}", path.display()))
        }
        McapLogError::Interrupted(_) => anyhow::Error::new(crate::output::Interrupted),
        e => anyhow::Error::new(e).context(format!("--mcap {}", path.display())),
    }
}

/// As [`figure_error`], for `--live`: a port in use (or a bad `--speed`) is one line, exit 2.
fn live_error(e: crate::mcap_log::live::LiveError) -> anyhow::Error {
    use crate::mcap_log::live::LiveError;
    match e {
        LiveError::Bind { .. } | LiveError::Speed(_) => {
            crate::InputError::from_display(format!("--live: {e}"))
        }
        LiveError::Interrupted(_) => anyhow::Error::new(crate::output::Interrupted),
        LiveError::Log(e) => anyhow::Error::new(e).context("--live"),
    }
}

/// Serves the run live (`--live`), before any file is written: a stop signal during the live
/// view leaves no output, as during the run.
fn serve_live(args: &OutputArgs, log: &RunLog) -> anyhow::Result<()> {
    use crate::mcap_log::live;
    let opts = crate::mcap_log::McapOptions {
        decimate: args.decimate as usize,
        ..Default::default()
    };
    let run = live::prepare(log, &opts).map_err(|e| anyhow::Error::new(e).context("--live"))?;
    let server = live::LiveServer::start(
        &run,
        &live::LiveOptions {
            port: args.port,
            speed: args.speed,
        },
    )
    .map_err(live_error)?;
    eprintln!("{}", server.banner());
    let s = server.run(interrupt_flag()).map_err(live_error)?;
    eprintln!(
        "live view on port {}: {} messages in {:.3} s",
        s.port, s.messages, s.wall_s
    );
    Ok(())
}

/// An output written completely before it appears: a file under a temporary name, or the bytes
/// for stdout in an anonymous temporary file (nothing reaches stdout unless every output is
/// complete).
enum Staged {
    /// Renamed onto its target by `commit`.
    File(crate::output::AtomicFile),
    /// Copied to stdout after every file is in place.
    Stdout(File),
}

impl Staged {
    /// Where `path` goes: `-` is stdout.
    fn create(path: &Path) -> Result<Self, String> {
        if is_stdout(path) {
            tempfile::tempfile()
                .map(Staged::Stdout)
                .map_err(|e| format!("cannot create a temporary file: {e}"))
        } else {
            crate::output::AtomicFile::create(path)
                .map(Staged::File)
                .map_err(|e| e.to_string())
        }
    }

    /// The open file to write into.
    fn file(&self) -> &File {
        match self {
            Staged::File(f) => f.file(),
            Staged::Stdout(f) => f,
        }
    }
}

/// The run log as JSON, staged for `path` (a temporary file next to it, or for stdout).
fn write_signals(path: &Path, log: &RunLog) -> anyhow::Result<Staged> {
    let input = |e: &dyn std::fmt::Display| {
        crate::InputError::from_display(format!("--signals {}: {e}", path.display()))
    };
    let staged = Staged::create(path).map_err(|e| input(&e))?;
    let mut w = std::io::BufWriter::new(staged.file());
    serde_json::to_writer(&mut w, log).map_err(|e| input(&e))?;
    w.write_all(b"\n").map_err(|e| input(&e))?;
    w.flush().map_err(|e| input(&e))?;
    drop(w);
    Ok(staged)
}

/// The run as MCAP ([`crate::mcap_log::write_mcap`]), staged for `path`.
fn write_mcap(
    path: &Path,
    log: &RunLog,
    opts: &crate::mcap_log::McapOptions,
) -> anyhow::Result<(Staged, crate::mcap_log::McapSummary)> {
    let staged = Staged::create(path)
        .map_err(|e| crate::InputError::from_display(format!("--mcap {}: {e}", path.display())))?;
    let sink = staged
        .file()
        .try_clone()
        .map_err(|e| anyhow::Error::new(e).context(format!("--mcap {}", path.display())))?;
    let (_, summary) =
        crate::mcap_log::write_mcap(log, std::io::BufWriter::new(sink), opts, interrupt_flag())
            .map_err(|e| mcap_error(path, e))?;
    Ok((staged, summary))
}

/// Copies a staged stdout output to stdout.
fn copy_to_stdout(flag: &str, mut file: File) -> anyhow::Result<()> {
    let fail = |e: std::io::Error| {
        crate::InputError::from_display(format!("{flag} -: writing to stdout: {e}"))
    };
    file.rewind().map_err(fail)?;
    let mut out = std::io::stdout().lock();
    std::io::copy(&mut file, &mut out).map_err(fail)?;
    out.flush().map_err(fail)
}

/// Writes the outputs asked for; all are complete or none is written (the figures are rendered
/// before the live view and the MCAP file, and renamed into place after them; an output for
/// stdout is copied there last). Reports them on stderr.
pub fn write(args: &OutputArgs, log: &RunLog) -> anyhow::Result<()> {
    if [&args.mcap, &args.signals]
        .into_iter()
        .all(|p| p.as_deref().is_some_and(is_stdout))
    {
        return Err(crate::InputError::from_display(
            "--mcap - and --signals -: only one output can go to stdout",
        ));
    }
    let flag = interrupt_flag();
    let figures = match &args.figures {
        Some(dir) => {
            let figs = crate::figures::run_figures(log)?;
            let pending = crate::figures::render_figures(&figs, dir, flag)
                .map_err(|e| figure_error(dir, e))?;
            Some((dir, pending))
        }
        None => None,
    };
    if args.live {
        serve_live(args, log)?;
    }
    let signals = match &args.signals {
        Some(path) => Some((path, write_signals(path, log)?)),
        None => None,
    };
    let mcap = match &args.mcap {
        Some(path) => {
            let opts = crate::mcap_log::McapOptions {
                decimate: args.decimate as usize,
                ..Default::default()
            };
            let (staged, summary) = write_mcap(path, log, &opts)?;
            Some((path, staged, summary))
        }
        None => None,
    };
    // The files in place, the MCAP file first; a later failure removes it again.
    let mut stdout = None;
    let mut mcap_file = None;
    let mut mcap_written = None;
    if let Some((path, staged, summary)) = mcap {
        match staged {
            Staged::File(f) => {
                mcap_file = Some(f.commit().map_err(|e| {
                    crate::InputError::from_display(format!("--mcap {}: {e}", path.display()))
                })?);
            }
            Staged::Stdout(f) => stdout = Some(("--mcap", f)),
        }
        mcap_written = Some((path, summary));
    }
    let remove_mcap = || {
        if let Some(p) = &mcap_file {
            // Best effort: the later error is the one worth reporting.
            let _ = std::fs::remove_file(p);
        }
    };
    let mut signals_written = None;
    if let Some((path, staged)) = signals {
        match staged {
            Staged::File(f) => {
                if let Err(e) = f.commit() {
                    remove_mcap();
                    return Err(crate::InputError::from_display(format!(
                        "--signals {}: {e}",
                        path.display()
                    )));
                }
            }
            Staged::Stdout(f) => stdout = Some(("--signals", f)),
        }
        signals_written = Some(path);
    }
    let figures_written = match figures {
        Some((dir, pending)) => match pending.commit() {
            Ok(written) => Some((dir, written)),
            Err(e) => {
                remove_mcap();
                return Err(figure_error(dir, e));
            }
        },
        None => None,
    };
    if let Some((flag_name, f)) = stdout {
        copy_to_stdout(flag_name, f)?;
    }
    let shown = |p: &Path| {
        if is_stdout(p) {
            "- (stdout)".to_string()
        } else {
            p.display().to_string()
        }
    };
    if let Some(path) = signals_written {
        eprintln!("wrote {}", shown(path));
    }
    if let Some((path, s)) = mcap_written {
        eprintln!(
            "wrote {}: {} messages, {} samples, t = {:.3} .. {:.3} s",
            shown(path),
            s.messages,
            s.samples,
            s.time_range_ns.0 as f64 * 1e-9,
            s.time_range_ns.1 as f64 * 1e-9
        );
    }
    if let Some((dir, written)) = figures_written {
        eprintln!("wrote {} figures in {}", written.len(), dir.display());
    }
    Ok(())
}
