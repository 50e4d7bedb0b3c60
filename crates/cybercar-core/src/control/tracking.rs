//! Sliding-mode trajectory tracking for the kinematic bicycle (Solea & Nunes Sec. 3.1, Eq. 19-28).
//!
//! Surfaces (Eq. 19, 20), on the errors of Eq. 13 and their rates (Eq. 14):
//!
//! ```text
//! s1 = xe' + k1 xe
//! s2 = ye' + k2 ye + k0 sw(ye) theta_e
//! ```
//!
//! Each is driven by its reaching law, `s_i' = R_i(s_i)` (Eq. 23 by default: -q_i s_i - p_i sw(s_i)).
//!
//! **Speed (Eq. 27, an acceleration).** Differentiating s1 along Eq. 14 gives
//! `s1' = -vd' + vr' cos(theta_e) - v_r sin(theta_e) theta_e' + ye' w_d + ye wd' + k1 xe'`, so
//!
//! ```text
//! dv_c/dt = [R_1(s1) - k1 xe' - wd' ye - w_d ye' + v_r theta_e' sin(theta_e) + vd'] / cos(theta_e)
//! ```
//!
//! and the speed command v_c is its integral, kept in [`TrackingState`] (clamped to the speed
//! limits, which is the integrator's anti-windup).
//!
//! **Steering (Eq. 28, with the reference notes' corrections).** Differentiating s2 with
//! `theta_e' = w_r - w_d`:
//!
//! ```text
//! w_c = w_d + [R_2(s2) - k2 ye' - vr' sin(theta_e) + wd' xe + w_d xe' - k0 sw'(ye) ye' theta_e]
//!             / (v_r cos(theta_e) + k0 sw(ye))
//! phi_c = atan(l w_c / v_r)
//! ```
//!
//! The last term of the numerator, k0 sw'(ye) ye' theta_e, is ours: the paper treats sgn(ye) as
//! piecewise constant, which it is; once sgn is replaced by a saturation (as in the paper's runs) it
//! has a slope inside the layer, and without the term the reaching law of s2 would not hold there.
//! It vanishes for [`Switching::Sign`] and outside the layer.
//!
//! vr', the actual acceleration in Eq. 28, is taken as the commanded one, dv_c/dt of this same
//! step: with an ideal speed actuator they are equal, and it needs no differentiation of a
//! measured speed.
//!
//! **Singularities.**
//! - v_r -> 0 (the trajectory starts and ends at rest): Eq. 28 divides by v_r. Below
//!   [`CarLimits::speed_floor`] the steering holds the feed-forward angle atan(l kappa_d); between the
//!   floor and twice it the law is blended in linearly, so the command is continuous in v_r. The
//!   speed law has no such division and keeps working at rest.
//! - v_r cos(theta_e) + k0 sw(ye) -> 0 (for ye < 0 at low speed it crosses zero): the divisor is held
//!   at +-[`CarLimits::divisor_min`] with its sign; the output flags it.
//! - |theta_e| -> pi/2: Eq. 27 divides by cos(theta_e), held at +-[`CarLimits::cos_min`] with its
//!   sign. Beyond pi/2 (the car faces away from the virtual car) the formulas stay defined, and the
//!   reaching laws formally still hold where no guard or limit binds, but the paper's assumption
//!   |theta_e| < pi/2 is violated: speed control then acts with reversed sign on xe', and
//!   with speed_min = 0 the car cannot reverse. Nothing is claimed there beyond finite, bounded
//!   commands; convergence is tested for |theta_e| < pi/2.
//! - Every command is clamped: steering to +-steering_max, dv_c/dt to +-accel_max, v_c to
//!   [speed_min, speed_max]. The measured steering angle is clamped to +-steering_max before tan().

use super::config::{non_negative, positive, CarLimits, ConfigError, Limits};
use super::errors::{StepTrig, TrackingDeviation};
use super::reaching::{Reaching, ReachingGains, ReachingLaw};
use super::switching::{Switch, Switching};
use crate::scalar::Real;

/// Gains and options of [`TrackingSmc`], in f64 (validated and converted once).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct TrackingConfig {
    /// Wheelbase l, m (the paper does not give it; ~2 m reproduces Fig. 9's steering peaks).
    pub wheelbase: f64,
    /// k0, the y_e / theta_e coupling of s2, m/s (Eq. 20). Paper: 0.05.
    pub k0: f64,
    /// k1, slope of s1, 1/s (Eq. 19). Paper: 0.25.
    pub k1: f64,
    /// k2, slope of s2, 1/s (Eq. 20). Paper: 0.5.
    pub k2: f64,
    /// The reaching law of both surfaces. Paper: Eq. 23.
    pub reaching: ReachingLaw,
    /// q1, p1 of s1. Paper: 1, 1.
    pub gains1: ReachingGains,
    /// q2, p2 of s2. Paper: 1, 1.
    pub gains2: ReachingGains,
    /// What replaces sgn(s_i) in the reaching laws. Paper: saturation with +-0.5 thresholds.
    pub reaching_switch: Switching,
    /// What replaces sgn(y_e) in s2 and in Eq. 28's divisor. Paper: the same saturation.
    pub surface_switch: Switching,
    /// Actuator limits and singularity guards.
    pub limits: CarLimits,
}

impl Default for TrackingConfig {
    fn default() -> Self {
        TrackingConfig {
            wheelbase: 2.0,
            k0: 0.05,
            k1: 0.25,
            k2: 0.5,
            reaching: ReachingLaw::ConstantPlusProportional,
            gains1: ReachingGains::PAPER,
            gains2: ReachingGains::PAPER,
            reaching_switch: Switching::PAPER,
            surface_switch: Switching::PAPER,
            limits: CarLimits::default(),
        }
    }
}

impl TrackingConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("wheelbase", self.wheelbase)?;
        non_negative("k0", self.k0)?;
        positive("k1", self.k1)?;
        positive("k2", self.k2)?;
        self.reaching
            .validate(&self.gains1, "gains1.q", "gains1.p")?;
        self.reaching
            .validate(&self.gains2, "gains2.q", "gains2.p")?;
        self.reaching_switch.validate("reaching_switch")?;
        self.surface_switch.validate("surface_switch")?;
        self.limits.validate()
    }
}

/// The controller's memory: the integrated speed command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingState<S> {
    /// Speed command v_c, m/s (the integral of Eq. 27).
    pub speed: S,
    /// False until the first step, which starts v_c at the measured speed.
    pub initialized: bool,
}

/// What [`TrackingSmc::step`] reads.
pub type TrackingInput<S> = super::input::CarInput<S>;

/// One step's result, term by term.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TrackingOutput<S> {
    /// The errors of Eq. 13 and 14.
    pub error: TrackingDeviation<S>,
    /// Sliding variable s1, m/s.
    pub s1: S,
    /// Sliding variable s2, m/s.
    pub s2: S,
    /// Equivalent part of dv_c/dt (Eq. 27 without the reaching term), m/s^2.
    pub accel_equivalent: S,
    /// Reaching (switching) part of dv_c/dt, R_1(s1) / cos(theta_e), m/s^2.
    pub accel_switching: S,
    /// dv_c/dt after the limit, m/s^2.
    pub accel: S,
    /// Speed command v_c after the limits, m/s.
    pub speed: S,
    /// Equivalent part of the turn-rate command (w_d plus Eq. 28's terms without R_2), rad/s.
    pub turn_rate_equivalent: S,
    /// Reaching (switching) part of the turn-rate command, rad/s.
    pub turn_rate_switching: S,
    /// Feed-forward steering atan(l kappa_d) when blended in (law_weight < 1), else 0; rad.
    pub steering_feedforward: S,
    /// Steering command phi_c after the low-speed blend and the limit, rad.
    pub steering: S,
    /// Weight of the law against the feed-forward (0 below the speed floor, 1 above twice it).
    pub law_weight: S,
    /// A divisor guard (cos(theta_e) or Eq. 28's v_r cos(theta_e) + k0 sw(y_e)) was active.
    pub guarded: bool,
    /// A command limit (steering, acceleration or speed) was active.
    pub limited: bool,
}

/// The sliding-mode trajectory-tracking controller of Solea & Nunes, over scalar `S`.
#[derive(Clone, Copy, Debug)]
pub struct TrackingSmc<S> {
    wheelbase: S,
    inv_wheelbase: S,
    k0: S,
    k1: S,
    k2: S,
    reach1: Reaching<S>,
    reach2: Reaching<S>,
    surface: Switch<S>,
    limits: Limits<S>,
    /// The integrated speed command.
    pub state: TrackingState<S>,
}

impl<S: Real> TrackingSmc<S> {
    /// Validates `config` and converts it to `S`.
    pub fn new(config: &TrackingConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let sw = config.reaching_switch.to_scalar();
        Ok(TrackingSmc {
            wheelbase: S::from_f64(config.wheelbase),
            inv_wheelbase: S::from_f64(1.0 / config.wheelbase),
            k0: S::from_f64(config.k0),
            k1: S::from_f64(config.k1),
            k2: S::from_f64(config.k2),
            reach1: config.reaching.to_scalar(&config.gains1, sw),
            reach2: config.reaching.to_scalar(&config.gains2, sw),
            surface: config.surface_switch.to_scalar(),
            limits: Limits::new(&config.limits),
            state: TrackingState::default(),
        })
    }

    /// Starts the speed integrator at `speed` (m/s, limited).
    pub fn reset(&mut self, speed: S) {
        self.state = TrackingState {
            speed: speed.clamp(self.limits.speed_min, self.limits.speed_max),
            initialized: true,
        };
    }

    /// One control period: reads the reference and the measurements, integrates dv_c/dt over `dt`
    /// (s) and returns the commands with their terms. With `input.trig` given, Eq. 13's rotation
    /// and theta_e's sin and cos are products of the given values. Never fails; allocation-free.
    ///
    /// A reverse reference ([`Gear::Reverse`](crate::reference::Gear)) is tracked in the travel
    /// frame ([`super::reverse`]; the derivation is in `docs/reversing.md`): the errors, surfaces
    /// and turn rates of the output are the travel frame's (x_e along the direction of travel),
    /// the speed, accelerations and steering angles are the car's (v_c <= 0 within
    /// [-speed_max, -speed_min]).
    #[inline]
    pub fn step(&mut self, input: &TrackingInput<S>, dt: S) -> TrackingOutput<S> {
        // One call of the forward law for both gears (inlined once: the step's code size).
        let reverse = input.reference.gear.is_reverse();
        let travel;
        let input = if reverse {
            // The forward law on the travel-frame input; the integrator holds the car's v_c.
            travel = super::reverse::travel_input(input);
            self.state.speed = -self.state.speed;
            &travel
        } else {
            input
        };
        let mut o = self.step_forward(input, dt);
        if reverse {
            // The commands mapped back: v -> -v, phi -> -phi.
            self.state.speed = -self.state.speed;
            o.accel_equivalent = -o.accel_equivalent;
            o.accel_switching = -o.accel_switching;
            o.accel = -o.accel;
            o.speed = -o.speed;
            o.steering_feedforward = -o.steering_feedforward;
            o.steering = -o.steering;
        }
        o
    }

    /// The law of the module docs, forwards.
    #[inline(always)]
    fn step_forward(&mut self, input: &TrackingInput<S>, dt: S) -> TrackingOutput<S> {
        let trig = input.trig.as_ref();
        if !self.state.initialized {
            self.reset(input.speed);
        }
        let lim = &self.limits;
        let r = &input.reference;
        let v_r = input.speed;
        let phi_r = input.steering.clamp(-lim.steering_max, lim.steering_max);
        // Eq. 12: w_r = v_r tan(phi_r) / l.
        let tan_phi = StepTrig::tan_of_clamped(trig, input.steering, phi_r);
        let w_r = v_r * tan_phi * self.inv_wheelbase;
        let (e, sin_e, cos_e) = match trig {
            Some(t) => TrackingDeviation::from_headings(
                &r.pose,
                &input.pose,
                &t.headings,
                r.v,
                r.w,
                v_r,
                w_r,
            ),
            None => TrackingDeviation::with_trig(&r.pose, &input.pose, r.v, r.w, v_r, w_r),
        };

        let sw_y = self.surface.apply(e.y);
        let s1 = e.x_dot + self.k1 * e.x;
        let s2 = e.y_dot + self.k2 * e.y + self.k0 * sw_y * e.theta;

        // Eq. 27.
        let (cos_div, cos_guarded) = Limits::away_from_zero(cos_e, lim.cos_min);
        let inv_cos = S::one() / cos_div;
        let accel_equivalent = (-self.k1 * e.x_dot - r.w_dot * e.y - r.w * e.y_dot
            + v_r * e.theta_dot * sin_e
            + r.accel_long)
            * inv_cos;
        let accel_switching = self.reach1.rate(s1) * inv_cos;
        let accel_raw = accel_equivalent + accel_switching;
        let accel = if accel_raw.is_finite() {
            accel_raw.clamp(-lim.accel_max, lim.accel_max)
        } else {
            S::zero()
        };
        let speed_raw = self.state.speed + accel * dt;
        let speed = speed_raw.clamp(lim.speed_min, lim.speed_max);
        self.state.speed = speed;

        // Eq. 28 (corrected), as a turn rate.
        let (divisor, div_guarded) =
            Limits::away_from_zero(v_r * cos_e + self.k0 * sw_y, lim.divisor_min);
        let inv_div = S::one() / divisor;
        let numerator_eq = -self.k2 * e.y_dot - accel * sin_e + r.w_dot * e.x + r.w * e.x_dot
            - self.k0 * self.surface.slope(e.y) * e.y_dot * e.theta;
        let turn_rate_equivalent = r.w + numerator_eq * inv_div;
        let turn_rate_switching = self.reach2.rate(s2) * inv_div;
        let turn_rate = turn_rate_equivalent + turn_rate_switching;

        let (law_weight, v_div) = lim.low_speed_blend(v_r);
        let steering_law = (self.wheelbase * turn_rate / v_div).atan();
        let (steering_feedforward, steering_raw) =
            lim.blend_steering(steering_law, law_weight, self.wheelbase, r.curvature);
        let steering = lim.steering(steering_raw, steering_feedforward);

        TrackingOutput {
            error: e,
            s1,
            s2,
            accel_equivalent,
            accel_switching,
            accel,
            speed,
            turn_rate_equivalent,
            turn_rate_switching,
            steering_feedforward,
            steering,
            law_weight,
            guarded: cos_guarded || div_guarded,
            limited: accel != accel_raw || speed != speed_raw || steering != steering_raw,
        }
    }
}

crate::law_terms!(TrackingOutput<S>, |o| {
    xe "m" = o.error.x,
    ye "m" = o.error.y,
    theta_e "rad" = o.error.theta,
    xe_dot "m/s" = o.error.x_dot,
    ye_dot "m/s" = o.error.y_dot,
    theta_e_dot "rad/s" = o.error.theta_dot,
    s1 "m/s" = o.s1,
    s2 "m/s" = o.s2,
    accel_equivalent "m/s^2" = o.accel_equivalent,
    accel_switching "m/s^2" = o.accel_switching,
    accel "m/s^2" = o.accel,
    speed "m/s" = o.speed,
    turn_rate_equivalent "rad/s" = o.turn_rate_equivalent,
    turn_rate_switching "rad/s" = o.turn_rate_switching,
    steering_feedforward "rad" = o.steering_feedforward,
    steering "rad" = o.steering,
    law_weight "" = o.law_weight,
    guarded "flag" = flag(o.guarded),
    limited "flag" = flag(o.limited),
});

impl<S: Real> super::Law<S> for TrackingSmc<S> {
    type Input = TrackingInput<S>;
    type Output = TrackingOutput<S>;
    type Config = TrackingConfig;
    fn from_config(config: &TrackingConfig) -> Result<Self, super::ConfigError> {
        Self::new(config)
    }
    #[inline]
    fn step(&mut self, input: &TrackingInput<S>, dt: S) -> TrackingOutput<S> {
        TrackingSmc::step(self, input, dt)
    }
}

impl<S: Copy> super::CarCommands<S> for TrackingOutput<S> {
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

    fn at_rest_input() -> TrackingInput<f64> {
        TrackingInput {
            pose: Pose::new(0.0, -0.3, 0.2),
            ..TrackingInput::default()
        }
    }

    #[test]
    fn paper_defaults_validate() {
        assert!(TrackingSmc::<f64>::new(&TrackingConfig::default()).is_ok());
    }

    #[test]
    fn rejects_a_non_positive_wheelbase() {
        let cfg = TrackingConfig {
            wheelbase: 0.0,
            ..TrackingConfig::default()
        };
        assert_eq!(
            TrackingSmc::<f64>::new(&cfg).err(),
            Some(ConfigError::NotPositive {
                parameter: "wheelbase"
            })
        );
    }

    #[test]
    fn at_rest_the_steering_holds_the_feedforward_angle() {
        let mut c = TrackingSmc::<f64>::new(&TrackingConfig::default()).unwrap();
        let mut input = at_rest_input();
        input.reference.curvature = 0.2;
        let out = c.step(&input, 0.01);
        assert_eq!(out.law_weight, 0.0);
        assert!((out.steering - (2.0f64 * 0.2).atan()).abs() < 1e-15);
        // The speed law still acts: the car is 0 m ahead, 0.3 m right, so no longitudinal push,
        // but dv_c/dt is finite and the speed command within limits.
        assert!(out.accel.is_finite() && out.speed >= 0.0);
    }

    #[test]
    fn perpendicular_heading_is_guarded_not_nan() {
        let mut c = TrackingSmc::<f64>::new(&TrackingConfig::default()).unwrap();
        let mut input = at_rest_input();
        input.pose.theta = core::f64::consts::FRAC_PI_2;
        input.speed = 1.0;
        input.reference.v = 1.0;
        let out = c.step(&input, 0.01);
        assert!(out.guarded);
        assert!(out.accel.abs() <= 5.0 && out.steering.abs() <= core::f64::consts::FRAC_PI_3);
    }
}
