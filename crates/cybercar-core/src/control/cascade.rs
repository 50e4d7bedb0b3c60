//! The outer loop of a tracking cascade for a differential-drive vehicle: the trajectory-tracking
//! SMC ([`super::tracking`]) on a virtual car-like vehicle, its commands turned into the speed,
//! turn-rate and direction-angle references of an inner loop (e.g. Soysal's continuous-mode SMC,
//! [`super::cmsmc`], which turns them into wheel torques). Neither paper shows this cascade.
//!
//! The tracking law wants the measured steering angle; a differential drive has none, so the
//! virtual wheel angle that gives the measured yaw rate is used, phi = atan(l phi' / v), held at the
//! last command below [`CascadeOuterConfig::min_speed`] (the division by v is undefined at rest).
//! The commanded turn rate is w_c = v_c tan(phi_c) / l; the inner loop's direction reference is its
//! integral, started at the measured heading on the first step.
//!
//! Backwards (a reverse reference), the tracking law runs in its travel frame
//! ([`super::reverse`]) and returns v_c <= 0 and the virtual wheel angle of the car; the turn rate
//! w_c = v_c tan(phi_c) / l and the direction reference (the body heading's) are unchanged in form,
//! so the inner loop tracks a negative speed reference.

use super::config::{positive, ConfigError};
use super::tracking::{TrackingConfig, TrackingInput, TrackingOutput, TrackingSmc};
use crate::reference::{ControlSample, Pose};
use crate::scalar::Real;

/// The two trigonometric functions of the virtual steering angle (atan of the measured one, tan of
/// the commanded one). [`ScalarTrig`] uses the scalar's own ([`Real`]: libm for f64); a host may
/// pass its platform's (e.g. std's, which can differ from libm in the last bit) to reproduce
/// results computed with them.
pub trait SteeringTrig<S> {
    /// atan(x), rad.
    fn atan(x: S) -> S;
    /// tan(x), x in rad.
    fn tan(x: S) -> S;
}

/// [`SteeringTrig`] through the scalar's [`Real`] functions (the default).
#[derive(Clone, Copy, Debug, Default)]
pub struct ScalarTrig;

impl<S: Real> SteeringTrig<S> for ScalarTrig {
    #[inline]
    fn atan(x: S) -> S {
        x.atan()
    }
    #[inline]
    fn tan(x: S) -> S {
        x.tan()
    }
}

/// Gains and options of [`CascadeOuter`], in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct CascadeOuterConfig {
    /// The tracking SMC on the virtual car; its `wheelbase` is the virtual wheelbase l, m
    /// (default 2 m, the car's; any l > 0 gives the same w_c for the same s2 dynamics).
    pub tracking: TrackingConfig,
    /// Measured speed below which the virtual steering angle is held at the last command, m/s.
    /// Default 0.05 (the tracking law's own speed floor).
    pub min_speed: f64,
}

impl Default for CascadeOuterConfig {
    fn default() -> Self {
        CascadeOuterConfig {
            tracking: TrackingConfig::default(),
            min_speed: 0.05,
        }
    }
}

impl CascadeOuterConfig {
    /// Checks every parameter.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.tracking.validate()?;
        positive("min_speed", self.min_speed)?;
        Ok(())
    }
}

/// What [`CascadeOuter::step`] reads.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CascadeOuterInput<S> {
    /// The trajectory reference at this instant.
    pub reference: ControlSample<S>,
    /// Measured pose (x, y in m, heading rad).
    pub pose: Pose<S>,
    /// Measured speed v, m/s.
    pub speed: S,
    /// Measured yaw rate phi', rad/s.
    pub yaw_rate: S,
    /// Measured direction angle phi, rad (starts the direction reference).
    pub heading: S,
}

/// The controller's memory.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CascadeOuterState<S> {
    /// Direction reference of the inner loop, the integral of w_c, rad.
    pub direction: S,
    /// The last virtual steering command, rad.
    pub last_steering: S,
    /// False until the first step.
    pub initialized: bool,
}

/// One step's result.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CascadeOuterOutput<S> {
    /// The tracking law's terms (its `speed` is v_c, its `steering` the virtual phi_c).
    pub tracking: TrackingOutput<S>,
    /// The virtual steering angle fed to the tracking law as measured, rad.
    pub measured_steering: S,
    /// Speed reference of the inner loop v_c, m/s.
    pub speed: S,
    /// Turn-rate reference w_c = v_c tan(phi_c) / l, rad/s.
    pub turn_rate: S,
    /// Direction-angle reference, rad.
    pub direction: S,
}

/// The cascade's outer loop over scalar `S`, its virtual-steering trigonometry from `T`.
#[derive(Clone, Copy, Debug)]
pub struct CascadeOuter<S, T = ScalarTrig> {
    tracking: TrackingSmc<S>,
    wheelbase: S,
    min_speed: S,
    /// Integrator and held steering.
    pub state: CascadeOuterState<S>,
    trig: core::marker::PhantomData<T>,
}

impl<S: Real, T: SteeringTrig<S>> CascadeOuter<S, T> {
    /// Validates `config` and converts it to `S`.
    pub fn new(config: &CascadeOuterConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        Ok(CascadeOuter {
            tracking: TrackingSmc::new(&config.tracking)?,
            wheelbase: S::from_f64(config.tracking.wheelbase),
            min_speed: S::from_f64(config.min_speed),
            state: CascadeOuterState::default(),
            trig: core::marker::PhantomData,
        })
    }

    /// One control period of `dt` s. Never fails; allocation-free.
    #[inline]
    pub fn step(&mut self, input: &CascadeOuterInput<S>, dt: S) -> CascadeOuterOutput<S> {
        if !self.state.initialized {
            self.state.direction = input.heading;
            self.state.initialized = true;
        }
        // In reverse the speed along the direction of travel is -v (the tracking law then runs
        // in the travel frame and returns the car's v_c <= 0 and wheel angle; w_c is the same).
        let travel_speed = if input.reference.gear.is_reverse() {
            -input.speed
        } else {
            input.speed
        };
        let measured_steering = if travel_speed > self.min_speed {
            T::atan(self.wheelbase * input.yaw_rate / input.speed)
        } else {
            self.state.last_steering
        };
        let o = self.tracking.step(
            &TrackingInput {
                reference: input.reference,
                pose: input.pose,
                speed: input.speed,
                steering: measured_steering,
                trig: None,
            },
            dt,
        );
        self.state.last_steering = o.steering;
        let turn_rate = o.speed * T::tan(o.steering) / self.wheelbase;
        self.state.direction += turn_rate * dt;
        CascadeOuterOutput {
            tracking: o,
            measured_steering,
            speed: o.speed,
            turn_rate,
            direction: self.state.direction,
        }
    }
}

crate::law_terms!(CascadeOuterOutput<S>, |o| {
    xe "m" = o.tracking.error.x,
    ye "m" = o.tracking.error.y,
    theta_e "rad" = o.tracking.error.theta,
    s1 "m/s" = o.tracking.s1,
    s2 "m/s" = o.tracking.s2,
    accel_equivalent "m/s^2" = o.tracking.accel_equivalent,
    accel_switching "m/s^2" = o.tracking.accel_switching,
    turn_rate_equivalent "rad/s" = o.tracking.turn_rate_equivalent,
    turn_rate_switching "rad/s" = o.tracking.turn_rate_switching,
    virtual_steering "rad" = o.tracking.steering,
    measured_steering "rad" = o.measured_steering,
    speed "m/s" = o.speed,
    turn_rate "rad/s" = o.turn_rate,
    direction "rad" = o.direction,
    guarded "flag" = flag(o.tracking.guarded),
    limited "flag" = flag(o.tracking.limited),
});

impl<S: Real, T: SteeringTrig<S>> super::Law<S> for CascadeOuter<S, T> {
    type Input = CascadeOuterInput<S>;
    type Output = CascadeOuterOutput<S>;
    type Config = CascadeOuterConfig;
    fn from_config(config: &CascadeOuterConfig) -> Result<Self, super::ConfigError> {
        Self::new(config)
    }
    #[inline]
    fn step(&mut self, input: &CascadeOuterInput<S>, dt: S) -> CascadeOuterOutput<S> {
        CascadeOuter::step(self, input, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_a_non_positive_min_speed() {
        let cfg = CascadeOuterConfig {
            min_speed: 0.0,
            ..CascadeOuterConfig::default()
        };
        assert_eq!(
            CascadeOuter::<f64, ScalarTrig>::new(&cfg).err(),
            Some(ConfigError::NotPositive {
                parameter: "min_speed"
            })
        );
    }

    #[test]
    fn at_rest_the_direction_starts_at_the_heading_and_the_steering_is_held() {
        let mut c = CascadeOuter::<f64, ScalarTrig>::new(&CascadeOuterConfig::default()).unwrap();
        let input = CascadeOuterInput {
            heading: 0.7,
            yaw_rate: 3.0, // ignored at rest: v below min_speed
            ..CascadeOuterInput::default()
        };
        let o = c.step(&input, 0.01);
        assert_eq!(o.measured_steering, 0.0);
        // At rest the tracking law commands v_c = 0 (plus at most accel_max dt = 0.05 m/s), so
        // w_c = v_c tan(phi_c) / l and the direction moves by w_c dt exactly.
        assert_eq!(o.direction, 0.7 + o.turn_rate * 0.01);
        assert_eq!(c.state.last_steering, o.tracking.steering);
    }

    #[test]
    fn the_virtual_steering_reproduces_the_measured_yaw_rate() {
        let mut c = CascadeOuter::<f64, ScalarTrig>::new(&CascadeOuterConfig::default()).unwrap();
        let input = CascadeOuterInput {
            speed: 1.0,
            yaw_rate: 0.25,
            ..CascadeOuterInput::default()
        };
        let o = c.step(&input, 0.01);
        // v tan(phi) / l = phi' for the default l = 2 m, to rounding (two libm calls).
        assert!((1.0 * o.measured_steering.tan() / 2.0 - 0.25).abs() < 1e-15);
    }
}
