//! `cybercar._cybercar`: the Python extension module over the cybercar core and simulator.
//!
//! The Python package `cybercar` (python/cybercar) re-exports it; users import `cybercar`.
//! Every call into Rust runs through [`errors::detached`] or [`errors::guarded`], so a Rust error
//! is a `cybercar.CybercarError` subclass and a panic never reaches Python as `PanicException`.

use pyo3::prelude::*;

// The failure helpers are used by the planner, controller and simulator bindings.
#[allow(dead_code)]
mod errors;

/// Comfortable trajectory planning and sliding-mode tracking control (Rust core).
#[pymodule]
fn _cybercar(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    Ok(())
}
