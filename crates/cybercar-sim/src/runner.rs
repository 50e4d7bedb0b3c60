//! Runs a scenario: the closed loop of reference, controller, input noise and plant at the control
//! period, filling a [`RunLog`] and the metrics.
//!
//! Every buffer is allocated before the first step ([`Simulation::new`]); [`Simulation::step`]
//! allocates nothing. Errors are reported when building, never during a step.
//!
//! Logged channels (SI units): `/reference` (the virtual car or Soysal's references), `/state` (the
//! true vehicle state), `/command` (the controller's commands, the noise and what the actuators
//! received), `/errors` (the metric errors, on the true state), `/controller` (the law's terms).
//! Metrics are computed on the true state, at every control step, whatever the log decimation.

use cybercar_core::control::{control_point, control_point_rotated, relative_pose_rotated};
use cybercar_core::trajectory::{IncrementalReference, SampledReference};
use cybercar_core::{wrap_angle, Pose};

use crate::channels::{Row, RowChannel, TermChannel};
use crate::error::SimError;
use crate::laws::{
    AgvContext, AgvLaw, AgvLawInput, CarContext, CarLaw, CarLawInput, MetricFrame, Reference,
    MAX_TERMS,
};
use crate::leg_tracker::LegTracker;
use crate::log::{LegResult, RunLog, VehicleKind};
use crate::metrics::{MetricsAccumulator, StepSample};
use crate::noise::InputNoise;
use crate::plan::Plan;
use crate::plants::agv::Agv;
use crate::plants::bicycle::Bicycle;
use crate::scenario::{ControllerSpec, LoadChange, Scenario, MAX_STEPS};

/// Extra simulated time after the trajectory's end (default duration), s: lets errors settle.
pub const SETTLE_S: f64 = 5.0;
/// Default AGV experiment length without a trajectory, s.
pub const AGV_DEFAULT_S: f64 = 15.0;

/// Runs a scenario to the end and returns its log (with metrics).
pub fn run(scenario: &Scenario) -> Result<RunLog, SimError> {
    let plan = Plan::for_scenario(scenario)?;
    let sim = Simulation::new(scenario, plan.as_ref())?;
    sim.run_to_end()
}

/// Runs a car scenario to the end with `law` in place of its `[controller]`: the scenario's plant,
/// actuators, noise, metrics and log, the law's commands. For a law that needs the plan (a
/// closest-point tracker, say), plan with [`Plan::for_scenario`], build the law from
/// [`car_context`] and use [`Simulation::with_law`].
pub fn run_with_law<'l>(
    scenario: &Scenario,
    law: Box<dyn CarLaw + 'l>,
) -> Result<RunLog, SimError> {
    let plan = Plan::for_scenario(scenario)?;
    let sim = Simulation::with_law(scenario, plan.as_ref(), law)?;
    sim.run_to_end()
}

/// Runs an AGV scenario to the end with `law` in place of its `[controller]` (see
/// [`run_with_law`]).
pub fn run_with_agv_law(scenario: &Scenario, law: Box<dyn AgvLaw>) -> Result<RunLog, SimError> {
    let plan = Plan::for_scenario(scenario)?;
    let sim = Simulation::with_agv_law(scenario, plan.as_ref(), law)?;
    sim.run_to_end()
}

/// The car's initial pose: the scenario's `initial_pose`, else the trajectory's start.
pub fn start_pose(scenario: &Scenario, plan: Option<&Plan>) -> Pose<f64> {
    scenario
        .initial_pose
        .map(|p| Pose::new(p.x, p.y, p.theta))
        .or_else(|| plan.map(|p| p.sample(0.0).pose))
        .unwrap_or_default()
}

/// What a car law of `scenario` is built from (the plan, the start pose, the control period),
/// as [`Simulation::new`] builds the `[controller]`'s.
pub fn car_context<'p>(
    scenario: &Scenario,
    plan: Option<&'p Plan>,
) -> Result<CarContext<'p>, SimError> {
    let plan =
        plan.ok_or_else(|| SimError::invalid("path", "a car scenario needs a planned path"))?;
    Ok(CarContext {
        trajectory: plan.trajectory(),
        start: start_pose(scenario, Some(plan)),
        period_s: scenario.period_s,
    })
}

/// Which law a simulation runs.
enum LawChoice<'p> {
    /// The scenario's `[controller]`.
    Scenario,
    /// A car law of the caller's.
    Car(Box<dyn CarLaw + 'p>),
    /// An AGV law of the caller's.
    Agv(Box<dyn AgvLaw>),
}

crate::row!(
    /// `/reference` of the car: the virtual car of the trajectory (v signed; gear +1 forward,
    /// -1 reverse).
    CarReferenceRow { x, y, theta, v, w, curvature, accel_long, accel_lat, steering, gear }
);
crate::row!(
    /// `/state` of the car: the true state.
    CarStateRow { x, y, theta, v, yaw_rate, steering, accel_long, accel_lat }
);
crate::row!(
    /// `/command` of the car: the law's commands, the input noise and what the actuators got.
    CarCommandRow { steering, speed, noise_steering, noise_speed, steering_applied, speed_applied }
);
crate::row!(
    /// `/errors` against the virtual car (Eq. 13).
    TrackingErrorsRow { xe, ye, theta_e }
);
crate::row!(
    /// `/errors` at the control point (Eq. 29 / 31) and the rear axle's offset.
    PathErrorsRow { ye, theta_e, ye_rear_axle }
);
crate::row!(
    /// `/reference` of the AGV driven by Soysal's references.
    AgvReferenceRow { v, phi_dot, phi }
);
crate::row!(
    /// `/reference` of the cascade: the inner loop's references, the trajectory's position and
    /// its gear (+1 forward, -1 reverse).
    CascadeReferenceRow { v, phi_dot, phi, x, y, gear }
);
crate::row!(
    /// `/state` of the AGV: the true state and the encoder-based measurement.
    AgvStateRow { x, y, phi, v, phi_dot, v_measured, phi_dot_measured, phi_measured }
);
crate::row!(
    /// `/command` of the AGV: torques commanded and applied, disturbances, the inner references.
    AgvCommandRow {
        torque_right, torque_left, torque_right_applied, torque_left_applied,
        disturbance_right, disturbance_left, speed, turn_rate,
    }
);
crate::row!(
    /// `/errors` of the AGV against Soysal's references.
    AgvErrorsRow { velocity, direction }
);
crate::row!(
    /// `/errors` of the cascade: the inner loop's and Eq. 13's against the trajectory.
    CascadeErrorsRow { velocity, direction, xe, ye, theta_e }
);

/// Most values the preallocated log may hold (samples x columns): 5e7 f64, 400 MB.
pub const MAX_LOG_VALUES: usize = 50_000_000;

/// The logged columns of a run whose law logs `terms` terms, time included.
fn log_columns<Ref: Row, State: Row, Command: Row, Errors: Row>(terms: usize) -> usize {
    1 + Ref::FIELDS.len()
        + State::FIELDS.len()
        + Command::FIELDS.len()
        + Errors::FIELDS.len()
        + terms
}

/// The car's logged channels.
#[derive(Debug)]
struct CarLog {
    reference: RowChannel<CarReferenceRow>,
    state: RowChannel<CarStateRow>,
    command: RowChannel<CarCommandRow>,
    errors: CarErrors,
}

/// The car's `/errors`, in the frame its law is measured in.
#[derive(Debug)]
enum CarErrors {
    Tracking(RowChannel<TrackingErrorsRow>),
    Path(RowChannel<PathErrorsRow>),
}

/// The AGV's logged channels: with Soysal's references, or the cascade's trajectory.
#[derive(Debug)]
enum AgvLog {
    References {
        reference: RowChannel<AgvReferenceRow>,
        state: RowChannel<AgvStateRow>,
        command: RowChannel<AgvCommandRow>,
        errors: RowChannel<AgvErrorsRow>,
    },
    Cascade {
        reference: RowChannel<CascadeReferenceRow>,
        state: RowChannel<AgvStateRow>,
        command: RowChannel<AgvCommandRow>,
        errors: RowChannel<CascadeErrorsRow>,
    },
}

/// The vehicle and its law. One per simulation, never moved in the loop: the size difference of
/// the variants costs nothing, a box would cost a pointer chase every step.
#[derive(Debug)]
#[allow(clippy::large_enum_variant)]
enum Rig<'p> {
    Car {
        plant: Bicycle,
        law: Box<dyn CarLaw + 'p>,
        /// Where the metrics get the control point's projection onto the path (path following
        /// only).
        control_point: Option<ControlPointMetric<'p>>,
        /// Metric projection of the rear axle (path following only).
        rear: Option<LegTracker<'p>>,
        /// Look-ahead of the control point, m.
        look_ahead: f64,
        log: CarLog,
    },
    Agv {
        plant: Agv,
        law: Box<dyn AgvLaw>,
        next_load: usize,
        last_speed: f64,
        log: AgvLog,
    },
}

/// The car's true state between two steps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarTrueState {
    /// Rear-axle pose.
    pub pose: Pose<f64>,
    /// Speed, m/s.
    pub speed: f64,
    /// Wheel angle, rad.
    pub steering: f64,
    /// Yaw rate, rad/s.
    pub yaw_rate: f64,
}

/// A scenario being simulated, step by step.
#[derive(Debug)]
pub struct Simulation<'p> {
    sc: Scenario,
    plan: Option<&'p Plan>,
    /// The plan's reference at the control steps (the loop's steps only increase).
    reference: Option<IncrementalReference<'p, f64>>,
    /// The same steps precomputed and shared with other runs ([`Simulation::share_reference`]).
    table: Option<&'p SampledReference<f64>>,
    rig: Rig<'p>,
    io: LoopIo,
    /// The kind whose metrics [`Simulation::run_to_end`] requires, for a law of the caller's
    /// (that of its metric frame); `None`: the scenario's.
    checked_as: Option<ControllerSpec>,
    k: u64,
    steps: u64,
    dt: f64,
    log_countdown: usize,
    /// The planned route's legs and how the vehicle ended them ([`LegResult`]).
    legs: Vec<LegResult>,
    /// The first leg whose end is not recorded yet.
    next_leg: usize,
}

/// What both vehicles' steps share: the input noise, the metrics, the logged time and terms, the
/// period.
#[derive(Debug)]
struct LoopIo {
    noise: InputNoise,
    metrics: MetricsAccumulator,
    time: Vec<f64>,
    controller: TermChannel,
    /// The law's terms of a logged step, before they are appended.
    terms: [f64; MAX_TERMS],
    dt: f64,
}

impl LoopIo {
    /// The slots the law writes its terms to on a logged step.
    #[inline]
    fn term_slots(&mut self, log_now: bool) -> Option<&mut [f64]> {
        let n = self.controller.width();
        log_now.then(|| &mut self.terms[..n])
    }

    /// Appends the terms the law wrote on this logged step.
    #[inline]
    fn log_terms(&mut self) {
        let n = self.controller.width();
        self.controller.push(&self.terms[..n]);
    }
}

impl<'p> Simulation<'p> {
    /// Builds the plant, law, noise and preallocated log for `scenario` (validated again here);
    /// `plan` is the planned trajectory of car and cascade scenarios ([`Plan::for_scenario`]).
    pub fn new(scenario: &Scenario, plan: Option<&'p Plan>) -> Result<Self, SimError> {
        Self::build(scenario, plan, LawChoice::Scenario)
    }

    /// As [`new`](Self::new), with `law` in place of the scenario's `[controller]` (a car
    /// scenario's); the metric frame is the law's ([`CarLaw::metric_frame`]).
    pub fn with_law(
        scenario: &Scenario,
        plan: Option<&'p Plan>,
        law: Box<dyn CarLaw + 'p>,
    ) -> Result<Self, SimError> {
        Self::build(scenario, plan, LawChoice::Car(law))
    }

    /// As [`new`](Self::new), with `law` in place of the scenario's `[controller]` (an AGV
    /// scenario's).
    pub fn with_agv_law(
        scenario: &Scenario,
        plan: Option<&'p Plan>,
        law: Box<dyn AgvLaw>,
    ) -> Result<Self, SimError> {
        Self::build(scenario, plan, LawChoice::Agv(law))
    }

    /// Steps to the end and returns the log, refusing a run whose state or metrics are not
    /// finite ([`crate::finite::check_run`]).
    pub fn run_to_end(mut self) -> Result<RunLog, SimError> {
        while self.step() {}
        self.finish_checked()
    }

    /// The log of the run so far ([`finish`](Self::finish)), refusing one whose state or
    /// metrics are not finite ([`crate::finite::check_run`]; for a law of the caller's, the
    /// metrics of its frame).
    pub fn finish_checked(mut self) -> Result<RunLog, SimError> {
        let mut sc = self.sc.clone();
        if let Some(c) = self.checked_as.take() {
            sc.controller = c;
        }
        let log = self.finish();
        crate::finite::check_run(&sc, &log)?;
        Ok(log)
    }

    fn build(
        scenario: &Scenario,
        plan: Option<&'p Plan>,
        choice: LawChoice<'p>,
    ) -> Result<Self, SimError> {
        scenario.validate()?;
        match (&choice, scenario.car.is_some()) {
            (LawChoice::Car(_), false) => {
                return Err(SimError::invalid(
                    "controller",
                    "a car law cannot drive an AGV scenario",
                ))
            }
            (LawChoice::Agv(_), true) => {
                return Err(SimError::invalid(
                    "controller",
                    "an AGV law cannot drive a car scenario",
                ))
            }
            _ => {}
        }
        let sc = scenario.clone();
        let dt = sc.period_s;
        let duration = match (sc.duration_s, plan) {
            (Some(d), _) => d,
            (None, Some(p)) => p.duration() + SETTLE_S,
            (None, None) => AGV_DEFAULT_S,
        };
        // The default duration is not checked by `validate`: check the effective step count here,
        // before anything is allocated for it.
        let knob = if sc.duration_s.is_some() {
            "duration_s"
        } else {
            "period_s"
        };
        let steps_f = (duration / dt).round().max(1.0);
        if steps_f.is_nan() || steps_f > MAX_STEPS as f64 {
            return Err(SimError::invalid(
                knob,
                format!(
                    "{steps_f:e} control steps ({duration} s / period_s {dt} s), more than {MAX_STEPS}"
                ),
            ));
        }
        let steps = steps_f as u64;
        crate::ranges::check_work(steps, sc.substeps, knob)?;
        let cap = (steps as usize).div_ceil(sc.log_decimation) + 1;
        let check_log = |columns: usize| {
            if cap.saturating_mul(columns) > MAX_LOG_VALUES {
                return Err(SimError::invalid(
                    knob,
                    format!(
                        "{cap} logged samples x {columns} columns exceed {MAX_LOG_VALUES} values; \
                         raise period_s or log_decimation, or shorten duration_s"
                    ),
                ));
            }
            Ok(())
        };
        let noise = InputNoise::new(&sc.noise, dt, sc.seed)?;
        let first_dist = sc
            .disturbances
            .iter()
            .min_by(|a, b| a.start_s.total_cmp(&b.start_s))
            .map(|d| (d.start_s, d.end_s()));
        // Car runs: the r.m.s. rows cover the trajectory's own duration unless the scenario asks
        // for the rest tail too (see the metrics module); AGV runs have no rest tail.
        let rms_window_end = plan
            .filter(|_| sc.car.is_some() && !sc.metrics.include_rest_tail)
            .map(Plan::duration);
        // The Wd weighting starts in the state of the trajectory's first instant (at rest for a
        // plan that starts at rest: the rest state).
        let initial_accel = plan.map_or((0.0, 0.0), |p| {
            let r0 = p.sample(0.0);
            (r0.accel_lat, r0.accel_long)
        });
        let metrics =
            MetricsAccumulator::new(sc.metrics, steps as usize, dt, first_dist, sc.is_agv())
                .with_rms_window_end(rms_window_end)
                .with_initial_accel(initial_accel.0, initial_accel.1);
        let start_pose = start_pose(&sc, plan);
        let user_law = !matches!(choice, LawChoice::Scenario);
        let mut checked_as = None;
        let (rig, term_names) = if let Some(car) = &sc.car {
            let plan = plan
                .ok_or_else(|| SimError::invalid("path", "a car scenario needs a planned path"))?;
            let mut plant = Bicycle::new(car.wheelbase_m, car.actuators(), dt, sc.substeps)?;
            let r0 = plan.sample(0.0);
            plant.reset(start_pose, r0.v, 0.0);
            let law = match choice {
                LawChoice::Car(law) => law,
                _ => sc.controller.car_law(&CarContext {
                    trajectory: plan.trajectory(),
                    start: start_pose,
                    period_s: dt,
                })?,
            };
            let term_names = checked_terms(law.term_names())?;
            let (path_following, look_ahead) = match law.metric_frame() {
                MetricFrame::Trajectory => (false, 0.0),
                MetricFrame::Path { look_ahead } => (true, look_ahead),
            };
            if user_law {
                // The metrics a run must report follow the law's frame, not the scenario's kind.
                let kind = if path_following {
                    "path-following-smc"
                } else {
                    "tracking-smc"
                };
                checked_as = ControllerSpec::default_for(kind);
            }
            check_log(if path_following {
                log_columns::<CarReferenceRow, CarStateRow, CarCommandRow, PathErrorsRow>(
                    term_names.len(),
                )
            } else {
                log_columns::<CarReferenceRow, CarStateRow, CarCommandRow, TrackingErrorsRow>(
                    term_names.len(),
                )
            })?;
            let reverse = plan
                .trajectory()
                .segments()
                .iter()
                .any(|s| s.gear.is_reverse());
            let reverses = if user_law {
                law.reverses()
            } else {
                sc.controller.reverses()
            };
            if reverse && !reverses {
                let name = if user_law {
                    "this car law".to_string()
                } else {
                    format!("`{}`", sc.controller.kind())
                };
                return Err(SimError::invalid(
                    "controller.kind",
                    format!("{name} cannot drive backwards, and the path has a reverse leg"),
                ));
            }
            // The metrics' control point starts in the travel frame of a plan starting in reverse.
            let cp = if plan.sample(0.0).gear.is_reverse() {
                control_point(
                    &cybercar_core::control::travel_pose(&start_pose),
                    look_ahead,
                )
            } else {
                control_point(&start_pose, look_ahead)
            };
            // Without measurement noise the law projects the true control point: the metrics
            // reuse its projection (one closest-point search a step, not two).
            let control_point = path_following.then(|| {
                if !noise.measurement_on() && law.control_point_projection().is_some() {
                    ControlPointMetric::Law
                } else {
                    ControlPointMetric::Own(LegTracker::new(plan.trajectory(), cp.x, cp.y))
                }
            });
            let rear = path_following
                .then(|| LegTracker::new(plan.trajectory(), start_pose.x, start_pose.y));
            let log = CarLog {
                reference: RowChannel::new("/reference", cap),
                state: RowChannel::new("/state", cap),
                command: RowChannel::new("/command", cap),
                errors: if path_following {
                    CarErrors::Path(RowChannel::new("/errors", cap))
                } else {
                    CarErrors::Tracking(RowChannel::new("/errors", cap))
                },
            };
            let rig = Rig::Car {
                plant,
                law,
                control_point,
                rear,
                look_ahead,
                log,
            };
            (rig, term_names)
        } else {
            let cfg = sc.agv.ok_or_else(|| SimError::invalid("agv", "missing"))?;
            let mut plant = Agv::new(cfg, dt, sc.substeps)?;
            plant.reset(start_pose);
            let law = match choice {
                LawChoice::Agv(law) => law,
                _ => sc.controller.agv_law(&AgvContext {
                    agv: &cfg,
                    reference: sc.reference.as_ref(),
                    planned: plan.is_some(),
                    period_s: dt,
                })?,
            };
            let term_names = checked_terms(law.term_names())?;
            let log = if plan.is_some() {
                check_log(log_columns::<
                    CascadeReferenceRow,
                    AgvStateRow,
                    AgvCommandRow,
                    CascadeErrorsRow,
                >(term_names.len()))?;
                AgvLog::Cascade {
                    reference: RowChannel::new("/reference", cap),
                    state: RowChannel::new("/state", cap),
                    command: RowChannel::new("/command", cap),
                    errors: RowChannel::new("/errors", cap),
                }
            } else {
                check_log(log_columns::<
                    AgvReferenceRow,
                    AgvStateRow,
                    AgvCommandRow,
                    AgvErrorsRow,
                >(term_names.len()))?;
                AgvLog::References {
                    reference: RowChannel::new("/reference", cap),
                    state: RowChannel::new("/state", cap),
                    command: RowChannel::new("/command", cap),
                    errors: RowChannel::new("/errors", cap),
                }
            };
            let rig = Rig::Agv {
                plant,
                law,
                next_load: 0,
                last_speed: 0.0,
                log,
            };
            (rig, term_names)
        };
        let mut loads = sc.loads.clone();
        loads.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        let mut sc = sc;
        sc.loads = loads;
        Ok(Simulation {
            sc,
            plan,
            reference: plan.map(|p| p.trajectory().view().incremental(dt)),
            table: None,
            rig,
            io: LoopIo {
                noise,
                metrics,
                time: Vec::with_capacity(cap),
                controller: TermChannel::new(term_names, cap),
                terms: [0.0; MAX_TERMS],
                dt,
            },
            checked_as,
            k: 0,
            steps,
            dt,
            log_countdown: 0,
            legs: plan.map_or_else(Vec::new, |p| {
                p.trajectory()
                    .legs()
                    .iter()
                    .map(LegResult::planned)
                    .collect()
            }),
            next_leg: 0,
        })
    }

    /// Reads the reference from `table` (steps 0 .. n of this run's plan at its period,
    /// precomputed once for many runs, [`SampledReference`]) instead of stepping its own: the
    /// same numbers, bit for bit. A table of another trajectory or period is refused with a
    /// [`SimError`] naming it; steps past the table's end step the run's own reference.
    pub fn share_reference(mut self, table: &'p SampledReference<f64>) -> Result<Self, SimError> {
        let fits = self
            .plan
            .is_some_and(|p| table.serves(&p.trajectory().view(), self.dt));
        if !fits {
            return Err(SimError::invalid(
                "reference table",
                "a shared reference must sample this run's plan at its control period",
            ));
        }
        self.table = Some(table);
        Ok(self)
    }

    /// Number of control steps the run takes.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time of the next step, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.dt
    }

    /// The metrics of the steps taken so far (as [`finish`](Self::finish) gives them).
    pub fn metrics(&self) -> std::collections::BTreeMap<String, Option<f64>> {
        self.io.metrics.finish()
    }

    /// Control steps taken so far.
    pub fn steps_taken(&self) -> u64 {
        self.k
    }

    /// The car's true state at [`time`](Self::time) (what the next step's law will measure,
    /// before noise); `None` for an AGV.
    pub fn car_state(&self) -> Option<CarTrueState> {
        match &self.rig {
            Rig::Car { plant, .. } => Some(CarTrueState {
                pose: plant.pose(),
                speed: plant.speed(),
                steering: plant.steering(),
                yaw_rate: plant.yaw_rate(),
            }),
            Rig::Agv { .. } => None,
        }
    }

    /// One control period: reference, law, noise, plant, metrics, log. Returns false once the run
    /// is over (and then does nothing). Allocation-free.
    pub fn step(&mut self) -> bool {
        if self.k >= self.steps {
            return false;
        }
        // A countdown instead of k % decimation: no division in the loop.
        let log_now = self.log_countdown == 0;
        self.log_countdown = if log_now {
            self.sc.log_decimation - 1
        } else {
            self.log_countdown - 1
        };
        let t = self.k as f64 * self.dt;
        self.record_leg_ends(t);
        match &mut self.rig {
            Rig::Car {
                plant,
                law,
                control_point,
                rear,
                look_ahead,
                log,
            } => {
                let Some(steps) = self.reference.as_mut() else {
                    return false;
                };
                let mut car = CarStep {
                    plant,
                    law: law.as_mut(),
                    control_point: control_point.as_mut(),
                    rear: rear.as_mut(),
                    look_ahead: *look_ahead,
                    log,
                };
                let mut reference = Reference::stepped(steps, self.table, self.k);
                car.step(&mut reference, t, log_now, &mut self.io);
            }
            Rig::Agv {
                plant,
                law,
                next_load,
                last_speed,
                log,
            } => {
                let mut agv = AgvStep {
                    plant,
                    law: law.as_mut(),
                    next_load,
                    last_speed,
                    log,
                };
                let table = self.table;
                let k = self.k;
                let mut reference = self
                    .reference
                    .as_mut()
                    .map(|steps| Reference::stepped(steps, table, k));
                agv.step(
                    reference.as_mut(),
                    &self.sc,
                    t,
                    self.k == 0,
                    log_now,
                    &mut self.io,
                );
            }
        }
        self.k += 1;
        true
    }

    /// The vehicle's true pose (the car's rear axle, the AGV's centre), m and rad.
    fn true_pose(&self) -> Pose<f64> {
        match &self.rig {
            Rig::Car { plant, .. } => plant.pose(),
            Rig::Agv { plant, .. } => plant.pose(),
        }
    }

    /// Records the error of every leg but the last whose planned end is at or before `t` s (the
    /// last is recorded when the run finishes). Allocation-free.
    fn record_leg_ends(&mut self, t: f64) {
        while self.next_leg + 1 < self.legs.len() && self.legs[self.next_leg].end_s <= t {
            if let Some(plan) = self.plan {
                let target = plan.sample(self.legs[self.next_leg].end_s).pose;
                let pose = self.true_pose();
                self.legs[self.next_leg].record(pose, target);
            }
            self.next_leg += 1;
        }
    }

    /// The log of the run so far, with its metrics.
    pub fn finish(mut self) -> RunLog {
        // The last leg ends with the run (its settling time included), if the run got there.
        if let (Some(plan), Some(last)) = (self.plan, self.legs.len().checked_sub(1)) {
            if self.next_leg == last && self.time() >= self.legs[last].end_s {
                let target = plan.sample(self.legs[last].end_s).pose;
                let pose = self.true_pose();
                self.legs[last].record(pose, target);
            }
        }
        let legs = std::mem::take(&mut self.legs);
        let io = self.io;
        let metrics = io.metrics.finish();
        let (planned_path, waypoints) = match self.plan {
            Some(p) => (p.polyline().to_vec(), p.waypoints().to_vec()),
            None => (Vec::new(), Vec::new()),
        };
        let geo = self.plan.and_then(|p| p.geo().cloned());
        let mut channels = match self.rig {
            Rig::Car { log, .. } => vec![
                log.reference.into_channel(),
                log.state.into_channel(),
                log.command.into_channel(),
                match log.errors {
                    CarErrors::Tracking(c) => c.into_channel(),
                    CarErrors::Path(c) => c.into_channel(),
                },
            ],
            Rig::Agv { log, .. } => match log {
                AgvLog::References {
                    reference,
                    state,
                    command,
                    errors,
                } => vec![
                    reference.into_channel(),
                    state.into_channel(),
                    command.into_channel(),
                    errors.into_channel(),
                ],
                AgvLog::Cascade {
                    reference,
                    state,
                    command,
                    errors,
                } => vec![
                    reference.into_channel(),
                    state.into_channel(),
                    command.into_channel(),
                    errors.into_channel(),
                ],
            },
        };
        channels.push(io.controller.into_channel());
        RunLog {
            scenario: self.sc.name.clone(),
            vehicle: if self.sc.is_agv() {
                VehicleKind::Agv
            } else {
                VehicleKind::Car
            },
            time: io.time,
            channels,
            planned_path,
            waypoints,
            metrics,
            geo,
            legs,
        }
    }
}

/// A law's term names, at most [`MAX_TERMS`] of them.
fn checked_terms(names: Vec<String>) -> Result<Vec<String>, SimError> {
    if names.len() > MAX_TERMS {
        return Err(SimError::invalid(
            "controller",
            format!("the law logs {} terms, more than {MAX_TERMS}", names.len()),
        ));
    }
    Ok(names)
}

/// Where a path-following run's metrics project the true control point onto the path.
#[derive(Debug)]
enum ControlPointMetric<'p> {
    /// The law's own projection of the measured control point, which is the true one when
    /// nothing is measured with noise.
    Law,
    /// A tracker of the metrics' own.
    Own(LegTracker<'p>),
}

/// The car's part of a step: plant, law, the metric projections and the log.
struct CarStep<'a, 'p> {
    plant: &'a mut Bicycle,
    law: &'a mut (dyn CarLaw + 'p),
    control_point: Option<&'a mut ControlPointMetric<'p>>,
    rear: Option<&'a mut LegTracker<'p>>,
    look_ahead: f64,
    log: &'a mut CarLog,
}

impl CarStep<'_, '_> {
    /// Reference, law, noise, plant, metrics and log of one control period at `t` s.
    #[inline]
    fn step(&mut self, reference: &mut Reference<'_, '_>, t: f64, log_now: bool, io: &mut LoopIo) {
        let plant = &mut *self.plant;
        let pose = plant.pose();
        let (v, phi) = (plant.speed(), plant.steering());
        let (mx, my, mth) = io.noise.measurement();
        let meas = Pose::new(pose.x + mx, pose.y + my, wrap_angle(pose.theta + mth));
        let heading_trig = if io.noise.heading_noise_on() {
            meas.theta.sin_cos()
        } else {
            plant.heading_trig()
        };
        let out = self.law.step(
            &mut CarLawInput {
                t,
                reference,
                pose: meas,
                speed: v,
                steering: phi,
                dt: io.dt,
                heading_trig,
                tan_steering: plant.tan_steering(),
            },
            io.term_slots(log_now),
        );
        let (ns, nv) = io.noise.sample();
        let (sa, va) = plant
            .actuators()
            .saturate(out.steering + ns, out.speed + nv);
        let a_long = plant.actuators().acceleration(va);
        let a_lat = v * plant.yaw_rate();
        // Metric errors on the true pose: Eq. 13 against the virtual car (tracking), or
        // Eq. 29 / 31 at the control point against its closest path point (path following,
        // as Table 4 reports them), plus the rear axle's distance to the path.
        let (mut ye_rear, mut the_rear) = (None, None);
        let (xe, ye, the) = match self.control_point.as_deref_mut() {
            Some(metric) => {
                // In reverse the path's tangent is the direction of travel: the control point and
                // the heading error are the travel frame's (heading + pi, the point behind).
                let reverse = reference.gear().is_reverse();
                let (pose, heading_trig) = if reverse {
                    let (s, c) = plant.heading_trig();
                    (cybercar_core::control::travel_pose(&pose), (-s, -c))
                } else {
                    (pose, plant.heading_trig())
                };
                let proj = match metric {
                    // Chosen at build only for a law that has one.
                    ControlPointMetric::Law => self
                        .law
                        .control_point_projection()
                        .copied()
                        .unwrap_or_default(),
                    ControlPointMetric::Own(tr) => {
                        let cp = control_point_rotated(&pose, heading_trig, self.look_ahead);
                        tr.update(t, cp.x, cp.y);
                        *tr.last()
                    }
                };
                let (p, off) = (proj.point, proj.offset);
                let the = wrap_angle(pose.theta - p.pose.theta);
                if self.look_ahead == 0.0 {
                    // Without look-ahead the control point is the rear axle: the rear tracker
                    // would repeat this one's search (same start, same queries), so reuse it.
                    if self.rear.is_some() {
                        (ye_rear, the_rear) = (Some(off), Some(the));
                    }
                } else if let Some(rt) = self.rear.as_deref_mut() {
                    let pr = rt.update(t, pose.x, pose.y);
                    ye_rear = Some(rt.last().offset);
                    // The car's heading against the path tangent at the rear axle's own
                    // closest point (Table 4 F's angle at the car).
                    the_rear = Some(wrap_angle(pose.theta - pr.pose.theta));
                }
                (None, off, the)
            }
            None => {
                let (r, ref_trig) = reference.sample();
                let e = relative_pose_rotated(&r.pose, ref_trig, &pose);
                (Some(e.x), e.y, e.theta)
            }
        };
        io.metrics.add(&StepSample {
            t,
            xe,
            ye: Some(ye),
            theta_e: Some(the),
            accel_lat: Some(a_lat),
            accel_long: Some(a_long),
            steering_cmd: Some(out.steering),
            speed_cmd: Some(out.speed),
            ye_rear_axle: ye_rear,
            theta_e_rear_axle: the_rear,
            ..Default::default()
        });
        if log_now {
            io.time.push(t);
            let (r, _) = reference.sample();
            let log = &mut *self.log;
            log.reference.push(CarReferenceRow {
                x: r.pose.x,
                y: r.pose.y,
                theta: r.pose.theta,
                v: r.v,
                w: r.w,
                curvature: r.curvature,
                accel_long: r.accel_long,
                accel_lat: r.accel_lat,
                steering: reference.steering_at(r.curvature),
                gear: f64::from(r.gear.sign()),
            });
            log.state.push(CarStateRow {
                x: pose.x,
                y: pose.y,
                theta: pose.theta,
                v,
                yaw_rate: plant.yaw_rate(),
                steering: phi,
                accel_long: a_long,
                accel_lat: a_lat,
            });
            log.command.push(CarCommandRow {
                steering: out.steering,
                speed: out.speed,
                noise_steering: ns,
                noise_speed: nv,
                steering_applied: sa,
                speed_applied: va,
            });
            match (&mut log.errors, xe) {
                (CarErrors::Tracking(c), Some(xe)) => c.push(TrackingErrorsRow {
                    xe,
                    ye,
                    theta_e: the,
                }),
                (CarErrors::Path(c), _) => c.push(PathErrorsRow {
                    ye,
                    theta_e: the,
                    ye_rear_axle: ye_rear.unwrap_or(ye),
                }),
                // The frame is fixed at build: tracking errors always have x_e.
                (CarErrors::Tracking(_), None) => {}
            }
            io.log_terms();
        }
        plant.step(sa, va);
    }
}

/// The AGV's part of a step: plant, law, load changes, the speed of the last step and the log.
struct AgvStep<'a> {
    plant: &'a mut Agv,
    law: &'a mut dyn AgvLaw,
    next_load: &'a mut usize,
    last_speed: &'a mut f64,
    log: &'a mut AgvLog,
}

impl AgvStep<'_> {
    /// Loads, law, disturbances, plant, metrics and log of one control period at `t` s.
    #[inline]
    fn step(
        &mut self,
        mut trajectory: Option<&mut Reference<'_, '_>>,
        sc: &Scenario,
        t: f64,
        first: bool,
        log_now: bool,
        io: &mut LoopIo,
    ) {
        let plant = &mut *self.plant;
        apply_loads(plant, &sc.loads, self.next_load, t);
        let pose = plant.pose();
        let (v, w) = (plant.speed(), plant.yaw_rate());
        let m = plant.measurement();
        let (mx, my, mth) = io.noise.measurement();
        let meas_pose = Pose::new(pose.x + mx, pose.y + my, pose.theta + mth);
        let out = self.law.step(
            &mut AgvLawInput {
                t,
                trajectory: trajectory.as_deref_mut(),
                pose: meas_pose,
                measurement: m,
                model: plant.model(),
                dt: io.dt,
            },
            io.term_slots(log_now),
        );
        let mut dist = (0.0, 0.0);
        for d in &sc.disturbances {
            let (a, b) = d.torque_at(t);
            dist.0 += a;
            dist.1 += b;
        }
        let a_long = (v - *self.last_speed) / io.dt;
        *self.last_speed = v;
        let (e_v, e_phi) = (out.ref_v - v, out.ref_phi - pose.theta);
        let sampled = trajectory.map(|r| r.sample());
        let (xe, ye, the) = match &sampled {
            Some((r, ref_trig)) => {
                let e = relative_pose_rotated(&r.pose, *ref_trig, &pose);
                (Some(e.x), Some(e.y), Some(e.theta))
            }
            None => (None, None, None),
        };
        let cascade = sampled.is_some();
        io.metrics.add(&StepSample {
            t,
            xe,
            ye,
            theta_e: the,
            accel_lat: cascade.then_some(v * w),
            accel_long: cascade.then_some(if first { 0.0 } else { a_long }),
            torque_cmd: Some(out.torque),
            velocity_error: (!cascade).then_some(e_v),
            direction_error: (!cascade).then_some(e_phi),
            ..Default::default()
        });
        plant.step(out.torque.0, out.torque.1, dist);
        if log_now {
            io.time.push(t);
            let (ta, tb) = plant.applied_torques();
            let state = AgvStateRow {
                x: pose.x,
                y: pose.y,
                phi: pose.theta,
                v,
                phi_dot: w,
                v_measured: m.v,
                phi_dot_measured: m.phi_dot,
                phi_measured: m.phi,
            };
            let command = AgvCommandRow {
                torque_right: out.torque.0,
                torque_left: out.torque.1,
                torque_right_applied: ta,
                torque_left_applied: tb,
                disturbance_right: dist.0,
                disturbance_left: dist.1,
                speed: out.ref_v,
                turn_rate: out.ref_phi_dot,
            };
            match &mut *self.log {
                AgvLog::References {
                    reference,
                    state: st,
                    command: cmd,
                    errors,
                } => {
                    reference.push(AgvReferenceRow {
                        v: out.ref_v,
                        phi_dot: out.ref_phi_dot,
                        phi: out.ref_phi,
                    });
                    st.push(state);
                    cmd.push(command);
                    errors.push(AgvErrorsRow {
                        velocity: e_v,
                        direction: e_phi,
                    });
                }
                AgvLog::Cascade {
                    reference,
                    state: st,
                    command: cmd,
                    errors,
                } => {
                    let (rx, ry, gear) =
                        sampled.map_or((0.0, 0.0, 1), |(r, _)| (r.pose.x, r.pose.y, r.gear.sign()));
                    reference.push(CascadeReferenceRow {
                        v: out.ref_v,
                        phi_dot: out.ref_phi_dot,
                        phi: out.ref_phi,
                        x: rx,
                        y: ry,
                        gear: f64::from(gear),
                    });
                    st.push(state);
                    cmd.push(command);
                    errors.push(CascadeErrorsRow {
                        velocity: e_v,
                        direction: e_phi,
                        xe: xe.unwrap_or(0.0),
                        ye: ye.unwrap_or(0.0),
                        theta_e: the.unwrap_or(0.0),
                    });
                }
            }
            io.log_terms();
        }
    }
}

/// Applies the load changes due by `t` s (`loads` sorted by time; `next` the first not applied).
#[inline]
fn apply_loads(plant: &mut Agv, loads: &[LoadChange], next: &mut usize, t: f64) {
    while let Some(l) = loads.get(*next) {
        if l.time_s > t {
            break;
        }
        plant.set_mass(l.mass_kg);
        *next += 1;
    }
}
