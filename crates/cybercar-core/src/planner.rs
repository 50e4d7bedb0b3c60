//! The comfort-constrained planner (Solea & Nunes 2006, Section 2 and Table 2).
//!
//! # The loop
//! 1. Quintic G2 segments through the waypoints (`Path::through`); their lengths s_k and
//!    largest curvatures.
//! 2. t_k = sqrt(2 s_k / awx) with awx = 0.24 m/s^2 (Eq. 5).
//! 3. Waypoint speeds (below).
//! 4. For each segment k in order: build the five-piece profile from v_k to v_{k+1} over t_k
//!    ([`SpeedProfile::new`]); (b1) if its minimum speed is negative, lower v_{k+1} by the
//!    factor `speed_decrease` and rebuild; (d) compute aw_k (Eq. 3); (e) while aw_k >= 0.4 m/s^2
//!    (or a peak acceleration exceeds `accel_peak_max`) lengthen t_k by 10 % and rebuild. At most
//!    `max_iterations` lengthenings per segment, then [`PlanError::Uncomfortable`].
//! 5. (A step beyond Table 2.) Once every aw_k < 0.4, if the overall aw of the whole
//!    trajectory is at or above `aw_total_target` (default 0.28 m/s^2), lengthen by 10 % the
//!    segment with the largest integral of squared acceleration, re-derive the waypoint speeds
//!    for the new times and run step 4 again; repeat until the total is below the target (or
//!    for at most [`MAX_PASSES`] passes in all: the target is a target, not a constraint).
//!    Table 2 alone stops at aw_k < 0.4 per segment, which on the paper's path leaves the total
//!    at 0.3035 (in 134 s): too close to ISO 2631-1's 0.315 once tracking adds its share (the
//!    paper: 0.2737 planned, 0.2904 tracked). With the step the paper's path plans to 0.274 in
//!    138 s (paper: 0.2737 in 145 s).
//!
//! # Waypoint speeds (Table 2 leaves this open; this is the project's design)
//! Eq. 4, v_{i+1} = v_i +- awx t_k, read as a rule applied forward from rest would keep speeding
//! up on every segment and drive a fast straight into a tight turn. Instead, for the current
//! times t_k:
//! 1. the interior waypoint speeds are those that minimise the integral of (dv/dt)^2 over the
//!    whole trajectory (each segment's least-acceleration profile of [`SpeedProfile::new`] makes
//!    its integral a quadratic form in its two end speeds, so the optimum solves one tridiagonal
//!    linear system), at rest at the first and the last waypoint. A long straight between two
//!    turns thus keeps its speed up and slows down before the turn, without stops;
//! 2. each is capped by sqrt(`lateral_design` / kmax) for the largest |curvature| kmax of either
//!    segment it joins, so a turn is never entered faster than its sharpest point allows;
//! 3. Eq. 4 is applied as a bound in a forward pass (v_{i+1} <= v_i + awx t_k, from rest at the
//!    start) and a backward pass (v_i <= v_{i+1} + awx t_k, to rest at the end), so no segment
//!    must change speed by more than awx t_k.
//!
//! In step 4 speeds only go down: (b1) lowers v_{k+1}; when v_{k+1} cannot go lower (the last
//! waypoint, or already 0) it lowers v_k instead and revisits segment k - 1, whose end speed it
//! changed. Times only ever grow, so every t_k the loop did not lengthen is exactly Eq. 5's.
//!
//! # The min-time objective
//! [`Objective::MinTime`] replaces the loop by an optimiser: the least t_fin with every
//! aw_k < `aw_segment_max`, the whole trip's aw <= `aw_total_target` (here a constraint, not a
//! target), the peaks <= `accel_peak_max`, v <= `speed_max`, |jerk| <= `jerk_max`, at rest at both
//! ends. The speed is optimised on an arc-length grid and fitted into [`MAX_PIECES`] pieces per
//! segment (the module `min_time` of this file's directory documents the method). On the paper's
//! path it plans the trip in about 125 s at aw 0.28, against the loop's 138 s.
//!
//! `speed_max` and `jerk_max` (default: none) hold for both objectives: the loop caps the
//! waypoint speeds by `speed_max` and lengthens a segment whose speed or jerk exceeds them.
//!
//! # A moving start
//! `start_speed` v_s and `start_accel` a_s ([`START_RANGES`]; default 0: at rest) plan from a
//! vehicle already moving at the first waypoint; the trajectory's speed and dv/dt at t = 0 (and
//! before) are v_s and a_s. The paper loop fixes v_0 = v_s in the waypoint-speed solve (its term
//! moves to the right-hand side) and in the passes of Eq. 4 (step (b1) never lowers it), and
//! builds the first segment with [`SpeedProfile::with_start_accel`] (the least-acceleration
//! five-piece profile whose first knot is a_s; its derivation is in the profile module). Min-time
//! and peaks-only fix b_0 = v_s^2 on the grid and a_s as the fit's first knot; their recheck
//! re-solves with tightened bounds instead of slowing uniformly, which would change v_s
//! (`min_time`). Stops, speed zones and the legs of a route are [`route`]'s.
//!
//! # The figures are the trajectory's
//! Every aw_k, the overall aw and the peaks a plan reports come from
//! [`segment_integrals_bounded`](crate::comfort::segment_integrals_bounded): the lateral peak is
//! attained and at most 1 % below the true one (certified by branch and bound), and a profile
//! piece whose curvature varies too fast for its 8 Gauss-Legendre nodes is subdivided. No piece is subdivided on the paper's path
//! or on the built-in paths (their figures are the 8-node rule's bit for bit); on random and
//! adversarial waypoint sets every figure is within 1 % of a dense resampling
//! (tests/comfort_resampled.rs).
//!
//! # Bounds, each checked before the work it bounds
//! 1. Every option inside [`OPTION_RANGES`] and [`START_RANGES`] ([`PlannerConfig::validate`];
//!    the error names the field).
//! 2. At most [`MAX_WAYPOINTS`] waypoints (paper loop, peaks-only), [`MAX_WAYPOINTS_MIN_TIME`] for
//!    min-time (its Newton step solves a dense system with a row per segment), before the path
//!    is built.
//! 3. The path at most [`MAX_PATH_LENGTH_M`] long (the quintics' lengths), before any profile or
//!    grid.
//! 4. The steering limit: every segment's largest |curvature|, certified by branch and bound on
//!    the quintic's polynomials ([`CurvaturePolys`](crate::path::CurvaturePolys)), at most
//!    tan(`steering_max`) / `wheelbase` ([`PlanError::SteeringLimit`]).
//! 5. Min-time and peaks-only: an option that alone needs a longer trip than the planner's
//!    duration bound (`speed_max`, `jerk_max`, `accel_peak_max`, `aw_total_target`,
//!    `aw_segment_max`, from the shortest rest-to-rest trip each allows) is refused by name
//!    before the grid, which holds at most [`MAX_GRID_INTERVALS`] intervals plus 9 per segment;
//!    the barrier method runs at most 12 rounds of 60 Newton steps.
//! 6. The paper loop runs at most [`MAX_PASSES`] passes, each segment at most `max_iterations`
//!    lengthenings.
//!
//! Measured worst cases at the bounds (release build, CPU time of the planning thread on a shared
//! 2-core x86-64 machine, 99,900 m paths; `cargo test --release --test planner_bounds -- --ignored
//! --nocapture`; the peak resident memory of the whole test process stayed at 79 MB):
//!
//! | objective  | waypoints | path, options                                     | time   |
//! |------------|-----------|---------------------------------------------------|--------|
//! | paper      | 10,000    | zigzag, defaults                                  | 0.4 s  |
//! | paper      | 10,000    | zigzag, `aw_total_target` 1e-3 (32 passes)        | 2.4 s  |
//! | paper      | 10,000    | quarter turns, defaults                           | 0.4 s  |
//! | paper      | 10,000    | quarter turns, `max_iterations` 1000, growth 1.001, decrease 0.99, target 1e-3 | 3.2 s |
//! | min-time   | 201       | zigzag, defaults                                  | 0.8 s  |
//! | min-time   | 201       | zigzag, no whole-trip bound                       | 0.6 s  |
//! | min-time   | 201       | quarter turns, defaults                           | 1.4 s  |
//! | peaks-only | 10,000    | zigzag                                            | 0.6 s  |
//! | peaks-only | 10,000    | quarter turns                                     | 0.6 s  |
//!
//! [`MAX_PIECES`]: crate::profile::MAX_PIECES
//! [`SpeedProfile::new`]: crate::profile::SpeedProfile::new
//! [`SpeedProfile::with_start_accel`]: crate::profile::SpeedProfile::with_start_accel

#[cfg(feature = "alloc")]
mod min_time;
#[cfg(feature = "alloc")]
pub use min_time::{MAX_GRID_INTERVALS, MAX_WAYPOINTS_MIN_TIME};

#[cfg(feature = "alloc")]
pub use owned::plan;

#[cfg(feature = "alloc")]
pub mod headings;
#[cfg(feature = "alloc")]
pub mod route;
#[cfg(feature = "alloc")]
pub use headings::{pose_waypoints, Waypoint};

#[cfg(feature = "alloc")]
pub mod legs;
#[cfg(feature = "alloc")]
pub use legs::{body_poses, split_legs, DirectionLeg};

/// Defined in [`crate::error`] (so that [`crate::path`] does not depend on the planner).
pub use crate::error::PlanError;

/// What the planner optimises.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Objective {
    /// The paper's Table 2 loop with the whole-trip step (module docs; Table 3).
    #[default]
    Paper,
    /// The least t_fin under every comfort bound ([`min_time`](self#the-min-time-objective)).
    MinTime,
    /// The least t_fin under the peak bounds only (no r.m.s. budget): the time-optimal
    /// parameterisation a tool such as TOPP-RA gives, for comparison; not comfortable.
    PeaksOnly,
}

impl Objective {
    /// The objective's name in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Paper => "paper",
            Objective::MinTime => "min-time",
            Objective::PeaksOnly => "peaks-only",
        }
    }

    /// The objective named `name` (see [`Objective::name`]).
    pub fn from_name(name: &str) -> Option<Objective> {
        [Objective::Paper, Objective::MinTime, Objective::PeaksOnly]
            .into_iter()
            .find(|o| o.name() == name)
    }
}

/// The planner's settings (numbers from the paper where it gives them).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PlannerConfig {
    /// awx of Eq. 4-5, m/s^2 (> 0; paper: 0.24, the "not uncomfortable" r.m.s. level).
    pub awx_nominal: f64,
    /// Largest aw_k a segment may keep, m/s^2 (> 0; paper: 0.4, Eq. 6). The loop stops at
    /// aw_k < this.
    pub aw_segment_max: f64,
    /// Factor by which t_k grows per lengthening (> 1; paper: 1.1).
    pub time_growth: f64,
    /// Largest |longitudinal| and |lateral| acceleration allowed, m/s^2 (> 0; 0.6: the paper's
    /// peaks stay below 0.51).
    pub accel_peak_max: f64,
    /// Target for the overall aw of the whole trajectory, m/s^2 (1e-3 or more; at or above
    /// `aw_segment_max`, up to `f64::INFINITY`, it acts as none). While the total is at or
    /// above it, the segment with the largest integral of squared acceleration is lengthened
    /// (a step beyond Table 2; see the module docs). Default 0.28: the paper's planned total is
    /// 0.2737, and tracking adds about 0.017 (0.2904 tracked), which must stay under ISO 2631-1's
    /// 0.315 "not uncomfortable". A target, not a constraint: once every segment has had
    /// `max_iterations` lengthenings, or after [`MAX_PASSES`] passes, the plan is returned as it
    /// is. `f64::INFINITY` turns the step off (Table 2 alone).
    pub aw_total_target: f64,
    /// Lateral acceleration used to cap waypoint speeds at turns, sqrt(this / kmax), m/s^2 (> 0).
    pub lateral_design: f64,
    /// Factor applied to a waypoint speed in step (b1), in (0, 1).
    pub speed_decrease: f64,
    /// Lengthenings allowed per segment before [`PlanError::Uncomfortable`] (1 to 1000).
    pub max_iterations: u32,
    /// Wheelbase l for the steering angle atan(l k), m (0.1 to 20; not given in the paper: 2 m
    /// gives the ~50-55 deg steering peaks of its Fig. 9 on the quarter turns).
    pub wheelbase: f64,
    /// What to optimise (default: the paper's loop).
    #[cfg_attr(feature = "serde", serde(default))]
    pub objective: Objective,
    /// Top speed, m/s (1e-3 or more; `f64::INFINITY`, the default, for none). Both objectives.
    #[cfg_attr(feature = "serde", serde(default = "unlimited"))]
    pub speed_max: f64,
    /// Largest |jerk| d2v/dt2, m/s^3 (1e-3 or more; `f64::INFINITY`, the default, for none).
    /// Both objectives.
    #[cfg_attr(feature = "serde", serde(default = "unlimited"))]
    pub jerk_max: f64,
    /// Largest steering angle, rad (0.01 to 1.5; default 1.0): a path whose |curvature| anywhere exceeds
    /// tan(`steering_max`) / `wheelbase` is refused ([`PlanError::SteeringLimit`]).
    #[cfg_attr(feature = "serde", serde(default = "default_steering_max"))]
    pub steering_max: f64,
    /// Speed at the first waypoint, m/s ([`START_RANGES`]; default 0: at rest): a moving start,
    /// for re-planning while driving. Both objectives (module docs, "A moving start").
    #[cfg_attr(feature = "serde", serde(default))]
    pub start_speed: f64,
    /// dv/dt at the first waypoint, m/s^2 ([`START_RANGES`]; default 0; not negative at
    /// `start_speed` 0).
    #[cfg_attr(feature = "serde", serde(default))]
    pub start_accel: f64,
}

#[cfg(feature = "serde")]
fn default_steering_max() -> f64 {
    DEFAULT_STEERING_MAX_RAD
}

/// The default [`PlannerConfig::steering_max`], rad.
pub const DEFAULT_STEERING_MAX_RAD: f64 = 1.0;

#[cfg(feature = "serde")]
fn unlimited() -> f64 {
    f64::INFINITY
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            awx_nominal: 0.24,
            aw_segment_max: 0.4,
            aw_total_target: 0.28,
            time_growth: 1.1,
            accel_peak_max: 0.6,
            lateral_design: 0.4,
            speed_decrease: 0.9,
            max_iterations: 100,
            wheelbase: 2.0,
            objective: Objective::Paper,
            speed_max: f64::INFINITY,
            jerk_max: f64::INFINITY,
            steering_max: DEFAULT_STEERING_MAX_RAD,
            start_speed: 0.0,
            start_accel: 0.0,
        }
    }
}

/// Eq. 5's nominal time sqrt(2 s / awx) of a segment `length` m long, s.
#[cfg(feature = "alloc")]
fn nominal_time(length: f64, config: &PlannerConfig) -> f64 {
    libm::sqrt(2.0 * length / config.awx_nominal)
}

/// The planner's duration bound, s: the loop lengthens each segment at most `max_iterations`
/// times by `time_growth`, so no loop trip exceeds the sum of nominal times times
/// `time_growth^max_iterations`; the min-time objective refuses options that would need longer.
#[cfg(feature = "alloc")]
fn duration_bound(lengths: &[f64], config: &PlannerConfig) -> f64 {
    let growth = libm::pow(config.time_growth, f64::from(config.max_iterations));
    lengths
        .iter()
        .map(|&s| nominal_time(s, config) * growth)
        .sum()
}

/// One documented range of a [`PlannerConfig`] field: `lo <= value <= hi`, both inclusive, in
/// the field's unit (`f64::INFINITY` as `hi`: "none" is accepted).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptionRange {
    /// The field's name.
    pub field: &'static str,
    /// Lowest accepted value.
    pub lo: f64,
    /// Highest accepted value.
    pub hi: f64,
    /// Unit.
    pub unit: &'static str,
}

const fn range(field: &'static str, lo: f64, hi: f64, unit: &'static str) -> OptionRange {
    OptionRange {
        field,
        lo,
        hi,
        unit,
    }
}

/// The range of every [`PlannerConfig`] number, in the struct's order. Inside them every
/// objective's work is bounded as the module docs measure. An `aw_total_target` at or above
/// `aw_segment_max` constrains nothing the segments do not (the whole trip's aw is a weighted
/// mean of the segments'), so any such value, up to `f64::INFINITY`, acts as none.
pub const OPTION_RANGES: [OptionRange; 12] = [
    range("awx_nominal", 1e-3, 10.0, "m/s^2"),
    range("aw_segment_max", 1e-3, 10.0, "m/s^2"),
    range("time_growth", 1.001, 10.0, ""),
    range("accel_peak_max", 1e-3, 10.0, "m/s^2"),
    range("aw_total_target", 1e-3, f64::INFINITY, "m/s^2"),
    range("lateral_design", 1e-3, 10.0, "m/s^2"),
    range("speed_decrease", 0.01, 0.99, ""),
    range("max_iterations", 1.0, 1000.0, ""),
    range("wheelbase", 0.1, 20.0, "m"),
    range("speed_max", 1e-3, f64::INFINITY, "m/s"),
    range("jerk_max", 1e-3, f64::INFINITY, "m/s^3"),
    range("steering_max", 0.01, 1.5, "rad"),
];

/// The ranges of the moving start's two [`PlannerConfig`] fields, as [`OPTION_RANGES`]:
/// `start_speed` 0 to 50 m/s, `start_accel` -10 to 10 m/s^2 (the bounds of `accel_peak_max`).
/// A negative `start_accel` at `start_speed` 0 would start backwards and is refused as
/// `start_accel`.
pub const START_RANGES: [OptionRange; 2] = [
    range("start_speed", 0.0, 50.0, "m/s"),
    range("start_accel", -10.0, 10.0, "m/s^2"),
];

/// Longest path any objective plans, m (checked from the quintics' lengths before any grid or
/// profile is built).
pub const MAX_PATH_LENGTH_M: f64 = 1e5;

/// Most waypoints the paper loop and the peaks-only objective plan.
pub const MAX_WAYPOINTS: usize = 10_000;

/// Most passes of the paper loop (waypoint speeds, Table 2's loop over every segment, the
/// whole-trip check; see the module docs): the whole-trip step lengthens one segment a pass, so
/// without a bound a target it cannot reach would re-plan n x `max_iterations` times. The paper's
/// path takes 5 passes.
pub const MAX_PASSES: usize = 32;

impl PlannerConfig {
    /// The value of the field `field` of [`OPTION_RANGES`].
    fn value_of(&self, field: &str) -> f64 {
        match field {
            "awx_nominal" => self.awx_nominal,
            "aw_segment_max" => self.aw_segment_max,
            "time_growth" => self.time_growth,
            "accel_peak_max" => self.accel_peak_max,
            "aw_total_target" => self.aw_total_target,
            "lateral_design" => self.lateral_design,
            "speed_decrease" => self.speed_decrease,
            "max_iterations" => f64::from(self.max_iterations),
            "wheelbase" => self.wheelbase,
            "speed_max" => self.speed_max,
            "jerk_max" => self.jerk_max,
            "steering_max" => self.steering_max,
            "start_speed" => self.start_speed,
            "start_accel" => self.start_accel,
            _ => f64::NAN,
        }
    }

    /// Checks every field against [`OPTION_RANGES`]; the error names the first bad field.
    pub fn validate(&self) -> Result<(), PlanError> {
        for r in OPTION_RANGES.iter().chain(&START_RANGES) {
            let v = self.value_of(r.field);
            if !(v >= r.lo && v <= r.hi) {
                return Err(PlanError::InvalidConfig { field: r.field });
            }
        }
        if self.start_speed == 0.0 && self.start_accel < 0.0 {
            return Err(PlanError::InvalidConfig {
                field: "start_accel",
            });
        }
        Ok(())
    }

    /// Whether the plan starts moving (`start_speed` or `start_accel` nonzero).
    pub fn moving_start(&self) -> bool {
        self.start_speed != 0.0 || self.start_accel != 0.0
    }

    /// The documented range of the field `field` ([`OPTION_RANGES`] or [`START_RANGES`]).
    pub fn range_of(field: &str) -> Option<OptionRange> {
        OPTION_RANGES
            .iter()
            .chain(&START_RANGES)
            .find(|r| r.field == field)
            .copied()
    }

    /// The largest curvature the vehicle can steer, tan(`steering_max`) / `wheelbase`, 1/m.
    pub fn curvature_limit(&self) -> f64 {
        libm::tan(self.steering_max) / self.wheelbase
    }

    /// Whether `aw_total_target` constrains anything (below `aw_segment_max`; see
    /// [`OPTION_RANGES`]).
    pub fn has_total_target(&self) -> bool {
        self.aw_total_target < self.aw_segment_max
    }
}

#[cfg(feature = "alloc")]
mod owned {
    use super::*;
    use crate::comfort::{segment_integrals_bounded, ComfortIntegrals};
    use crate::path::{PanelBounds, Path};
    use crate::profile::{accel_square_form, SpeedProfile, PIECES};
    use crate::reference::Pose;
    use crate::scalar::Real;
    use crate::trajectory::{SegmentPlan, Trajectory};
    use alloc::vec;
    use alloc::vec::Vec;

    /// Below this speed (m/s) step (b1) sets a waypoint speed to 0 rather than shrinking it.
    const SPEED_FLOOR: f64 = 1e-3;

    /// Bound on the passes of (waypoint speeds, loop, overall check): every pass but the last
    /// lengthens a segment, each segment may be lengthened `max_iterations` times, and there are
    /// at most [`MAX_PASSES`] (each pass re-plans every segment).
    fn max_passes(n: usize, config: &PlannerConfig) -> usize {
        n.saturating_mul(config.max_iterations as usize)
            .saturating_add(2)
            .min(MAX_PASSES)
    }

    /// Relative tolerance of the certified largest curvature of a segment (the steering check).
    const CURVATURE_TOL: f64 = 1e-6;

    /// The curvature bounds of every segment ([`PanelBounds`]), once each segment is known to be
    /// steerable: its certified largest |curvature| (branch and bound on the quintic's
    /// polynomials, not a scan) at most [`PlannerConfig::curvature_limit`].
    pub(super) fn steerable<S: Real>(
        path: &Path<S>,
        config: &PlannerConfig,
    ) -> Result<Vec<PanelBounds>, PlanError> {
        let limit = config.curvature_limit();
        path.segments()
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let b = PanelBounds::of(&p.curve);
                let m = b.polys.max_abs_curvature_above(CURVATURE_TOL, limit);
                if m.found > limit || m.bound > limit * (1.0 + CURVATURE_TOL) {
                    return Err(PlanError::SteeringLimit {
                        segment: k,
                        curvature: m.found.max(limit.min(m.bound)),
                        limit,
                    });
                }
                Ok(b)
            })
            .collect()
    }

    /// Plans a comfortable trajectory through `waypoints` (x, y in m, theta in rad; the vehicle
    /// starts at rest, or at `start_speed` and `start_accel`, and ends at rest) by the loop of
    /// the module docs (or the objective's optimiser). Stops and speed zones:
    /// [`route::plan_route`](super::route::plan_route).
    ///
    /// ```
    /// use cybercar_core::planner::{plan, PlannerConfig, PlanError};
    /// use cybercar_core::Pose;
    ///
    /// let waypoints = [
    ///     Pose::new(0.0, 0.0, 0.0),
    ///     Pose::new(12.0, 0.0, 0.0),
    ///     Pose::new(14.0, 2.0, core::f64::consts::FRAC_PI_2),
    /// ];
    /// let traj = plan(&waypoints, &PlannerConfig::default())?;
    /// assert!(traj.segments().iter().all(|s| s.comfort.aw < 0.4));
    /// let halfway = traj.sample(0.5 * traj.duration());
    /// assert!(halfway.v > 0.0 && (halfway.w - halfway.v * halfway.curvature).abs() < 1e-12);
    /// assert_eq!(traj.sample(traj.duration() + 1.0).v, 0.0);
    ///
    /// let err = plan(&waypoints[..1], &PlannerConfig::default()).unwrap_err();
    /// assert_eq!(err, PlanError::TooFewWaypoints { count: 1 });
    /// # Ok::<(), PlanError>(())
    /// ```
    pub fn plan<S: Real>(
        waypoints: &[Pose<S>],
        config: &PlannerConfig,
    ) -> Result<Trajectory<S>, PlanError> {
        plan_leg(waypoints, None, config)
    }

    /// The top speed of every segment, m/s: `config.speed_max`, lowered by `zones[k]` where
    /// given (`f64::INFINITY`: none).
    fn segment_caps(n: usize, zones: Option<&[f64]>, config: &PlannerConfig) -> Vec<f64> {
        (0..n)
            .map(|k| match zones.and_then(|z| z.get(k)) {
                Some(&z) => config.speed_max.min(z),
                None => config.speed_max,
            })
            .collect()
    }

    /// [`plan`] with a top speed per segment (`zones[k]`, m/s, `f64::INFINITY` for none): one
    /// leg of a route ([`super::route`]).
    pub(crate) fn plan_leg<S: Real>(
        waypoints: &[Pose<S>],
        zones: Option<&[f64]>,
        config: &PlannerConfig,
    ) -> Result<Trajectory<S>, PlanError> {
        config.validate()?;
        let max = match config.objective {
            Objective::Paper => MAX_WAYPOINTS,
            Objective::MinTime => min_time::MAX_WAYPOINTS_MIN_TIME,
            Objective::PeaksOnly => min_time::MAX_WAYPOINTS_PEAKS_ONLY,
        };
        if waypoints.len() > max {
            return Err(PlanError::TooManyWaypoints {
                count: waypoints.len(),
                max,
            });
        }
        let path = Path::through(waypoints)?;
        let length = path.length().to_f64();
        if length.is_nan() || length > MAX_PATH_LENGTH_M {
            return Err(PlanError::PathTooLong {
                length_m: length,
                max_m: MAX_PATH_LENGTH_M,
            });
        }
        let bounds = steerable(&path, config)?;
        let caps = segment_caps(path.segments().len(), zones, config);
        match config.objective {
            Objective::Paper => {}
            Objective::MinTime => return min_time::plan(path, &bounds, &caps, config, true),
            Objective::PeaksOnly => return min_time::plan(path, &bounds, &caps, config, false),
        }
        let f = S::from_f64;
        let n = path.segments().len();
        let lengths: Vec<S> = path.segments().iter().map(|p| p.curve.length()).collect();
        let awx = f(config.awx_nominal);
        // Eq. 5.
        let nominal: Vec<S> = lengths.iter().map(|&s| (f(2.0) * s / awx).sqrt()).collect();
        let mut times = nominal.clone();
        let speed_caps: Vec<S> = path
            .segments()
            .iter()
            .zip(&caps)
            .map(|(p, &top)| {
                let k = p.curve.max_abs_curvature();
                let cap = if k > S::zero() {
                    (f(config.lateral_design) / k).sqrt()
                } else {
                    f(f64::MAX.sqrt())
                };
                if top.is_finite() {
                    cap.min(f(top))
                } else {
                    cap
                }
            })
            .collect();
        let start = (f(config.start_speed), f(config.start_accel));

        let mut lengthened = vec![0u32; n];
        let mut v;
        let mut plans: Vec<Option<(SpeedProfile<S>, ComfortIntegrals<S>)>>;
        let total_target = f(config.aw_total_target);
        let mut passes = 0usize;
        loop {
            v = waypoint_speeds(&lengths, &times, &speed_caps, awx, start.0);
            plans = vec![None; n];
            let before = lengthened.iter().sum::<u32>();
            run_loop(
                &path,
                &bounds,
                &lengths,
                &caps,
                start.1,
                &mut times,
                &mut v,
                &mut lengthened,
                &mut plans,
                config,
            )?;
            passes += 1;
            if passes >= max_passes(n, config) {
                break;
            }
            if lengthened.iter().sum::<u32>() != before {
                // The loop changed some times: re-derive the waypoint speeds for them.
                continue;
            }
            // Every segment is comfortable; now the whole trajectory (see the module docs).
            let total = plans
                .iter()
                .flatten()
                .fold(ComfortIntegrals::default(), |acc, p| acc.then(p.1));
            if total.comfort().aw < total_target {
                break;
            }
            let mut worst = 0;
            let mut worst_sq = S::zero();
            for (k, p) in plans.iter().enumerate() {
                if let Some((_, i)) = p {
                    let sq = i.long_sq + i.lat_sq;
                    if sq > worst_sq && lengthened[k] < config.max_iterations {
                        worst_sq = sq;
                        worst = k;
                    }
                }
            }
            if worst_sq <= S::zero() {
                break;
            }
            lengthened[worst] += 1;
            times[worst] *= f(config.time_growth);
        }

        let mut segments = Vec::with_capacity(n);
        let mut total = ComfortIntegrals::default();
        let mut t = S::zero();
        for (k, p) in plans.into_iter().enumerate() {
            let Some((profile, integrals)) = p else {
                return Err(PlanError::Uncomfortable { segment: k });
            };
            total = total.then(integrals);
            segments.push(SegmentPlan {
                t_start: t,
                length: lengths[k],
                nominal_time: nominal[k],
                lengthened: lengthened[k],
                profile,
                comfort: integrals.comfort(),
                gear: crate::reference::Gear::Forward,
            });
            t += profile.duration();
        }
        Ok(Trajectory::from_parts(
            path,
            segments,
            v,
            f(config.wheelbase),
            total.comfort(),
        ))
    }

    /// Step 4 of the module docs (Table 2's step 6) for every segment in order, from the
    /// current times and waypoint speeds; both are updated in place. `caps[k]`: segment k's top
    /// speed, m/s; `start_accel`: the first segment's first knot, m/s^2.
    #[allow(clippy::too_many_arguments)]
    fn run_loop<S: Real>(
        path: &Path<S>,
        bounds: &[PanelBounds],
        lengths: &[S],
        caps: &[f64],
        start_accel: S,
        times: &mut [S],
        v: &mut [S],
        lengthened: &mut [u32],
        plans: &mut [Option<(SpeedProfile<S>, ComfortIntegrals<S>)>],
        config: &PlannerConfig,
    ) -> Result<(), PlanError> {
        let f = S::from_f64;
        let n = lengths.len();
        let aw_max = f(config.aw_segment_max);
        let peak_max = f(config.accel_peak_max);
        let growth = f(config.time_growth);
        let jerk_max = config.jerk_max.is_finite().then(|| f(config.jerk_max));
        let dec = f(config.speed_decrease);
        let floor = f(SPEED_FLOOR);
        let lower = |x: S| if x * dec < floor { S::zero() } else { x * dec };
        // Each step either finishes a segment, lengthens one (bounded per segment) or lowers a
        // speed (bounded by the floor after ~ln(v / floor) / ln(1 / dec) steps per waypoint).
        let budget = (n as u64 + 1) * (config.max_iterations as u64 + 200) * 4;
        let mut steps = 0u64;
        let mut k = 0;
        while k < n {
            steps += 1;
            if steps > budget {
                return Err(PlanError::Uncomfortable { segment: k });
            }
            let profile = if k == 0 && start_accel != S::zero() {
                SpeedProfile::with_start_accel(v[k], start_accel, v[k + 1], times[k], lengths[k])
            } else {
                SpeedProfile::new(v[k], v[k + 1], times[k], lengths[k])
            };
            if profile.min_speed() < S::zero() {
                // (b1).
                if k + 1 < n && v[k + 1] > S::zero() {
                    v[k + 1] = lower(v[k + 1]);
                    continue;
                }
                if k > 0 && v[k] > S::zero() {
                    v[k] = lower(v[k]);
                    k -= 1;
                    continue;
                }
                return Err(PlanError::Uncomfortable { segment: k });
            }
            let integrals =
                segment_integrals_bounded(&path.segments()[k].curve, &bounds[k], &profile);
            let c = integrals.comfort();
            let speed_max = caps[k].is_finite().then(|| f(caps[k]));
            let too_fast = speed_max.is_some_and(|m| profile.max_speed() > m)
                || jerk_max.is_some_and(|m| profile.peak_jerk() > m);
            if c.aw >= aw_max || c.peak_long > peak_max || c.peak_lat > peak_max || too_fast {
                // (e).
                if lengthened[k] >= config.max_iterations {
                    return Err(PlanError::Uncomfortable { segment: k });
                }
                lengthened[k] += 1;
                times[k] *= growth;
                continue;
            }
            plans[k] = Some((profile, integrals));
            k += 1;
        }
        Ok(())
    }

    /// Waypoint speeds for the given segment lengths and times (see the module docs): the
    /// least total integral of (dv/dt)^2 over the trajectory, from `v_start` m/s (0: at rest)
    /// to rest at the end, then capped by the curvature limits and by Eq. 4 forward and
    /// backward (the first speed stays `v_start`).
    fn waypoint_speeds<S: Real>(
        lengths: &[S],
        times: &[S],
        caps: &[S],
        awx: S,
        v_start: S,
    ) -> Vec<S> {
        let v0 = v_start.to_f64();
        let n = lengths.len();
        let mut v = vec![0.0f64; n + 1];
        v[0] = v0;
        if n >= 2 {
            // Segment k contributes (h/6) (B w + c)^T P (B w + c), w = (v_k, v_{k+1}),
            // B = [[-1/h, 1/h], [-5/h, 0]], c = (0, s/h^2). Its gradient and Hessian in w go
            // into a tridiagonal system over the interior speeds v_1 .. v_{n-1}.
            let p = accel_square_form();
            let m = n - 1;
            let mut diag = vec![0.0f64; m];
            let mut off = vec![0.0f64; m];
            let mut rhs = vec![0.0f64; m];
            for k in 0..n {
                let h = times[k].to_f64() / PIECES as f64;
                let s = lengths[k].to_f64();
                let b = [[-1.0 / h, 1.0 / h], [-5.0 / h, 0.0]];
                let c = [0.0, s / (h * h)];
                // H = (h/3) B^T P B, g = (h/3) B^T P c.
                let mut hm = [[0.0; 2]; 2];
                let mut g = [0.0; 2];
                for i in 0..2 {
                    for r in 0..2 {
                        for q in 0..2 {
                            for j in 0..2 {
                                hm[i][j] += b[r][i] * p[r][q] * b[q][j] * h / 3.0;
                            }
                            g[i] += b[r][i] * p[r][q] * c[q] * h / 3.0;
                        }
                    }
                }
                // Unknown index of v_k is k - 1 (v_0 and v_n are fixed: v_start and 0).
                if k == 0 && v0 != 0.0 {
                    rhs[0] -= hm[1][0] * v0;
                }
                if k >= 1 {
                    diag[k - 1] += hm[0][0];
                    rhs[k - 1] -= g[0];
                }
                if k < m {
                    diag[k] += hm[1][1];
                    rhs[k] -= g[1];
                }
                if k >= 1 && k < m {
                    off[k - 1] += hm[0][1];
                }
            }
            let x = solve_tridiagonal(&diag, &off, &rhs);
            for i in 0..m {
                v[i + 1] = if x[i].is_finite() { x[i].max(0.0) } else { 0.0 };
            }
        }
        let mut v: Vec<S> = v.into_iter().map(S::from_f64).collect();
        for i in 1..n {
            v[i] = v[i].min(caps[i - 1]).min(caps[i]);
        }
        for k in 0..n {
            v[k + 1] = v[k + 1].min(v[k] + awx * times[k]);
        }
        for k in (0..n).rev() {
            v[k] = v[k].min(v[k + 1] + awx * times[k]);
        }
        v[0] = v_start;
        v[n] = S::zero();
        v
    }

    /// Solves a symmetric tridiagonal system (diagonal `d`, off-diagonal `e` with e[i] joining
    /// i and i + 1, right-hand side `r`) by the Thomas algorithm.
    fn solve_tridiagonal(d: &[f64], e: &[f64], r: &[f64]) -> Vec<f64> {
        let m = d.len();
        let mut c = vec![0.0; m];
        let mut y = vec![0.0; m];
        let mut denom = d[0];
        c[0] = if m > 1 { e[0] / denom } else { 0.0 };
        y[0] = r[0] / denom;
        for i in 1..m {
            denom = d[i] - e[i - 1] * c[i - 1];
            c[i] = if i + 1 < m { e[i] / denom } else { 0.0 };
            y[i] = (r[i] - e[i - 1] * y[i - 1]) / denom;
        }
        for i in (0..m.saturating_sub(1)).rev() {
            y[i] -= c[i] * y[i + 1];
        }
        y
    }
}

#[cfg(all(test, feature = "alloc"))]
mod tests {
    use super::*;
    use crate::example::SOLEA_NUNES_2006;
    use crate::reference::Pose;
    use alloc::string::ToString;

    fn p(x: f64, y: f64, theta: f64) -> Pose<f64> {
        Pose::new(x, y, theta)
    }

    #[test]
    fn each_bad_input_is_a_typed_error_naming_its_place() {
        let cfg = PlannerConfig::default();
        assert_eq!(
            plan(&[p(0.0, 0.0, 0.0)], &cfg).unwrap_err(),
            PlanError::TooFewWaypoints { count: 1 }
        );
        assert_eq!(
            plan::<f64>(&[], &cfg).unwrap_err(),
            PlanError::TooFewWaypoints { count: 0 }
        );
        let nan = [p(0.0, 0.0, 0.0), p(5.0, 0.0, 0.0), p(9.0, f64::NAN, 0.0)];
        assert_eq!(
            plan(&nan, &cfg).unwrap_err(),
            PlanError::NonFinite { waypoint: 2 }
        );
        let inf = [p(0.0, 0.0, f64::INFINITY), p(5.0, 0.0, 0.0)];
        assert_eq!(
            plan(&inf, &cfg).unwrap_err(),
            PlanError::NonFinite { waypoint: 0 }
        );
        let same = [p(0.0, 0.0, 0.0), p(5.0, 0.0, 0.0), p(5.0, 0.0, 1.0)];
        let e = plan(&same, &cfg).unwrap_err();
        assert_eq!(e, PlanError::CoincidentWaypoints { waypoint: 2 });
        assert_eq!(e.to_string(), "waypoints 1 and 2 are at the same position");
        // Straight ahead to a point behind, or a half turn on the spot: both need a cusp.
        let back = [p(0.0, 0.0, 0.0), p(10.0, 0.0, 0.0), p(5.0, 0.0, 0.0)];
        assert_eq!(
            plan(&back, &cfg).unwrap_err(),
            PlanError::HeadingReversal { segment: 1 }
        );
        let flip = [p(0.0, 0.0, 0.0), p(10.0, 0.0, core::f64::consts::PI)];
        assert_eq!(
            plan(&flip, &cfg).unwrap_err(),
            PlanError::HeadingReversal { segment: 0 }
        );
        // A U-turn with room (8 m between the two legs) is joinable.
        let uturn = [
            p(0.0, 0.0, 0.0),
            p(10.0, 0.0, 0.0),
            p(10.0, 8.0, core::f64::consts::PI),
        ];
        assert!(plan(&uturn, &cfg).is_ok());
    }

    #[test]
    fn bounded_iterations_end_in_a_typed_error() {
        // Segment 0 of the example needs three lengthenings; allow one.
        let cfg = PlannerConfig {
            max_iterations: 1,
            ..PlannerConfig::default()
        };
        assert_eq!(
            plan(&SOLEA_NUNES_2006, &cfg).unwrap_err(),
            PlanError::Uncomfortable { segment: 0 }
        );
    }

    #[test]
    fn config_is_validated_field_by_field() {
        let bad = [
            (
                PlannerConfig {
                    time_growth: 1.0,
                    ..Default::default()
                },
                "time_growth",
            ),
            (
                PlannerConfig {
                    wheelbase: f64::NAN,
                    ..Default::default()
                },
                "wheelbase",
            ),
            (
                PlannerConfig {
                    speed_decrease: 1.0,
                    ..Default::default()
                },
                "speed_decrease",
            ),
            (
                PlannerConfig {
                    awx_nominal: -0.24,
                    ..Default::default()
                },
                "awx_nominal",
            ),
        ];
        for (cfg, field) in bad {
            assert_eq!(cfg.validate(), Err(PlanError::InvalidConfig { field }));
            assert_eq!(
                plan(&SOLEA_NUNES_2006, &cfg).unwrap_err(),
                PlanError::InvalidConfig { field }
            );
        }
        assert_eq!(PlannerConfig::default().validate(), Ok(()));
    }

    #[test]
    fn without_the_overall_target_table2_alone_runs() {
        // Table 2 alone (no overall target): each segment still below 0.4, fewer lengthenings.
        let cfg = PlannerConfig {
            aw_total_target: f64::INFINITY,
            ..PlannerConfig::default()
        };
        let alone = plan(&SOLEA_NUNES_2006, &cfg).unwrap();
        let full = plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        assert!(alone.segments().iter().all(|s| s.comfort.aw < 0.4));
        assert!(alone.duration() < full.duration());
        assert!(full.total_comfort().aw < 0.28);
    }
}
