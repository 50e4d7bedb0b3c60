//! Driving backwards: the travel frame, in which a reversing car is a forward one.
//!
//! The kinematic bicycle with its reference point on the rear axle,
//!
//! ```text
//! x' = v cos(theta),  y' = v sin(theta),  theta' = v tan(phi) / l,
//! ```
//!
//! is unchanged by the map (theta, v, phi) -> (theta + pi, -v, -phi): with theta_t = theta + pi,
//! v_t = -v and phi_t = -phi, x' = v_t cos(theta_t), y' = v_t sin(theta_t) and
//! theta_t' = theta' = v_t tan(phi_t) / l. A car backing at v < 0 with body heading theta and wheel
//! angle phi is, point for point, a car driving forwards at v_t = -v > 0 with heading theta + pi and
//! wheel angle -phi: its **travel frame**. The same map takes a reverse reference sample (body
//! heading theta_d, v_d < 0, signed curvature kappa = w_d / v_d, dv_d/dt) to a forward one
//! (theta_d + pi, -v_d, -kappa, -dv_d/dt; w_d and dw_d/dt unchanged), whose pose heading is the path
//! tangent: the trajectory of a reverse leg *is* a forward trajectory in the travel frame. First-order
//! actuator lags and symmetric limits commute with the sign changes, so the whole plant of the
//! simulator has the symmetry.
//!
//! So a law designed for forward driving tracks a reverse reference by running in the travel
//! frame: its input mapped by [`travel_input`] (or its parts by [`travel_sample`],
//! [`travel_pose`]), its speed and steering commands mapped back by negation. Every proof of
//! convergence of the forward law holds unchanged for the mirrored errors. What "ahead" means
//! follows: a look-ahead point or control point ahead in the travel frame lies behind the rear
//! axle, and the tracked errors (x_e along the direction of travel) are the travel frame's.
//! `docs/reversing.md` writes out what this means for Eqs. 13-28 of the tracking SMC.

use super::errors::StepTrig;
use super::input::{CarInput, Measured};
use crate::angle::{wrap_angle, Headings};
use crate::reference::{ControlSample, Gear, Pose};
use crate::scalar::Real;

/// The pose with its heading turned by pi (wrapped): the travel frame of a reversing car.
#[inline]
pub fn travel_pose<S: Real>(p: &Pose<S>) -> Pose<S> {
    Pose::new(p.x, p.y, wrap_angle(p.theta + S::pi()))
}

/// A reverse sample in the travel frame: heading + pi, speed, curvature, longitudinal and lateral
/// acceleration negated, turn rate and its rate kept; gear forward. A forward sample is returned
/// as it is.
#[inline]
pub fn travel_sample<S: Real>(r: &ControlSample<S>) -> ControlSample<S> {
    if !r.gear.is_reverse() {
        return *r;
    }
    ControlSample {
        pose: travel_pose(&r.pose),
        v: -r.v,
        curvature: -r.curvature,
        accel_long: -r.accel_long,
        accel_lat: -r.accel_lat,
        gear: Gear::Forward,
        ..*r
    }
}

/// (sin, cos) of a heading + pi.
#[inline]
fn turned<S: Real>((s, c): (S, S)) -> (S, S) {
    (-s, -c)
}

/// The step's trigonometry in the travel frame: both headings turned by pi (when `desired_too`;
/// a path point's heading already is the travel direction), the wheel angle's tangent negated.
#[inline]
pub fn travel_trig<S: Real>(t: &StepTrig<S>, desired_too: bool) -> StepTrig<S> {
    StepTrig {
        headings: Headings {
            desired: if desired_too {
                turned(t.headings.desired)
            } else {
                t.headings.desired
            },
            actual: turned(t.headings.actual),
        },
        tan_steering: -t.tan_steering,
    }
}

/// The car's measurements in the travel frame: heading + pi, speed and wheel angle negated. The
/// trigonometry's desired heading is kept (a path point's tangent is the direction of travel).
#[inline]
pub fn travel_measured<S: Real>(m: &Measured<S>) -> Measured<S> {
    Measured {
        pose: travel_pose(&m.pose),
        speed: -m.speed,
        steering: -m.steering,
        trig: m.trig.as_ref().map(|t| travel_trig(t, false)),
    }
}

/// A car law's input in the travel frame of a reverse reference (the sample by
/// [`travel_sample`], the measurements as [`travel_measured`], both headings' trigonometry
/// turned). A forward input is returned as it is.
#[inline]
pub fn travel_input<S: Real>(c: &CarInput<S>) -> CarInput<S> {
    if !c.reference.gear.is_reverse() {
        return *c;
    }
    CarInput {
        reference: travel_sample(&c.reference),
        pose: travel_pose(&c.pose),
        speed: -c.speed,
        steering: -c.steering,
        trig: c.trig.as_ref().map(|t| travel_trig(t, true)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    /// The map is the bicycle's symmetry: the travel frame's kinematics are the body frame's.
    #[test]
    fn the_travel_frame_moves_like_the_body_frame() {
        let (l, v, phi, theta) = (2.0, -1.3, 0.2, 0.4);
        let body = (v * theta.cos(), v * theta.sin(), v * f64::tan(phi) / l);
        let t = travel_pose(&Pose::new(0.0, 0.0, theta));
        let (vt, phit) = (-v, -phi);
        let travel = (
            vt * t.theta.cos(),
            vt * t.theta.sin(),
            vt * f64::tan(phit) / l,
        );
        // Rounding of the wrapped heading + pi and the cos/sin of it: 1e-15.
        assert!((body.0 - travel.0).abs() < 1e-15 && (body.1 - travel.1).abs() < 1e-15);
        assert_eq!(body.2, travel.2);
        assert!((t.theta - (theta + PI - 2.0 * PI)).abs() < 1e-15);
    }

    #[test]
    fn a_reverse_sample_maps_to_a_forward_one_and_a_forward_one_is_kept() {
        let r = ControlSample {
            pose: Pose::new(1.0, 2.0, 0.1),
            v: -0.8,
            w: 0.16,
            curvature: -0.2,
            accel_long: 0.3,
            accel_lat: -0.128,
            w_dot: 0.05,
            gear: Gear::Reverse,
            ..ControlSample::default()
        };
        let t = travel_sample(&r);
        assert_eq!(
            (t.v, t.w, t.curvature, t.gear),
            (0.8, 0.16, 0.2, Gear::Forward)
        );
        assert_eq!((t.accel_long, t.accel_lat, t.w_dot), (-0.3, 0.128, 0.05));
        assert_eq!(t.pose.theta, wrap_angle(0.1 + PI));
        // The travel sample is consistent: w = v kappa.
        assert!((t.w - t.v * t.curvature).abs() < 1e-15);
        let f = ControlSample {
            gear: Gear::Forward,
            ..r
        };
        assert_eq!(travel_sample(&f), f);
        let input = CarInput {
            reference: f,
            ..CarInput::default()
        };
        assert_eq!(travel_input(&input), input);
    }
}
