//! `run_scenario`, `run_scenario_toml`, `run_scenario_with`, `scenarios` and `scenario`: the
//! simulator from Python.
//! The Python layer (`cybercar.simulate`, `cybercar.sweep`) wraps the plain dicts returned here.

use cybercar_sim::scenario::{builtin_names, Scenario};
use cybercar_sim::{runner, RunLog, SimError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping, PyString};

use crate::convert::{json_to_py, py_to_json, runlog_to_dict};
use crate::errors::{detached, Failure};

/// The Python class of a simulator error, by who is at fault.
pub(crate) fn failure(e: SimError) -> Failure {
    let msg = e.to_string();
    #[allow(unreachable_patterns)] // variants added later default to the scenario's fault
    match e {
        SimError::Planner(_) => Failure::Plan(msg),
        SimError::Controller(_) => Failure::Config(msg),
        SimError::InvalidParameter { .. }
        | SimError::Parse { .. }
        | SimError::UnknownScenario(_) => Failure::Scenario(msg),
        // The file exists but the OS refuses it: the environment's fault, not the scenario's.
        SimError::Io { .. } | SimError::Worker(_) => Failure::Simulation(msg),
        // A run whose state or a metric overflowed: the issue-13 contract's SimulationError.
        SimError::NonFinite { .. } => Failure::Simulation(msg),
        _ => Failure::Scenario(msg),
    }
}

fn seed_from(py: Python<'_>, seed: Option<&Bound<'_, PyAny>>) -> PyResult<Option<u64>> {
    match seed {
        None => Ok(None),
        Some(s) if s.is_none() => Ok(None),
        Some(s) => s.extract::<u64>().map(Some).map_err(|_| {
            Failure::Scenario(format!("seed must be an integer in [0, 2^64), got {s}"))
                .into_pyerr(py)
        }),
    }
}

/// What a scenario argument names, read while holding the GIL.
pub(crate) enum Source {
    NameOrPath(String),
    Toml { text: String, origin: String },
    Json(serde_json::Value),
}

pub(crate) fn source_from(py: Python<'_>, scenario: &Bound<'_, PyAny>) -> PyResult<Source> {
    if let Ok(s) = scenario.cast::<PyString>() {
        return Ok(Source::NameOrPath(s.to_string()));
    }
    if scenario.cast::<PyMapping>().is_ok() {
        let v = py_to_json(scenario, "")
            .map_err(|m| Failure::Scenario(format!("scenario dict: {m}")).into_pyerr(py))?;
        return Ok(Source::Json(v));
    }
    // os.PathLike
    let os = py.import("os")?;
    match os.call_method1("fspath", (scenario,)) {
        Ok(p) => Ok(Source::NameOrPath(p.extract::<String>()?)),
        Err(_) => Err(Failure::Scenario(format!(
            "scenario must be a built-in name, a TOML path or a dict, got {}",
            scenario.get_type().name()?
        ))
        .into_pyerr(py)),
    }
}

pub(crate) fn load(source: Source) -> Result<Scenario, SimError> {
    match source {
        Source::NameOrPath(name) => Scenario::load(&name),
        Source::Toml { text, origin } => Scenario::from_toml(&text, &origin),
        Source::Json(v) => {
            let s: Scenario = serde_json::from_value(v).map_err(|e| SimError::Parse {
                origin: "dict".to_owned(),
                message: e.to_string(),
                source: None,
            })?;
            s.validate()?;
            Ok(s)
        }
    }
}

/// A non-finite metric as `None`, as `cybercar run --json` prints it.
fn null_non_finite(log: &mut RunLog) {
    for v in log.metrics.values_mut() {
        if v.is_some_and(|x| !x.is_finite()) {
            *v = None;
        }
    }
}

/// Runs a scenario (as `run_scenario` takes it) with the Python object `controller` as its law
/// (a car's or an AGV's), in the simulator's loop, holding the GIL (see `custom`).
#[pyfunction]
#[pyo3(signature = (scenario, controller, seed = None))]
pub fn run_scenario_with<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    controller: &Bound<'py, PyAny>,
    seed: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let seed = seed_from(py, seed)?;
    let source = source_from(py, scenario)?;
    let mut sc = detached(py, move || load(source).map_err(failure))?;
    if let Some(s) = seed {
        sc.seed = s;
    }
    let mut log = crate::custom::run(py, &sc, controller)?;
    null_non_finite(&mut log);
    let out = runlog_to_dict(py, log)?;
    out.set_item("seed", sc.seed)?;
    Ok(out)
}

fn run_source(py: Python<'_>, source: Source, seed: Option<u64>) -> PyResult<Bound<'_, PyDict>> {
    let (log, used_seed): (RunLog, u64) = detached(py, move || {
        let mut sc = load(source).map_err(failure)?;
        if let Some(s) = seed {
            sc.seed = s;
        }
        let mut log = runner::run(&sc).map_err(failure)?;
        null_non_finite(&mut log);
        Ok((log, sc.seed))
    })?;
    let out = runlog_to_dict(py, log)?;
    out.set_item("seed", used_seed)?;
    Ok(out)
}

/// Runs a scenario (a built-in name, a TOML path, or a dict shaped like the TOML file) with an
/// optional seed override, the GIL released; returns the run log as plain data (with the seed
/// the run used).
#[pyfunction]
#[pyo3(signature = (scenario, seed = None))]
pub fn run_scenario<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    seed: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let seed = seed_from(py, seed)?;
    let source = source_from(py, scenario)?;
    run_source(py, source, seed)
}

/// Runs a scenario given as TOML text; `origin` (e.g. the file's path) names it in errors.
#[pyfunction]
#[pyo3(signature = (text, origin, seed = None))]
pub fn run_scenario_toml<'py>(
    py: Python<'py>,
    text: String,
    origin: String,
    seed: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let seed = seed_from(py, seed)?;
    run_source(py, Source::Toml { text, origin }, seed)
}

/// The built-in scenario names, in `cybercar list` order.
#[pyfunction]
pub fn scenarios() -> Vec<&'static str> {
    builtin_names().collect()
}

/// A scenario (built-in name or TOML path) as the dict `simulate` accepts, every field filled
/// in: change some and simulate the dict.
#[pyfunction]
pub fn scenario<'py>(py: Python<'py>, name: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let source = source_from(py, name)?;
    let v = detached(py, move || {
        let sc = load(source).map_err(failure)?;
        serde_json::to_value(&sc).map_err(|e| Failure::Internal(e.to_string()))
    })?;
    json_to_py(py, &v)
}

/// How often the thread that waits for the live view looks for Ctrl-C (Python's signal
/// handlers run only on the main thread, holding the GIL).
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(50);

/// The Python class of a live view's failure.
fn live_failure(e: cybercar_foxglove::live::LiveError) -> Failure {
    use cybercar_foxglove::live::LiveError;
    match e {
        LiveError::Bind { .. } => Failure::LiveView(format!("live view: {e}")),
        LiveError::Speed(_) => Failure::Config(e.to_string()),
        LiveError::Interrupted(_) => Failure::Simulation(format!("live view: {e}")),
        LiveError::Log(e) => Failure::Simulation(format!("live view: {e}")),
    }
}

/// Serves `log` live on 127.0.0.1:`port` at `speed` x real time; calls `on_live(url, banner)`
/// once the port is bound. Returns when the run has been published, or raises the
/// `KeyboardInterrupt` (any exception a signal handler raises) after stopping the server. The
/// GIL is released while serving, and taken back every [`SIGNAL_POLL`] to run signal handlers.
fn serve_live(
    py: Python<'_>,
    log: &RunLog,
    opts: &cybercar_foxglove::McapOptions,
    live: &cybercar_foxglove::live::LiveOptions,
    on_live: Option<&Bound<'_, PyAny>>,
) -> PyResult<()> {
    use cybercar_foxglove::live::{prepare, LiveServer};
    use std::sync::atomic::{AtomicBool, Ordering};
    let run = prepare(log, opts)
        .map_err(|e| Failure::Simulation(format!("live view: {e}")).into_pyerr(py))?;
    let server = detached(py, || LiveServer::start(&run, live).map_err(live_failure))?;
    if let Some(f) = on_live {
        f.call1((server.url(), server.banner()))?;
    }
    let cancel = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let serving = scope.spawn(|| server.run(&cancel));
        loop {
            let finished = py.detach(|| {
                let until = std::time::Instant::now() + SIGNAL_POLL;
                while !serving.is_finished() && std::time::Instant::now() < until {
                    std::thread::sleep(std::time::Duration::from_millis(5));
                }
                serving.is_finished()
            });
            if finished {
                break;
            }
            if let Err(interrupt) = py.check_signals() {
                cancel.store(true, Ordering::SeqCst);
                // The server stops within its poll interval; its result is the interrupt's.
                let _ = py.detach(|| serving.join());
                return Err(interrupt);
            }
        }
        match serving.join() {
            Ok(r) => r.map(|_| ()).map_err(|e| live_failure(e).into_pyerr(py)),
            Err(_) => {
                Err(Failure::Internal("the live view's thread panicked".into()).into_pyerr(py))
            }
        }
    })
}

/// Runs a scenario as `run_scenario` (or, with `controller`, `run_scenario_with`) does, then
/// serves it live (`live`: on 127.0.0.1:`port` at `speed` x real time, 0 as fast as clients
/// take it) and writes it as MCAP (`mcap`: a path), with every `decimate`-th sample; returns
/// the run log as plain data.
#[pyfunction]
#[pyo3(signature = (scenario, seed = None, controller = None, *, mcap = None, live = false,
                    port = 8765, speed = 1.0, decimate = 1, on_live = None))]
pub fn run_scenario_outputs<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    seed: Option<&Bound<'py, PyAny>>,
    controller: Option<&Bound<'py, PyAny>>,
    mcap: Option<std::path::PathBuf>,
    live: bool,
    port: i64,
    speed: f64,
    decimate: i64,
    on_live: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let port = u16::try_from(port).map_err(|_| {
        Failure::Config(format!(
            "port {port}: must be in 0..=65535 (0: any free port)"
        ))
        .into_pyerr(py)
    })?;
    if !speed.is_finite() || speed < 0.0 {
        return Err(Failure::Config(format!(
            "speed {speed}: must be a finite number >= 0 (0: as fast as clients take it)"
        ))
        .into_pyerr(py));
    }
    let decimate = usize::try_from(decimate)
        .ok()
        .filter(|&d| d >= 1)
        .ok_or_else(|| {
            Failure::Config(format!("decimate {decimate}: must be an integer >= 1")).into_pyerr(py)
        })?;
    let seed = seed_from(py, seed)?;
    let source = source_from(py, scenario)?;
    let controller = controller.filter(|c| !c.is_none());
    let mut sc = detached(py, move || load(source).map_err(failure))?;
    if let Some(s) = seed {
        sc.seed = s;
    }
    let mut log = match controller {
        Some(c) => crate::custom::run(py, &sc, c)?,
        None => {
            let sc = &sc;
            detached(py, move || runner::run(sc).map_err(failure))?
        }
    };
    let opts = cybercar_foxglove::McapOptions {
        decimate,
        ..Default::default()
    };
    if live {
        let live = cybercar_foxglove::live::LiveOptions { port, speed };
        serve_live(py, &log, &opts, &live, on_live)?;
    }
    if let Some(path) = mcap {
        let log = &log;
        detached(py, move || {
            let never = std::sync::atomic::AtomicBool::new(false);
            cybercar_foxglove::write_run_mcap(log, &path, &opts, &never)
                .map_err(|e| Failure::Simulation(format!("mcap: {e}")))
        })?;
    }
    null_non_finite(&mut log);
    let out = runlog_to_dict(py, log)?;
    out.set_item("seed", sc.seed)?;
    Ok(out)
}
