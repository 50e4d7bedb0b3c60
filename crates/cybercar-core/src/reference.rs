//! The plain data that passes between the planner and the controllers.

use crate::scalar::Real;

/// A planar pose: position in m, heading in rad (counter-clockwise from the x axis).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pose<S> {
    /// x, m.
    pub x: S,
    /// y, m.
    pub y: S,
    /// Heading, rad.
    pub theta: S,
}

impl<S: Real> Pose<S> {
    /// A pose from its parts.
    pub fn new(x: S, y: S, theta: S) -> Self {
        Pose { x, y, theta }
    }
}

/// The direction a vehicle drives in: its gear.
///
/// A reference sample's `theta` is always the body heading; in [`Gear::Reverse`] the vehicle
/// moves against it (speed v < 0) and the path tangent points the other way (theta + pi).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(into = "i8", try_from = "i8")
)]
#[repr(i8)]
pub enum Gear {
    /// Forward: v >= 0 along the body heading (+1).
    #[default]
    Forward = 1,
    /// Reverse: v <= 0, the body heading is the direction of travel + pi (-1).
    Reverse = -1,
}

impl Gear {
    /// +1 forward, -1 reverse.
    #[inline]
    pub const fn sign(self) -> i8 {
        self as i8
    }

    /// The sign as a scalar: +1 or -1.
    #[inline]
    pub fn signum<S: Real>(self) -> S {
        match self {
            Gear::Forward => S::one(),
            Gear::Reverse => -S::one(),
        }
    }

    /// Whether this is [`Gear::Reverse`].
    #[inline]
    pub const fn is_reverse(self) -> bool {
        matches!(self, Gear::Reverse)
    }

    /// The gear of sign `sign` (+1 or -1); `None` for anything else.
    pub const fn from_sign(sign: i8) -> Option<Self> {
        match sign {
            1 => Some(Gear::Forward),
            -1 => Some(Gear::Reverse),
            _ => None,
        }
    }
}

impl From<Gear> for i8 {
    fn from(g: Gear) -> i8 {
        g.sign()
    }
}

/// A gear other than +1 or -1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct InvalidGear(pub i8);

impl core::fmt::Display for InvalidGear {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "gear {} is neither +1 (forward) nor -1 (reverse)",
            self.0
        )
    }
}

impl TryFrom<i8> for Gear {
    type Error = InvalidGear;
    fn try_from(sign: i8) -> Result<Self, InvalidGear> {
        Gear::from_sign(sign).ok_or(InvalidGear(sign))
    }
}

/// The reference (desired, "virtual car") signals at one instant of a planned trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RefSample<S> {
    /// Time since the start of the trajectory, s.
    pub t: S,
    /// Arc length travelled since the start, m.
    pub s: S,
    /// Desired pose (x_d, y_d in m, theta_d in rad): theta_d is the body heading (in reverse,
    /// the direction of travel + pi).
    pub pose: Pose<S>,
    /// Signed linear speed v_d along the body heading, m/s (>= 0 forward, <= 0 in reverse).
    pub v: S,
    /// Angular speed w_d = d theta_d / dt = v_d * curvature, rad/s.
    pub w: S,
    /// Signed curvature w_d / v_d of the body's motion, 1/m (in reverse, minus the path's
    /// curvature in the direction of travel), so that atan(l curvature) is the rear-axle
    /// bicycle's steering angle in either gear.
    pub curvature: S,
    /// Signed longitudinal acceleration dv_d/dt, m/s^2.
    pub accel_long: S,
    /// Lateral acceleration v_d w_d = curvature * v_d^2, m/s^2 (body frame, left positive).
    pub accel_lat: S,
    /// Angular acceleration dw_d/dt, rad/s^2.
    pub w_dot: S,
    /// The gear: [`Gear::Forward`] (+1) or [`Gear::Reverse`] (-1); the sign of `v` when moving.
    #[cfg_attr(feature = "serde", serde(default))]
    pub gear: Gear,
    /// Front-wheel steering angle phi_d = atan(l * curvature) for the trajectory's wheelbase l, rad.
    pub steering: S,
}

impl<S: Copy> RefSample<S> {
    /// What a control law reads of this sample: every field but the steering angle.
    #[inline]
    pub fn control(&self) -> ControlSample<S> {
        ControlSample {
            t: self.t,
            s: self.s,
            pose: self.pose,
            v: self.v,
            w: self.w,
            curvature: self.curvature,
            accel_long: self.accel_long,
            accel_lat: self.accel_lat,
            w_dot: self.w_dot,
            gear: self.gear,
        }
    }
}

/// The reference as the control laws read it: a [`RefSample`] without the steering angle
/// phi_d = atan(l kappa) (each law computes its own feed-forward from the curvature, with its own
/// wheelbase), which saves a sample its one arc tangent
/// ([`TrajectoryCursor::sample_for_control`](crate::trajectory::TrajectoryCursor::sample_for_control)).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ControlSample<S> {
    /// Time since the start of the trajectory, s.
    pub t: S,
    /// Arc length travelled since the start, m.
    pub s: S,
    /// Desired pose (x_d, y_d in m, theta_d in rad): theta_d is the body heading (in reverse,
    /// the direction of travel + pi).
    pub pose: Pose<S>,
    /// Signed linear speed v_d along the body heading, m/s (>= 0 forward, <= 0 in reverse).
    pub v: S,
    /// Angular speed w_d = d theta_d / dt = v_d * curvature, rad/s.
    pub w: S,
    /// Signed curvature w_d / v_d of the body's motion, 1/m (in reverse, minus the path's
    /// curvature in the direction of travel), so that atan(l curvature) is the rear-axle
    /// bicycle's steering angle in either gear.
    pub curvature: S,
    /// Signed longitudinal acceleration dv_d/dt, m/s^2.
    pub accel_long: S,
    /// Lateral acceleration v_d w_d = curvature * v_d^2, m/s^2 (body frame, left positive).
    pub accel_lat: S,
    /// Angular acceleration dw_d/dt, rad/s^2.
    pub w_dot: S,
    /// The gear: [`Gear::Forward`] (+1) or [`Gear::Reverse`] (-1); the sign of `v` when moving.
    #[cfg_attr(feature = "serde", serde(default))]
    pub gear: Gear,
}

impl<S: Copy> ControlSample<S> {
    /// The whole sample, with the steering angle `steering` (rad).
    #[inline]
    pub fn with_steering(&self, steering: S) -> RefSample<S> {
        RefSample {
            t: self.t,
            s: self.s,
            pose: self.pose,
            v: self.v,
            w: self.w,
            curvature: self.curvature,
            accel_long: self.accel_long,
            accel_lat: self.accel_lat,
            w_dot: self.w_dot,
            gear: self.gear,
            steering,
        }
    }
}

impl<S: Copy> From<RefSample<S>> for ControlSample<S> {
    fn from(r: RefSample<S>) -> Self {
        r.control()
    }
}

/// A point on the planned path (no timing), as the path-following laws need it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PathPoint<S> {
    /// Pose on the path (heading is the path tangent).
    pub pose: Pose<S>,
    /// Curvature at that point, 1/m.
    pub curvature: S,
    /// Arc length from the path start, m.
    pub s: S,
}
