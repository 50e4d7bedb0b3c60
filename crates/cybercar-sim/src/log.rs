//! What a simulated run records: columnar signals grouped in channels, plus the planned path.
//!
//! This is the one shape every consumer reads: the MCAP writer (one topic per channel, one JSON
//! message per sample with the channel's fields), the figure writer, JSON/CSV output, and the Python
//! bindings (one numpy array per field).

use std::collections::BTreeMap;

/// The metrics of a run (or their means over seeds) by name, as `cybercar run --json` prints them;
/// `None` where a metric does not apply.
pub type Metrics = BTreeMap<String, Option<f64>>;

/// Which kind of vehicle a run drove.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VehicleKind {
    /// Car-like vehicle (kinematic bicycle with steering and speed actuators), Solea & Nunes.
    Car,
    /// Differential-drive AGV with two geared DC motors, Soysal.
    Agv,
}

/// One group of signals logged at the same instants, e.g. `/state` with fields `x`, `y`, `theta`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Channel {
    /// Topic name, starting with `/` (`/reference`, `/state`, `/command`, `/errors`, `/controller`).
    pub topic: String,
    /// Field names, each with its unit in the docs of the producer (SI: m, s, rad, m/s, m/s^2, N m).
    pub fields: Vec<String>,
    /// `data[i][k]` is field `i` at sample `k`; every column has `RunLog::time.len()` entries.
    pub data: Vec<Vec<f64>>,
}

impl Channel {
    /// The column of a field, if the channel has it.
    pub fn field(&self, name: &str) -> Option<&[f64]> {
        self.fields
            .iter()
            .position(|f| f == name)
            .map(|i| self.data[i].as_slice())
    }
}

/// Everything a run produced.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunLog {
    /// Scenario name.
    pub scenario: String,
    /// Vehicle kind.
    pub vehicle: VehicleKind,
    /// Logged instants, s (simulated time, ascending).
    pub time: Vec<f64>,
    /// The signal groups, all sampled at `time`.
    pub channels: Vec<Channel>,
    /// The planned path as an x-y polyline, m (empty when the run has no planned path).
    pub planned_path: Vec<[f64; 2]>,
    /// The waypoints the path was planned through: x, y in m, theta in rad.
    pub waypoints: Vec<[f64; 3]>,
    /// Metric values keyed as in the reference file's "metrics" object; `None` where not applicable.
    pub metrics: Metrics,
    /// The geographic route the path was planned on (its origin and stops; the path's x is
    /// east and y north of the origin, m); `None` (and left out of the JSON) for metric paths.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geo: Option<crate::geo::GeoRoute>,
    /// The planned route's legs (between rests: stops and cusps) and the vehicle's error when
    /// each ends; empty for a run without a planned path.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub legs: Vec<LegResult>,
}

/// One leg of a planned route and how the vehicle ended it.
///
/// The error is the distance from the vehicle's reference point to the leg's end pose (the
/// planned pose at the leg's end) and the heading difference, wrapped, taken at the first
/// control step at or after the leg's planned end for every leg but the last, and at the end of
/// the run (after the settling time) for the last. `None` where the run stopped before the leg
/// ended.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LegResult {
    /// When the leg starts, s.
    pub start_s: f64,
    /// When it ends (at rest), s.
    pub end_s: f64,
    /// Driven backwards.
    pub reverse: bool,
    /// |position - leg end position|, m.
    pub final_position_error_m: Option<f64>,
    /// |heading - leg end heading| (wrapped to [0, pi]), rad.
    pub final_heading_error_rad: Option<f64>,
}

impl LegResult {
    /// The leg of `leg`, not ended yet.
    pub fn planned(leg: &cybercar_core::trajectory::Leg) -> Self {
        LegResult {
            start_s: leg.t_start_s,
            end_s: leg.t_end_s,
            reverse: leg.reverse,
            final_position_error_m: None,
            final_heading_error_rad: None,
        }
    }

    /// Records the vehicle at `pose` against the leg's end pose `target`.
    pub fn record(&mut self, pose: cybercar_core::Pose<f64>, target: cybercar_core::Pose<f64>) {
        self.final_position_error_m = Some((pose.x - target.x).hypot(pose.y - target.y));
        self.final_heading_error_rad =
            Some(cybercar_core::angle::wrap_angle(pose.theta - target.theta).abs());
    }
}

impl RunLog {
    /// The channel with this topic, if present.
    pub fn channel(&self, topic: &str) -> Option<&Channel> {
        self.channels.iter().find(|c| c.topic == topic)
    }
}
