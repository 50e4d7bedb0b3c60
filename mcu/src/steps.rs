//! The measured steps, generated from the core's one list of laws
//! ([`for_each_law!`](cybercar_core::for_each_law)), and the step table.
//!
//! Every registry line gives its law's steps (`law_steps!` below): by default one, f32, the law's
//! `Default` configuration, no state set from the input, the budget [`DEFAULT_BUDGET`]. The laws
//! that `law_steps!` names get more (Fix variants, a second configuration, the state a step sets
//! from its input, their own budgets), and a law that reads the planned trajectory (`reads
//! agv_trajectory`: the AGV cascade, whose inner loop is the `cmsmc` step) gets none. Each step is
//! a module `<law>_<variant>` (`<law>` the registry's variant name in snake case): its
//! controller, its input wire (from the law's `reads`, [`crate::reads`]), its output wire (the
//! law's declared terms, [`Terms`]), `init`, `run` and its row of the table ([`StepInfo`]).
//!
//! Besides the laws, [`trajectory_sample_f32`] samples the Solea trajectory kept in flash.

use crate::configs;
use crate::reads;
use crate::wire::{Terms, Wire};
use cybercar_core::control::*;
use cybercar_core::trajectory::TrajectoryRef;
use cybercar_core::{Fix, RefSample};
use paste::paste;

/// The median instruction budget of a law without a line of its own in `law_steps!`: one lateral
/// law on a closest path point or on the reference pose plus the longitudinal law (at most two
/// sin_cos, two atan, one sqrt, a few divisions, no sliding surfaces): half of path following's
/// 2,000, 6 us at 168 MHz, 0.6 % of the 1 kHz loop. Such laws measure 330-520, so a regression of
/// the size of one more sin_cos and atan per step, or a soft-float routine on the path, fails it.
pub const DEFAULT_BUDGET: u32 = 1000;

/// One row of the step table.
#[derive(Clone, Copy, Debug)]
pub struct StepInfo {
    /// The step's name (its ELF is `<name>`, its symbols `<name>_step` and `<name>_init`).
    pub name: &'static str,
    /// The registry's `kind` of the step's law (`trajectory-sample` for the flash trajectory).
    pub law: &'static str,
    /// The scalar (`f32` or `fix`, see [`Wire::NAME`]).
    pub scalar: &'static str,
    /// The input struct's generator (`car`, `path`, `baseline`, `cmsmc`, `switching`, `time`:
    /// the `KIND` of the law's `reads`, [`crate::reads`]).
    pub input_kind: &'static str,
    /// Input field names, comma-separated.
    pub inputs: &'static str,
    /// The output's terms, in wire order (each one wire scalar; flags are 0 or 1).
    pub outputs: &'static [Term],
    /// Size of the controller, bytes (the same on the host and the target: its fields are `f32`,
    /// `i64`, `bool` and enums of them, laid out alike; the output comparison checks it).
    pub ctrl_size: usize,
    /// Alignment of the controller, bytes.
    pub ctrl_align: usize,
    /// Median instructions per call the step must stay within, if it has a budget.
    pub budget: Option<u32>,
    /// Largest `.text` of the step's ELF, bytes, if it has a limit.
    pub text_limit: Option<u32>,
    /// How far ahead of the rear axle the point lies whose closest path point the input carries,
    /// m (0 but for path following with a look-ahead; NaN if the configuration is rejected).
    pub look_ahead: fn() -> f64,
}

/// The controller type of a law from its registry line: the AGV laws as the AGV uses them (two
/// torque channels, states v, phi', phi), every other law on its scalar alone.
macro_rules! ctrl {
    (agv_reference, $law:ident, $s:ty) => { $law<$s, 2, 3> };
    (agv_model, $law:ident, $s:ty) => { $law<$s, 2, 3> };
    ($via:ident, $law:ident, $s:ty) => { $law<$s> };
}

/// The configuration of a law without a line of its own in `law_steps!`: the AGV design for the
/// AGV laws, else the law's `Default`.
macro_rules! default_config {
    (agv_reference) => {
        configs::agv()
    };
    (agv_model) => {
        configs::agv()
    };
    ($via:ident) => {
        Default::default()
    };
}

/// One step module (see the module docs).
macro_rules! step {
    ($name:ident, $law:expr, $ctrl:ty, $scalar:ty, $via:ident, $config:expr, $budget:expr,
     $text:expr, state($c:ident, $i:ident) $state:block) => {
        #[doc = concat!("`", stringify!($ctrl), "` on `reads ", stringify!($via), "`.")]
        pub mod $name {
            use super::*;
            /// The loop scalar.
            pub type Scalar = $scalar;
            /// The controller (built once, on the host, by [`init`]; copied to the target's RAM).
            pub type Ctrl = $ctrl;
            /// The input struct.
            pub type In = reads::$via::In<<Scalar as Wire>::W>;
            /// The law's output.
            pub type Output = <Ctrl as Law<Scalar>>::Output;
            /// The output's declared terms: the output wire's fields.
            pub const TERMS: &[Term] = <Output as LawOutput<Scalar>>::TERMS;
            /// The output struct: one wire scalar per term.
            pub type Out = Terms<<Scalar as Wire>::W, { TERMS.len() }>;
            /// Builds the controller from its configuration (validated in f64, converted once).
            pub fn init() -> Result<Ctrl, ConfigError> {
                <Ctrl as Law<Scalar>>::from_config(&$config)
            }
            /// Sets the controller's state from the input (a step is independent of the last).
            #[inline(always)]
            #[allow(unused_variables)]
            fn set_state($c: &mut Ctrl, $i: &In) $state
            /// Runs the step.
            #[inline(always)]
            pub fn run(c: &mut Ctrl, i: &In, o: &mut Out) {
                set_state(c, i);
                let (input, dt) = reads::$via::input::<Scalar, Ctrl>(i);
                Scalar::write_terms(&<Ctrl as Law<Scalar>>::step(c, &input, dt), &mut o.values);
            }
            fn look_ahead() -> f64 {
                init().map_or(f64::NAN, |c| reads::$via::look_ahead::<Scalar, Ctrl>(&c))
            }
            /// The step's row of the table.
            pub const INFO: StepInfo = StepInfo {
                name: stringify!($name),
                law: $law,
                scalar: <Scalar as Wire>::NAME,
                input_kind: reads::$via::KIND,
                inputs: In::FIELDS,
                outputs: TERMS,
                ctrl_size: core::mem::size_of::<Ctrl>(),
                ctrl_align: core::mem::align_of::<Ctrl>(),
                budget: $budget,
                text_limit: $text,
                look_ahead,
            };
            #[cfg(not(target_os = "none"))]
            crate::export_step!($name);
            #[cfg(not(target_os = "none"))]
            crate::export_init!($name);

            #[cfg(test)]
            mod tests {
                use super::*;
                use cybercar_core::Real;

                #[test]
                fn builds_and_writes_every_declared_term() {
                    // The wire is one scalar per term, in TERMS order, each term the core law's
                    // value on the example situation (bit for bit: the same scalar, the same
                    // input); the configuration is accepted; every term is finite, every flag
                    // 0 or 1.
                    assert_eq!(
                        core::mem::size_of::<Out>(),
                        TERMS.len() * core::mem::size_of::<<Scalar as Wire>::W>()
                    );
                    let i = In::from_fn(|f| {
                        <Scalar as Real>::from_f64(crate::steps::tests::example(f)).to_wire()
                    });
                    let mut ctrl = init().expect("the step's configuration is valid");
                    let mut out = Out::default();
                    run(&mut init().expect("valid"), &i, &mut out);
                    set_state(&mut ctrl, &i);
                    let (input, dt) = reads::$via::input::<Scalar, Ctrl>(&i);
                    let core_out = <Ctrl as Law<Scalar>>::step(&mut ctrl, &input, dt);
                    let mut values = [Scalar::default(); TERMS.len()];
                    core_out.term_values(&mut values);
                    for (k, t) in TERMS.iter().enumerate() {
                        assert_eq!(out.values[k], values[k].to_wire(), "{}", t.name);
                        assert_eq!(out.get(TERMS, t.name), Some(out.values[k]));
                        let v = Real::to_f64(values[k]);
                        assert!(v.is_finite(), "{} = {v}", t.name);
                        if t.unit == "flag" {
                            assert!(v == 0.0 || v == 1.0, "{} = {v}", t.name);
                        }
                    }
                }
            }
        }
    };
}

/// The steps of one registry line (see the module docs). A line is
/// `<variant>: state(c, i) { <sets c's state from the input i> }` and one
/// `<suffix>: <scalar>, config <expr>, budget <Option<u32>>, text <Option<u32>>;` per step.
macro_rules! law_steps {
    // The AGV cascade reads the planned trajectory; its inner loop is the cmsmc step.
    ($kind:literal $variant:ident $law:ident via agv_trajectory) => {
        paste! {
            const [<$variant:snake:upper _STEPS>]: &[StepInfo] = &[];
        }
    };
    ($kind:literal TrackingSmc $law:ident via $via:ident) => {
        law_steps!(@emit $kind TrackingSmc $law $via;
            state(c, i) {
                c.state = TrackingState { speed: Scalar::from_wire(i.state_speed), initialized: true };
            }
            f32: f32, config Default::default(), budget Some(1500), text Some(6 * 1024);
            fix: Fix, config Default::default(), budget Some(6000), text None;
        );
    };
    ($kind:literal PathFollowingSmc $law:ident via $via:ident) => {
        law_steps!(@emit $kind PathFollowingSmc $law $via;
            state(c, i) {
                c.state = PathFollowingState {
                    steering: Scalar::from_wire(i.state_steering),
                    initialized: true,
                };
            }
            // Eq. 34 (no look-ahead) and Eq. 35 (the paper's 1.5 m).
            eq34_f32: f32, config Default::default(), budget Some(2000), text None;
            eq35_f32: f32, config configs::path_eq35(), budget Some(2000), text None;
            eq34_fix: Fix, config Default::default(), budget None, text None;
            eq35_fix: Fix, config configs::path_eq35(), budget None, text None;
        );
    };
    ($kind:literal PolarSmc $law:ident via $via:ident) => {
        law_steps!(@emit $kind PolarSmc $law $via;
            state(c, i) {
                c.state = PolarState {
                    speed: Scalar::from_wire(i.state_speed),
                    turn_rate: Scalar::from_wire(i.state_turn_rate),
                    initialized: true,
                };
            }
            f32: f32, config Default::default(), budget Some(2000), text None;
            fix: Fix, config Default::default(), budget None, text None;
        );
    };
    ($kind:literal Cmsmc $law:ident via $via:ident) => {
        law_steps!(@emit $kind Cmsmc $law $via;
            state(c, i) {
                let w = Scalar::from_wire;
                c.state = CmsmcState {
                    u: [w(i.u_prev_r), w(i.u_prev_l)],
                    eps: [w(i.eps_prev_v), w(i.eps_prev_phi)],
                    initialized: true,
                };
            }
            f32: f32, config configs::agv(), budget Some(250), text None;
            fix: Fix, config configs::agv(), budget None, text None;
        );
    };
    ($kind:literal SwitchingSmc $law:ident via $via:ident) => {
        law_steps!(@emit $kind SwitchingSmc $law $via;
            state(_c, _i) {}
            f32: f32, config configs::agv(), budget None, text None;
        );
    };
    ($kind:literal $variant:ident $law:ident via $via:ident) => {
        law_steps!(@emit $kind $variant $law $via;
            state(_c, _i) {}
            f32: f32, config default_config!($via), budget Some(DEFAULT_BUDGET), text None;
        );
    };
    (@emit $kind:literal $variant:ident $law:ident $via:ident;
     state($c:ident, $i:ident) $state:block
     $($suffix:ident: $scalar:ty, config $config:expr, budget $budget:expr, text $text:expr;)+) => {
        paste! {
            $(
                step!([<$variant:snake _ $suffix>], $kind, ctrl!($via, $law, $scalar), $scalar, $via,
                    $config, $budget, $text, state($c, $i) $state);
            )+
            const [<$variant:snake:upper _STEPS>]: &[StepInfo] =
                &[$([<$variant:snake _ $suffix>]::INFO),+];
        }
    };
}

/// The registry's callback: every law's steps, and [`LAW_STEPS`].
macro_rules! registry_steps {
    ($($(#[$d:meta])* $vehicle:ident $kind:literal $variant:ident($law:ident, $cfg:ident)
       via $via:ident, reverses $reverses:literal;)*) => {
        $(law_steps!($kind $variant $law via $via);)*
        paste! {
            /// Every law's steps, in the registry's order.
            pub const LAW_STEPS: &[&[StepInfo]] = &[$([<$variant:snake:upper _STEPS>]),*];
        }
    };
}

cybercar_core::for_each_law!(registry_steps);

/// The Solea trajectory in flash as a "law" whose input is the sample time: its
/// `TrajectoryRef::sample`. One byte, so that its reference is an ordinary pointer on both sides.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default)]
pub struct FlashTrajectory {
    _unused: u8,
}

/// A scalar with a trajectory in flash.
pub trait Flash: Wire {
    /// The Solea trajectory in this scalar.
    fn trajectory() -> &'static TrajectoryRef<'static, Self>;
}

impl Flash for f32 {
    #[inline(always)]
    fn trajectory() -> &'static TrajectoryRef<'static, f32> {
        &crate::solea::TRAJECTORY
    }
}

/// A trajectory sample, field by field (units in `RefSample`).
#[derive(Clone, Copy, Debug)]
pub struct SampleTerms<S>(pub RefSample<S>);

cybercar_core::law_terms!(SampleTerms<S>, |o| {
    t "s" = o.0.t,
    s "m" = o.0.s,
    x "m" = o.0.pose.x,
    y "m" = o.0.pose.y,
    theta "rad" = o.0.pose.theta,
    v "m/s" = o.0.v,
    w "rad/s" = o.0.w,
    curvature "1/m" = o.0.curvature,
    accel_long "m/s^2" = o.0.accel_long,
    accel_lat "m/s^2" = o.0.accel_lat,
    w_dot "rad/s^2" = o.0.w_dot,
    steering "rad" = o.0.steering,
});

impl<S: Flash> Law<S> for FlashTrajectory {
    type Config = ();
    type Input = S;
    type Output = SampleTerms<S>;
    fn from_config(_: &()) -> Result<Self, ConfigError> {
        Ok(FlashTrajectory::default())
    }
    #[inline(always)]
    fn step(&mut self, t: &S, _dt: S) -> SampleTerms<S> {
        SampleTerms(S::trajectory().sample(*t))
    }
}

step!(trajectory_sample_f32, "trajectory-sample", FlashTrajectory, f32, time, (), Some(500),
    None, state(_c, _i) {});

/// Every step, in report order: the laws' (registry order), then the flash trajectory's.
pub fn steps() -> impl Iterator<Item = &'static StepInfo> {
    LAW_STEPS
        .iter()
        .flat_map(|s| s.iter())
        .chain(core::iter::once(&trajectory_sample_f32::INFO))
}

#[cfg(test)]
mod tests;
