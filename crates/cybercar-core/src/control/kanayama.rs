//! Kanayama, Kimura, Miyazaki & Noguchi (1990), "A stable tracking control method for an autonomous
//! mobile robot": the Lyapunov-stable trajectory-tracking law, the third baseline.
//!
//! The reference pose's error in the *vehicle* frame (reference minus car, rotated by -theta):
//!
//! ```text
//! x_e =  cos(theta) (x_d - x) + sin(theta) (y_d - y)
//! y_e = -sin(theta) (x_d - x) + cos(theta) (y_d - y)
//! theta_e = theta_d - theta
//! v = v_d cos(theta_e) + K_x x_e
//! w = w_d + v_d (K_y y_e + K_theta sin(theta_e))
//! ```
//!
//! For a car: the speed command is v plus the lead tau_ff dv_d/dt that cancels the speed actuator's
//! first-order lag (0 gives Kanayama's v alone), and the steering is phi = atan(l w / v_m) on the
//! measured speed v_m.
//!
//! **Singularities.** atan(l w / v_m) divides by the measured speed: below
//! [`CarLimits::speed_floor`] the steering holds the feed-forward angle atan(l kappa_d), between
//! the floor and twice it the law is blended in linearly (as the sliding-mode laws do). No other
//! division. Commands are clamped to +-steering_max and [speed_min, speed_max]; a NaN from a
//! non-finite input becomes the feed-forward angle (0 if that is NaN too) and speed_min.
//!
//! **Default tuning.** Kanayama et al. choose K_y = K_theta^2 / 4 (critical damping of the
//! linearised lateral error, whose characteristic polynomial is
//! s^2 + v_d K_theta s + v_d^2 K_y) and K_x = 10 1/s, K_y = 64 1/m^2, K_theta = 16 1/m for their
//! 0.3 m/s robot. Kept critical, scaled for a 2 m car whose steering servo lags ~50 ms and whose
//! speed lags 0.25 s (our tuning on the Solea & Nunes path): K_theta = 4 1/m, K_y = 4 1/m^2
//! (lateral poles at -2 v_d rad/s, -3 rad/s at the path's 1.5 m/s), K_x = 1 1/s, tau_ff = 0.25 s.

use super::config::{non_negative, CarLimits, Limits};
use super::longitudinal::wheelbase;
use super::ConfigError;
use crate::angle::wrap_angle;
use crate::scalar::Real;

/// Gains of [`Kanayama`], in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct KanayamaConfig {
    /// Wheelbase l, m (> 0). Default 2 (the sim's car).
    pub wheelbase: f64,
    /// K_x, the along-track gain, 1/s (>= 0). Default 1.
    pub k_x: f64,
    /// K_y, the lateral gain, 1/m^2 (>= 0). Default 4 (= K_theta^2 / 4, critical).
    pub k_y: f64,
    /// K_theta, the heading gain, 1/m (>= 0). Default 4.
    pub k_theta: f64,
    /// tau_ff, the lead on dv_d/dt for the speed actuator's lag, s (>= 0). Default 0.25 (the
    /// sim's car, Solea & Nunes Eq. 36).
    pub speed_lag: f64,
    /// Actuator limits and the low-speed guard (steering_max, the speed limits, speed_floor).
    pub limits: CarLimits,
}

impl Default for KanayamaConfig {
    fn default() -> Self {
        KanayamaConfig {
            wheelbase: 2.0,
            k_x: 1.0,
            k_y: 4.0,
            k_theta: 4.0,
            speed_lag: 0.25,
            limits: CarLimits::default(),
        }
    }
}

impl KanayamaConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), ConfigError> {
        wheelbase(self.wheelbase)?;
        non_negative("k_x", self.k_x)?;
        non_negative("k_y", self.k_y)?;
        non_negative("k_theta", self.k_theta)?;
        non_negative("speed_lag", self.speed_lag)?;
        self.limits.validate()
    }
}

/// What [`Kanayama::step`] reads (its measured wheel angle and `trig` are not used).
pub type KanayamaInput<S> = super::input::CarInput<S>;

/// One step's result, term by term.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KanayamaOutput<S> {
    /// x_e, m, in the vehicle frame (positive: the reference is ahead of the car).
    pub x_error: S,
    /// y_e, m, in the vehicle frame (positive: the reference is left of the car).
    pub y_error: S,
    /// theta_e = theta_d - theta, rad, wrapped.
    pub theta_error: S,
    /// Kanayama's speed v = v_d cos(theta_e) + K_x x_e, m/s.
    pub speed_law: S,
    /// Kanayama's turn rate w, rad/s.
    pub turn_rate: S,
    /// Feed-forward steering atan(l kappa_d) when blended in (law_weight < 1), else 0; rad.
    pub steering_feedforward: S,
    /// Weight of the law against the feed-forward (0 below the speed floor, 1 above twice it).
    pub law_weight: S,
    /// Steering command after the low-speed blend and the limit, rad.
    pub steering: S,
    /// Speed command v + tau_ff dv_d/dt after the limits, m/s.
    pub speed: S,
    /// A command limit (steering or speed) was active.
    pub limited: bool,
}

/// Kanayama's stable tracking law for a car, over scalar `S`. Stateless.
#[derive(Clone, Copy, Debug)]
pub struct Kanayama<S> {
    wheelbase: S,
    k_x: S,
    k_y: S,
    k_theta: S,
    speed_lag: S,
    limits: Limits<S>,
}

impl<S: Real> Kanayama<S> {
    /// Validates `config` and converts it to `S`.
    pub fn new(config: &KanayamaConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(Kanayama {
            wheelbase: S::from_f64(config.wheelbase),
            k_x: S::from_f64(config.k_x),
            k_y: S::from_f64(config.k_y),
            k_theta: S::from_f64(config.k_theta),
            speed_lag: S::from_f64(config.speed_lag),
            limits: Limits::new(&config.limits),
        })
    }

    /// One control period (the law is static: `dt`, s, is not used). Never fails;
    /// allocation-free.
    ///
    /// A reverse reference is tracked in the travel frame ([`super::reverse`]): the law of
    /// Kanayama et al. for the mirrored car (its proof needs v_d > 0, which the travel frame
    /// gives), the errors the travel frame's, the speed (<= 0) and steering the car's.
    pub fn step(&mut self, input: &KanayamaInput<S>, dt: S) -> KanayamaOutput<S> {
        // One call of the forward law for both gears (inlined once: the step's code size).
        let reverse = input.reference.gear.is_reverse();
        let travel;
        let input = if reverse {
            travel = super::reverse::travel_input(input);
            &travel
        } else {
            input
        };
        let mut o = self.step_forward(input, dt);
        if reverse {
            o.speed_law = -o.speed_law;
            o.speed = -o.speed;
            o.steering_feedforward = -o.steering_feedforward;
            o.steering = -o.steering;
        }
        o
    }

    /// The law forwards.
    #[inline(always)]
    fn step_forward(&mut self, input: &KanayamaInput<S>, _dt: S) -> KanayamaOutput<S> {
        let lim = &self.limits;
        let r = &input.reference;
        let pose = &input.pose;
        let (sin_r, cos_r) = pose.theta.sin_cos();
        let dx = r.pose.x - pose.x;
        let dy = r.pose.y - pose.y;
        let x_error = cos_r * dx + sin_r * dy;
        let y_error = -sin_r * dx + cos_r * dy;
        let theta_error = wrap_angle(r.pose.theta - pose.theta);
        let (sin_e, cos_e) = theta_error.sin_cos();

        let speed_law = r.v * cos_e + self.k_x * x_error;
        let turn_rate = r.w + r.v * (self.k_y * y_error + self.k_theta * sin_e);

        let (law_weight, v_div) = lim.low_speed_blend(input.speed);
        let steering_law = (self.wheelbase * turn_rate / v_div).atan();
        let (steering_feedforward, steering_raw) =
            lim.blend_steering(steering_law, law_weight, self.wheelbase, r.curvature);
        let fallback = if steering_feedforward.is_finite() {
            steering_feedforward
        } else {
            S::zero()
        };
        let steering = lim.steering(steering_raw, fallback);

        let speed_raw = speed_law + self.speed_lag * r.accel_long;
        let speed = speed_raw.clamp(lim.speed_min, lim.speed_max);
        KanayamaOutput {
            x_error,
            y_error,
            theta_error,
            speed_law,
            turn_rate,
            steering_feedforward,
            law_weight,
            steering,
            speed,
            limited: steering != steering_raw || speed != speed_raw,
        }
    }
}

crate::law_terms!(KanayamaOutput<S>, |o| {
    x_error "m" = o.x_error,
    y_error "m" = o.y_error,
    theta_error "rad" = o.theta_error,
    speed_law "m/s" = o.speed_law,
    turn_rate "rad/s" = o.turn_rate,
    steering_feedforward "rad" = o.steering_feedforward,
    law_weight "" = o.law_weight,
    steering "rad" = o.steering,
    speed "m/s" = o.speed,
    limited "flag" = flag(o.limited),
});

impl<S: Real> super::Law<S> for Kanayama<S> {
    type Input = KanayamaInput<S>;
    type Output = KanayamaOutput<S>;
    type Config = KanayamaConfig;
    fn from_config(config: &KanayamaConfig) -> Result<Self, super::ConfigError> {
        Self::new(config)
    }
    #[inline]
    fn step(&mut self, input: &KanayamaInput<S>, dt: S) -> KanayamaOutput<S> {
        Kanayama::step(self, input, dt)
    }
}

impl<S: Copy> super::CarCommands<S> for KanayamaOutput<S> {
    fn steering_command(&self) -> S {
        self.steering
    }
    fn speed_command(&self) -> Option<S> {
        Some(self.speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Pose;

    #[test]
    fn errors_are_in_the_vehicle_frame() {
        // Car heading north at the origin; reference 1 m north, 0.5 m west: 1 m ahead, 0.5 m left.
        let mut k = Kanayama::<f64>::new(&KanayamaConfig::default()).unwrap();
        let mut input = KanayamaInput {
            pose: Pose::new(0.0, 0.0, core::f64::consts::FRAC_PI_2),
            speed: 1.0,
            ..KanayamaInput::default()
        };
        input.reference.pose = Pose::new(-0.5, 1.0, core::f64::consts::FRAC_PI_2);
        input.reference.v = 1.0;
        let out = k.step(&input, 0.001);
        assert!((out.x_error - 1.0).abs() < 1e-15);
        assert!((out.y_error - 0.5).abs() < 1e-15);
        // v = 1 + K_x * 1 = 2; w = 1 * (4 * 0.5) = 2 rad/s: a left turn.
        assert!((out.speed_law - 2.0).abs() < 1e-15);
        assert!((out.turn_rate - 2.0).abs() < 1e-15);
        assert!(out.steering > 0.0);
    }

    #[test]
    fn at_rest_the_steering_holds_the_feedforward_angle() {
        let mut k = Kanayama::<f64>::new(&KanayamaConfig::default()).unwrap();
        let mut input = KanayamaInput {
            pose: Pose::new(0.0, -0.3, 0.2),
            ..KanayamaInput::default()
        };
        input.reference.curvature = 0.2;
        let out = k.step(&input, 0.001);
        assert_eq!(out.law_weight, 0.0);
        assert_eq!(out.steering, (2.0f64 * 0.2).atan());
    }
}
