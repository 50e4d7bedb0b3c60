//! `compare`: `cybercar compare`'s rows from Python (the same runs, seeds and means:
//! `cybercar_sim::compare`).

use cybercar_sim::compare::{compare as run_compare, CompareSpec};
use pyo3::prelude::*;

use crate::convert::json_to_py;
use crate::errors::{detached, Failure};
use crate::sim::failure;

/// Every controller on every path for the cases, each row's metrics the means over seeds
/// `1 ..= seeds`, run on `threads` threads (0: every core) with the GIL released. Returns
/// `[{"controller", "path", "case", "metrics"}, ...]` as `cybercar compare --json` prints them.
#[pyfunction]
#[pyo3(signature = (controllers = None, cases = None, paths = None, seeds = 1, threads = 0))]
pub fn compare<'py>(
    py: Python<'py>,
    controllers: Option<Vec<String>>,
    cases: Option<Vec<String>>,
    paths: Option<Vec<String>>,
    seeds: u64,
    threads: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let v = detached(py, move || {
        let spec = CompareSpec::new(
            controllers.as_deref(),
            cases.as_deref(),
            paths.as_deref(),
            seeds,
        )
        .map_err(failure)?;
        let rows = run_compare(&spec, threads).map_err(failure)?;
        serde_json::to_value(&rows).map_err(|e| Failure::Internal(e.to_string()))
    })?;
    json_to_py(py, &v)
}
