//! `cybercar._cybercar`: the Python extension module over the cybercar core and simulator.
//!
//! The Python package `cybercar` (python/cybercar) re-exports it; users import `cybercar`.
//! Every call into Rust runs through `errors::detached` or `errors::guarded`, so a Rust error
//! is a `cybercar.CybercarError` subclass and a panic never reaches Python as `PanicException`.

use pyo3::prelude::*;

mod compare;
mod control;
mod convert;
mod custom;
mod custom_compare;
mod errors;
mod outputs;
mod plan;
mod sim;
mod stepper;

/// Comfortable trajectory planning and sliding-mode tracking control (Rust core).
#[pymodule]
fn _cybercar(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_function(wrap_pyfunction!(plan::planner_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(plan::example_waypoints, m)?)?;
    m.add_class::<plan::Trajectory>()?;
    m.add_class::<plan::RefSample>()?;
    m.add_class::<plan::PathPoint>()?;
    m.add_function(wrap_pyfunction!(sim::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(sim::run_scenario_toml, m)?)?;
    m.add_function(wrap_pyfunction!(sim::run_scenario_with, m)?)?;
    m.add_function(wrap_pyfunction!(sim::run_scenario_outputs, m)?)?;
    m.add_class::<custom::CarState>()?;
    m.add_class::<custom::AgvState>()?;
    m.add_class::<custom::AgvReference>()?;
    m.add_class::<stepper::CarStepper>()?;
    m.add_function(wrap_pyfunction!(sim::scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(sim::scenario, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add_function(wrap_pyfunction!(custom_compare::compare_object, m)?)?;
    m.add_class::<outputs::LawOutputBase>()?;
    control::register(m)?;
    Ok(())
}
