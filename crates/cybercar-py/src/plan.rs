//! `plan(waypoints, **options)` and the `Trajectory`, `RefSample` and `PathPoint` classes.

use cybercar_core::example::SOLEA_NUNES_2006;
use cybercar_core::path::ClosestPointTracker;
use cybercar_core::planner::route::plan_route;
use cybercar_core::planner::{Objective, PlannerConfig, Waypoint};
use cybercar_core::trajectory::{SegmentSummary, Trajectory as CoreTrajectory};
use cybercar_core::{Gear, PathPoint as CorePathPoint, Pose, RefSample as CoreRefSample};
use numpy::{IntoPyArray, PyReadonlyArray2};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping, PySequence};

use crate::convert::rows_to_array;
use crate::errors::{detached, guarded, Failure};
use cybercar_sim::geo::{GeoOrigin, GeoRoute};

/// The planner options, by the field names of the Rust `PlannerConfig` (and the same defaults).
const OPTIONS: [&str; 15] = [
    "awx_nominal",
    "aw_segment_max",
    "aw_total_target",
    "time_growth",
    "accel_peak_max",
    "lateral_design",
    "speed_decrease",
    "max_iterations",
    "wheelbase",
    "objective",
    "speed_max",
    "jerk_max",
    "steering_max",
    "start_speed",
    "start_accel",
];

/// Most samples `Trajectory.sample` returns (12 arrays of this length), to refuse a dt that
/// would exhaust memory rather than try.
const MAX_SAMPLES: f64 = 1e8;

fn config_to_dict<'py>(py: Python<'py>, c: &PlannerConfig) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("awx_nominal", c.awx_nominal)?;
    d.set_item("aw_segment_max", c.aw_segment_max)?;
    d.set_item("aw_total_target", c.aw_total_target)?;
    d.set_item("time_growth", c.time_growth)?;
    d.set_item("accel_peak_max", c.accel_peak_max)?;
    d.set_item("lateral_design", c.lateral_design)?;
    d.set_item("speed_decrease", c.speed_decrease)?;
    d.set_item("max_iterations", c.max_iterations)?;
    d.set_item("wheelbase", c.wheelbase)?;
    d.set_item("objective", c.objective.name())?;
    d.set_item("speed_max", c.speed_max)?;
    d.set_item("jerk_max", c.jerk_max)?;
    d.set_item("steering_max", c.steering_max)?;
    d.set_item("start_speed", c.start_speed)?;
    d.set_item("start_accel", c.start_accel)?;
    Ok(d)
}

/// `PlannerConfig::default()` with the given options set; unknown names are a `TypeError`, as
/// for any Python function, and values of the wrong type a `PlanError`.
fn config_from_options(
    py: Python<'_>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PlannerConfig> {
    let mut c = PlannerConfig::default();
    let Some(options) = options else {
        return Ok(c);
    };
    for (key, value) in options.iter() {
        let key: String = key.extract()?;
        let number = || {
            value.extract::<f64>().map_err(|_| {
                Failure::Plan(format!("planner option {key} must be a number")).into_pyerr(py)
            })
        };
        match key.as_str() {
            "awx_nominal" => c.awx_nominal = number()?,
            "aw_segment_max" => c.aw_segment_max = number()?,
            "aw_total_target" => c.aw_total_target = number()?,
            "time_growth" => c.time_growth = number()?,
            "accel_peak_max" => c.accel_peak_max = number()?,
            "lateral_design" => c.lateral_design = number()?,
            "speed_decrease" => c.speed_decrease = number()?,
            "wheelbase" => c.wheelbase = number()?,
            "speed_max" => c.speed_max = number()?,
            "jerk_max" => c.jerk_max = number()?,
            "steering_max" => c.steering_max = number()?,
            "start_speed" => c.start_speed = number()?,
            "start_accel" => c.start_accel = number()?,
            "objective" => {
                let name: String = value.extract().map_err(|_| {
                    Failure::Plan("planner option objective must be a string".into()).into_pyerr(py)
                })?;
                c.objective = Objective::from_name(&name).ok_or_else(|| {
                    Failure::Plan(format!(
                        "planner option objective: unknown `{name}` (paper, min-time, peaks-only)"
                    ))
                    .into_pyerr(py)
                })?;
            }
            "max_iterations" => {
                c.max_iterations = value.extract::<u32>().map_err(|_| {
                    Failure::Plan("planner option max_iterations must be an integer >= 1".into())
                        .into_pyerr(py)
                })?
            }
            _ => {
                return Err(PyTypeError::new_err(format!(
                    "plan() got an unexpected option '{key}' (options: {})",
                    OPTIONS.join(", ")
                )))
            }
        }
    }
    Ok(c)
}

/// Waypoints from a sequence of mappings with `x`, `y` and optionally `theta`, `stop`,
/// `dwell_s`, `name` and `speed_max` (other keys ignored, as in the CLI's files) or anything
/// numpy reads as an (n, 3) or (n, 2) float array; a heading left out (or `None`) is the
/// planner's to choose (`cybercar_core::planner::headings`).
fn free_waypoints_from(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Vec<Waypoint>> {
    let bad = |msg: String| Failure::Plan(msg).into_pyerr(py);
    let is_mapping_list = obj
        .cast::<PySequence>()
        .ok()
        .filter(|_| !obj.hasattr("shape").unwrap_or(false))
        .and_then(|seq| seq.get_item(0).ok())
        .is_some_and(|first| first.cast::<PyMapping>().is_ok());
    if is_mapping_list {
        let seq = obj.cast::<PySequence>()?;
        let mut out = Vec::with_capacity(seq.len().unwrap_or(0));
        for (i, item) in seq.try_iter()?.enumerate() {
            let item = item?;
            let map = item
                .cast::<PyMapping>()
                .map_err(|_| bad(format!("waypoint {i} is not a dict with x, y, theta")))?;
            let get = |k: &str| -> PyResult<f64> {
                let v = map
                    .get_item(k)
                    .map_err(|_| bad(format!("waypoint {i} has no `{k}`")))?;
                v.extract::<f64>()
                    .map_err(|_| bad(format!("waypoint {i}: `{k}` must be a number")))
            };
            let optional = |k: &str| -> PyResult<Option<f64>> {
                match map.get_item(k) {
                    Ok(v) if !v.is_none() => Ok(Some(v.extract::<f64>().map_err(|_| {
                        bad(format!("waypoint {i}: `{k}` must be a number or None"))
                    })?)),
                    _ => Ok(None),
                }
            };
            let stop = match map.get_item("stop") {
                Ok(v) if !v.is_none() => v
                    .extract::<bool>()
                    .map_err(|_| bad(format!("waypoint {i}: `stop` must be a bool")))?,
                _ => false,
            };
            let reverse = match map.get_item("reverse") {
                Ok(v) if !v.is_none() => v
                    .extract::<bool>()
                    .map_err(|_| bad(format!("waypoint {i}: `reverse` must be a bool")))?,
                _ => false,
            };
            let name = match map.get_item("name") {
                Ok(v) if !v.is_none() => Some(
                    v.extract::<String>()
                        .map_err(|_| bad(format!("waypoint {i}: `name` must be a string")))?,
                ),
                _ => None,
            };
            out.push(Waypoint {
                x: get("x")?,
                y: get("y")?,
                theta: optional("theta")?,
                stop,
                dwell_s: optional("dwell_s")?.unwrap_or(0.0),
                name,
                speed_max: optional("speed_max")?,
                reverse,
            });
        }
        return Ok(out);
    }
    if obj
        .cast::<PySequence>()
        .is_ok_and(|s| s.len().unwrap_or(1) == 0)
    {
        return Ok(Vec::new());
    }
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj, "float64")).map_err(|e| {
        bad(format!(
            "waypoints must be a list of dicts with x, y, theta or an (n, 3) array: {e}"
        ))
    })?;
    let arr: PyReadonlyArray2<'_, f64> = arr.extract().map_err(|_| {
        let shape = arr
            .getattr("shape")
            .map(|s| s.to_string())
            .unwrap_or_default();
        bad(format!(
            "waypoints must be an (n, 3) array of x, y, theta or an (n, 2) one of x, y, got shape {shape}"
        ))
    })?;
    let view = arr.as_array();
    if view.ncols() != 3 && view.ncols() != 2 {
        return Err(bad(format!(
            "waypoints must be an (n, 3) array of x, y, theta or an (n, 2) one of x, y, got shape ({}, {})",
            view.nrows(),
            view.ncols()
        )));
    }
    Ok(view
        .rows()
        .into_iter()
        .map(|r| Waypoint {
            theta: r.get(2).copied(),
            ..Waypoint::at(r[0], r[1])
        })
        .collect())
}

fn summary_dict<'py>(py: Python<'py>, s: &SegmentSummary<f64>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("s", s.s)?;
    d.set_item("t", s.t)?;
    d.set_item("awx", s.awx)?;
    d.set_item("awy", s.awy)?;
    d.set_item("aw", s.aw)?;
    Ok(d)
}

/// A geographic route from `obj` when it is one: a path to a GeoJSON file (an `os.PathLike`,
/// or a `str` naming a file or ending in `.geojson` / `.json`), or a GeoJSON dict (`"type"`
/// `Feature` or `FeatureCollection`); `None` otherwise. A path to anything but GeoJSON is a
/// `PlanError` naming it.
fn geo_route_from(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    origin: Option<GeoOrigin>,
) -> PyResult<Option<GeoRoute>> {
    let bad = |msg: String| Failure::Plan(msg).into_pyerr(py);
    let names_a_file = |s: &str| {
        let p = std::path::Path::new(s);
        p.is_file()
            || p.extension().is_some_and(|e| {
                e.eq_ignore_ascii_case("geojson") || e.eq_ignore_ascii_case("json")
            })
    };
    let is_path = obj.hasattr("__fspath__")?
        || obj
            .cast::<pyo3::types::PyString>()
            .ok()
            .and_then(|s| s.extract::<String>().ok())
            .is_some_and(|s| names_a_file(&s));
    if is_path {
        let path: std::path::PathBuf = obj.extract()?;
        let shown = path.display().to_string();
        let text = cybercar_sim::input_file::read_bounded(&path)
            .map_err(|e| bad(format!("{shown}: cannot read: {e}")))?;
        if !cybercar_sim::geo::is_geojson(&path, &text) {
            return Err(bad(format!(
                "{shown}: not a GeoJSON route (a .geojson file or a Feature / FeatureCollection);                  give metric waypoints as a list of dicts or an array"
            )));
        }
        return cybercar_sim::geo::parse(&text, origin)
            .map(Some)
            .map_err(|e| bad(format!("{shown}: {e}")));
    }
    let is_geojson_dict = obj.cast::<PyMapping>().is_ok_and(|m| {
        m.get_item("type")
            .and_then(|t| t.extract::<String>())
            .is_ok_and(|t| t == "Feature" || t == "FeatureCollection")
    });
    if is_geojson_dict {
        let text: String = py
            .import("json")?
            .call_method1("dumps", (obj,))
            .and_then(|t| t.extract())
            .map_err(|e| bad(format!("the GeoJSON dict does not encode as JSON: {e}")))?;
        return cybercar_sim::geo::parse(&text, origin)
            .map(Some)
            .map_err(|e| bad(e.to_string()));
    }
    Ok(None)
}

/// Plans a comfortable trajectory through posed waypoints (Solea & Nunes 2006, Table 2), as
/// `cybercar plan` does.
///
/// `waypoints`: a list of dicts with `x`, `y` (m) and `theta` (rad; left out or `None`: the
/// planner chooses it, `Trajectory.waypoints` reports it), and optionally `stop` (bool),
/// `dwell_s` (s), `name` (str) and `speed_max` (m/s, to the next waypoint); or an (n, 3) or
/// (n, 2) array; or a GeoJSON route (docs/routes.md): a path to a `.geojson` file (or any JSON
/// file of a Feature or FeatureCollection), or such a dict, planned in its east-north-up frame
/// (x east, y north, m) from `origin` = `(lat, lon)` in degrees (WGS84; default the route's
/// first position), its stop Points stops. `options`: the fields of the Rust `PlannerConfig`
/// (`awx_nominal`, `aw_segment_max`, `aw_total_target`, `time_growth`, `accel_peak_max`,
/// `lateral_design`, `speed_decrease`, `max_iterations`, `wheelbase`, `objective`, `speed_max`,
/// `jerk_max`, `steering_max`, `start_speed`, `start_accel`), defaults as there (see
/// `planner_defaults()`).
/// Raises `PlanError` (a `ValueError`) when the waypoints or options cannot give a trajectory.
#[pyfunction]
#[pyo3(signature = (waypoints, *, origin = None, **options))]
pub fn plan(
    py: Python<'_>,
    waypoints: &Bound<'_, PyAny>,
    origin: Option<(f64, f64)>,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<Trajectory> {
    let config = config_from_options(py, options)?;
    let origin = origin
        .map(|(lat, lon)| GeoOrigin::new(lat, lon))
        .transpose()
        .map_err(|e| Failure::Plan(e.to_string()).into_pyerr(py))?;
    let geo = geo_route_from(py, waypoints, origin)?;
    let route = match &geo {
        Some(g) => g.waypoints.clone(),
        None if origin.is_some() => {
            return Err(Failure::Plan(
                "origin applies to GeoJSON routes only; these waypoints are in metres".into(),
            )
            .into_pyerr(py))
        }
        None => free_waypoints_from(py, waypoints)?,
    };
    let points = cybercar_core::planner::body_poses(&route)
        .map_err(|e| Failure::Plan(e.to_string()).into_pyerr(py))?;
    let traj = detached(py, || {
        plan_route(&route, &config).map_err(|e| Failure::Plan(e.to_string()))
    })?;
    Ok(Trajectory {
        inner: traj,
        waypoints: points.iter().map(|p| [p.x, p.y, p.theta]).collect(),
        route,
        config,
        geo,
    })
}

/// The planner's default options (the Rust `PlannerConfig::default()`).
#[pyfunction]
pub fn planner_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    config_to_dict(py, &PlannerConfig::default())
}

/// A built-in waypoint set as an (n, 3) array of x, y (m), theta (rad): `"solea"` is Fig. 2 of
/// Solea & Nunes 2006 with its two label corrections (as `cybercar plan --example solea`).
#[pyfunction]
#[pyo3(signature = (name = "solea"))]
pub fn example_waypoints<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    match name {
        "solea" => {
            let rows: Vec<[f64; 3]> = SOLEA_NUNES_2006
                .iter()
                .map(|p| [p.x, p.y, p.theta])
                .collect();
            rows_to_array(py, &rows)
        }
        other => Err(
            Failure::Plan(format!("unknown example `{other}` (built-in: solea)")).into_pyerr(py),
        ),
    }
}

/// The reference signals at one instant (the Rust `RefSample`): build one to drive a controller
/// with a reference of your own, or get one from `Trajectory.at(t)`.
#[pyclass(frozen, get_all, module = "cybercar._cybercar")]
#[derive(Clone, Copy)]
pub struct RefSample {
    /// Time since the start, s.
    pub t: f64,
    /// Arc length since the start, m.
    pub s: f64,
    /// Desired x, m.
    pub x: f64,
    /// Desired y, m.
    pub y: f64,
    /// Desired heading, rad.
    pub theta: f64,
    /// Desired speed v_d, m/s.
    pub v: f64,
    /// Desired angular speed w_d, rad/s.
    pub w: f64,
    /// Path curvature, 1/m.
    pub curvature: f64,
    /// dv_d/dt, m/s^2.
    pub accel_long: f64,
    /// curvature * v_d^2, m/s^2.
    pub accel_lat: f64,
    /// dw_d/dt, rad/s^2.
    pub w_dot: f64,
    /// Steering angle atan(l * curvature), rad.
    pub steering: f64,
    /// The gear: +1 forward, -1 reverse (then v <= 0 and theta is the body heading).
    pub gear: i8,
}

impl From<CoreRefSample<f64>> for RefSample {
    fn from(r: CoreRefSample<f64>) -> Self {
        RefSample {
            t: r.t,
            s: r.s,
            x: r.pose.x,
            y: r.pose.y,
            theta: r.pose.theta,
            v: r.v,
            w: r.w,
            curvature: r.curvature,
            accel_long: r.accel_long,
            accel_lat: r.accel_lat,
            w_dot: r.w_dot,
            steering: r.steering,
            gear: r.gear.sign(),
        }
    }
}

impl RefSample {
    /// The core's sample.
    pub fn to_core(self) -> CoreRefSample<f64> {
        CoreRefSample {
            t: self.t,
            s: self.s,
            pose: Pose::new(self.x, self.y, self.theta),
            v: self.v,
            w: self.w,
            curvature: self.curvature,
            accel_long: self.accel_long,
            accel_lat: self.accel_lat,
            w_dot: self.w_dot,
            // `new` accepts +1 and -1 only.
            gear: Gear::from_sign(self.gear).unwrap_or_default(),
            steering: self.steering,
        }
    }
}

#[pymethods]
impl RefSample {
    #[new]
    #[pyo3(signature = (*, t = 0.0, s = 0.0, x = 0.0, y = 0.0, theta = 0.0, v = 0.0, w = 0.0,
        curvature = 0.0, accel_long = 0.0, accel_lat = 0.0, w_dot = 0.0, steering = 0.0, gear = 1))]
    fn new(
        py: Python<'_>,
        t: f64,
        s: f64,
        x: f64,
        y: f64,
        theta: f64,
        v: f64,
        w: f64,
        curvature: f64,
        accel_long: f64,
        accel_lat: f64,
        w_dot: f64,
        steering: f64,
        gear: i8,
    ) -> PyResult<Self> {
        if Gear::from_sign(gear).is_none() {
            return Err(Failure::Config(format!(
                "RefSample gear must be +1 (forward) or -1 (reverse), got {gear}"
            ))
            .into_pyerr(py));
        }
        Ok(RefSample {
            t,
            s,
            x,
            y,
            theta,
            v,
            w,
            curvature,
            accel_long,
            accel_lat,
            w_dot,
            steering,
            gear,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "RefSample(t={:?}, s={:?}, x={:?}, y={:?}, theta={:?}, v={:?}, w={:?}, curvature={:?}, accel_long={:?}, accel_lat={:?}, w_dot={:?}, steering={:?}, gear={})",
            self.t, self.s, self.x, self.y, self.theta, self.v, self.w, self.curvature,
            self.accel_long, self.accel_lat, self.w_dot, self.steering, self.gear
        )
    }
}

/// A point of the planned path (the Rust `PathPoint`), as the path-following law reads it.
#[pyclass(frozen, get_all, module = "cybercar._cybercar")]
#[derive(Clone, Copy)]
pub struct PathPoint {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Path tangent heading, rad.
    pub theta: f64,
    /// Curvature, 1/m.
    pub curvature: f64,
    /// Arc length from the path start, m.
    pub s: f64,
}

impl From<CorePathPoint<f64>> for PathPoint {
    fn from(p: CorePathPoint<f64>) -> Self {
        PathPoint {
            x: p.pose.x,
            y: p.pose.y,
            theta: p.pose.theta,
            curvature: p.curvature,
            s: p.s,
        }
    }
}

impl PathPoint {
    /// The core's point.
    pub fn to_core(self) -> CorePathPoint<f64> {
        CorePathPoint {
            pose: Pose::new(self.x, self.y, self.theta),
            curvature: self.curvature,
            s: self.s,
        }
    }
}

#[pymethods]
impl PathPoint {
    #[new]
    #[pyo3(signature = (*, x = 0.0, y = 0.0, theta = 0.0, curvature = 0.0, s = 0.0))]
    fn new(x: f64, y: f64, theta: f64, curvature: f64, s: f64) -> Self {
        PathPoint {
            x,
            y,
            theta,
            curvature,
            s,
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "PathPoint(x={:?}, y={:?}, theta={:?}, curvature={:?}, s={:?})",
            self.x, self.y, self.theta, self.curvature, self.s
        )
    }
}

/// A planned trajectory (from `plan`): Table 3's lines and the time-sampled reference.
#[pyclass(frozen, module = "cybercar._cybercar")]
pub struct Trajectory {
    inner: CoreTrajectory<f64>,
    waypoints: Vec<[f64; 3]>,
    /// The waypoints as given (stops and zones).
    route: Vec<Waypoint>,
    config: PlannerConfig,
    /// The geographic route planned on (`None` for metric waypoints).
    geo: Option<GeoRoute>,
}

impl Trajectory {
    /// The core trajectory.
    pub fn core(&self) -> &CoreTrajectory<f64> {
        &self.inner
    }
}

#[pymethods]
impl Trajectory {
    /// Table 3's lines, one dict per segment: s (m), t (s), awx, awy, aw (m/s^2).
    #[getter]
    fn segments<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .segment_summaries()
            .map(|s| summary_dict(py, &s))
            .collect()
    }

    /// Table 3's total line: s = s_fin (m), t = t_fin (s), r.m.s. awx, awy, aw (m/s^2).
    #[getter]
    fn total<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        summary_dict(py, &self.inner.total_summary())
    }

    /// t_fin, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration()
    }

    /// s_fin, m.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.length()
    }

    /// The wheelbase l of the steering reference, m.
    #[getter]
    fn wheelbase(&self) -> f64 {
        self.inner.wheelbase()
    }

    /// The waypoints planned through, (n, 3): x, y (m), theta (rad).
    #[getter]
    fn waypoints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows_to_array(py, &self.waypoints)
    }

    /// The planned speed at each waypoint, m/s (0 at both ends).
    #[getter]
    fn waypoint_speeds<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        self.inner
            .waypoint_speeds()
            .to_vec()
            .into_pyarray(py)
            .into_any()
    }

    /// The origin `(lat, lon)` in degrees (WGS84) of a geographic route's east-north-up frame
    /// (x east, y north of it, m); `None` for metric waypoints.
    #[getter]
    fn origin(&self) -> Option<(f64, f64)> {
        self.geo
            .as_ref()
            .map(|g| (g.origin.lat_deg, g.origin.lon_deg))
    }

    /// The legs between rests, one dict each: `from`, `to` (waypoint indices), `t_start_s`,
    /// `t_end_s` (s) and `reverse` (driven backwards). One leg for a route without stops or
    /// cusps.
    #[getter]
    fn legs<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .legs()
            .iter()
            .map(|l| {
                let d = PyDict::new(py);
                d.set_item("from", l.from)?;
                d.set_item("to", l.to)?;
                d.set_item("t_start_s", l.t_start_s)?;
                d.set_item("t_end_s", l.t_end_s)?;
                d.set_item("reverse", l.reverse)?;
                Ok(d)
            })
            .collect()
    }

    /// The stops, one dict each: `waypoint` (index), `name` (str or None), `arrive_s`,
    /// `depart_s` (s).
    #[getter]
    fn stops<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.inner
            .stops()
            .iter()
            .map(|s| {
                let d = PyDict::new(py);
                d.set_item("waypoint", s.waypoint)?;
                d.set_item("name", s.name.clone())?;
                d.set_item("arrive_s", s.arrive_s)?;
                d.set_item("depart_s", s.depart_s)?;
                Ok(d)
            })
            .collect()
    }

    /// The planner options this trajectory was planned with.
    #[getter]
    fn options<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        config_to_dict(py, &self.config)
    }

    /// The reference at time `t` (s); outside [0, t_fin] at the first pose (at rest, or in a
    /// moving start's state) or at rest at the last; at rest at a stop during its dwell.
    fn at(&self, py: Python<'_>, t: f64) -> PyResult<RefSample> {
        if !t.is_finite() {
            return Err(Failure::Plan(format!("t must be finite, got {t}")).into_pyerr(py));
        }
        guarded(py, || Ok(self.inner.sample(t).into()))
    }

    /// The path point closest to (x, y) in m, by a search of the whole path.
    fn closest_point(&self, py: Python<'_>, x: f64, y: f64) -> PyResult<PathPoint> {
        if !(x.is_finite() && y.is_finite()) {
            return Err(
                Failure::Plan(format!("x and y must be finite, got ({x}, {y})")).into_pyerr(py),
            );
        }
        guarded(py, || {
            Ok(ClosestPointTracker::new(self.inner.path())
                .relocate(x, y)
                .into())
        })
    }

    /// The path point at arc length `s` (m, clamped to [0, length]): e.g. a goal point `s` m
    /// along the path from a foot point (`foot.s + ctrl.goal_distance(v)`).
    fn point_at(&self, py: Python<'_>, s: f64) -> PyResult<PathPoint> {
        if !s.is_finite() {
            return Err(Failure::Plan(format!("s must be finite, got {s}")).into_pyerr(py));
        }
        guarded(py, || Ok(self.inner.path().point_at(s).into()))
    }

    /// Every reference signal at 0, dt, 2 dt, ... and t_fin, as float64 arrays keyed t, x, y,
    /// theta, v, w, curvature, accel_long, accel_lat, w_dot, steering, s (SI units; v signed,
    /// negative in reverse), and gear (+1 forward, -1 reverse); on a geographic route also lat
    /// and lon (deg, WGS84: each sample's x, y converted back).
    fn sample<'py>(&self, py: Python<'py>, dt: f64) -> PyResult<Bound<'py, PyDict>> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(
                Failure::Plan(format!("dt must be finite and > 0, got {dt}")).into_pyerr(py),
            );
        }
        if self.inner.duration() / dt > MAX_SAMPLES {
            return Err(Failure::Plan(format!(
                "dt = {dt} s would give more than {MAX_SAMPLES:e} samples over {} s",
                self.inner.duration()
            ))
            .into_pyerr(py));
        }
        let columns = detached(py, || {
            // `samples` walks a TrajectoryCursor (monotone times): the same values as `sample(t)`.
            let it = self.inner.samples(dt);
            let n = it.len();
            let mut c: [Vec<f64>; 13] = std::array::from_fn(|_| Vec::with_capacity(n));
            for r in it {
                let v = [
                    r.t,
                    r.pose.x,
                    r.pose.y,
                    r.pose.theta,
                    r.v,
                    r.w,
                    r.curvature,
                    r.accel_long,
                    r.accel_lat,
                    r.w_dot,
                    r.steering,
                    r.s,
                    f64::from(r.gear.sign()),
                ];
                for (col, x) in c.iter_mut().zip(v) {
                    col.push(x);
                }
            }
            Ok(c)
        })?;
        let names = [
            "t",
            "x",
            "y",
            "theta",
            "v",
            "w",
            "curvature",
            "accel_long",
            "accel_lat",
            "w_dot",
            "steering",
            "s",
            "gear",
        ];
        let geodetic = self.geo.as_ref().map(|g| {
            let (xs, ys) = (&columns[1], &columns[2]);
            let (mut lat, mut lon) = (Vec::with_capacity(xs.len()), Vec::with_capacity(xs.len()));
            for (&x, &y) in xs.iter().zip(ys) {
                let [a, b] = g.origin.to_geodetic(x, y);
                lat.push(a);
                lon.push(b);
            }
            (lat, lon)
        });
        let d = PyDict::new(py);
        for (name, col) in names.into_iter().zip(columns) {
            d.set_item(name, col.into_pyarray(py))?;
        }
        if let Some((lat, lon)) = geodetic {
            d.set_item("lat", lat.into_pyarray(py))?;
            d.set_item("lon", lon.into_pyarray(py))?;
        }
        Ok(d)
    }

    /// Pickles as `functools.partial(plan, **options)(waypoints)` (a geographic route as
    /// `functools.partial(plan, origin=origin, **options)(route as a GeoJSON dict)`): unpickling
    /// re-plans, which is deterministic, so the copy equals the original.
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyAny>,))> {
        let plan_fn = py.import("cybercar._cybercar")?.getattr("plan")?;
        let partial = py.import("functools")?.getattr("partial")?;
        let options = config_to_dict(py, &self.config)?;
        if let Some(g) = &self.geo {
            // The GeoJSON carries the route and its stops; the origin rides with the options.
            options.set_item("origin", (g.origin.lat_deg, g.origin.lon_deg))?;
            let arg = py
                .import("json")?
                .call_method1("loads", (g.to_geojson(),))?;
            let remake = partial.call((plan_fn,), Some(&options))?;
            return Ok((remake, (arg,)));
        }
        let remake = partial.call((plan_fn,), Some(&options))?;
        let plain = self
            .route
            .iter()
            .all(|w| !w.stop && w.speed_max.is_none() && w.name.is_none() && !w.reverse);
        if plain {
            return Ok((remake, (rows_to_array(py, &self.waypoints)?,)));
        }
        // Stops and zones travel as dicts, each with its posed heading.
        let list = pyo3::types::PyList::empty(py);
        for (w, p) in self.route.iter().zip(&self.waypoints) {
            let d = PyDict::new(py);
            d.set_item("x", p[0])?;
            d.set_item("y", p[1])?;
            d.set_item("theta", p[2])?;
            d.set_item("stop", w.stop)?;
            d.set_item("dwell_s", w.dwell_s)?;
            d.set_item("name", w.name.clone())?;
            d.set_item("speed_max", w.speed_max)?;
            d.set_item("reverse", w.reverse)?;
            list.append(d)?;
        }
        Ok((remake, (list.into_any(),)))
    }

    fn __repr__(&self) -> String {
        format!(
            "Trajectory(segments={}, length={:.4} m, duration={:.4} s)",
            self.inner.segments().len(),
            self.inner.length(),
            self.inner.duration()
        )
    }
}
