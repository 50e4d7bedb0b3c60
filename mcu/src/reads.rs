//! The input wire of each `reads` kind of the registry ([`for_each_law!`]), and how a law's input
//! is made of it.
//!
//! One module per `reads` kind, each with the same three items: `In<W>` (a `repr(C)` struct whose
//! fields all have the wire type `W`), `KIND` (the name of the input generator of
//! `scripts/mcu_report.py` that fills it), `look_ahead(&law)` (m ahead of the rear axle of the
//! point whose closest path point the input carries) and `input::<S, L>(&In) -> (L::Input, dt)`. A step
//! reads its input through the module named by its law's `reads`, so a law inherits its wire
//! from its registry line; a `reads` kind without a module here is a compile error of the steps.
//!
//! [`for_each_law!`]: cybercar_core::for_each_law

use crate::wire::Wire;
use cybercar_core::control::{
    CarInput, Law, Measured, ReadsControlPoint, ReadsFootPoint, ReadsGoal,
};
use cybercar_core::{ControlSample, Gear, PathPoint, Pose};

/// A `repr(C)` struct whose fields all have the wire type `W`, with its field names (in order) as
/// `FIELDS` and a constructor from a value per field name.
macro_rules! wire_struct {
    ($(#[$m:meta])* $name:ident { $($f:ident),* $(,)? }) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        #[allow(missing_docs)]
        pub struct $name<W> {
            $(pub $f: W,)*
        }
        impl<W> $name<W> {
            /// The field names, comma-separated, in memory order.
            pub const FIELDS: &'static str = concat!($(stringify!($f), ","),*);
            /// Every field from `value(field name)`.
            pub fn from_fn(mut value: impl FnMut(&str) -> W) -> Self {
                $name { $($f: value(stringify!($f)),)* }
            }
        }
    };
}

wire_struct!(
    /// The reference sample (`ref_*`, as `ControlSample`), the measured pose (m, m, rad), speed
    /// (m/s) and steering angle (rad), the period `dt` (s), and the controller's state before the
    /// step (`state_speed` m/s, `state_turn_rate` rad/s) for the laws that keep one.
    CarIn {
        ref_t, ref_s, ref_x, ref_y, ref_theta, ref_v, ref_w, ref_curvature, ref_accel_long,
        ref_accel_lat, ref_w_dot, x, y, theta, speed, steering, dt, state_speed,
        state_turn_rate,
    }
);

wire_struct!(
    /// The closest path point of the control point (`point_*`, as `PathPoint`), the measured
    /// pose, speed, steering and the planned acceleration (m/s^2), `dt` (s), and the integrated
    /// steering command before the step (`state_steering`, rad; read with a look-ahead only).
    PathIn {
        point_x, point_y, point_theta, point_curvature, point_s, x, y, theta, speed, steering,
        accel, dt, state_steering,
    }
);

wire_struct!(
    /// The reference sample (`ref_*`, as `ControlSample`), the path point closest to the rear
    /// axle (`foot_*`, as `PathPoint`), a goal point ahead of it on the path (`goal_*`), and the
    /// measured pose (m, m, rad), speed (m/s) and steering angle (rad).
    BaselineIn {
        ref_t, ref_s, ref_x, ref_y, ref_theta, ref_v, ref_w, ref_curvature, ref_accel_long,
        ref_accel_lat, ref_w_dot, foot_x, foot_y, foot_theta, foot_curvature,
        foot_s, goal_x, goal_y, goal_theta, goal_curvature, goal_s, x, y, theta, speed,
        steering,
    }
);

wire_struct!(
    /// The AGV's states (v m/s, phi' rad/s, phi rad): reference and measured, and the law's
    /// memory u(k-1) (N m, right and left) and eps(k-1).
    CmsmcIn {
        ref_v, ref_phi_dot, ref_phi, v, phi_dot, phi, u_prev_r, u_prev_l, eps_prev_v,
        eps_prev_phi,
    }
);

wire_struct!(
    /// The AGV's reference and measured states, d(G x_r)/dt and G f(x) of the controller's model.
    SwitchingIn {
        ref_v, ref_phi_dot, ref_phi, v, phi_dot, phi, ref_rate_v, ref_rate_phi, drift_v,
        drift_phi,
    }
);

wire_struct!(
    /// A trajectory sample's time, s.
    SampleIn { t }
);

#[inline(always)]
fn control_sample<S: Wire>(w: [S::W; 11]) -> ControlSample<S> {
    let [t, s, x, y, theta, v, wr, curvature, accel_long, accel_lat, w_dot] = w.map(S::from_wire);
    ControlSample {
        t,
        s,
        pose: Pose::new(x, y, theta),
        v,
        w: wr,
        curvature,
        accel_long,
        accel_lat,
        w_dot,
        // The wire carries no gear: the step ELFs measure the forward law (its text and
        // instruction budgets). A reversing firmware fills the gear from its trajectory's
        // segment (`SegmentPlan::gear`), which the sample of an exported trajectory carries.
        gear: Gear::Forward,
    }
}

#[inline(always)]
fn path_point<S: Wire>(w: [S::W; 5]) -> PathPoint<S> {
    let [x, y, theta, curvature, s] = w.map(S::from_wire);
    PathPoint {
        pose: Pose::new(x, y, theta),
        curvature,
        s,
    }
}

/// `reads reference`: [`CarInput`] from [`CarIn`].
pub mod reference {
    use super::*;
    /// The wire.
    pub type In<W> = CarIn<W>;
    /// The input generator.
    pub const KIND: &str = "car";
    /// How far ahead of the rear axle the law's input point lies, m: none (0).
    pub fn look_ahead<S: Wire, L: Law<S>>(_: &L) -> f64 {
        0.0
    }
    /// The law's input and the period.
    #[inline(always)]
    pub fn input<S: Wire, L: Law<S, Input = CarInput<S>>>(i: &In<S::W>) -> (CarInput<S>, S) {
        let w = S::from_wire;
        let car = CarInput {
            reference: control_sample::<S>([
                i.ref_t,
                i.ref_s,
                i.ref_x,
                i.ref_y,
                i.ref_theta,
                i.ref_v,
                i.ref_w,
                i.ref_curvature,
                i.ref_accel_long,
                i.ref_accel_lat,
                i.ref_w_dot,
            ]),
            pose: Pose::new(w(i.x), w(i.y), w(i.theta)),
            speed: w(i.speed),
            steering: w(i.steering),
            trig: None,
        };
        (car, w(i.dt))
    }
}

/// The shared input and the foot and goal points of a [`BaselineIn`].
#[inline(always)]
fn baseline<S: Wire>(i: &BaselineIn<S::W>) -> (CarInput<S>, PathPoint<S>, PathPoint<S>) {
    let w = S::from_wire;
    (
        CarInput {
            reference: control_sample::<S>([
                i.ref_t,
                i.ref_s,
                i.ref_x,
                i.ref_y,
                i.ref_theta,
                i.ref_v,
                i.ref_w,
                i.ref_curvature,
                i.ref_accel_long,
                i.ref_accel_lat,
                i.ref_w_dot,
            ]),
            pose: Pose::new(w(i.x), w(i.y), w(i.theta)),
            speed: w(i.speed),
            steering: w(i.steering),
            trig: None,
        },
        path_point::<S>([i.foot_x, i.foot_y, i.foot_theta, i.foot_curvature, i.foot_s]),
        path_point::<S>([i.goal_x, i.goal_y, i.goal_theta, i.goal_curvature, i.goal_s]),
    )
}

/// `reads foot_point`: [`ReadsFootPoint::input`] of [`BaselineIn`]'s rear-axle foot point (the
/// goal is not read; `dt` is 0: these laws have no dynamics of their own).
pub mod foot_point {
    use super::*;
    /// The wire.
    pub type In<W> = BaselineIn<W>;
    /// The input generator.
    pub const KIND: &str = "baseline";
    /// How far ahead of the rear axle the law's input point lies, m: none (0).
    pub fn look_ahead<S: Wire, L: Law<S>>(_: &L) -> f64 {
        0.0
    }
    /// The law's input and the period.
    #[inline(always)]
    pub fn input<S: Wire, L: ReadsFootPoint<S>>(i: &In<S::W>) -> (L::Input, S) {
        let (car, foot, _) = baseline::<S>(i);
        (L::input(&car, foot), S::zero())
    }
}

/// `reads goal`: [`ReadsGoal::input`] of [`BaselineIn`]'s foot and goal points (`dt` is 0).
pub mod goal {
    use super::*;
    /// The wire.
    pub type In<W> = BaselineIn<W>;
    /// The input generator.
    pub const KIND: &str = "baseline";
    /// How far ahead of the rear axle the law's input point lies, m: none (0).
    pub fn look_ahead<S: Wire, L: Law<S>>(_: &L) -> f64 {
        0.0
    }
    /// The law's input and the period.
    #[inline(always)]
    pub fn input<S: Wire, L: ReadsGoal<S>>(i: &In<S::W>) -> (L::Input, S) {
        let (car, foot, goal) = baseline::<S>(i);
        (L::input(&car, foot, goal), S::zero())
    }
}

/// `reads control_point`: [`ReadsControlPoint::input`] of [`PathIn`] (the reference sample is
/// not read: a default one stands in).
pub mod control_point {
    use super::*;
    /// The wire.
    pub type In<W> = PathIn<W>;
    /// The input generator.
    pub const KIND: &str = "path";
    /// How far ahead of the rear axle the control point lies, m
    /// ([`ReadsControlPoint::look_ahead`]): where the generator takes `point_*` from.
    pub fn look_ahead<S: Wire, L: ReadsControlPoint<S>>(law: &L) -> f64 {
        law.look_ahead().to_f64()
    }
    /// The law's input and the period.
    #[inline(always)]
    pub fn input<S: Wire, L: ReadsControlPoint<S>>(i: &In<S::W>) -> (L::Input, S) {
        let w = S::from_wire;
        let car = Measured {
            pose: Pose::new(w(i.x), w(i.y), w(i.theta)),
            speed: w(i.speed),
            steering: w(i.steering),
            trig: None,
        };
        let point = path_point::<S>([
            i.point_x,
            i.point_y,
            i.point_theta,
            i.point_curvature,
            i.point_s,
        ]);
        (L::input(point, w(i.accel), &car), w(i.dt))
    }
}

/// `reads agv_reference`: the AGV's reference and measured states (`dt` is 0: the design's
/// period is the configuration's).
pub mod agv_reference {
    use super::*;
    use cybercar_core::control::CmsmcInput;
    /// The wire.
    pub type In<W> = CmsmcIn<W>;
    /// The input generator.
    pub const KIND: &str = "cmsmc";
    /// How far ahead of the rear axle the law's input point lies, m: none (0).
    pub fn look_ahead<S: Wire, L: Law<S>>(_: &L) -> f64 {
        0.0
    }
    /// The law's input and the period.
    #[inline(always)]
    pub fn input<S: Wire, L: Law<S, Input = CmsmcInput<S, 3>>>(
        i: &In<S::W>,
    ) -> (CmsmcInput<S, 3>, S) {
        let w = S::from_wire;
        (
            CmsmcInput {
                reference: [w(i.ref_v), w(i.ref_phi_dot), w(i.ref_phi)],
                state: [w(i.v), w(i.phi_dot), w(i.phi)],
            },
            S::zero(),
        )
    }
}

/// `reads agv_model`: the AGV's states, the reference's rate and the model's drift (`dt` is 0).
pub mod agv_model {
    use super::*;
    use cybercar_core::control::SwitchingSmcInput;
    /// The wire.
    pub type In<W> = SwitchingIn<W>;
    /// The input generator.
    pub const KIND: &str = "switching";
    /// How far ahead of the rear axle the law's input point lies, m: none (0).
    pub fn look_ahead<S: Wire, L: Law<S>>(_: &L) -> f64 {
        0.0
    }
    /// The law's input and the period.
    #[inline(always)]
    pub fn input<S: Wire, L: Law<S, Input = SwitchingSmcInput<S, 2, 3>>>(
        i: &In<S::W>,
    ) -> (SwitchingSmcInput<S, 2, 3>, S) {
        let w = S::from_wire;
        (
            SwitchingSmcInput {
                reference: [w(i.ref_v), w(i.ref_phi_dot), w(i.ref_phi)],
                state: [w(i.v), w(i.phi_dot), w(i.phi)],
                reference_rate: [w(i.ref_rate_v), w(i.ref_rate_phi)],
                drift: [w(i.drift_v), w(i.drift_phi)],
            },
            S::zero(),
        )
    }
}

/// The sample time of the flash trajectory ([`crate::steps::FlashTrajectory`]).
pub mod time {
    use super::*;
    /// The wire.
    pub type In<W> = SampleIn<W>;
    /// The input generator.
    pub const KIND: &str = "time";
    /// How far ahead of the rear axle the law's input point lies, m: none (0).
    pub fn look_ahead<S: Wire, L: Law<S>>(_: &L) -> f64 {
        0.0
    }
    /// The sample time and a zero period.
    #[inline(always)]
    pub fn input<S: Wire, L: Law<S, Input = S>>(i: &In<S::W>) -> (S, S) {
        (S::from_wire(i.t), S::zero())
    }
}
