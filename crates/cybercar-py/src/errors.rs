//! The `CybercarError` exception tree and the boundary every binding crosses into Rust.
//!
//! Classes whose cause is the caller's input (`PlanError`, `ScenarioError`, `ConfigError`) also
//! derive from `ValueError`, so `except ValueError` keeps working for code that knows nothing of
//! cybercar. Messages are the Rust errors' `Display`, the same text the CLI prints after `error: `.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::{PyException, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// What went wrong on the Rust side, by who is at fault.
#[derive(Debug)]
pub enum Failure {
    /// The waypoints or planner options cannot give a trajectory.
    Plan(String),
    /// The scenario name, file or dict is unknown or malformed.
    Scenario(String),
    /// Controller gains or options are invalid.
    Config(String),
    /// A run failed for a reason that is not the input's (e.g. I/O).
    Simulation(String),
    /// The live view cannot listen on its port (in use, or not ours to bind).
    LiveView(String),
    /// A bug: a Rust panic caught at the boundary.
    Internal(String),
}

/// The exception classes, created once per interpreter when the module is initialised.
struct Classes {
    base: Py<PyType>,
    plan: Py<PyType>,
    scenario: Py<PyType>,
    config: Py<PyType>,
    simulation: Py<PyType>,
    live_view: Py<PyType>,
}

static CLASSES: PyOnceLock<Classes> = PyOnceLock::new();

/// Creates `class NAME(*bases)` with `__module__ = "cybercar"` (where users import it from).
fn new_class<'py>(
    py: Python<'py>,
    name: &str,
    doc: &str,
    bases: Vec<Bound<'py, PyAny>>,
) -> PyResult<Py<PyType>> {
    let dict = PyDict::new(py);
    dict.set_item("__module__", "cybercar")?;
    dict.set_item("__doc__", doc)?;
    let bases = PyTuple::new(py, bases)?;
    let class = py
        .get_type::<PyType>()
        .call1((name, bases, dict))?
        .cast_into::<PyType>()?;
    Ok(class.unbind())
}

fn classes(py: Python<'_>) -> PyResult<&Classes> {
    CLASSES.get_or_try_init(py, || {
        let base = new_class(
            py,
            "CybercarError",
            "Base class of every error raised by cybercar.",
            vec![py.get_type::<PyException>().into_any()],
        )?;
        let value_error = || py.get_type::<PyValueError>().into_any();
        let sub = |name: &str, doc: &str, input: bool| {
            let mut bases = vec![base.bind(py).clone().into_any()];
            if input {
                bases.push(value_error());
            }
            new_class(py, name, doc, bases)
        };
        Ok::<_, PyErr>(Classes {
            plan: sub(
                "PlanError",
                "The waypoints or planner options cannot give a trajectory.",
                true,
            )?,
            scenario: sub(
                "ScenarioError",
                "A scenario name, TOML file or dict is unknown or malformed.",
                true,
            )?,
            config: sub(
                "ConfigError",
                "Controller gains or options are out of their valid range.",
                true,
            )?,
            simulation: sub(
                "SimulationError",
                "A run failed for a reason that is not its input's (e.g. an unreadable file).",
                false,
            )?,
            live_view: new_class(
                py,
                "LiveViewError",
                "The live view cannot listen on its port (in use, or not ours to bind); also an \
                 OSError.",
                vec![
                    base.bind(py).clone().into_any(),
                    py.get_type::<PyOSError>().into_any(),
                ],
            )?,
            base,
        })
    })
}

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let c = classes(py)?;
    m.add("CybercarError", c.base.bind(py))?;
    m.add("PlanError", c.plan.bind(py))?;
    m.add("ScenarioError", c.scenario.bind(py))?;
    m.add("ConfigError", c.config.bind(py))?;
    m.add("SimulationError", c.simulation.bind(py))?;
    m.add("LiveViewError", c.live_view.bind(py))?;
    Ok(())
}

impl Failure {
    /// The Python exception for this failure.
    pub fn into_pyerr(self, py: Python<'_>) -> PyErr {
        let c = match classes(py) {
            Ok(c) => c,
            Err(e) => return e,
        };
        let (class, msg) = match self {
            Failure::Plan(m) => (&c.plan, m),
            Failure::Scenario(m) => (&c.scenario, m),
            Failure::Config(m) => (&c.config, m),
            Failure::Simulation(m) => (&c.simulation, m),
            Failure::LiveView(m) => (&c.live_view, m),
            Failure::Internal(m) => (&c.base, format!("internal error (please report): {m}")),
        };
        PyErr::from_type(class.bind(py).clone(), msg)
    }
}

fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "a Rust panic without a message".to_owned()
    }
}

/// Runs `f` with the GIL released, turning its failure or a panic into a `CybercarError`.
pub fn detached<T: Send>(
    py: Python<'_>,
    f: impl FnOnce() -> Result<T, Failure> + Send,
) -> PyResult<T> {
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(f)));
    match outcome {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(failure)) => Err(failure.into_pyerr(py)),
        Err(payload) => Err(Failure::Internal(panic_message(payload.as_ref())).into_pyerr(py)),
    }
}

/// Runs `f` holding the GIL (for work too short to be worth releasing it), mapping a panic as
/// [`detached`] does.
pub fn guarded<T>(py: Python<'_>, f: impl FnOnce() -> Result<T, Failure>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(failure)) => Err(failure.into_pyerr(py)),
        Err(payload) => Err(Failure::Internal(panic_message(payload.as_ref())).into_pyerr(py)),
    }
}
