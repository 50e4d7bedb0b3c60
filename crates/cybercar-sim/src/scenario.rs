//! Scenarios as data: everything one run needs, read from TOML (a file or a built-in of the same
//! format). Unknown keys are errors, so a typo is reported with its field and line.
//!
//! ```toml
//! name = "solea-a"
//! period_s = 0.001          # control period, s (default 1 kHz)
//! substeps = 1              # integration sub-steps per period
//! seed = 1
//! log_decimation = 10       # keep every 10th sample in the log (metrics use every step)
//! [path]                    # the planned trajectory: builtin = "solea", waypoints = [[x, y, theta], [x, y], ...]
//!                           # or waypoints_file = "route.geojson" (docs/routes.md)
//! builtin = "solea"
//! [car]                     # or [agv]: exactly one vehicle table
//! wheelbase_m = 2.0
//! [controller]
//! kind = "tracking-smc"
//! [initial_pose]            # default: the trajectory's start
//! x = 1.0
//! y = 9.0
//! theta = 0.3927
//! [noise]
//! variance = 0.05
//! ```
//! See the files under `crates/cybercar-sim/scenarios/` for every table.
//!
//! Names: a `*Config` is one component's configuration (a law, the car, the AGV, the actuators,
//! the noise, the metrics); a `*Spec` describes what to run (the path to plan, the initial pose,
//! a reference signal, a disturbance, the choice of controller).

use serde::{Deserialize, Serialize};

use crate::actuators::ActuatorConfig;
use crate::error::{positive, SimError};
use crate::noise::NoiseConfig;
use crate::plants::agv::{AgvConfig, Wheel};
use crate::plants::bicycle::DEFAULT_WHEELBASE_M;
use crate::range;
use crate::ranges::{
    check_all, documented, markdown_table, Field, FieldRange, Range, Ranged, MAX_COORD_M,
    MAX_HEADING_RAD, MAX_TIME_S, MAX_WAYPOINTS,
};

mod locate;
mod waypoint;
use waypoint::waypoint_list;
pub use waypoint::PathWaypoint;

/// Most control steps one run may take (duration / period_s): 2e7, i.e. 5.5 h at 1 ms. Bounds the
/// preallocated AGV error history (16 bytes a step, <= 320 MB) and the run time.
pub const MAX_STEPS: u64 = 20_000_000;

/// One simulated run, as read from TOML.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (printed and logged).
    pub name: String,
    /// One line saying what the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Control period T, s (default 0.001: 1 kHz).
    #[serde(default = "default_period")]
    pub period_s: f64,
    /// Integration sub-steps per control period (default 1).
    #[serde(default = "default_one")]
    pub substeps: usize,
    /// Simulated time, s. Default: the trajectory's duration plus 5 s (car, cascade), 15 s (AGV).
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// Seed of the noise generators.
    #[serde(default)]
    pub seed: u64,
    /// Keep every n-th control step in the log (1: all). Metrics always use every step.
    #[serde(default = "default_one")]
    pub log_decimation: usize,
    /// The planned path (car and cascade scenarios).
    #[serde(default)]
    pub path: Option<PathSpec>,
    /// Velocity and direction-angle references (AGV scenarios without a path).
    #[serde(default)]
    pub reference: Option<AgvReferenceSpec>,
    /// The cybercar (kinematic bicycle with actuators).
    #[serde(default)]
    pub car: Option<CarConfig>,
    /// The differential-drive AGV.
    #[serde(default)]
    pub agv: Option<AgvConfig>,
    /// The controller and its gains.
    pub controller: ControllerSpec,
    /// Initial pose; default: the trajectory's start (car, cascade) or the origin (AGV).
    #[serde(default)]
    pub initial_pose: Option<PoseSpec>,
    /// Input disturbance and measurement noise.
    #[serde(default)]
    pub noise: NoiseConfig,
    /// Disturbance torques on the AGV's wheels.
    #[serde(default)]
    pub disturbances: Vec<DisturbanceSpec>,
    /// Load changes of the AGV.
    #[serde(default)]
    pub loads: Vec<LoadChange>,
    /// Options of the metrics.
    #[serde(default)]
    pub metrics: MetricsConfig,
}

impl Ranged for Scenario {
    const RANGES: &'static [FieldRange<Self>] = &[
        range!(period_s => 1e-5, 1.0, "s"),
        range!(substeps => 1.0, 1000.0, ""),
        range!(duration_s => 1e-5, MAX_TIME_S, "s"),
        range!(log_decimation => 1.0, 1e6, ""),
    ];
}

fn default_period() -> f64 {
    1e-3
}
fn default_one() -> usize {
    1
}

/// A planar pose in the scenario file: m, m, rad.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad.
    pub theta: f64,
}

impl Ranged for PoseSpec {
    const RANGES: &'static [FieldRange<Self>] = &[
        range!(x => -MAX_COORD_M, MAX_COORD_M, "m"),
        range!(y => -MAX_COORD_M, MAX_COORD_M, "m"),
        range!(theta => -MAX_HEADING_RAD, MAX_HEADING_RAD, "rad"),
    ];
}

/// The path to plan a trajectory through.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PathSpec {
    /// A built-in waypoint set: `"solea"` (Fig. 2 with the reference file's corrections), or
    /// one of [`crate::paths`] (`rounded-rectangle`, `chicane`, `campus-loop`).
    #[serde(default)]
    pub builtin: Option<String>,
    /// Own waypoints, `[x m, y m, theta rad]` or `[x m, y m]` (the planner chooses the heading,
    /// [`cybercar_core::planner::headings`]), or inline tables `{ x, y, theta, stop, dwell_s,
    /// name, speed_max }` for stops and speed zones ([`cybercar_core::planner::route`]).
    #[serde(default, deserialize_with = "waypoint_list")]
    pub waypoints: Option<Vec<PathWaypoint>>,
    /// A GeoJSON route file ([`crate::geo`]; docs/routes.md), relative to the scenario file
    /// (made so when [`Scenario::load`] reads one) or else to the working directory.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub waypoints_file: Option<String>,
    /// Origin of a geographic route's east-north-up frame, `[latitude deg, longitude deg]`
    /// (WGS84); default: the route's first position. Only with `waypoints_file` or a geographic
    /// `builtin` (`campus-shuttle`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub origin: Option<[f64; 2]>,
    /// Planner objective: `"paper"` (default, Table 2's loop), `"min-time"` or
    /// `"peaks-only"` (comparison only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<String>,
    /// Whole-trip aw target (paper) or bound (min-time), m/s^2 (> 0; default 0.28).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aw_total_target: Option<f64>,
    /// Top speed, m/s (> 0; default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_max: Option<f64>,
    /// Largest |jerk|, m/s^3 (> 0; default none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jerk_max: Option<f64>,
    /// Largest steering angle, rad (default 1.0): a path whose curvature exceeds
    /// tan(steering_max) / car.wheelbase_m is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steering_max: Option<f64>,
    /// Speed at the first waypoint, m/s (default 0: at rest; range of
    /// [`cybercar_core::planner::START_RANGES`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_speed: Option<f64>,
    /// dv/dt at the first waypoint, m/s^2 (default 0; range of
    /// [`cybercar_core::planner::START_RANGES`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start_accel: Option<f64>,
}

impl PathSpec {
    /// Checks the table of a scenario that plans it: its planner options, and exactly one of
    /// `builtin` (a known name) or `waypoints` (at least two; their ranges are
    /// [`PathSpec::WAYPOINT_RANGES`]).
    fn validate(&self) -> Result<(), SimError> {
        self.planner_config(cybercar_core::planner::PlannerConfig::default())?;
        match (&self.builtin, &self.waypoints, &self.waypoints_file) {
            (Some(b), None, None) => {
                crate::paths::builtin_path(b)?;
            }
            (None, Some(w), None) => {
                if w.len() < 2 {
                    return Err(SimError::invalid(
                        "path.waypoints",
                        "needs at least two waypoints",
                    ));
                }
            }
            (None, None, Some(_)) => {}
            _ => {
                return Err(SimError::invalid(
                    "path",
                    "give one of `builtin`, `waypoints` or `waypoints_file`",
                ))
            }
        }
        let geo = self.geo_route()?;
        if self.origin.is_some() && geo.is_none() {
            return Err(SimError::invalid(
                "path.origin",
                "applies to a geographic route (`waypoints_file` or builtin `campus-shuttle`) only",
            ));
        }
        if let Some(route) = geo {
            if route.waypoints.len() > MAX_WAYPOINTS {
                return Err(SimError::invalid(
                    "path.waypoints_file",
                    format!(
                        "{} waypoints, at most {MAX_WAYPOINTS}",
                        route.waypoints.len()
                    ),
                ));
            }
            for (i, w) in route.waypoints.iter().enumerate() {
                check_all(
                    PathSpec::WAYPOINT_RANGES,
                    &PathWaypoint {
                        dwell_s: Some(w.dwell_s),
                        ..PathWaypoint::at(w.x, w.y)
                    },
                    &format!("path.waypoints_file: waypoint {i} (m from the origin)"),
                )?;
            }
        }
        Ok(())
    }

    /// The geographic route of this path, in the frame of `origin`: the GeoJSON file of
    /// `waypoints_file`, or a geographic built-in's; `None` for metric waypoints. Errors name
    /// `path.waypoints_file` (or `path.origin`) and say what is wrong, one line.
    pub fn geo_route(&self) -> Result<Option<crate::geo::GeoRoute>, SimError> {
        let origin = self
            .origin
            .map(|[lat, lon]| crate::geo::GeoOrigin::new(lat, lon))
            .transpose()
            .map_err(|e| SimError::invalid("path.origin", e.to_string()))?;
        if let Some(file) = &self.waypoints_file {
            return crate::geo::read(std::path::Path::new(file), origin)
                .map(Some)
                .map_err(|e| SimError::invalid("path.waypoints_file", e.to_string()));
        }
        match &self.builtin {
            Some(b) => crate::paths::builtin_route(b, origin),
            None => Ok(None),
        }
    }

    /// The ranges of one waypoint `[x m, y m, theta rad]` of [`PathSpec::waypoints`] (its errors
    /// name the waypoint, e.g. `path.waypoints[3]`).
    pub const WAYPOINT_RANGES: &'static [FieldRange<PathWaypoint>] = &[
        FieldRange {
            label: " x, y",
            range: Range::new(-MAX_COORD_M, MAX_COORD_M, "m"),
            fields: &[
                Field {
                    key: "",
                    get: |w| Some(w.x),
                },
                Field {
                    key: "",
                    get: |w| Some(w.y),
                },
            ],
        },
        FieldRange {
            label: " theta",
            range: Range::new(-MAX_HEADING_RAD, MAX_HEADING_RAD, "rad"),
            fields: &[Field {
                key: "",
                get: |w| w.theta,
            }],
        },
        FieldRange {
            label: ".dwell_s",
            range: Range::new(0.0, MAX_TIME_S, "s"),
            fields: &[Field {
                key: ".dwell_s",
                get: |w| w.dwell_s,
            }],
        },
        FieldRange {
            label: ".speed_max",
            range: Range::new(cybercar_core::planner::route::MIN_ZONE_SPEED, 100.0, "m/s"),
            fields: &[Field {
                key: ".speed_max",
                get: |w| w.speed_max,
            }],
        },
    ];

    /// The planner settings this table asks for, on top of `base`; every option checked, the
    /// error naming it (`path.objective`, `path.aw_total_target`, ...).
    pub fn planner_config(
        &self,
        base: cybercar_core::planner::PlannerConfig,
    ) -> Result<cybercar_core::planner::PlannerConfig, SimError> {
        use cybercar_core::planner::Objective;
        let mut cfg = base;
        if let Some(name) = &self.objective {
            cfg.objective = Objective::from_name(name).ok_or_else(|| {
                SimError::invalid(
                    "path.objective",
                    format!("unknown objective `{name}` (known: paper, min-time, peaks-only)"),
                )
            })?;
        }
        if let Some(v) = self.aw_total_target {
            cfg.aw_total_target = positive("path.aw_total_target", v)?;
        }
        if let Some(v) = self.speed_max {
            cfg.speed_max = positive("path.speed_max", v)?;
        }
        if let Some(v) = self.jerk_max {
            cfg.jerk_max = positive("path.jerk_max", v)?;
        }
        if let Some(v) = self.steering_max {
            cfg.steering_max = positive("path.steering_max", v)?;
        }
        if let Some(v) = self.start_speed {
            cfg.start_speed = v;
        }
        if let Some(v) = self.start_accel {
            cfg.start_accel = v;
        }
        // The planner's documented ranges, each error named as the table's key.
        cfg.validate().map_err(|e| match e {
            cybercar_core::error::PlanError::InvalidConfig { field } => {
                let name = if field == "wheelbase" {
                    "car.wheelbase_m".to_string()
                } else {
                    format!("path.{field}")
                };
                let range = cybercar_core::planner::PlannerConfig::range_of(field)
                    .map(|r| format!(" [{:e}, {:e}] {}", r.lo, r.hi, r.unit))
                    .unwrap_or_default();
                SimError::invalid(name, format!("outside the planner's range{range}"))
            }
            other => SimError::invalid("path", other.to_string()),
        })?;
        Ok(cfg)
    }
}

/// The cybercar: wheelbase and actuators (defaults: Eq. 36 and the documented wheelbase).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CarConfig {
    /// Wheelbase l, m (default 2.0, see [`DEFAULT_WHEELBASE_M`]).
    pub wheelbase_m: f64,
    /// Steering damping ratio D.
    pub steering_damping: f64,
    /// Steering natural frequency, rad/s.
    pub steering_natural_frequency_rad_s: f64,
    /// Steering limit, rad.
    pub steering_limit_rad: f64,
    /// Speed-loop time constant, s.
    pub speed_time_constant_s: f64,
    /// Speed command limit, m/s.
    pub speed_limit_m_s: f64,
}

impl Ranged for CarConfig {
    const RANGES: &'static [FieldRange<Self>] = &[
        range!(wheelbase_m => 0.1, 20.0, "m"),
        range!(steering_damping => 0.05, 20.0, ""),
        range!(steering_natural_frequency_rad_s => 0.1, 1000.0, "rad/s"),
        range!(steering_limit_rad => 0.01, 1.5, "rad"),
        range!(speed_time_constant_s => 1e-3, 100.0, "s"),
        range!(speed_limit_m_s => 0.01, 100.0, "m/s"),
    ];
}

impl Default for CarConfig {
    fn default() -> Self {
        let a = ActuatorConfig::default();
        CarConfig {
            wheelbase_m: DEFAULT_WHEELBASE_M,
            steering_damping: a.steering_damping,
            steering_natural_frequency_rad_s: a.steering_natural_frequency_rad_s,
            steering_limit_rad: a.steering_limit_rad,
            speed_time_constant_s: a.speed_time_constant_s,
            speed_limit_m_s: a.speed_limit_m_s,
        }
    }
}

impl CarConfig {
    /// The actuator part.
    pub fn actuators(&self) -> ActuatorConfig {
        ActuatorConfig {
            steering_damping: self.steering_damping,
            steering_natural_frequency_rad_s: self.steering_natural_frequency_rad_s,
            steering_limit_rad: self.steering_limit_rad,
            speed_time_constant_s: self.speed_time_constant_s,
            speed_limit_m_s: self.speed_limit_m_s,
        }
    }
}

pub use crate::controller::{AgvSmcConfig, CascadeConfig, ControllerSpec, CONTROLLER_KINDS};

pub use crate::signals::{AgvReferenceSpec, SignalKind, SignalSpec};

/// A signal's offset and amplitude are in its reference's unit, so their ranges are declared
/// per reference; its period and start share one range.
impl Ranged for AgvReferenceSpec {
    const RANGES: &'static [FieldRange<Self>] = &[
        range!(velocity.offset => -20.0, 20.0, "m/s"),
        range!(velocity.amplitude => -20.0, 20.0, "m/s"),
        range!(direction.offset => -MAX_HEADING_RAD, MAX_HEADING_RAD, "rad"),
        range!(direction.amplitude => -100.0, 100.0, "rad"),
        range!("*.period_s": velocity.period_s, direction.period_s => 1e-2, MAX_TIME_S, "s"),
        range!("*.start_s": velocity.start_s, direction.start_s => 0.0, MAX_TIME_S, "s"),
    ];
}

/// Shape of a disturbance torque.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DisturbanceKind {
    /// Constant from `start_s` on.
    Step,
    /// Constant for `duration_s` from `start_s`.
    Pulse,
}

/// A disturbance torque at the wheel(s), N m, opposing positive wheel rotation.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Step or pulse.
    pub kind: DisturbanceKind,
    /// Onset, s.
    pub start_s: f64,
    /// Length of a pulse, s.
    #[serde(default)]
    pub duration_s: f64,
    /// Torque at the wheel, N m.
    pub torque_nm: f64,
    /// Which wheel.
    pub wheel: Wheel,
}

impl Ranged for DisturbanceSpec {
    const RANGES: &'static [FieldRange<Self>] = &[
        range!(start_s => 0.0, MAX_TIME_S, "s"),
        range!(duration_s => 0.0, MAX_TIME_S, "s"),
        range!(torque_nm => -1e4, 1e4, "N m"),
    ];
}

impl DisturbanceSpec {
    /// The disturbance torques (right, left) at `t` s.
    #[inline]
    pub fn torque_at(&self, t: f64) -> (f64, f64) {
        let on = t >= self.start_s
            && (self.kind == DisturbanceKind::Step || t < self.start_s + self.duration_s);
        if !on {
            return (0.0, 0.0);
        }
        let tq = self.torque_nm;
        match self.wheel {
            Wheel::Right => (tq, 0.0),
            Wheel::Left => (0.0, tq),
            Wheel::Both => (tq, tq),
        }
    }

    /// When its effect ends, s (infinity for a step).
    pub fn end_s(&self) -> f64 {
        match self.kind {
            DisturbanceKind::Step => f64::INFINITY,
            DisturbanceKind::Pulse => self.start_s + self.duration_s,
        }
    }
}

/// The AGV's total mass changes to `mass_kg` at `time_s`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadChange {
    /// When, s.
    pub time_s: f64,
    /// New total mass, kg.
    pub mass_kg: f64,
}

impl Ranged for LoadChange {
    const RANGES: &'static [FieldRange<Self>] = &[
        range!(time_s => 0.0, MAX_TIME_S, "s"),
        range!(mass_kg => 0.1, 1e5, "kg"),
    ];
}

/// Options of the metrics.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MetricsConfig {
    /// Position band for "converged", m (|x_e| and |y_e| below it from then on).
    pub converge_position_m: f64,
    /// Velocity band for "converged" (AGV), m/s.
    pub converge_velocity_m_s: f64,
    /// Direction band for "converged" (AGV), rad.
    pub converge_direction_rad: f64,
    /// Car runs: let the r.m.s. rows also cover the rest appended after the trajectory's end (the
    /// default duration adds 5 s at standstill, which lowers every r.m.s. by about 2 %). Default
    /// false: the r.m.s. values cover the trajectory's own duration, as the paper's Table 4 is
    /// read here; the metric `rms_window_s` says how long the window was. Maxima, time to
    /// converge, chattering and the AGV runs (no rest tail) always cover the whole run.
    pub include_rest_tail: bool,
}

impl Ranged for MetricsConfig {
    const RANGES: &'static [FieldRange<Self>] = &[range!(
        "converge_*": converge_position_m, converge_velocity_m_s, converge_direction_rad
            => 1e-9, 1e3, "m, m/s, rad"
    )];
}

impl Default for MetricsConfig {
    fn default() -> Self {
        MetricsConfig {
            converge_position_m: 0.05,
            converge_velocity_m_s: 0.02,
            converge_direction_rad: 0.02,
            include_rest_tail: false,
        }
    }
}

/// Built-in scenarios: name, TOML text.
const BUILTINS: &[(&str, &str)] = &[
    ("solea-a", include_str!("../scenarios/solea-a.toml")),
    ("solea-b", include_str!("../scenarios/solea-b.toml")),
    ("solea-c", include_str!("../scenarios/solea-c.toml")),
    ("solea-d", include_str!("../scenarios/solea-d.toml")),
    ("solea-e", include_str!("../scenarios/solea-e.toml")),
    ("solea-f", include_str!("../scenarios/solea-f.toml")),
    ("solea-d-ff", include_str!("../scenarios/solea-d-ff.toml")),
    ("solea-e-ff", include_str!("../scenarios/solea-e-ff.toml")),
    ("solea-f-ff", include_str!("../scenarios/solea-f-ff.toml")),
    ("solea-g", include_str!("../scenarios/solea-g.toml")),
    (
        "solea-a-fast",
        include_str!("../scenarios/solea-a-fast.toml"),
    ),
    ("soysal-fig5", include_str!("../scenarios/soysal-fig5.toml")),
    ("soysal-fig6", include_str!("../scenarios/soysal-fig6.toml")),
    ("soysal-fig7", include_str!("../scenarios/soysal-fig7.toml")),
    ("soysal-fig8", include_str!("../scenarios/soysal-fig8.toml")),
    ("agv-cascade", include_str!("../scenarios/agv-cascade.toml")),
    (
        "campus-shuttle",
        include_str!("../scenarios/campus-shuttle.toml"),
    ),
    ("agv-dock", include_str!("../scenarios/agv-dock.toml")),
    (
        "parallel-park",
        include_str!("../scenarios/parallel-park.toml"),
    ),
    (
        "three-point-turn",
        include_str!("../scenarios/three-point-turn.toml"),
    ),
];

/// Names of the built-in scenarios, in `cybercar list` order.
pub fn builtin_names() -> impl Iterator<Item = &'static str> {
    BUILTINS.iter().map(|(n, _)| *n)
}

/// The TOML text of a built-in scenario.
pub fn builtin_source(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|(n, _)| *n == name).map(|(_, s)| *s)
}

impl Scenario {
    /// Parses and validates TOML; `origin` (a path or built-in name) goes into error messages.
    /// A relative `[path] waypoints_file` is read from the working directory.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, SimError> {
        Scenario::from_toml_in(text, origin, None)
    }

    /// As [`Scenario::from_toml`], with a relative `[path] waypoints_file` taken relative to
    /// `dir` (the scenario file's directory) and rewritten so.
    pub fn from_toml_in(
        text: &str,
        origin: &str,
        dir: Option<&std::path::Path>,
    ) -> Result<Self, SimError> {
        let mut s: Scenario = toml::from_str(text).map_err(|e| SimError::Parse {
            origin: origin.to_string(),
            message: locate::parse_message(&e, text),
            source: Some(Box::new(e)),
        })?;
        if let (Some(dir), Some(file)) =
            (dir, s.path.as_mut().and_then(|p| p.waypoints_file.as_mut()))
        {
            if std::path::Path::new(file.as_str()).is_relative() {
                *file = dir.join(file.as_str()).display().to_string();
            }
        }
        s.validate().map_err(|e| match e {
            SimError::InvalidParameter { name, reason } => {
                let reason = match locate::parameter_line(text, &name) {
                    Some(line) => format!("{reason} ({origin}, line {line})"),
                    None => format!("{reason} ({origin})"),
                };
                SimError::InvalidParameter { name, reason }
            }
            other => other,
        })?;
        Ok(s)
    }

    /// A built-in scenario by name.
    pub fn builtin(name: &str) -> Result<Self, SimError> {
        let text =
            builtin_source(name).ok_or_else(|| SimError::UnknownScenario(name.to_string()))?;
        Scenario::from_toml(text, name)
    }

    /// A built-in name, or else a path to a TOML file.
    pub fn load(name_or_path: &str) -> Result<Self, SimError> {
        if builtin_source(name_or_path).is_some() {
            return Scenario::builtin(name_or_path);
        }
        let path = std::path::Path::new(name_or_path);
        if !path.exists() {
            return Err(SimError::UnknownScenario(name_or_path.to_string()));
        }
        let text = crate::input_file::read_bounded(path).map_err(|e| SimError::Io {
            path: name_or_path.to_string(),
            source: std::sync::Arc::new(e),
        })?;
        Scenario::from_toml_in(&text, name_or_path, path.parent())
    }

    /// Whether this scenario drives the AGV.
    pub fn is_agv(&self) -> bool {
        self.agv.is_some()
    }

    /// Checks the parts that serde cannot (ranges, combinations); errors name the field.
    pub fn validate(&self) -> Result<(), SimError> {
        // Every number with a declared range first: what follows may divide by them.
        self.validate_ranges()?;
        if let Some(d) = self.duration_s {
            if d / self.period_s > MAX_STEPS as f64 {
                return Err(SimError::invalid(
                    "duration_s",
                    format!("more than {MAX_STEPS} control steps of period_s"),
                ));
            }
        }
        match (&self.car, &self.agv) {
            (Some(_), Some(_)) => {
                return Err(SimError::invalid(
                    "car / agv",
                    "give exactly one vehicle table, not both",
                ))
            }
            (None, None) => {
                return Err(SimError::invalid("car / agv", "a vehicle table is missing"))
            }
            _ => {}
        }
        let kind = self.controller.kind();
        if self.car.is_some() && self.controller.is_agv_law() {
            return Err(SimError::invalid(
                "controller.kind",
                format!(
                    "{kind} drives the AGV; a [car] scenario needs one of {}",
                    crate::controller::CAR_LAW_KINDS.join(", ")
                ),
            ));
        }
        if self.agv.is_some() && !self.controller.is_agv_law() {
            let agv: Vec<&str> = CONTROLLER_KINDS
                .iter()
                .copied()
                .filter(|k| !crate::controller::CAR_LAW_KINDS.contains(k))
                .collect();
            return Err(SimError::invalid(
                "controller.kind",
                format!(
                    "{kind} drives the car; an [agv] scenario needs one of {}",
                    agv.join(", ")
                ),
            ));
        }
        match (self.needs_path(), &self.path, &self.reference) {
            (true, None, _) => {
                return Err(SimError::invalid(
                    "path",
                    "this scenario needs a [path] table",
                ))
            }
            (true, Some(_), Some(_)) => {
                return Err(SimError::invalid(
                    "reference",
                    "this scenario follows its planned [path]; a [reference] is used only by AGV \
                     scenarios without a path: remove it",
                ))
            }
            (true, Some(p), None) => p.validate()?,
            (false, Some(_), _) => {
                return Err(SimError::invalid(
                    "path",
                    "this AGV scenario is driven by its [reference]; a [path] is used only by \
                     car scenarios and the cascade: remove it",
                ))
            }
            (false, None, None) => {
                return Err(SimError::invalid(
                    "reference",
                    "this AGV scenario needs a [reference] table",
                ))
            }
            (false, None, Some(_)) => {}
        }
        self.validate_controller()?;
        if (self.car.is_some()) && (!self.disturbances.is_empty() || !self.loads.is_empty()) {
            return Err(SimError::invalid(
                "disturbances / loads",
                "torque disturbances and load changes apply to the AGV only",
            ));
        }
        Ok(())
    }

    /// Whether this scenario follows a planned trajectory (a car law or the cascade, as its
    /// controller says): such a scenario needs a `[path]` and takes no `[reference]`; any other
    /// (an AGV law on Soysal's references) needs a `[reference]` and takes no `[path]`. Every
    /// check of which of the two tables a scenario uses asks this.
    pub fn needs_path(&self) -> bool {
        self.controller.reads_path()
    }

    /// Checks every declared range ([`Ranged`]) of the tables present, controller gains excepted
    /// (the core configs check those), and the waypoint count; errors name the field, its value
    /// and its range. Part of [`Scenario::validate`].
    pub fn validate_ranges(&self) -> Result<(), SimError> {
        self.check_ranges("")?;
        if let Some(p) = &self.initial_pose {
            p.check_ranges("initial_pose.")?;
        }
        if let Some(w) = self.path.as_ref().and_then(|p| p.waypoints.as_ref()) {
            if w.len() > MAX_WAYPOINTS {
                return Err(SimError::invalid(
                    "path.waypoints",
                    format!("{} waypoints, at most {MAX_WAYPOINTS}", w.len()),
                ));
            }
            for (i, q) in w.iter().enumerate() {
                check_all(
                    PathSpec::WAYPOINT_RANGES,
                    q,
                    &format!("path.waypoints[{i}]"),
                )?;
            }
        }
        if let Some(c) = &self.car {
            c.check_ranges("car.")?;
        }
        if let Some(a) = &self.agv {
            a.check_ranges("agv.")?;
        }
        if let Some(r) = &self.reference {
            r.check_ranges("reference.")?;
        }
        self.noise.check_ranges("noise.")?;
        for (i, d) in self.disturbances.iter().enumerate() {
            d.check_ranges(&format!("disturbances[{i}]."))?;
        }
        for (i, l) in self.loads.iter().enumerate() {
            l.check_ranges(&format!("loads[{i}]."))?;
        }
        self.metrics.check_ranges("metrics.")
    }

    /// The range table of `docs/scenarios.md` (markdown): every [`Ranged`] table's rows under
    /// its prefix, in the order [`Scenario::validate_ranges`] checks them.
    pub fn range_table() -> String {
        markdown_table(&Scenario::range_rows())
    }

    /// The rows of [`Scenario::range_table`]: dotted label and range.
    fn range_rows() -> Vec<(String, Range)> {
        [
            documented("", Scenario::RANGES),
            documented("initial_pose.", PoseSpec::RANGES),
            documented("path.waypoints[i]", PathSpec::WAYPOINT_RANGES),
            documented("car.", CarConfig::RANGES),
            documented("agv.", AgvConfig::RANGES),
            documented("reference.", AgvReferenceSpec::RANGES),
            documented("noise.", NoiseConfig::RANGES),
            documented("disturbances[i].", DisturbanceSpec::RANGES),
            documented("loads[i].", LoadChange::RANGES),
            documented("metrics.", MetricsConfig::RANGES),
        ]
        .concat()
    }
}

impl Scenario {
    /// The controller's checks: its own configuration (errors named `controller.<key>`), and a
    /// car law's wheelbase against the car's.
    fn validate_controller(&self) -> Result<(), SimError> {
        self.controller.validate()?;
        if let (Some(wheelbase), Some(car)) = (self.controller.wheelbase(), &self.car) {
            if wheelbase != car.wheelbase_m {
                return Err(SimError::invalid(
                    "controller.wheelbase",
                    format!(
                        "the controller's model of the car ({} m) differs from car.wheelbase_m ({} m); set both",
                        wheelbase, car.wheelbase_m
                    ),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_parses_and_validates() {
        for name in builtin_names() {
            let s = Scenario::builtin(name).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(s.name, name);
        }
        assert_eq!(builtin_names().count(), 20);
    }

    #[test]
    fn unknown_field_is_reported_with_its_name_and_line() {
        let text = "name = \"x\"\n[path]\nbuiltin = \"solea\"\n[car]\nwheelbase = 2.0\n[controller]\nkind = \"tracking-smc\"\n";
        let e = Scenario::from_toml(text, "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("wheelbase") && e.contains("line 5"), "{e}");
        assert!(e.contains("bad.toml"), "{e}");
    }

    #[test]
    fn wrong_type_is_reported_with_its_field_and_line() {
        let text = "name = \"x\"\nperiod_s = \"fast\"\n[controller]\nkind = \"cmsmc\"\n";
        let e = Scenario::from_toml(text, "t").unwrap_err().to_string();
        assert!(
            e.contains("line 2, column 12") && e.contains("`period_s`"),
            "{e}"
        );
    }

    #[test]
    fn unknown_controller_kind_names_the_choices() {
        let text =
            "name = \"x\"\n[car]\n[path]\nbuiltin = \"solea\"\n[controller]\nkind = \"pid\"\n";
        let e = Scenario::from_toml(text, "t").unwrap_err().to_string();
        assert!(e.contains("line 6") && e.contains("tracking-smc"), "{e}");
    }

    #[test]
    fn semantic_errors_name_the_field() {
        let base = builtin_source("solea-a").unwrap();
        let bad = base.replace("period_s = 0.001", "period_s = -1.0");
        let e = Scenario::from_toml(&bad, "t").unwrap_err().to_string();
        assert!(
            e.contains("`period_s`")
                && e.contains("-1e0 is outside its range [1e-5, 1e0] s")
                && e.contains("t, line 4"),
            "{e}"
        );
        let bad = base.replace("limits = { steering_max = 1.0 }", "");
        let bad = bad.replace("kind = \"tracking-smc\"", "kind = \"cmsmc\"");
        let e = Scenario::from_toml(&bad, "t").unwrap_err().to_string();
        assert!(e.contains("controller.kind"), "{e}");
    }

    /// A car and an AGV scenario with `[controller]` holding only `kind`.
    fn kind_only(kind: &str) -> String {
        // A [path] only where the law uses one (car laws and the cascade): an unused section is
        // an error.
        let path = "[path]\nbuiltin = \"solea\"\n";
        let vehicle = if kind == "cascade" {
            format!("{path}[agv]\n")
        } else if ControllerSpec::default_for(kind).unwrap().is_agv_law() {
            "[agv]\n[reference]\nvelocity = { kind = \"constant\", offset = 0.3 }\ndirection = { kind = \"constant\" }\n".to_string()
        } else {
            format!("{path}[car]\n")
        };
        format!("name = \"k\"\n{vehicle}[controller]\nkind = \"{kind}\"\n")
    }

    #[test]
    fn every_kind_runs_from_only_its_kind_with_its_default_configuration() {
        for kind in CONTROLLER_KINDS {
            let mut s = Scenario::from_toml(&kind_only(kind), "t")
                .unwrap_or_else(|e| panic!("{kind}: {e}"));
            assert_eq!(s.controller.kind(), *kind);
            assert_eq!(
                Some(s.controller),
                ControllerSpec::default_for(kind),
                "{kind}"
            );
            // Two seconds of the run: the law builds and steps to finite metrics.
            s.duration_s = Some(2.0);
            let log = crate::runner::run(&s).unwrap_or_else(|e| panic!("{kind}: {e}"));
            assert!(
                log.metrics.values().flatten().all(|v| v.is_finite()),
                "{kind}"
            );
            let terms = log.channel("/controller").expect("terms logged");
            assert!(!terms.fields.is_empty(), "{kind}");
            assert!(
                terms.data.iter().all(|c| c.len() == log.time.len()),
                "{kind}"
            );
        }
    }

    #[test]
    fn a_key_of_another_law_is_an_error_with_its_line() {
        // `k2` is the tracking law's, not path following's (whose slope is `k`).
        let text = kind_only("path-following-smc") + "k0 = 0.05\nk2 = 0.5\n";
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(
            e.contains("line 8, column 1") && e.contains("`k2`") && e.contains("`k`"),
            "{e}"
        );
        // In an inline table: the column of the key (1-based: "gains1 = { q = 1, p = 1, " is 25).
        let text = kind_only("tracking-smc") + "gains1 = { q = 1, p = 1, pp = 2.0 }\n";
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(e.contains("line 7, column 26") && e.contains("`pp`"), "{e}");
        // A mistyped value names its key.
        let text = kind_only("tracking-smc") + "k1 = \"fast\"\n";
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(e.contains("line 7") && e.contains("`k1`"), "{e}");
        // An inline [controller] table, a nested key of a dotted one, an unknown law.
        let text = "name = \"k\"\ncontroller = { kind = \"tracking-smc\", k2 = 0.5, kk = 1 }\n\
                    [path]\nbuiltin = \"solea\"\n[car]\n";
        let e = Scenario::from_toml(text, "t").unwrap_err().to_string();
        assert!(e.contains("line 2, column 49") && e.contains("`kk`"), "{e}");
        let text = kind_only("tracking-smc") + "limits.steering_maxx = 1.0\n";
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(
            e.contains("line 7, column 8") && e.contains("`steering_maxx`"),
            "{e}"
        );
        let text = kind_only("tracking-smc").replace("tracking-smc", "pid");
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(e.contains("line 6, column 8") && e.contains("`pid`"), "{e}");
    }

    #[test]
    fn controller_ranges_name_the_key_and_its_line() {
        let text = kind_only("tracking-smc") + "k1 = -1.0\n";
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(
            e.contains("`controller.k1`") && e.contains("t, line 7"),
            "{e}"
        );
        let text = kind_only("cmsmc") + "rho = [0.05, 0.0]\n";
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(e.contains("`controller.rho[1]`"), "{e}");
    }

    #[test]
    fn a_waypoint_is_two_or_three_numbers_and_a_missing_heading_is_chosen() {
        let base = builtin_source("solea-a").unwrap();
        for bad in [
            "[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0, 1.0]]",
            "[[0.0], [10.0, 0.0, 0.0]]",
        ] {
            let text = base.replace("builtin = \"solea\"", &format!("waypoints = {bad}"));
            let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
            assert!(e.contains("[x m, y m]") && e.contains("line"), "{e}");
        }
        // Headings left out at the ends, pinned in the middle: posed by the planner's rule.
        let mixed = base.replace(
            "builtin = \"solea\"",
            "waypoints = [[0.0, 0.0], [20.0, 0.0, 0.3], [40.0, 10.0]]",
        );
        let sc = Scenario::from_toml(&mixed, "t").expect("two or three numbers a waypoint");
        let w = sc.path.as_ref().unwrap().waypoints.clone().unwrap();
        assert_eq!(w[0], PathWaypoint::at(0.0, 0.0));
        assert_eq!(w[1], PathWaypoint::posed(20.0, 0.0, 0.3));
        let plan = crate::plan::Plan::for_scenario(&sc).unwrap().unwrap();
        let posed = plan.waypoints();
        // The first heading is its chord's (along +x), the last its chord's, the pinned kept.
        assert_eq!(posed[0][2], 0.0);
        assert_eq!(posed[1][2], 0.3);
        assert!((posed[2][2] - 10.0f64.atan2(20.0)).abs() < 1e-15);
        // The scenario serialises back to the same two- and three-number arrays.
        let again: Scenario = toml::from_str(&toml::to_string(&sc).unwrap()).unwrap();
        assert_eq!(again.path.unwrap().waypoints.unwrap(), w);
    }

    #[test]
    fn a_reversing_waypoint_is_a_table_and_plans_a_reverse_leg() {
        let base = builtin_source("solea-a").unwrap();
        let text = base.replace(
            "builtin = \"solea\"",
            "waypoints = [{ x = 12.0, y = 3.0, theta = 0.0, reverse = true }, [0.0, 0.0, 0.0]]",
        );
        let sc = Scenario::from_toml(&text, "t").expect("a table waypoint");
        let w = sc.path.as_ref().unwrap().waypoints.clone().unwrap();
        assert!(w[0].reverse == Some(true) && w[1].reverse.is_none());
        let plan = crate::plan::Plan::for_scenario(&sc).unwrap().unwrap();
        let mid = plan.sample(0.5 * plan.duration());
        assert!(mid.v < 0.0 && mid.gear == cybercar_core::Gear::Reverse);
        // The reported waypoints carry the body heading.
        assert_eq!(plan.waypoints()[0], [12.0, 3.0, 0.0]);
        let again: Scenario = toml::from_str(&toml::to_string(&sc).unwrap()).unwrap();
        assert_eq!(again.path.unwrap().waypoints.unwrap(), w);
        // Neither numbers nor a table: what a waypoint is, with the index.
        let text = base.replace("builtin = \"solea\"", "waypoints = [\"a\", [0.0, 0.0]]");
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(e.contains("waypoint 0"), "{e}");
        // Reverse on the last waypoint: an error naming it.
        let route = "[[0.0, 0.0, 0.0], { x = 8.0, y = 0.0, theta = 0.0, reverse = true }]";
        let text = base.replace("builtin = \"solea\"", &format!("waypoints = {route}"));
        let sc = Scenario::from_toml(&text, "t").unwrap();
        let e = crate::plan::Plan::for_scenario(&sc)
            .unwrap_err()
            .to_string();
        assert!(e.contains("waypoint 1 is the last and says reverse"), "{e}");
    }

    #[test]
    fn planner_options_outside_their_range_name_the_key_and_its_line() {
        let base = builtin_source("solea-a").unwrap();
        let bad = base.replace(
            "builtin = \"solea\"",
            "builtin = \"solea\"\nsteering_max = 2.0",
        );
        let e = Scenario::from_toml(&bad, "t").unwrap_err().to_string();
        assert!(
            e.contains("`path.steering_max`") && e.contains("1.5") && e.contains("t, line"),
            "{e}"
        );
    }

    #[test]
    fn the_controllers_wheelbase_must_be_the_cars() {
        let text = kind_only("polar-smc").replace("[car]\n", "[car]\nwheelbase_m = 2.5\n");
        let e = Scenario::from_toml(&text, "t").unwrap_err();
        assert!(
            matches!(&e, SimError::InvalidParameter { name, .. } if name == "controller.wheelbase"),
            "{e}"
        );
        let ok = text + "wheelbase = 2.5\n";
        assert!(Scenario::from_toml(&ok, "t").is_ok());
    }

    #[test]
    fn every_builtin_is_inside_its_ranges() {
        for name in builtin_names() {
            let sc = Scenario::builtin(name).unwrap();
            if let Err(e) = sc.validate_ranges() {
                panic!("{name}: {e}");
            }
        }
    }

    /// Every field of `rows` is found with its row's range, and no key is declared twice.
    fn assert_each_field_found<T: 'static>(rows: &[FieldRange<T>]) {
        let keys: Vec<&str> = rows
            .iter()
            .flat_map(|r| r.fields.iter().map(|f| f.key))
            .collect();
        for r in rows {
            for f in r.fields.iter().filter(|f| !f.key.is_empty()) {
                assert_eq!(crate::ranges::find(rows, f.key), r.range, "{}", f.key);
                assert_eq!(keys.iter().filter(|k| **k == f.key).count(), 1, "{}", f.key);
            }
        }
    }

    #[test]
    fn every_range_is_ordered_and_labelled_once() {
        let rows = Scenario::range_rows();
        assert_eq!(rows.len(), 45);
        for (i, (label, r)) in rows.iter().enumerate() {
            assert!(
                r.lo <= r.hi && r.lo.is_finite() && r.hi.is_finite(),
                "{label}"
            );
            assert!(rows[..i].iter().all(|(l, _)| l != label), "{label}");
        }
        assert_each_field_found(Scenario::RANGES);
        assert_each_field_found(PoseSpec::RANGES);
        assert_each_field_found(CarConfig::RANGES);
        assert_each_field_found(AgvConfig::RANGES);
        assert_each_field_found(AgvReferenceSpec::RANGES);
        assert_each_field_found(NoiseConfig::RANGES);
        assert_each_field_found(DisturbanceSpec::RANGES);
        assert_each_field_found(LoadChange::RANGES);
        assert_each_field_found(MetricsConfig::RANGES);
        assert_eq!(
            crate::range_of!(CarConfig, wheelbase_m),
            Range::new(0.1, 20.0, "m")
        );
        assert_eq!(crate::range_of!(Scenario, log_decimation).hi, 1e6);
        assert_eq!(
            crate::range_of!(AgvReferenceSpec, direction.period_s),
            Range::new(1e-2, MAX_TIME_S, "s")
        );
    }

    #[test]
    fn the_docs_list_every_range() {
        let docs = include_str!("../../../docs/scenarios.md");
        let table = Scenario::range_table();
        assert!(
            docs.contains(&table),
            "docs/scenarios.md's range table is stale:\n{table}"
        );
    }

    #[test]
    fn a_range_error_names_the_field_its_value_the_range_and_the_line() {
        let text = kind_only("cmsmc").replace("[agv]\n", "[agv]\nmass_kg = 1e300\n");
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(
            e.contains("`agv.mass_kg`") && e.contains("1e300") && e.contains("[1e-1, 1e5] kg"),
            "{e}"
        );
        assert!(e.contains("(t, line 3)"), "{e}");
        let text = kind_only("cmsmc")
            + "[[disturbances]]\nkind = \"step\"\nstart_s = 1.0\ntorque_nm = 2e4\nwheel = \"left\"\n";
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(
            e.contains("`disturbances[0].torque_nm`") && e.contains("(t, line 11)"),
            "{e}"
        );
    }

    #[test]
    fn a_path_if_and_only_if_the_scenario_follows_one() {
        let path = "[path]\nbuiltin = \"solea\"\n";
        let reference = "[reference]\nvelocity = { kind = \"constant\", offset = 0.3 }\n\
                         direction = { kind = \"constant\" }\n";
        let name = |text: &str| match Scenario::from_toml(text, "t") {
            Err(SimError::InvalidParameter { name, .. }) => name,
            other => panic!("{other:?}"),
        };
        // A car law without a path, or with a reference as well.
        let car = kind_only("tracking-smc");
        assert!(Scenario::from_toml(&car, "t").is_ok());
        assert_eq!(name(&car.replace(path, "")), "path");
        assert_eq!(name(&format!("{car}{reference}")), "reference");
        // An AGV law on its references: no path, and a reference it needs.
        let agv = kind_only("cmsmc");
        assert!(Scenario::from_toml(&agv, "t").is_ok());
        assert_eq!(name(&format!("{agv}{path}")), "path");
        let bare = agv.replace(reference, "");
        assert_ne!(bare, agv);
        assert_eq!(name(&bare), "reference");
        // The cascade follows a path.
        let cascade = kind_only("cascade");
        assert!(Scenario::from_toml(&cascade, "t").unwrap().needs_path());
        assert_eq!(name(&format!("{cascade}{reference}")), "reference");
    }

    #[test]
    fn missing_file_is_unknown_scenario() {
        let e = Scenario::load("/nonexistent/x.toml").unwrap_err();
        assert!(matches!(e, SimError::UnknownScenario(_)));
    }

    #[test]
    fn signals_and_disturbances_evaluate() {
        let s = SignalSpec {
            kind: SignalKind::Square,
            offset: 0.4,
            amplitude: 0.1,
            period_s: 2.0,
            start_s: 1.0,
        };
        assert_eq!(s.eval(0.5), (0.4, 0.0, 0.0));
        // offset +- amplitude, up to the rounding of one addition.
        assert!((s.eval(1.5).0 - 0.5).abs() < 1e-15);
        assert!((s.eval(2.5).0 - 0.3).abs() < 1e-15);
        let d = DisturbanceSpec {
            kind: DisturbanceKind::Pulse,
            start_s: 7.0,
            duration_s: 0.1,
            torque_nm: 1.0,
            wheel: Wheel::Right,
        };
        assert_eq!(d.torque_at(6.9), (0.0, 0.0));
        assert_eq!(d.torque_at(7.05), (1.0, 0.0));
        assert_eq!(d.torque_at(7.2), (0.0, 0.0));
    }
}
