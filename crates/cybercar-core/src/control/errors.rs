//! The kinematic error signals the laws are built on: trajectory tracking (Solea & Nunes Eq. 13,
//! 14) and path following (Eq. 29-31).

use crate::angle::wrap_angle;
use crate::reference::{PathPoint, Pose};
use crate::scalar::Real;

/// The trajectory-tracking error of Eq. 13: the actual pose minus the desired one, rotated into the
/// desired ("virtual car") frame, with its time derivatives (Eq. 14).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingError<S> {
    /// Longitudinal error x_e, m (positive: the car is ahead of the virtual car).
    pub x: S,
    /// Lateral error y_e, m (positive: the car is left of the virtual car).
    pub y: S,
    /// Orientation error theta_e = theta_r - theta_d, rad, wrapped to (-pi, pi].
    pub theta: S,
    /// dx_e/dt, m/s.
    pub x_dot: S,
    /// dy_e/dt, m/s.
    pub y_dot: S,
    /// dtheta_e/dt, rad/s.
    pub theta_dot: S,
}

impl<S: Real> TrackingError<S> {
    /// Eq. 13 and 14. `desired`: virtual car pose; `actual`: rear-axle pose; `v_d`, `w_d`: desired
    /// speed (m/s) and turn rate (rad/s); `v_r`, `w_r`: actual speed and turn rate
    /// (w_r = v_r tan(phi_r) / l).
    ///
    /// Eq. 14 writes w_d as v_d tan(phi_d) / l; the reference's own w_d is used here, which is the
    /// same thing without a wheelbase.
    #[inline]
    pub fn new(desired: &Pose<S>, actual: &Pose<S>, v_d: S, w_d: S, v_r: S, w_r: S) -> Self {
        let (sin_d, cos_d) = desired.theta.sin_cos();
        let dx = actual.x - desired.x;
        let dy = actual.y - desired.y;
        let x = cos_d * dx + sin_d * dy;
        let y = -sin_d * dx + cos_d * dy;
        let theta = wrap_angle(actual.theta - desired.theta);
        let (sin_e, cos_e) = theta.sin_cos();
        TrackingError {
            x,
            y,
            theta,
            x_dot: -v_d + v_r * cos_e + y * w_d,
            y_dot: v_r * sin_e - x * w_d,
            theta_dot: w_r - w_d,
        }
    }
}

/// The path-following error of Eq. 29 (control point on the rear axle) or of its look-ahead form
/// Eq. 31 (control point `look_ahead` m ahead along the heading).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PathError<S> {
    /// Lateral error y_e of the control point, m (positive: left of the path).
    pub y: S,
    /// Orientation error theta_e = theta_r - theta_d, rad, wrapped to (-pi, pi].
    pub theta: S,
    /// dy_e/dt, m/s (exact for the closest point: v sin(theta_e) + L_h w_r cos(theta_e)).
    pub y_dot: S,
    /// dtheta_e/dt = w_r - dtheta_d/dt, rad/s (Eq. 30 and 31 drop dtheta_d/dt; see
    /// [`PathError::new`]).
    pub theta_dot: S,
    /// Along-path speed of the control point's foot point, ds/dt, m/s.
    pub s_dot: S,
}

impl<S: Real> PathError<S> {
    /// Eq. 29 (`look_ahead` = 0) or 31. `point` is the path point closest to the control point
    /// (x_r + L_h cos(theta_r), y_r + L_h sin(theta_r)), found by the planner's tracker; `v_r`,
    /// `w_r` the actual speed (m/s) and turn rate (rad/s).
    ///
    /// With `path_rotation` the path's own turn rate dtheta_d/dt = kappa ds/dt is subtracted from
    /// theta_e's rate (exact on a curved path); without it theta_e's rate is w_r, as in Eq. 30-31 (exact
    /// on a straight line). ds/dt = (v_r cos(theta_e) - L_h w_r sin(theta_e)) / (1 - kappa y_e),
    /// with 1 - kappa y_e held at 0.1 or more: near the centre of curvature the foot point is not
    /// unique and the rate is not defined.
    #[inline]
    pub fn new(
        point: &PathPoint<S>,
        actual: &Pose<S>,
        look_ahead: S,
        v_r: S,
        w_r: S,
        path_rotation: bool,
    ) -> Self {
        let desired = &point.pose;
        let (sin_d, cos_d) = desired.theta.sin_cos();
        let (sin_r, cos_r) = actual.theta.sin_cos();
        let dx = actual.x - desired.x + look_ahead * cos_r;
        let dy = actual.y - desired.y + look_ahead * sin_r;
        let y = -sin_d * dx + cos_d * dy;
        let theta = wrap_angle(actual.theta - desired.theta);
        let (sin_e, cos_e) = theta.sin_cos();
        let y_dot = v_r * sin_e + look_ahead * w_r * cos_e;
        let tangential = v_r * cos_e - look_ahead * w_r * sin_e;
        let kappa = point.curvature;
        let foot_divisor = (S::one() - kappa * y).max(S::from_f64(0.1));
        let s_dot = tangential / foot_divisor;
        let path_rate = if path_rotation {
            kappa * s_dot
        } else {
            S::zero()
        };
        PathError {
            y,
            theta,
            y_dot,
            theta_dot: w_r - path_rate,
            s_dot,
        }
    }
}

/// The control point `look_ahead` m ahead of `pose` along its heading: the point whose closest
/// path point [`PathError::new`] expects (Fig. 7 right).
#[inline]
pub fn control_point<S: Real>(pose: &Pose<S>, look_ahead: S) -> Pose<S> {
    let (s, c) = pose.theta.sin_cos();
    Pose::new(pose.x + look_ahead * c, pose.y + look_ahead * s, pose.theta)
}

/// Turn rate of the kinematic bicycle (Eq. 12): v tan(phi) / l, rad/s.
#[inline]
pub fn bicycle_turn_rate<S: Real>(v: S, steering: S, inv_wheelbase: S) -> S {
    v * steering.tan() * inv_wheelbase
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracking_error_rotates_into_the_desired_frame() {
        // Desired heading north; the car 1 m east and 2 m north of it: 2 m ahead, 1 m to the right.
        let d = Pose::new(0.0, 0.0, core::f64::consts::FRAC_PI_2);
        let a = Pose::new(1.0, 2.0, core::f64::consts::FRAC_PI_2 + 0.1);
        let e = TrackingError::new(&d, &a, 1.0, 0.0, 1.0, 0.0);
        assert!((e.x - 2.0).abs() < 1e-12);
        assert!((e.y + 1.0).abs() < 1e-12);
        assert!((e.theta - 0.1).abs() < 1e-12);
        // Eq. 14: x_e' = -v_d + v_r cos(theta_e), y_e' = v_r sin(theta_e) with w_d = 0.
        assert!((e.x_dot - (0.1f64.cos() - 1.0)).abs() < 1e-12);
        assert!((e.y_dot - 0.1f64.sin()).abs() < 1e-12);
    }

    #[test]
    fn tracking_error_rates_match_a_finite_difference() {
        // Both cars on circles; the derivative of Eq. 13 along the motion must equal Eq. 14.
        let (v_d, w_d, v_r, w_r) = (1.2, 0.3, 0.9, -0.2);
        let at = |t: f64| {
            let d = Pose::new(
                (w_d * t).sin() * v_d / w_d,
                (1.0 - (w_d * t).cos()) * v_d / w_d,
                w_d * t,
            );
            let a0 = Pose::new(0.5, -0.3, 0.4);
            let th = a0.theta + w_r * t;
            let a = Pose::new(
                a0.x + v_r / w_r * (th.sin() - a0.theta.sin()),
                a0.y - v_r / w_r * (th.cos() - a0.theta.cos()),
                th,
            );
            TrackingError::new(&d, &a, v_d, w_d, v_r, w_r)
        };
        let h = 1e-5;
        let (e0, e1, e2) = (at(2.0 - h), at(2.0), at(2.0 + h));
        // Central differences of smooth signals: error h^2 |f'''| / 6 ~ 1e-10; 1e-8 allows for
        // the 1e-16 / h rounding.
        assert!(((e2.x - e0.x) / (2.0 * h) - e1.x_dot).abs() < 1e-8);
        assert!(((e2.y - e0.y) / (2.0 * h) - e1.y_dot).abs() < 1e-8);
        assert!(((e2.theta - e0.theta) / (2.0 * h) - e1.theta_dot).abs() < 1e-8);
    }

    #[test]
    fn look_ahead_moves_the_control_point() {
        let p = PathPoint {
            pose: Pose::new(0.0, 0.0, 0.0),
            curvature: 0.0,
            s: 0.0,
        };
        let car = Pose::new(0.0, 0.2, 0.1);
        let e0 = PathError::new(&p, &car, 0.0, 1.0, 0.0, false);
        let e1 = PathError::new(&p, &car, 1.5, 1.0, 0.0, false);
        assert!((e0.y - 0.2).abs() < 1e-12);
        assert!((e1.y - (0.2 + 1.5 * 0.1f64.sin())).abs() < 1e-12);
    }
}
