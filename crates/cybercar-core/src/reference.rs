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

/// The reference (desired, "virtual car") signals at one instant of a planned trajectory.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct RefSample<S> {
    /// Time since the start of the trajectory, s.
    pub t: S,
    /// Arc length travelled since the start, m.
    pub s: S,
    /// Desired pose (x_d, y_d in m, theta_d in rad).
    pub pose: Pose<S>,
    /// Linear speed v_d, m/s (>= 0).
    pub v: S,
    /// Angular speed w_d = v_d * curvature, rad/s.
    pub w: S,
    /// Path curvature, 1/m.
    pub curvature: S,
    /// Longitudinal acceleration dv_d/dt, m/s^2.
    pub accel_long: S,
    /// Lateral acceleration curvature * v_d^2, m/s^2.
    pub accel_lat: S,
    /// Angular acceleration dw_d/dt, rad/s^2.
    pub w_dot: S,
    /// Front-wheel steering angle phi_d = atan(l * curvature) for the trajectory's wheelbase l, rad
    /// (NaN from [`TrajectoryCursor::sample_for_control`](crate::trajectory::TrajectoryCursor::sample_for_control),
    /// which leaves it out).
    pub steering: S,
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
