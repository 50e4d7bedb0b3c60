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

use cybercar_core::control::{
    control_point, control_point_rotated, relative_pose_rotated, Headings, StepTrig,
};
use cybercar_core::path::ClosestPointTracker;
use cybercar_core::profile::Motion;
use cybercar_core::trajectory::TrajectoryCursor;
use cybercar_core::{wrap_angle, Pose, RefSample};

use crate::error::SimError;
use crate::laws::{
    agv_law, car_law, AgvLaw, AgvLawInput, CarContext, CarLaw, CarLawInput, MetricFrame,
    ReferenceUse, MAX_TERMS,
};
use crate::log::{Channel, RunLog, VehicleKind};
use crate::metrics::{MetricsAccumulator, StepSample};
use crate::noise::InputNoise;
use crate::plan::Plan;
use crate::plants::agv::Agv;
use crate::plants::bicycle::Bicycle;
use crate::scenario::{LoadChange, Scenario, MAX_STEPS};

/// Extra simulated time after the trajectory's end (default duration), s: lets errors settle.
pub const SETTLE_S: f64 = 5.0;
/// Default AGV experiment length without a trajectory, s.
pub const AGV_DEFAULT_S: f64 = 15.0;

/// Runs a scenario to the end and returns its log (with metrics).
pub fn run(scenario: &Scenario) -> Result<RunLog, SimError> {
    let plan = Plan::for_scenario(scenario)?;
    let mut sim = Simulation::new(scenario, plan.as_ref())?;
    while sim.step() {}
    let log = sim.finish();
    crate::finite::check_run(scenario, &log)?;
    Ok(log)
}

/// Column buffer of one channel, preallocated.
#[derive(Clone, Debug)]
struct ChannelBuf {
    topic: &'static str,
    fields: &'static [&'static str],
    data: Vec<Vec<f64>>,
}

impl ChannelBuf {
    fn new(topic: &'static str, fields: &'static [&'static str], cap: usize) -> Self {
        ChannelBuf {
            topic,
            fields,
            data: fields.iter().map(|_| Vec::with_capacity(cap)).collect(),
        }
    }
    /// Appends one sample: `values[i]` to field `i`. Values past the channel's fields are dropped
    /// (the AGV channels log a prefix); too few would leave columns short, so that is a bug.
    #[inline]
    fn push(&mut self, values: &[f64]) {
        debug_assert!(
            values.len() >= self.data.len(),
            "{}: {} values for {} fields",
            self.topic,
            values.len(),
            self.data.len()
        );
        for (col, v) in self.data.iter_mut().zip(values) {
            col.push(*v);
        }
    }
    fn into_channel(self) -> Channel {
        Channel {
            topic: self.topic.to_string(),
            fields: self.fields.iter().map(|f| f.to_string()).collect(),
            data: self.data,
        }
    }
}

const CAR_REFERENCE: &[&str] = &[
    "x",
    "y",
    "theta",
    "v",
    "w",
    "curvature",
    "accel_long",
    "accel_lat",
    "steering",
];
const CAR_STATE: &[&str] = &[
    "x",
    "y",
    "theta",
    "v",
    "yaw_rate",
    "steering",
    "accel_long",
    "accel_lat",
];
const CAR_COMMAND: &[&str] = &[
    "steering",
    "speed",
    "noise_steering",
    "noise_speed",
    "steering_applied",
    "speed_applied",
];
const TRACKING_ERRORS: &[&str] = &["xe", "ye", "theta_e"];
const PATH_ERRORS: &[&str] = &["ye", "theta_e", "ye_rear_axle"];
/// AGV reference fields; the cascade adds the trajectory's x, y (the first three otherwise).
const AGV_REFERENCE: &[&str] = &["v", "phi_dot", "phi", "x", "y"];
const AGV_STATE: &[&str] = &[
    "x",
    "y",
    "phi",
    "v",
    "phi_dot",
    "v_measured",
    "phi_dot_measured",
    "phi_measured",
];
const AGV_COMMAND: &[&str] = &[
    "torque_right",
    "torque_left",
    "torque_right_applied",
    "torque_left_applied",
    "disturbance_right",
    "disturbance_left",
    "speed",
    "turn_rate",
];
/// AGV error fields; the cascade adds Eq. 13's errors (the first two otherwise).
const AGV_ERRORS: &[&str] = &["velocity", "direction", "xe", "ye", "theta_e"];

/// Most values the preallocated log may hold (samples x columns): 5e7 f64, 400 MB.
pub const MAX_LOG_VALUES: usize = 50_000_000;

/// Upper bound on the logged columns of either vehicle, time included.
const LOG_COLUMNS: usize = {
    let car = CAR_REFERENCE.len() + CAR_STATE.len() + CAR_COMMAND.len() + PATH_ERRORS.len();
    let agv = AGV_REFERENCE.len() + AGV_STATE.len() + AGV_COMMAND.len() + AGV_ERRORS.len();
    1 + MAX_TERMS + if car > agv { car } else { agv }
};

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
        rear: Option<ClosestPointTracker<'p, f64>>,
        /// Look-ahead of the control point, m.
        look_ahead: f64,
        /// What the loop samples for the law on unlogged steps.
        reference_use: ReferenceUse,
    },
    Agv {
        plant: Agv,
        law: Box<dyn AgvLaw>,
        next_load: usize,
        last_speed: f64,
    },
}

/// A scenario being simulated, step by step.
#[derive(Debug)]
pub struct Simulation<'p> {
    sc: Scenario,
    plan: Option<&'p Plan>,
    /// The monotone-time sampling cursor on the plan (the loop's time only increases).
    cursor: Option<TrajectoryCursor<'p, f64>>,
    rig: Rig<'p>,
    io: LoopIo,
    k: u64,
    steps: u64,
    dt: f64,
    log_countdown: usize,
}

/// What both vehicles' steps share: the input noise, the metrics, the log buffers, the period.
#[derive(Debug)]
struct LoopIo {
    noise: InputNoise,
    metrics: MetricsAccumulator,
    time: Vec<f64>,
    reference: ChannelBuf,
    state: ChannelBuf,
    command: ChannelBuf,
    errors: ChannelBuf,
    controller: ChannelBuf,
    dt: f64,
}

impl<'p> Simulation<'p> {
    /// Builds the plant, law, noise and preallocated log for `scenario` (validated again here);
    /// `plan` is the planned trajectory of car and cascade scenarios ([`Plan::for_scenario`]).
    pub fn new(scenario: &Scenario, plan: Option<&'p Plan>) -> Result<Self, SimError> {
        scenario.validate()?;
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
        if cap.saturating_mul(LOG_COLUMNS) > MAX_LOG_VALUES {
            return Err(SimError::invalid(
                knob,
                format!(
                    "{cap} logged samples x {LOG_COLUMNS} columns exceed {MAX_LOG_VALUES} values; \
                     raise period_s or log_decimation, or shorten duration_s"
                ),
            ));
        }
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
        let metrics =
            MetricsAccumulator::new(sc.metrics, steps as usize, dt, first_dist, sc.is_agv())
                .with_rms_window_end(rms_window_end);
        let start_pose = sc
            .initial_pose
            .map(|p| Pose::new(p.x, p.y, p.theta))
            .or_else(|| plan.map(|p| p.sample(0.0).pose))
            .unwrap_or_default();
        let (rig, reference, state, command, errors, controller) = if let Some(car) = &sc.car {
            let plan = plan
                .ok_or_else(|| SimError::invalid("path", "a car scenario needs a planned path"))?;
            let mut plant = Bicycle::new(car.wheelbase_m, car.actuators(), dt, sc.substeps)?;
            let r0 = plan.sample(0.0);
            plant.reset(start_pose, r0.v, 0.0);
            let law = car_law(
                &sc.controller,
                &CarContext {
                    plan,
                    start: start_pose,
                    period_s: dt,
                },
            )?;
            let fields = law.term_names();
            let (path_following, look_ahead) = match law.metric_frame() {
                MetricFrame::Trajectory => (false, 0.0),
                MetricFrame::Path { look_ahead } => (true, look_ahead),
            };
            let cp = control_point(&start_pose, look_ahead);
            // Without measurement noise the law projects the true control point: the metrics
            // reuse its projection (one closest-point search a step, not two).
            let control_point = path_following.then(|| {
                if !noise.measurement_on() && law.control_point_projection().is_some() {
                    ControlPointMetric::Law
                } else {
                    let mut t = plan.tracker();
                    t.relocate(cp.x, cp.y);
                    ControlPointMetric::Own(t)
                }
            });
            let rear = path_following.then(|| {
                let mut t = plan.tracker();
                t.relocate(start_pose.x, start_pose.y);
                t
            });
            // The trajectory frame's metrics need the geometry whatever the law reads.
            let reference_use = match law.reference_use() {
                ReferenceUse::Motion if !path_following => ReferenceUse::NoSteering,
                u => u,
            };
            (
                Rig::Car {
                    plant,
                    law,
                    control_point,
                    rear,
                    look_ahead,
                    reference_use,
                },
                ChannelBuf::new("/reference", CAR_REFERENCE, cap),
                ChannelBuf::new("/state", CAR_STATE, cap),
                ChannelBuf::new("/command", CAR_COMMAND, cap),
                ChannelBuf::new(
                    "/errors",
                    if path_following {
                        PATH_ERRORS
                    } else {
                        TRACKING_ERRORS
                    },
                    cap,
                ),
                ChannelBuf::new("/controller", fields, cap),
            )
        } else {
            let cfg = sc.agv.ok_or_else(|| SimError::invalid("agv", "missing"))?;
            let mut plant = Agv::new(cfg, dt, sc.substeps)?;
            plant.reset(start_pose);
            let law = agv_law(&sc, &cfg, plan)?;
            let fields = law.term_names();
            let cascade = plan.is_some();
            (
                Rig::Agv {
                    plant,
                    law,
                    next_load: 0,
                    last_speed: 0.0,
                },
                ChannelBuf::new(
                    "/reference",
                    &AGV_REFERENCE[..if cascade { 5 } else { 3 }],
                    cap,
                ),
                ChannelBuf::new("/state", AGV_STATE, cap),
                ChannelBuf::new("/command", AGV_COMMAND, cap),
                ChannelBuf::new("/errors", &AGV_ERRORS[..if cascade { 5 } else { 2 }], cap),
                ChannelBuf::new("/controller", fields, cap),
            )
        };
        let mut loads = sc.loads.clone();
        loads.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
        let mut sc = sc;
        sc.loads = loads;
        Ok(Simulation {
            sc,
            plan,
            cursor: plan.map(|p| p.trajectory().cursor()),
            rig,
            io: LoopIo {
                noise,
                metrics,
                time: Vec::with_capacity(cap),
                reference,
                state,
                command,
                errors,
                controller,
                dt,
            },
            k: 0,
            steps,
            dt,
            log_countdown: 0,
        })
    }

    /// Number of control steps the run takes.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time of the next step, s.
    pub fn time(&self) -> f64 {
        self.k as f64 * self.dt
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
        let ok = match &mut self.rig {
            Rig::Car {
                plant,
                law,
                control_point,
                rear,
                look_ahead,
                reference_use,
            } => match self.cursor.as_mut() {
                Some(plan) => {
                    let mut car = CarStep {
                        plant,
                        law: law.as_mut(),
                        control_point: control_point.as_mut(),
                        rear: rear.as_mut(),
                        look_ahead: *look_ahead,
                        reference_use: *reference_use,
                    };
                    car.step(plan, t, log_now, &mut self.io);
                    true
                }
                None => false,
            },
            Rig::Agv {
                plant,
                law,
                next_load,
                last_speed,
            } => {
                let mut agv = AgvStep {
                    plant,
                    law: law.as_mut(),
                    next_load,
                    last_speed,
                };
                agv.step(
                    self.cursor.as_mut(),
                    &self.sc,
                    t,
                    self.k == 0,
                    log_now,
                    &mut self.io,
                );
                true
            }
        };
        if !ok {
            return false;
        }
        self.k += 1;
        true
    }

    /// The log of the run so far, with its metrics.
    pub fn finish(self) -> RunLog {
        let io = self.io;
        let metrics = io.metrics.finish();
        let (planned_path, waypoints) = match self.plan {
            Some(p) => (p.polyline().to_vec(), p.waypoints().to_vec()),
            None => (Vec::new(), Vec::new()),
        };
        RunLog {
            scenario: self.sc.name.clone(),
            vehicle: if self.sc.is_agv() {
                VehicleKind::Agv
            } else {
                VehicleKind::Car
            },
            time: io.time,
            channels: vec![
                io.reference.into_channel(),
                io.state.into_channel(),
                io.command.into_channel(),
                io.errors.into_channel(),
                io.controller.into_channel(),
            ],
            planned_path,
            waypoints,
            metrics,
        }
    }
}

/// Where a path-following run's metrics project the true control point onto the path.
#[derive(Debug)]
enum ControlPointMetric<'p> {
    /// The law's own projection of the measured control point, which is the true one when
    /// nothing is measured with noise.
    Law,
    /// A tracker of the metrics' own.
    Own(ClosestPointTracker<'p, f64>),
}

/// The car's part of a step: plant, law and the metric projections.
struct CarStep<'a, 'p> {
    plant: &'a mut Bicycle,
    law: &'a mut (dyn CarLaw + 'p),
    control_point: Option<&'a mut ControlPointMetric<'p>>,
    rear: Option<&'a mut ClosestPointTracker<'p, f64>>,
    look_ahead: f64,
    reference_use: ReferenceUse,
}

/// The reference of a step a [`ReferenceUse::Motion`] law reads and the loop does not log: the
/// profile's motion at `t` s (arc length, speed, acceleration: the bits the full sample has), the
/// geometry NaN; and NaN for the heading's sin and cos.
#[inline]
fn motion_reference(t: f64, m: Motion<f64>) -> (RefSample<f64>, (f64, f64)) {
    let nan = f64::NAN;
    let sample = RefSample {
        t,
        s: m.s,
        pose: Pose::new(nan, nan, nan),
        v: m.v,
        w: nan,
        curvature: nan,
        accel_long: m.a,
        accel_lat: nan,
        w_dot: nan,
        steering: nan,
    };
    (sample, (nan, nan))
}

impl CarStep<'_, '_> {
    /// Reference, law, noise, plant, metrics and log of one control period at `t` s.
    #[inline]
    fn step(
        &mut self,
        plan: &mut TrajectoryCursor<'_, f64>,
        t: f64,
        log_now: bool,
        io: &mut LoopIo,
    ) {
        let plant = &mut *self.plant;
        // The whole sample on logged steps; otherwise what the law reads.
        let (r, ref_trig) = match self.reference_use {
            _ if log_now => plan.sample_with_heading(t),
            ReferenceUse::Full => plan.sample_with_heading(t),
            ReferenceUse::NoSteering => plan.sample_for_control(t),
            ReferenceUse::Motion => motion_reference(t, plan.motion(t)),
        };
        let pose = plant.pose();
        let (v, phi) = (plant.speed(), plant.steering());
        let (mx, my, mth) = io.noise.measurement();
        let meas = Pose::new(pose.x + mx, pose.y + my, wrap_angle(pose.theta + mth));
        let trig = StepTrig {
            headings: Headings {
                desired: ref_trig,
                actual: if io.noise.heading_noise_on() {
                    meas.theta.sin_cos()
                } else {
                    plant.heading_trig()
                },
            },
            tan_steering: plant.tan_steering(),
        };
        let out = self.law.step(&CarLawInput {
            t,
            reference: r,
            pose: meas,
            speed: v,
            steering: phi,
            dt: io.dt,
            trig,
        });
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
                let proj = match metric {
                    // Chosen at build only for a law that has one.
                    ControlPointMetric::Law => self
                        .law
                        .control_point_projection()
                        .copied()
                        .unwrap_or_default(),
                    ControlPointMetric::Own(tr) => {
                        let cp =
                            control_point_rotated(&pose, plant.heading_trig(), self.look_ahead);
                        tr.update(cp.x, cp.y);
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
                    let pr = rt.update(pose.x, pose.y);
                    ye_rear = Some(rt.last().offset);
                    // The car's heading against the path tangent at the rear axle's own
                    // closest point (Table 4 F's angle at the car).
                    the_rear = Some(wrap_angle(pose.theta - pr.pose.theta));
                }
                (None, off, the)
            }
            None => {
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
            let p = r.pose;
            io.reference.push(&[
                p.x,
                p.y,
                p.theta,
                r.v,
                r.w,
                r.curvature,
                r.accel_long,
                r.accel_lat,
                r.steering,
            ]);
            io.state.push(&[
                pose.x,
                pose.y,
                pose.theta,
                v,
                plant.yaw_rate(),
                phi,
                a_long,
                a_lat,
            ]);
            io.command.push(&[out.steering, out.speed, ns, nv, sa, va]);
            match xe {
                Some(x) => io.errors.push(&[x, ye, the]),
                None => io.errors.push(&[ye, the, ye_rear.unwrap_or(ye)]),
            }
            io.controller.push(&out.terms[..]);
        }
        plant.step(sa, va);
    }
}

/// The AGV's part of a step: plant, law, load changes and the speed of the last step.
struct AgvStep<'a> {
    plant: &'a mut Agv,
    law: &'a mut dyn AgvLaw,
    next_load: &'a mut usize,
    last_speed: &'a mut f64,
}

impl AgvStep<'_> {
    /// Loads, law, disturbances, plant, metrics and log of one control period at `t` s.
    #[inline]
    fn step(
        &mut self,
        plan: Option<&mut TrajectoryCursor<'_, f64>>,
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
        // The cascade's outer law does not read the steering angle (nor does the log, here).
        let sampled = plan.map(|p| p.sample_for_control(t));
        let r = sampled.map(|(r, _)| r);
        let out = self.law.step(&AgvLawInput {
            t,
            trajectory: r,
            pose: meas_pose,
            measurement: m,
            model: plant.model(),
            dt: io.dt,
        });
        let mut dist = (0.0, 0.0);
        for d in &sc.disturbances {
            let (a, b) = d.torque_at(t);
            dist.0 += a;
            dist.1 += b;
        }
        let a_long = (v - *self.last_speed) / io.dt;
        *self.last_speed = v;
        let (e_v, e_phi) = (out.ref_v - v, out.ref_phi - pose.theta);
        let (xe, ye, the) = match &sampled {
            Some((r, ref_trig)) => {
                let e = relative_pose_rotated(&r.pose, *ref_trig, &pose);
                (Some(e.x), Some(e.y), Some(e.theta))
            }
            None => (None, None, None),
        };
        let cascade = r.is_some();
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
            // Channels carry only the fields that exist (push drops the rest): no NaN fillers.
            let (rx, ry) = r.map_or((0.0, 0.0), |r| (r.pose.x, r.pose.y));
            io.reference
                .push(&[out.ref_v, out.ref_phi_dot, out.ref_phi, rx, ry]);
            io.state
                .push(&[pose.x, pose.y, pose.theta, v, w, m.v, m.phi_dot, m.phi]);
            let (ta, tb) = plant.applied_torques();
            io.command.push(&[
                out.torque.0,
                out.torque.1,
                ta,
                tb,
                dist.0,
                dist.1,
                out.ref_v,
                out.ref_phi_dot,
            ]);
            let none = 0.0;
            io.errors.push(&[
                e_v,
                e_phi,
                xe.unwrap_or(none),
                ye.unwrap_or(none),
                the.unwrap_or(none),
            ]);
            io.controller.push(&out.terms[..]);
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
