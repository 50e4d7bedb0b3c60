//! The control laws in the loop: one trait per vehicle ([`CarLaw`]: reference and measurements to
//! speed and steering commands; [`AgvLaw`]: to wheel torques), each law's logged terms named by the
//! same list that yields their values ([`logged_terms!`](crate::logged_terms), so names and values cannot drift apart).
//!
//! Adding a car law: a struct implementing [`CarLaw`] (its terms declared with [`logged_terms!`](crate::logged_terms)),
//! [`CarLawSpec`] implemented for its config (validate, wheelbase, build), and a variant of
//! [`ControllerSpec`] holding that config (plus its arms in [`ControllerSpec::car_law`] and
//! [`ControllerSpec::kind`], and its name in [`crate::scenario::CONTROLLER_KINDS`]).

use cybercar_core::control::{
    control_point, control_point_rotated, CascadeOuter, CascadeOuterInput, CascadeOuterOutput,
    Cmsmc, CmsmcConfig, CmsmcInput, CmsmcOutput, ConfigError, Headings, PathFollowingConfig,
    PathFollowingInput, PathFollowingOutput, PathFollowingSmc, PolarConfig, PolarInput,
    PolarOutput, PolarSmc, SteeringTrig, StepTrig, Switching, SwitchingSmc, SwitchingSmcInput,
    TrackingConfig, TrackingInput, TrackingOutput, TrackingSmc,
};
use cybercar_core::path::{ClosestPointTracker, Projection};
use cybercar_core::{Pose, RefSample};

use crate::error::SimError;
use crate::plan::Plan;
use crate::plants::agv::{AgvConfig, AgvMeasurement, AgvModel};
use crate::scenario::{AgvReferenceSpec, AgvSmcConfig, ControllerSpec, Scenario};

/// Most terms one law logs (the `/controller` channel's fields).
pub const MAX_TERMS: usize = 12;

/// The values of a law's logged terms, in the order of its names; entries past the law's count
/// are 0 and not logged.
pub type Terms = [f64; MAX_TERMS];

/// A law's logged terms: the names (fields of `/controller`) and, from one step's output, the
/// values in the same order. Implement it with [`logged_terms!`](crate::logged_terms), which takes both from one list.
pub trait LoggedTerms {
    /// The law's step output.
    type Output;
    /// The names, as the `/controller` fields.
    const NAMES: &'static [&'static str];
    /// The values of one output, `NAMES[i]` at index i.
    fn values(o: &Self::Output) -> Terms;
}

/// Declares a [`LoggedTerms`] type from one list of `name = expression` pairs over the output
/// `o`: `logged_terms!(MyTerms: MyOutput, |o| { s = o.s, weight = o.law_weight });`. The field
/// name is the name's text, so a term cannot be logged under another term's name.
#[macro_export]
macro_rules! logged_terms {
    ($(#[$meta:meta])* $vis:vis $name:ident : $out:ty, |$o:ident| { $($field:ident = $e:expr),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug)]
        $vis struct $name;
        const _: () = assert!(
            [$(stringify!($field)),+].len() <= $crate::laws::MAX_TERMS,
            "too many logged terms"
        );
        impl $crate::laws::LoggedTerms for $name {
            type Output = $out;
            const NAMES: &'static [&'static str] = &[$(stringify!($field)),+];
            #[inline]
            fn values($o: &$out) -> $crate::laws::Terms {
                let v = [$($e),+];
                let mut out = [0.0; $crate::laws::MAX_TERMS];
                let mut i = 0;
                while i < v.len() {
                    out[i] = v[i];
                    i += 1;
                }
                out
            }
        }
    };
}

/// What a car law reads each step.
#[derive(Clone, Copy, Debug)]
pub struct CarLawInput {
    /// Time, s.
    pub t: f64,
    /// The reference at `t`: on steps the loop does not log, only the fields the law reads
    /// ([`CarLaw::reference_use`]), the others NaN.
    pub reference: RefSample<f64>,
    /// Measured pose.
    pub pose: Pose<f64>,
    /// Measured speed, m/s.
    pub speed: f64,
    /// Measured wheel angle, rad.
    pub steering: f64,
    /// Control period, s.
    pub dt: f64,
    /// Sines, cosines and the tangent the loop already has: (sin, cos) of the reference heading
    /// (from the path tangent) as the desired one, of the measured heading (from the plant's
    /// integrator, recomputed only when the heading measurement is noisy), and tan of the
    /// measured wheel angle. A law reads them instead of calling sin_cos or tan again.
    pub trig: StepTrig<f64>,
}

/// What a car law commands.
#[derive(Clone, Copy, Debug, Default)]
pub struct CarCommand {
    /// Steering command, rad.
    pub steering: f64,
    /// Speed command, m/s.
    pub speed: f64,
    /// The law's terms, named by [`CarLaw::term_names`].
    pub terms: Terms,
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

/// What a car law reads of [`CarLawInput::reference`]: on the steps it does not log, the loop
/// fills only that and sets the rest to NaN (logged steps get the whole sample).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReferenceUse {
    /// Every field (the default, for a law that does not say).
    Full,
    /// Every field but `steering`, the trajectory's own wheel angle atan(l kappa) (the one atan
    /// of a sample): the built-in laws compute their feed-forward from the curvature.
    NoSteering,
    /// Only the motion along the path: `t`, `s`, `v` and `accel_long` (a law that takes its
    /// geometry from the path itself). In the trajectory metric frame, whose errors need the
    /// geometry, the loop treats it as `NoSteering`.
    Motion,
}

/// A control law for the car: reference and measurements in, speed and steering commands out.
pub trait CarLaw: core::fmt::Debug {
    /// Names of the logged terms, in the order of [`CarCommand::terms`].
    fn term_names(&self) -> &'static [&'static str];
    /// One step. Never fails; allocation-free.
    fn step(&mut self, input: &CarLawInput) -> CarCommand;
    /// Where the metrics measure the error (default: against the trajectory).
    fn metric_frame(&self) -> MetricFrame {
        MetricFrame::Trajectory
    }
    /// What the law reads of the reference (default: all of it; the built-in laws read less).
    fn reference_use(&self) -> ReferenceUse {
        ReferenceUse::Full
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
    pub plan: &'p Plan,
    /// The car's initial pose.
    pub start: Pose<f64>,
    /// Control period, s.
    pub period_s: f64,
}

/// A car law's configuration as a `[controller]` table holds it.
pub trait CarLawSpec {
    /// The wheelbase the law assumes, m (checked against `car.wheelbase_m`).
    fn wheelbase(&self) -> f64;
    /// Checks every parameter.
    fn validate(&self) -> Result<(), ConfigError>;
    /// Builds the law (allocates once; the steps do not).
    fn build<'p>(&self, ctx: &CarContext<'p>) -> Result<Box<dyn CarLaw + 'p>, SimError>;
}

logged_terms!(
    /// `/controller` fields of the tracking SMC.
    pub TrackingTerms: TrackingOutput<f64>, |o| {
        s1 = o.s1,
        s2 = o.s2,
        accel_equivalent = o.accel_equivalent,
        accel_switching = o.accel_switching,
        turn_rate_equivalent = o.turn_rate_equivalent,
        turn_rate_switching = o.turn_rate_switching,
        steering_feedforward = o.steering_feedforward,
        law_weight = o.law_weight,
    }
);

logged_terms!(
    /// `/controller` fields of the polar SMC.
    pub PolarTerms: PolarOutput<f64>, |o| {
        s1 = o.s1,
        s2 = o.s2,
        rho_e = o.rho_e,
        phi_e = o.phi_e,
        accel_equivalent = o.accel_equivalent,
        accel_switching = o.accel_switching,
        turn_accel_equivalent = o.turn_accel_equivalent,
        turn_accel_switching = o.turn_accel_switching,
    }
);

logged_terms!(
    /// `/controller` fields of the path-following SMC.
    pub PathFollowingTerms: PathFollowingOutput<f64>, |o| {
        s = o.s,
        law_equivalent = o.law_equivalent,
        law_switching = o.law_switching,
        steering_rate = o.steering_rate,
        steering_feedforward = o.steering_feedforward,
        law_weight = o.law_weight,
        ye_control_point = o.error.y,
        theta_e = o.error.theta,
    }
);

/// Solea & Nunes trajectory tracking.
#[derive(Debug)]
pub struct TrackingLaw(pub TrackingSmc<f64>);

impl CarLaw for TrackingLaw {
    fn term_names(&self) -> &'static [&'static str] {
        TrackingTerms::NAMES
    }

    fn reference_use(&self) -> ReferenceUse {
        // It never reads the sample's steering angle.
        ReferenceUse::NoSteering
    }

    #[inline]
    fn step(&mut self, i: &CarLawInput) -> CarCommand {
        let o = self.0.step_with(
            &TrackingInput {
                reference: i.reference,
                pose: i.pose,
                speed: i.speed,
                steering: i.steering,
            },
            &i.trig,
            i.dt,
        );
        CarCommand {
            steering: o.steering,
            speed: o.speed,
            terms: TrackingTerms::values(&o),
        }
    }
}

impl CarLawSpec for TrackingConfig {
    fn wheelbase(&self) -> f64 {
        self.wheelbase
    }
    fn validate(&self) -> Result<(), ConfigError> {
        TrackingConfig::validate(self)
    }
    fn build<'p>(&self, _: &CarContext<'p>) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        Ok(Box::new(TrackingLaw(TrackingSmc::new(self)?)))
    }
}

/// The polar-coordinate baseline of Table 4 G.
#[derive(Debug)]
pub struct PolarLaw(pub PolarSmc<f64>);

impl CarLaw for PolarLaw {
    fn term_names(&self) -> &'static [&'static str] {
        PolarTerms::NAMES
    }

    fn reference_use(&self) -> ReferenceUse {
        // It never reads the sample's steering angle.
        ReferenceUse::NoSteering
    }

    #[inline]
    fn step(&mut self, i: &CarLawInput) -> CarCommand {
        let o = self.0.step(
            &PolarInput {
                reference: i.reference,
                pose: i.pose,
                speed: i.speed,
                steering: i.steering,
            },
            i.dt,
        );
        CarCommand {
            steering: o.steering,
            speed: o.speed,
            terms: PolarTerms::values(&o),
        }
    }
}

impl CarLawSpec for PolarConfig {
    fn wheelbase(&self) -> f64 {
        self.wheelbase
    }
    fn validate(&self) -> Result<(), ConfigError> {
        PolarConfig::validate(self)
    }
    fn build<'p>(&self, _: &CarContext<'p>) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        Ok(Box::new(PolarLaw(PolarSmc::new(self)?)))
    }
}

/// Solea & Nunes path following, with its own closest-point tracker of the control point. It
/// steers only: the speed command is the planned speed.
#[derive(Debug)]
pub struct PathFollowingLaw<'p> {
    /// The law.
    pub smc: PathFollowingSmc<f64>,
    /// Closest point of the control point.
    pub tracker: ClosestPointTracker<'p, f64>,
    /// Look-ahead L_h, m.
    pub look_ahead: f64,
}

impl CarLaw for PathFollowingLaw<'_> {
    fn term_names(&self) -> &'static [&'static str] {
        PathFollowingTerms::NAMES
    }

    #[inline]
    fn step(&mut self, i: &CarLawInput) -> CarCommand {
        // The control point (Eq. 31) from the measured heading's sin and cos the loop has.
        let cp = control_point_rotated(&i.pose, i.trig.headings.actual, self.look_ahead);
        let point = self.tracker.update(cp.x, cp.y);
        let trig = StepTrig {
            headings: Headings {
                desired: self.tracker.last().heading_trig,
                actual: i.trig.headings.actual,
            },
            tan_steering: i.trig.tan_steering,
        };
        let o = self.smc.step_with(
            &PathFollowingInput {
                point,
                pose: i.pose,
                speed: i.speed,
                steering: i.steering,
                accel: i.reference.accel_long,
            },
            &trig,
            i.dt,
        );
        CarCommand {
            steering: o.steering,
            speed: i.reference.v,
            terms: PathFollowingTerms::values(&o),
        }
    }

    fn metric_frame(&self) -> MetricFrame {
        MetricFrame::Path {
            look_ahead: self.look_ahead,
        }
    }

    fn reference_use(&self) -> ReferenceUse {
        // The speed and acceleration of the profile; the geometry comes from the tracker.
        ReferenceUse::Motion
    }

    fn control_point_projection(&self) -> Option<&Projection<f64>> {
        Some(self.tracker.last())
    }
}

impl CarLawSpec for PathFollowingConfig {
    fn wheelbase(&self) -> f64 {
        self.wheelbase
    }
    fn validate(&self) -> Result<(), ConfigError> {
        PathFollowingConfig::validate(self)
    }
    fn build<'p>(&self, ctx: &CarContext<'p>) -> Result<Box<dyn CarLaw + 'p>, SimError> {
        let smc = PathFollowingSmc::new(self)?;
        let mut tracker = ctx.plan.tracker();
        let cp = control_point(&ctx.start, self.look_ahead);
        tracker.relocate(cp.x, cp.y);
        Ok(Box::new(PathFollowingLaw {
            smc,
            tracker,
            look_ahead: self.look_ahead,
        }))
    }
}

/// Builds the car law of `spec`.
pub fn car_law<'p>(
    spec: &ControllerSpec,
    ctx: &CarContext<'p>,
) -> Result<Box<dyn CarLaw + 'p>, SimError> {
    match spec.car_law() {
        Some(law) => law.build(ctx),
        None => Err(SimError::invalid(
            "controller.kind",
            format!("{} is not a car law", spec.kind()),
        )),
    }
}

/// What an AGV law reads each step.
#[derive(Clone, Copy, Debug)]
pub struct AgvLawInput<'m> {
    /// Time, s.
    pub t: f64,
    /// The trajectory reference (cascade only; its `steering` is NaN: the cascade's outer law
    /// does not read it).
    pub trajectory: Option<RefSample<f64>>,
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
    /// Terms named by [`AgvLaw::term_names`].
    pub terms: Terms,
}

/// A control law for the AGV: references and measurements in, wheel torques out.
pub trait AgvLaw: core::fmt::Debug {
    /// Names of the logged terms, in the order of [`AgvCommand::terms`].
    fn term_names(&self) -> &'static [&'static str];
    /// One step. Never fails; allocation-free.
    fn step(&mut self, input: &AgvLawInput<'_>) -> AgvCommand;
}

logged_terms!(
    /// `/controller` fields of Soysal's laws.
    pub AgvSmcTerms: CmsmcOutput<f64, 2>, |o| {
        eps_v = o.eps[0],
        eps_phi = o.eps[1],
        u_eq_right = o.u_equivalent[0],
        u_eq_left = o.u_equivalent[1],
        u_sw_right = o.u_switching[0],
        u_sw_left = o.u_switching[1],
    }
);

logged_terms!(
    /// `/controller` fields of the cascade: the inner loop's, then the outer loop's surfaces.
    pub CascadeTerms: (CmsmcOutput<f64, 2>, CascadeOuterOutput<f64>), |o| {
        eps_v = o.0.eps[0],
        eps_phi = o.0.eps[1],
        u_eq_right = o.0.u_equivalent[0],
        u_eq_left = o.0.u_equivalent[1],
        u_sw_right = o.0.u_switching[0],
        u_sw_left = o.0.u_switching[1],
        outer_s1 = o.1.tracking.s1,
        outer_s2 = o.1.tracking.s2,
    }
);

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

fn command(o: &CmsmcOutput<f64, 2>, v: f64, phi_dot: f64, phi: f64, terms: Terms) -> AgvCommand {
    AgvCommand {
        torque: (o.u[0], o.u[1]),
        ref_v: v,
        ref_phi_dot: phi_dot,
        ref_phi: phi,
        terms,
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

impl AgvLaw for CmsmcLaw {
    fn term_names(&self) -> &'static [&'static str] {
        AgvSmcTerms::NAMES
    }

    #[inline]
    fn step(&mut self, i: &AgvLawInput<'_>) -> AgvCommand {
        let m = i.measurement;
        let (v, _, _) = self.reference.velocity.eval(i.t);
        let (phi, phi_dot, _) = self.reference.direction.eval(i.t);
        let o = self.smc.step(&CmsmcInput {
            reference: [v, phi_dot, phi],
            state: [m.v, m.phi_dot, m.phi],
        });
        command(&o, v, phi_dot, phi, AgvSmcTerms::values(&o))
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

impl AgvLaw for SwitchingLaw {
    fn term_names(&self) -> &'static [&'static str] {
        AgvSmcTerms::NAMES
    }

    #[inline]
    fn step(&mut self, i: &AgvLawInput<'_>) -> AgvCommand {
        let m = i.measurement;
        let x = [m.v, m.phi_dot, m.phi];
        let (v, v_dot, _) = self.reference.velocity.eval(i.t);
        let (phi, phi_dot, phi_ddot) = self.reference.direction.eval(i.t);
        let f = self.model.drift(x);
        let lambda = self.lambda;
        let o = self.smc.step(&SwitchingSmcInput {
            reference: [v, phi_dot, phi],
            state: x,
            reference_rate: [v_dot, phi_ddot + lambda * phi_dot],
            drift: [f[0], f[1] + lambda * f[2]],
        });
        command(&o, v, phi_dot, phi, AgvSmcTerms::values(&o))
    }
}

/// std's atan and tan for the cascade's virtual steering: the cascade's results (and the golden
/// file's AGV metrics) were computed with them before the outer loop moved into the core, whose
/// f64 functions are libm's (equal to a last bit or so).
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

impl AgvLaw for CascadeLaw {
    fn term_names(&self) -> &'static [&'static str] {
        CascadeTerms::NAMES
    }

    #[inline]
    fn step(&mut self, i: &AgvLawInput<'_>) -> AgvCommand {
        let Some(r) = i.trajectory else {
            return AgvCommand::default();
        };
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
        let inner = self.inner.step(&CmsmcInput {
            reference: [outer.speed, outer.turn_rate, outer.direction],
            state: [m.v, m.phi_dot, m.phi],
        });
        let terms = CascadeTerms::values(&(inner, outer));
        command(&inner, outer.speed, outer.turn_rate, outer.direction, terms)
    }
}

/// Builds the AGV law of `sc.controller` for the AGV `cfg`; `plan` is the cascade's trajectory.
pub fn agv_law(
    sc: &Scenario,
    cfg: &AgvConfig,
    plan: Option<&Plan>,
) -> Result<Box<dyn AgvLaw>, SimError> {
    let reference = || {
        sc.reference
            .ok_or_else(|| SimError::invalid("reference", "this AGV law needs [reference]"))
    };
    match &sc.controller {
        ControllerSpec::Cmsmc(spec) => Ok(Box::new(CmsmcLaw {
            smc: Cmsmc::new(&agv_config(spec, cfg, sc.period_s))?,
            reference: reference()?,
        })),
        ControllerSpec::SwitchingSmc(spec) => Ok(Box::new(SwitchingLaw {
            smc: SwitchingSmc::new(&agv_config(spec, cfg, sc.period_s))?,
            reference: reference()?,
            model: AgvModel::new(cfg, spec.nominal_mass_kg),
            lambda: spec.lambda,
        })),
        ControllerSpec::Cascade(spec) => {
            if plan.is_none() {
                return Err(SimError::invalid("path", "the cascade needs a [path]"));
            }
            Ok(Box::new(CascadeLaw {
                outer: CascadeOuter::new(&spec.outer)?,
                inner: Cmsmc::new(&agv_config(&spec.inner, cfg, sc.period_s))?,
            }))
        }
        other => Err(SimError::invalid(
            "controller.kind",
            format!("{} is not an AGV law", other.kind()),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_values_come_from_one_list() {
        let o = TrackingOutput {
            s1: 1.0,
            s2: 2.0,
            law_weight: 8.0,
            ..TrackingOutput::default()
        };
        let v = TrackingTerms::values(&o);
        let at = |n: &str| v[TrackingTerms::NAMES.iter().position(|x| *x == n).unwrap()];
        assert_eq!((at("s1"), at("s2"), at("law_weight")), (1.0, 2.0, 8.0));
        assert_eq!(TrackingTerms::NAMES.len(), 8);
        // Unused slots are zero (not logged: the channel has only NAMES.len() fields).
        assert!(v[TrackingTerms::NAMES.len()..].iter().all(|x| *x == 0.0));
        assert_eq!(CascadeTerms::NAMES[..6], *AgvSmcTerms::NAMES);
    }
}
