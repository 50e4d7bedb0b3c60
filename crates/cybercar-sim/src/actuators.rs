//! The cybercar's actuators of Solea & Nunes Eq. 36: a second-order steering servo
//! `wn^2 / (s^2 + 2 D wn s + wn^2)` with a mechanical limit, and a first-order speed loop
//! `1 / (tau s + 1)`. Both are linear, so they are discretised exactly (zero-order hold of the
//! command over one integration sub-step, see [`crate::integrate`]), once, at construction.

use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use crate::error::{positive, SimError};
use crate::integrate::{limit, Zoh1, Zoh2};

/// Parameters of the two actuators (defaults: the paper's Eq. 36).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorConfig {
    /// Steering damping ratio D (paper: 0.7).
    pub steering_damping: f64,
    /// Steering natural frequency wn, rad/s (paper: 2 pi 5).
    pub steering_natural_frequency_rad_s: f64,
    /// Steering angle limit, rad: the command is saturated to it and the wheel angle stops there.
    /// Default 1.0 rad (57 deg): above Fig. 9's +-55 deg peaks, near a passenger car's lock.
    pub steering_limit_rad: f64,
    /// Speed-loop time constant tau, s (paper: 0.25).
    pub speed_time_constant_s: f64,
    /// Speed command limit, m/s (the command is saturated). Default 5 m/s, far above the plan.
    pub speed_limit_m_s: f64,
}

impl Default for ActuatorConfig {
    fn default() -> Self {
        ActuatorConfig {
            steering_damping: 0.7,
            steering_natural_frequency_rad_s: 2.0 * std::f64::consts::PI * 5.0,
            steering_limit_rad: 1.0,
            speed_time_constant_s: 0.25,
            speed_limit_m_s: 5.0,
        }
    }
}

impl ActuatorConfig {
    /// Checks every parameter (names as in the scenario file's `[car]` table).
    pub fn validate(&self) -> Result<(), SimError> {
        positive("car.steering_damping", self.steering_damping)?;
        positive(
            "car.steering_natural_frequency_rad_s",
            self.steering_natural_frequency_rad_s,
        )?;
        positive("car.steering_limit_rad", self.steering_limit_rad)?;
        if self.steering_limit_rad >= std::f64::consts::FRAC_PI_2 {
            return Err(SimError::invalid(
                "car.steering_limit_rad",
                "must be below pi/2 (tan of the wheel angle must stay finite)",
            ));
        }
        positive("car.speed_time_constant_s", self.speed_time_constant_s)?;
        positive("car.speed_limit_m_s", self.speed_limit_m_s)?;
        Ok(())
    }
}

/// Discretised actuator pair for one sub-step `h` (and its half, for the RK4 midpoint).
#[derive(Clone, Copy, Debug)]
pub struct Actuators {
    cfg: ActuatorConfig,
    steer_full: Zoh2,
    steer_half: Zoh2,
    speed_full: Zoh1,
    speed_half: Zoh1,
    /// Steering state: wheel angle (rad) and its rate (rad/s).
    steer: [f64; 2],
    /// Actual speed, m/s.
    speed: f64,
}

/// Actuator outputs at the start, the middle and the end of a sub-step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ActuatorStages {
    /// Wheel angle at the three instants, rad.
    pub steering: [f64; 3],
    /// Speed at the three instants, m/s.
    pub speed: [f64; 3],
}

impl Actuators {
    /// Builds the actuators for sub-step `h` s, at rest with the wheels straight.
    pub fn new(cfg: ActuatorConfig, h: f64) -> Result<Self, SimError> {
        cfg.validate()?;
        positive("period_s / substeps", h)?;
        let (d, wn) = (cfg.steering_damping, cfg.steering_natural_frequency_rad_s);
        let a = Matrix2::new(0.0, 1.0, -wn * wn, -2.0 * d * wn);
        let b = Vector2::new(0.0, wn * wn);
        Ok(Actuators {
            cfg,
            steer_full: Zoh2::new(a, b, h),
            steer_half: Zoh2::new(a, b, 0.5 * h),
            speed_full: Zoh1::new(cfg.speed_time_constant_s, h),
            speed_half: Zoh1::new(cfg.speed_time_constant_s, 0.5 * h),
            steer: [0.0, 0.0],
            speed: 0.0,
        })
    }

    /// Sets the actual wheel angle (rad, clamped to the limit) and speed (m/s), rates zero.
    pub fn reset(&mut self, steering: f64, speed: f64) {
        let lim = self.cfg.steering_limit_rad;
        self.steer = [steering.clamp(-lim, lim), 0.0];
        self.speed = speed;
    }

    /// The configuration.
    pub fn config(&self) -> &ActuatorConfig {
        &self.cfg
    }

    /// Saturates raw commands (steering rad, speed m/s) to the limits; NaN becomes the lower limit.
    #[inline]
    pub fn saturate(&self, steering_cmd: f64, speed_cmd: f64) -> (f64, f64) {
        let sl = self.cfg.steering_limit_rad;
        let vl = self.cfg.speed_limit_m_s;
        (limit(steering_cmd, -sl, sl), limit(speed_cmd, -vl, vl))
    }

    /// Advances one sub-step with saturated commands held, returning the outputs at the start,
    /// middle and end of the step (for RK4 of the kinematics). The wheel angle stops at the limit.
    #[inline]
    pub fn advance(&mut self, steering_cmd: f64, speed_cmd: f64) -> ActuatorStages {
        let lim = self.cfg.steering_limit_rad;
        let s0 = self.steer;
        let sh = self.steer_half.step(s0, steering_cmd);
        let mut s1 = self.steer_full.step(s0, steering_cmd);
        // Mechanical stop: the 4.6 % overshoot of D = 0.7 could carry the wheel past the limit.
        if s1[0] > lim {
            s1 = [lim, 0.0];
        } else if s1[0] < -lim {
            s1 = [-lim, 0.0];
        }
        let v0 = self.speed;
        let vh = self.speed_half.step(v0, speed_cmd);
        let v1 = self.speed_full.step(v0, speed_cmd);
        self.steer = s1;
        self.speed = v1;
        ActuatorStages {
            steering: [s0[0], sh[0].clamp(-lim, lim), s1[0]],
            speed: [v0, vh, v1],
        }
    }

    /// Actual wheel angle, rad.
    #[inline]
    pub fn steering(&self) -> f64 {
        self.steer[0]
    }

    /// Actual wheel angle rate, rad/s.
    #[inline]
    pub fn steering_rate(&self) -> f64 {
        self.steer[1]
    }

    /// Actual speed, m/s.
    #[inline]
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Longitudinal acceleration dv/dt = (v_c - v) / tau for the held speed command, m/s^2.
    #[inline]
    pub fn acceleration(&self, speed_cmd: f64) -> f64 {
        (speed_cmd - self.speed) / self.cfg.speed_time_constant_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steering_step_overshoot_matches_damping() {
        // A step of 0.1 rad: peak overshoot of a D = 0.7 second-order lag is exp(-pi D / sqrt(1-D^2))
        // = 4.60 %, at t_p = pi / (wn sqrt(1 - D^2)) = 0.140 s.
        let mut a = Actuators::new(ActuatorConfig::default(), 1e-3).unwrap();
        let mut peak: f64 = 0.0;
        for _ in 0..1000 {
            a.advance(0.1, 0.0);
            peak = peak.max(a.steering());
        }
        let d: f64 = 0.7;
        let expected = 0.1 * (1.0 + (-std::f64::consts::PI * d / (1.0 - d * d).sqrt()).exp());
        // The 1 ms grid samples the peak within 1e-3 s of t_p: the relative miss is below 1e-5.
        assert!((peak - expected).abs() < 1e-6, "{peak} vs {expected}");
        assert!((a.steering() - 0.1).abs() < 1e-9);
    }

    #[test]
    fn steering_stops_at_limit() {
        let cfg = ActuatorConfig {
            steering_limit_rad: 0.5,
            ..Default::default()
        };
        let mut a = Actuators::new(cfg, 1e-3).unwrap();
        let (s, _) = a.saturate(3.0, 0.0);
        assert_eq!(s, 0.5);
        for _ in 0..2000 {
            a.advance(s, 0.0);
            assert!(a.steering() <= 0.5);
        }
        assert!((a.steering() - 0.5).abs() < 1e-9);
        assert_eq!(a.saturate(f64::NAN, f64::NAN), (-0.5, -5.0));
    }

    #[test]
    fn bad_parameters_are_named() {
        let cfg = ActuatorConfig {
            speed_time_constant_s: -1.0,
            ..Default::default()
        };
        let e = Actuators::new(cfg, 1e-3).unwrap_err();
        assert!(e.to_string().contains("car.speed_time_constant_s"), "{e}");
    }
}
