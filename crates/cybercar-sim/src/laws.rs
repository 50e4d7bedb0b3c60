//! The control laws in the loop: one object-safe trait per vehicle ([`CarLaw`]: reference and
//! measurements to speed and steering commands; [`AgvLaw`]: to wheel torques), and one generic
//! adapter per kind of input a core law reads (see [`cybercar_core::control::registry`]):
//!
//! - [`ViaReference`]: the reference sample and the car's measurements;
//! - [`ViaFootPoint`]: also the closest path point of a point of the car;
//! - [`ViaGoal`]: also the rear axle's foot point and a goal ahead on the path;
//! - [`ViaControlPoint`]: the closest path point of a control point ahead of the car and the
//!   planned motion only (path following);
//! - [`CmsmcLaw`], [`SwitchingLaw`], [`CascadeLaw`]: the AGV's.
//!
//! On a reverse leg (the reference's gear -1) the `foot_point`, `goal` and `control_point` adapters
//! run their law in the travel frame ([`cybercar_core::control::reverse`]: the car's heading + pi,
//! its speed and wheel angle negated; the tracked point, goal and control point behind the rear
//! axle) and negate its commands; the `reference` laws handle the gear in their own step.
//!
//! A law's logged terms are its core output's declared terms ([`LawOutput::TERMS`]): the
//! `/controller` channel logs every one of them under its declared name.
//!
//! A user's own car law in Rust implements [`CarLaw`] (or goes through an adapter by implementing
//! the core's [`Law`] and one of the `Reads*` traits); the built-ins are listed once in
//! [`cybercar_core::for_each_law`].

use cybercar_core::control::CascadeOuterConfig;
use cybercar_core::control::{
    control_point, control_point_rotated, CarCommands, CarInput, CascadeOuter, CascadeOuterInput,
    Cmsmc, CmsmcConfig, CmsmcInput, ConfigError, Headings, Law, LawOutput, Measured,
    ReadsControlPoint, ReadsFootPoint, ReadsGoal, SteeringTrig, StepTrig, Switching, SwitchingSmc,
    SwitchingSmcInput,
};
use cybercar_core::control::{travel_input, travel_measured, travel_pose};
use cybercar_core::path::{Path, Projection};
use cybercar_core::trajectory::{
    IncrementalReference, SampledReference, Trajectory, TrajectoryCursor,
};
use cybercar_core::{ControlSample, Gear, Pose};
use serde::{Deserialize, Serialize};

use crate::error::{non_negative, positive, SimError};
use crate::leg_tracker::LegTracker;
use crate::plants::agv::{AgvConfig, AgvMeasurement, AgvModel};
use crate::signals::AgvReferenceSpec;

/// Most terms one law logs (the `/controller` channel's fields).
pub const MAX_TERMS: usize = 32;

/// The reference of one step, sampled when first asked for: a law that reads only the planned
/// motion (path following) does not pay for the path's geometry on the steps nothing else needs
/// it, and the loop reads the same sample the law read.
///
/// It comes from one of three sources: the loop's [`IncrementalReference`] at step k (what
/// [`Simulation`](crate::runner::Simulation) steps by default), a [`SampledReference`] of the
/// same steps shared by many runs (the same bits, read from memory), or a random-access
/// [`TrajectoryCursor`] at any time.
#[derive(Debug)]
pub struct Reference<'c, 'p> {
    source: Source<'c, 'p>,
    sample: Option<(ControlSample<f64>, (f64, f64))>,
}

/// Where a [`Reference`] takes its sample from.
#[derive(Debug)]
enum Source<'c, 'p> {
    /// A cursor at time t, s.
    Cursor(&'c mut TrajectoryCursor<'p, f64>, f64),
    /// An incremental reference at step k, with the steps' shared table if there is one.
    Steps(
        &'c mut IncrementalReference<'p, f64>,
        Option<&'c SampledReference<f64>>,
        u64,
    ),
}

impl<'c, 'p> Reference<'c, 'p> {
    /// The reference of `cursor`'s trajectory at `t` s, not sampled yet.
    #[inline]
    pub fn new(cursor: &'c mut TrajectoryCursor<'p, f64>, t: f64) -> Self {
        Reference {
            source: Source::Cursor(cursor, t),
            sample: None,
        }
    }

    /// The reference at step `k` of `steps` (read from `table` where it holds step k: the same
    /// bits), not sampled yet.
    #[inline]
    pub fn stepped(
        steps: &'c mut IncrementalReference<'p, f64>,
        table: Option<&'c SampledReference<f64>>,
        k: u64,
    ) -> Self {
        Reference {
            source: Source::Steps(steps, table, k),
            sample: None,
        }
    }

    /// The sample (without the steering angle) and (sin, cos) of its heading, from the path
    /// tangent.
    #[inline]
    pub fn sample(&mut self) -> (ControlSample<f64>, (f64, f64)) {
        match self.sample {
            Some(s) => s,
            None => {
                let s = match &mut self.source {
                    Source::Cursor(c, t) => c.sample_for_control(*t),
                    Source::Steps(inc, table, k) => match table.and_then(|tb| tb.get(*k)) {
                        Some(&s) => s,
                        None => inc.control_sample(*k),
                    },
                };
                self.sample = Some(s);
                s
            }
        }
    }

    /// The planned speed (m/s, signed: negative in reverse) and acceleration (m/s^2): the same
    /// bits as the sample's `v` and `accel_long`.
    #[inline]
    pub fn motion(&mut self) -> (f64, f64) {
        if let Some((s, _)) = &self.sample {
            return (s.v, s.accel_long);
        }
        match &mut self.source {
            Source::Cursor(c, t) => {
                let m = c.motion(*t);
                if c.gear(*t).is_reverse() {
                    (-m.v, -m.a)
                } else {
                    (m.v, m.a)
                }
            }
            Source::Steps(inc, table, k) => match table.and_then(|tb| tb.get(*k)) {
                Some((s, _)) => (s.v, s.accel_long),
                None => {
                    let m = inc.motion(*k);
                    (m.v, m.a)
                }
            },
        }
    }

    /// The gear of the reference at this step.
    #[inline]
    pub fn gear(&mut self) -> Gear {
        if let Some((s, _)) = &self.sample {
            return s.gear;
        }
        match &mut self.source {
            Source::Cursor(c, t) => c.gear(*t),
            Source::Steps(inc, table, k) => match table.and_then(|tb| tb.get(*k)) {
                Some((s, _)) => s.gear,
                None => inc.gear_at(*k),
            },
        }
    }

    /// The reference steering angle atan(l kappa) of the trajectory's wheelbase at curvature
    /// `curvature`, rad.
    #[inline]
    pub fn steering_at(&self, curvature: f64) -> f64 {
        match &self.source {
            Source::Cursor(c, _) => c.trajectory().steering_at(curvature),
            Source::Steps(inc, _, _) => inc.trajectory().steering_at(curvature),
        }
    }
}

/// What a car law reads each step.
#[derive(Debug)]
pub struct CarLawInput<'r, 'c, 'p> {
    /// Time, s.
    pub t: f64,
    /// The reference at `t`.
    pub reference: &'r mut Reference<'c, 'p>,
    /// Measured pose.
    pub pose: Pose<f64>,
    /// Measured speed, m/s.
    pub speed: f64,
    /// Measured wheel angle, rad.
    pub steering: f64,
    /// Control period, s.
    pub dt: f64,
    /// (sin, cos) of the measured heading the loop already has (from the plant's integrator,
    /// or of the noisy measurement).
    pub heading_trig: (f64, f64),
    /// tan of the measured wheel angle (the plant keeps it).
    pub tan_steering: f64,
}

impl CarLawInput<'_, '_, '_> {
    /// The shared core input, with the step's trigonometry: the reference heading's from the path
    /// tangent, the measured heading's and the wheel angle's tangent from the plant.
    #[inline]
    pub fn car_input(&mut self) -> CarInput<f64> {
        let (reference, desired) = self.reference.sample();
        let m = self.measured(desired);
        CarInput {
            reference,
            pose: m.pose,
            speed: m.speed,
            steering: m.steering,
            trig: m.trig,
        }
    }

    /// The car's measurements with the step's trigonometry, `desired` being (sin, cos) of the
    /// heading the law follows.
    #[inline]
    fn measured(&self, desired: (f64, f64)) -> Measured<f64> {
        Measured {
            pose: self.pose,
            speed: self.speed,
            steering: self.steering,
            trig: Some(StepTrig {
                headings: Headings {
                    desired,
                    actual: self.heading_trig,
                },
                tan_steering: self.tan_steering,
            }),
        }
    }
}

/// What a car law commands.
#[derive(Clone, Copy, Debug, Default)]
pub struct CarCommand {
    /// Steering command, rad.
    pub steering: f64,
    /// Speed command, m/s.
    pub speed: f64,
}

/// Where the metrics measure a car's error (Table 4 reports path following at its control point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MetricFrame {
    /// Eq. 13 against the virtual car of the trajectory.
    Trajectory,
    /// The lateral offset of the control point `look_ahead` m ahead of the rear axle from its
    /// closest path point (Eq. 29 / 31), and the rear axle's own offset.
    Path {
        /// Look-ahead of the control point, m.
        look_ahead: f64,
    },
}

/// A control law for the car in the loop: reference and measurements in, speed and steering
/// commands out.
pub trait CarLaw: core::fmt::Debug {
    /// Names of the logged terms, in the order [`step`](Self::step) writes them.
    fn term_names(&self) -> Vec<String>;
    /// One step; writes the law's terms to `terms` when given (a logged step). Never fails;
    /// allocation-free.
    fn step(
        &mut self,
        input: &mut CarLawInput<'_, '_, '_>,
        terms: Option<&mut [f64]>,
    ) -> CarCommand;
    /// Where the metrics measure the error (default: against the trajectory).
    fn metric_frame(&self) -> MetricFrame {
        MetricFrame::Trajectory
    }
    /// Whether the law tracks a reverse reference (default: no; a run whose plan has a reverse
    /// leg refuses a law that does not).
    fn reverses(&self) -> bool {
        false
    }
    /// For a law in the [`MetricFrame::Path`] frame that projects the measured control point
    /// onto the path itself: that projection after the last step. Without measurement noise it is
    /// the projection the metrics need, so they take it instead of searching again.
    fn control_point_projection(&self) -> Option<&Projection<f64>> {
        None
    }
}

/// What building a car law may read.
#[derive(Clone, Copy, Debug)]
pub struct CarContext<'p> {
    /// The planned trajectory.
    pub trajectory: &'p Trajectory<f64>,
    /// The car's initial pose.
    pub start: Pose<f64>,
    /// Control period, s.
    pub period_s: f64,
}

/// Builds a core law from its configuration, refusing one designed for another period.
fn build_core<L: Law<f64>>(config: &L::Config, period_s: f64) -> Result<L, SimError> {
    if let Some(design) = L::design_period(config) {
        if design != period_s {
            return Err(SimError::invalid(
                "controller.period",
                format!(
                    "the law's gains are designed for {design} s but the scenario's period_s is {period_s} s; set both"
                ),
            ));
        }
    }
    Ok(L::from_config(config)?)
}

/// A tracker on the plan's first leg (the whole path for a route of one leg), started by a
/// search of that leg from (x, y) m.
fn tracker_at(trajectory: &Trajectory<f64>, x: f64, y: f64) -> LegTracker<'_> {
    LegTracker::new(trajectory, x, y)
}

/// The declared term names of a law's output.
fn names<O: LawOutput<f64>>() -> Vec<String> {
    O::TERMS.iter().map(|t| t.name.to_string()).collect()
}

/// The commands of a car law's output, its terms written to `terms` on a logged step; `planned`
/// is the speed for a law that only steers.
#[inline]
fn commands<O: CarCommands<f64> + LawOutput<f64>>(
    o: &O,
    terms: Option<&mut [f64]>,
    planned: f64,
) -> CarCommand {
    if let Some(t) = terms {
        o.term_values(t);
    }
    CarCommand {
        steering: o.steering_command(),
        speed: o.speed_command().unwrap_or(planned),
    }
}

/// A command of the travel frame ([`cybercar_core::control::reverse`]) as the car's: in
/// `reverse`, speed and wheel angle negated; forward, as it is.
#[inline]
fn from_travel_frame(c: CarCommand, reverse: bool) -> CarCommand {
    if reverse {
        CarCommand {
            steering: -c.steering,
            speed: -c.speed,
        }
    } else {
        c
    }
}

/// The pose a tracker starts from: the start pose, or its travel frame when the trajectory starts
/// in reverse.
fn start_in_travel_frame(ctx: &CarContext<'_>) -> Pose<f64> {
    if ctx.trajectory.sample(0.0).gear.is_reverse() {
        travel_pose(&ctx.start)
    } else {
        ctx.start
    }
}

/// An AGV law's torques and references, its terms written to `terms` on a logged step.
#[inline]
fn agv_command(
    o: &cybercar_core::control::CmsmcOutput<f64, 2>,
    terms: Option<&mut [f64]>,
    (ref_v, ref_phi_dot, ref_phi): (f64, f64, f64),
) -> AgvCommand {
    if let Some(t) = terms {
        o.term_values(t);
    }
    AgvCommand {
        torque: (o.u[0], o.u[1]),
        ref_v,
        ref_phi_dot,
        ref_phi,
    }
}

/// A core law that reads the reference and the car's measurements ([`CarInput`]), and whether it
/// tracks a reverse reference itself (its registry line's `reverses`: the law reads the gear).
#[derive(Debug)]
pub struct ViaReference<L> {
    /// The law.
    pub law: L,
    /// Whether the law tracks a reverse reference.
    pub reverses: bool,
}

impl<L> ViaReference<L>
where
    L: Law<f64, Input = CarInput<f64>> + core::fmt::Debug + 'static,
    L::Output: CarCommands<f64>,
{
    /// Builds the law from its configuration; `reverses`: whether it tracks a reverse reference.
    pub fn build<'p>(
        config: &L::Config,
        ctx: &CarContext<'p>,
        reverses: bool,
    ) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        Ok(Box::new(ViaReference {
            law: build_core::<L>(config, ctx.period_s)?,
            reverses,
        }))
    }
}

impl<L> CarLaw for ViaReference<L>
where
    L: Law<f64, Input = CarInput<f64>> + core::fmt::Debug,
    L::Output: CarCommands<f64>,
{
    fn term_names(&self) -> Vec<String> {
        names::<L::Output>()
    }

    #[inline]
    fn step(&mut self, i: &mut CarLawInput<'_, '_, '_>, terms: Option<&mut [f64]>) -> CarCommand {
        let input = i.car_input();
        let o = self.law.step(&input, i.dt);
        commands(&o, terms, input.reference.v)
    }

    fn reverses(&self) -> bool {
        self.reverses
    }
}

/// A core law that also reads the closest path point of a point of the car ([`ReadsFootPoint`]),
/// with its own closest-point tracker.
#[derive(Debug)]
pub struct ViaFootPoint<'p, L> {
    /// The law.
    pub law: L,
    /// Closest path point (on the current leg) of the point the law follows.
    pub tracker: LegTracker<'p>,
}

impl<'p, L> ViaFootPoint<'p, L>
where
    L: ReadsFootPoint<f64> + core::fmt::Debug + 'p,
    L::Output: CarCommands<f64>,
{
    /// Builds the law and starts its tracker by a whole-path search from the start pose.
    pub fn build(
        config: &L::Config,
        ctx: &CarContext<'p>,
    ) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        let law = build_core::<L>(config, ctx.period_s)?;
        let (x, y) = law.tracked_point(&start_in_travel_frame(ctx));
        Ok(Box::new(ViaFootPoint {
            law,
            tracker: tracker_at(ctx.trajectory, x, y),
        }))
    }
}

impl<L> CarLaw for ViaFootPoint<'_, L>
where
    L: ReadsFootPoint<f64> + core::fmt::Debug,
    L::Output: CarCommands<f64>,
{
    fn term_names(&self) -> Vec<String> {
        names::<L::Output>()
    }

    #[inline]
    fn step(&mut self, i: &mut CarLawInput<'_, '_, '_>, terms: Option<&mut [f64]>) -> CarCommand {
        // One call of the law for both gears (inlined once). In reverse the law runs in the
        // travel frame: the tracked point of the car turned by pi (Stanley's front axle lies
        // behind the rear axle), the path point as it is.
        let reverse = i.reference.gear().is_reverse();
        let car = i.car_input();
        let car = if reverse { travel_input(&car) } else { car };
        let (x, y) = self.law.tracked_point(&car.pose);
        let point = self.tracker.update(i.t, x, y);
        let o = self.law.step(&L::input(&car, point), i.dt);
        from_travel_frame(commands(&o, terms, car.reference.v), reverse)
    }

    fn reverses(&self) -> bool {
        true
    }
}

/// A core law that also reads the rear axle's foot point and a goal ahead of it ([`ReadsGoal`]).
#[derive(Debug)]
pub struct ViaGoal<'p, L> {
    /// The law.
    pub law: L,
    /// Closest path point (on the current leg) of the rear axle.
    pub rear: LegTracker<'p>,
    /// The path (for the goal point).
    pub path: &'p Path<f64>,
}

impl<'p, L> ViaGoal<'p, L>
where
    L: ReadsGoal<f64> + core::fmt::Debug + 'p,
    L::Output: CarCommands<f64>,
{
    /// Builds the law and starts its tracker by a whole-path search from the start pose.
    pub fn build(
        config: &L::Config,
        ctx: &CarContext<'p>,
    ) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        Ok(Box::new(ViaGoal {
            law: build_core::<L>(config, ctx.period_s)?,
            rear: tracker_at(ctx.trajectory, ctx.start.x, ctx.start.y),
            path: ctx.trajectory.path(),
        }))
    }
}

impl<L> CarLaw for ViaGoal<'_, L>
where
    L: ReadsGoal<f64> + core::fmt::Debug,
    L::Output: CarCommands<f64>,
{
    fn term_names(&self) -> Vec<String> {
        names::<L::Output>()
    }

    #[inline]
    fn step(&mut self, i: &mut CarLawInput<'_, '_, '_>, terms: Option<&mut [f64]>) -> CarCommand {
        // One call of the law for both gears (inlined once). In reverse the law runs in the
        // travel frame: the goal ahead along the direction of travel (behind the car), at the
        // look-ahead of the travel speed -v.
        let reverse = i.reference.gear().is_reverse();
        let foot = self.rear.update(i.t, i.pose.x, i.pose.y);
        let travel_speed = if reverse { -i.speed } else { i.speed };
        // The goal stays on the current leg: past a cusp the path runs the other way.
        let goal = self
            .path
            .point_at((foot.s + self.law.goal_distance(travel_speed)).min(self.rear.leg_end_s()));
        let car = i.car_input();
        let car = if reverse { travel_input(&car) } else { car };
        let o = self.law.step(&L::input(&car, foot, goal), i.dt);
        from_travel_frame(commands(&o, terms, car.reference.v), reverse)
    }

    fn reverses(&self) -> bool {
        true
    }
}

/// A core law that steers a control point onto the path ([`ReadsControlPoint`]), with its own
/// closest-point tracker of that point. It reads only the planned motion of the reference.
#[derive(Debug)]
pub struct ViaControlPoint<'p, L> {
    /// The law.
    pub law: L,
    /// Closest point (on the current leg) of the control point.
    pub tracker: LegTracker<'p>,
    /// Look-ahead L_h, m.
    pub look_ahead: f64,
}

impl<'p, L> ViaControlPoint<'p, L>
where
    L: ReadsControlPoint<f64> + core::fmt::Debug + 'p,
    L::Output: CarCommands<f64>,
{
    /// Builds the law and starts its tracker by a whole-path search from the start pose's control
    /// point.
    pub fn build(
        config: &L::Config,
        ctx: &CarContext<'p>,
    ) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        let law = build_core::<L>(config, ctx.period_s)?;
        let look_ahead = law.look_ahead();
        let cp = control_point(&start_in_travel_frame(ctx), look_ahead);
        Ok(Box::new(ViaControlPoint {
            law,
            tracker: tracker_at(ctx.trajectory, cp.x, cp.y),
            look_ahead,
        }))
    }
}

impl<L> CarLaw for ViaControlPoint<'_, L>
where
    L: ReadsControlPoint<f64> + core::fmt::Debug,
    L::Output: CarCommands<f64>,
{
    fn term_names(&self) -> Vec<String> {
        names::<L::Output>()
    }

    #[inline]
    fn step(&mut self, i: &mut CarLawInput<'_, '_, '_>, terms: Option<&mut [f64]>) -> CarCommand {
        // One call of the law for both gears (inlined once). In reverse the law runs in the
        // travel frame: the control point of Eq. 31 `look_ahead` m along the heading + pi,
        // behind the rear axle, and the planned motion along the travel (-v, -a).
        let reverse = i.reference.gear().is_reverse();
        let (s, c) = i.heading_trig;
        let (pose, trig) = if reverse {
            (travel_pose(&i.pose), (-s, -c))
        } else {
            (i.pose, (s, c))
        };
        // The control point (Eq. 31) from the measured heading's sin and cos the loop has.
        let cp = control_point_rotated(&pose, trig, self.look_ahead);
        let point = self.tracker.update(i.t, cp.x, cp.y);
        let (v, accel) = i.reference.motion();
        // The desired heading's trig is the tracked path point's; no reference sample is taken.
        let measured = i.measured(self.tracker.last().heading_trig);
        let (measured, accel, v) = if reverse {
            (travel_measured(&measured), -accel, -v)
        } else {
            (measured, accel, v)
        };
        let o = self.law.step(&L::input(point, accel, &measured), i.dt);
        from_travel_frame(commands(&o, terms, v), reverse)
    }

    fn metric_frame(&self) -> MetricFrame {
        MetricFrame::Path {
            look_ahead: self.look_ahead,
        }
    }

    fn control_point_projection(&self) -> Option<&Projection<f64>> {
        Some(self.tracker.last())
    }

    fn reverses(&self) -> bool {
        true
    }
}

/// What an AGV law reads each step.
#[derive(Debug)]
pub struct AgvLawInput<'m, 'r, 'c, 'p> {
    /// Time, s.
    pub t: f64,
    /// The trajectory reference (cascade only).
    pub trajectory: Option<&'r mut Reference<'c, 'p>>,
    /// Measured pose (cascade's outer loop).
    pub pose: Pose<f64>,
    /// Encoder-based measurement.
    pub measurement: AgvMeasurement,
    /// The plant's true model (used only by the switching law's equivalent control).
    pub model: &'m AgvModel,
    /// Control period, s.
    pub dt: f64,
}

/// What an AGV law commands.
#[derive(Clone, Copy, Debug, Default)]
pub struct AgvCommand {
    /// Motor torques (right, left), N m.
    pub torque: (f64, f64),
    /// Velocity reference the inner loop tracked, m/s.
    pub ref_v: f64,
    /// Yaw-rate reference, rad/s.
    pub ref_phi_dot: f64,
    /// Direction-angle reference, rad.
    pub ref_phi: f64,
}

/// A control law for the AGV: references and measurements in, wheel torques out.
pub trait AgvLaw: core::fmt::Debug {
    /// Names of the logged terms, in the order [`step`](Self::step) writes them.
    fn term_names(&self) -> Vec<String>;
    /// One step; writes the law's terms to `terms` when given. Never fails; allocation-free.
    fn step(
        &mut self,
        input: &mut AgvLawInput<'_, '_, '_, '_>,
        terms: Option<&mut [f64]>,
    ) -> AgvCommand;
}

/// The AGV laws' sliding-variable slope G = [1 0 0; 0 1 lambda] (states v, phi', phi).
pub fn agv_g(lambda: f64) -> [[f64; 3]; 2] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, lambda]]
}

/// The core configuration of Soysal's laws for the AGV: G, the model's B at the controller's
/// nominal mass, D, rho, the period and the drive's torque limit.
pub fn agv_config(spec: &AgvSmcConfig, cfg: &AgvConfig, period_s: f64) -> CmsmcConfig<2, 3> {
    let model = AgvModel::new(cfg, spec.nominal_mass_kg);
    CmsmcConfig {
        g: agv_g(spec.lambda),
        b: model.input_matrix(),
        d: spec.d,
        rho: spec.rho,
        period: period_s,
        u_max: [cfg.torque_limit_nm; 2],
        switching: Switching::Sign,
        max_condition: 1e6,
    }
}

/// What building an AGV law may read.
#[derive(Clone, Copy, Debug)]
pub struct AgvContext<'s> {
    /// The AGV.
    pub agv: &'s AgvConfig,
    /// Soysal's references (`None` for the cascade, which follows the plan).
    pub reference: Option<&'s AgvReferenceSpec>,
    /// Whether a trajectory is planned (the cascade's).
    pub planned: bool,
    /// Control period, s.
    pub period_s: f64,
}

impl AgvContext<'_> {
    fn reference(&self) -> Result<AgvReferenceSpec, SimError> {
        self.reference
            .copied()
            .ok_or_else(|| SimError::invalid("reference", "this AGV law needs [reference]"))
    }
}

/// Soysal's continuous-mode SMC on the velocity and direction references.
#[derive(Debug)]
pub struct CmsmcLaw {
    /// The law.
    pub smc: Cmsmc<f64, 2, 3>,
    /// v_r(t), phi_r(t).
    pub reference: AgvReferenceSpec,
}

impl CmsmcLaw {
    /// Builds the law for the AGV of `ctx`.
    pub fn build(spec: &AgvSmcConfig, ctx: &AgvContext<'_>) -> Result<Box<dyn AgvLaw>, SimError> {
        Ok(Box::new(CmsmcLaw {
            smc: Cmsmc::new(&agv_config(spec, ctx.agv, ctx.period_s))?,
            reference: ctx.reference()?,
        }))
    }
}

impl AgvLaw for CmsmcLaw {
    fn term_names(&self) -> Vec<String> {
        names::<cybercar_core::control::CmsmcOutput<f64, 2>>()
    }

    #[inline]
    fn step(
        &mut self,
        i: &mut AgvLawInput<'_, '_, '_, '_>,
        terms: Option<&mut [f64]>,
    ) -> AgvCommand {
        let m = i.measurement;
        let (v, _, _) = self.reference.velocity.eval(i.t);
        let (phi, phi_dot, _) = self.reference.direction.eval(i.t);
        let o = self.smc.step(
            &CmsmcInput {
                reference: [v, phi_dot, phi],
                state: [m.v, m.phi_dot, m.phi],
            },
            i.dt,
        );
        agv_command(&o, terms, (v, phi_dot, phi))
    }
}

/// The discontinuous law of Eqs. 21-22 with the nominal model's equivalent control.
#[derive(Debug)]
pub struct SwitchingLaw {
    /// The law.
    pub smc: SwitchingSmc<f64, 2, 3>,
    /// v_r(t), phi_r(t).
    pub reference: AgvReferenceSpec,
    /// The controller's model (nominal mass).
    pub model: AgvModel,
    /// lambda of G.
    pub lambda: f64,
}

impl SwitchingLaw {
    /// Builds the law for the AGV of `ctx`.
    pub fn build(spec: &AgvSmcConfig, ctx: &AgvContext<'_>) -> Result<Box<dyn AgvLaw>, SimError> {
        Ok(Box::new(SwitchingLaw {
            smc: SwitchingSmc::new(&agv_config(spec, ctx.agv, ctx.period_s))?,
            reference: ctx.reference()?,
            model: AgvModel::new(ctx.agv, spec.nominal_mass_kg),
            lambda: spec.lambda,
        }))
    }
}

impl AgvLaw for SwitchingLaw {
    fn term_names(&self) -> Vec<String> {
        names::<cybercar_core::control::CmsmcOutput<f64, 2>>()
    }

    #[inline]
    fn step(
        &mut self,
        i: &mut AgvLawInput<'_, '_, '_, '_>,
        terms: Option<&mut [f64]>,
    ) -> AgvCommand {
        let m = i.measurement;
        let x = [m.v, m.phi_dot, m.phi];
        let (v, v_dot, _) = self.reference.velocity.eval(i.t);
        let (phi, phi_dot, phi_ddot) = self.reference.direction.eval(i.t);
        let f = self.model.drift(x);
        let lambda = self.lambda;
        let o = self.smc.step(
            &SwitchingSmcInput {
                reference: [v, phi_dot, phi],
                state: x,
                reference_rate: [v_dot, phi_ddot + lambda * phi_dot],
                drift: [f[0], f[1] + lambda * f[2]],
            },
            i.dt,
        );
        agv_command(&o, terms, (v, phi_dot, phi))
    }
}

/// std's atan and tan for the cascade's virtual steering: the cascade's results (and the golden
/// file's AGV metrics) are computed with them, not with the core's f64 functions (libm's, equal
/// to a last bit or so).
#[derive(Clone, Copy, Debug, Default)]
pub struct StdTrig;

impl SteeringTrig<f64> for StdTrig {
    #[inline]
    fn atan(x: f64) -> f64 {
        x.atan()
    }
    #[inline]
    fn tan(x: f64) -> f64 {
        x.tan()
    }
}

/// The core's cascade outer loop (v_c, w_c and the direction reference) over the continuous-mode
/// SMC (torques).
#[derive(Debug)]
pub struct CascadeLaw {
    /// Outer loop.
    pub outer: CascadeOuter<f64, StdTrig>,
    /// Inner loop.
    pub inner: Cmsmc<f64, 2, 3>,
}

impl CascadeLaw {
    /// Builds both loops for the AGV of `ctx`.
    pub fn build(spec: &CascadeConfig, ctx: &AgvContext<'_>) -> Result<Box<dyn AgvLaw>, SimError> {
        if !ctx.planned {
            return Err(SimError::invalid("path", "the cascade needs a [path]"));
        }
        Ok(Box::new(CascadeLaw {
            outer: CascadeOuter::new(&spec.outer)?,
            inner: Cmsmc::new(&agv_config(&spec.inner, ctx.agv, ctx.period_s))?,
        }))
    }
}

/// The cascade's logged terms: the inner loop's, then the outer loop's prefixed `outer_`.
type InnerOutput = cybercar_core::control::CmsmcOutput<f64, 2>;
type OuterOutput = cybercar_core::control::CascadeOuterOutput<f64>;

impl AgvLaw for CascadeLaw {
    fn term_names(&self) -> Vec<String> {
        let mut n = names::<InnerOutput>();
        n.extend(
            OuterOutput::TERMS
                .iter()
                .map(|t| format!("outer_{}", t.name)),
        );
        n
    }

    #[inline]
    fn step(
        &mut self,
        i: &mut AgvLawInput<'_, '_, '_, '_>,
        terms: Option<&mut [f64]>,
    ) -> AgvCommand {
        let Some(reference) = i.trajectory.as_deref_mut() else {
            return AgvCommand::default();
        };
        let (r, _) = reference.sample();
        let m = i.measurement;
        let outer = self.outer.step(
            &CascadeOuterInput {
                reference: r,
                pose: i.pose,
                speed: m.v,
                yaw_rate: m.phi_dot,
                heading: m.phi,
            },
            i.dt,
        );
        let inner = self.inner.step(
            &CmsmcInput {
                reference: [outer.speed, outer.turn_rate, outer.direction],
                state: [m.v, m.phi_dot, m.phi],
            },
            i.dt,
        );
        if let Some(t) = terms {
            let n = InnerOutput::TERMS.len();
            let (a, b) = t.split_at_mut(n.min(t.len()));
            inner.term_values(a);
            outer.term_values(b);
        }
        AgvCommand {
            torque: (inner.u[0], inner.u[1]),
            ref_v: outer.speed,
            ref_phi_dot: outer.turn_rate,
            ref_phi: outer.direction,
        }
    }
}

/// A configuration error of a core law, as the scenario's `controller.<key>`.
pub fn controller_error(prefix: &str, e: ConfigError) -> SimError {
    SimError::invalid(format!("{prefix}{}", e.parameter()), e.to_string())
}

/// The checks of an AGV law's configuration (the simulator's physical one), errors named
/// `controller.<key>`.
pub trait AgvControllerConfig {
    /// Checks every parameter.
    fn validate_controller(&self) -> Result<(), SimError>;
}

impl AgvControllerConfig for AgvSmcConfig {
    fn validate_controller(&self) -> Result<(), SimError> {
        self.validate("controller.")
    }
}

impl AgvControllerConfig for CascadeConfig {
    fn validate_controller(&self) -> Result<(), SimError> {
        self.outer
            .validate()
            .map_err(|e| controller_error("controller.outer.", e))?;
        self.inner.validate("controller.inner.")
    }
}

/// Soysal's laws on the AGV (`cmsmc`, `switching-smc`, and the cascade's inner loop): the
/// physical parameters the simulator turns into the core's [`CmsmcConfig`]: G from `lambda`, B from the AGV model at
/// `nominal_mass_kg`, the period from `period_s`, the torque limit from `agv.torque_limit_nm`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AgvSmcConfig {
    /// Reaching rates D (velocity m/s^2, direction rad/s^2). Default (2.5, 5): with rho,
    /// T D / rho = 0.25 at T = 5 ms, a 20 ms contraction inside the layer (stable below 2).
    pub d: [f64; 2],
    /// Boundary layers rho of Eq. 27 (velocity m/s, direction rad/s). Default (0.05, 0.1).
    pub rho: [f64; 2],
    /// Slope lambda of the direction surface eps2 = e_phi' + lambda e_phi, 1/s. Default 5.
    pub lambda: f64,
    /// The mass of the controller's model (GB, and f(x) of the switching law), kg. Default 17 kg,
    /// the paper's AGV: a 30 kg run then tests robustness to the load.
    pub nominal_mass_kg: f64,
}

impl Default for AgvSmcConfig {
    fn default() -> Self {
        AgvSmcConfig {
            d: [2.5, 5.0],
            rho: [0.05, 0.1],
            lambda: 5.0,
            nominal_mass_kg: 17.0,
        }
    }
}

impl AgvSmcConfig {
    /// Checks the ranges; errors name the key under `prefix` (e.g. `controller.`).
    pub fn validate(&self, prefix: &str) -> Result<(), SimError> {
        for i in 0..2 {
            positive(&format!("{prefix}d[{i}]"), self.d[i])?;
            positive(&format!("{prefix}rho[{i}]"), self.rho[i])?;
        }
        non_negative(&format!("{prefix}lambda"), self.lambda)?;
        positive(&format!("{prefix}nominal_mass_kg"), self.nominal_mass_kg)?;
        Ok(())
    }
}

/// The AGV cascade: the core's outer loop (tracking SMC on a virtual car) and Soysal's
/// continuous-mode SMC as the inner loop.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CascadeConfig {
    /// The outer loop ([`CascadeOuterConfig`]: `tracking` and `min_speed`).
    pub outer: CascadeOuterConfig,
    /// The inner loop.
    pub inner: AgvSmcConfig,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terms_are_the_core_outputs_declared_terms_in_order() {
        let o = TrackingOutput {
            s1: 1.0,
            s2: 2.0,
            law_weight: 8.0,
            guarded: true,
            ..TrackingOutput::default()
        };
        let mut v = [0.0; MAX_TERMS];
        o.term_values(&mut v);
        let n = names::<TrackingOutput<f64>>();
        let at = |name: &str| v[n.iter().position(|x| x == name).unwrap()];
        assert_eq!(
            (
                at("s1"),
                at("s2"),
                at("law_weight"),
                at("guarded"),
                at("limited")
            ),
            (1.0, 2.0, 8.0, 1.0, 0.0)
        );
        // Every built-in output fits the log's term slots and names each term once.
        macro_rules! car_term_names {
            ($($(#[$d:meta])* $v:ident $kind:literal $variant:ident($law:ident, $cfg:ident) via $via:ident, reverses $reverses:literal;)*) => {
                [$(car_term_names!(@ $v $law)),*]
            };
            (@ car $law:ident) => {
                Some(names::<<$law<f64> as Law<f64>>::Output>())
            };
            (@ agv $law:ident) => {
                None
            };
        }
        #[allow(unused_imports)]
        use cybercar_core::control::*;
        let mut all: Vec<Vec<String>> = cybercar_core::for_each_law!(car_term_names)
            .into_iter()
            .flatten()
            .collect();
        assert_eq!(all.len(), crate::controller::CAR_LAW_KINDS.len());
        all.push(CascadeLaw::term_names_static());
        for names in all {
            assert!(names.len() <= MAX_TERMS, "{names:?}");
            let mut sorted = names.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), names.len(), "{names:?}");
        }
    }

    impl CascadeLaw {
        fn term_names_static() -> Vec<String> {
            let mut n = names::<InnerOutput>();
            n.extend(
                OuterOutput::TERMS
                    .iter()
                    .map(|t| format!("outer_{}", t.name)),
            );
            n
        }
    }
}
