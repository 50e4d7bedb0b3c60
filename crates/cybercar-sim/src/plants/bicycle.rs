//! The cybercar: the kinematic bicycle of Solea & Nunes Eq. 12 driven through the actuators of
//! Eq. 36.
//!
//! ```text
//! x' = v cos(theta),  y' = v sin(theta),  theta' = v tan(phi) / l
//! ```
//! (x, y) is the rear-axle midpoint, `phi` the actual front-wheel angle and `v` the actual speed, both
//! outputs of [`Actuators`]. Per control period the commands are held; each of the `substeps`
//! sub-steps advances the actuators exactly and the kinematics by RK4, fed with the actuator outputs
//! at the start, middle and end of the sub-step.

use cybercar_core::{wrap_angle, Pose};

use crate::actuators::{ActuatorConfig, Actuators};
use crate::error::{positive, SimError};
use crate::integrate::{rotate, tan_shift, SMALL_ANGLE};

/// Default wheelbase, m. The paper does not give l. Fig. 9's steering peaks of about +-55 deg on the
/// 2 m-radius quarter turns of the Solea path need atan(l * kappa_max) ~ 55 deg; the planned quintic
/// turns peak near kappa ~ 0.7 1/m, so l ~ 2 m (a 1.2 m cybercar would stay under 40 deg).
pub const DEFAULT_WHEELBASE_M: f64 = 2.0;

/// The kinematic bicycle with its actuators.
#[derive(Clone, Debug)]
pub struct Bicycle {
    wheelbase: f64,
    substeps: usize,
    h: f64,
    act: Actuators,
    /// x, y (m), theta (rad, continuous: not wrapped, so RK4 never sees a jump).
    q: [f64; 3],
    yaw_rate: f64,
    steering_cmd: f64,
    speed_cmd: f64,
    /// The wheel angle whose tangent is cached, rad, and that tangent.
    tan_angle: f64,
    tan_value: f64,
    /// (sin, cos) of the heading q[2] at the end of the last sub-step: the next sub-step's
    /// first RK4 stage and the control law both read it.
    heading_trig: (f64, f64),
    /// Sub-steps left before `heading_trig` is taken afresh from sin_cos instead of carried by
    /// the addition formula.
    trig_resync_in: u32,
}

/// Sub-steps between fresh sin_cos calls for the carried heading trig. Each carried sub-step
/// rounds sin and cos by about an ulp (the series' remainder is below 4e-17); a random walk of
/// 1024 of them stays below ~1e-14, and the call costs a tenth of a step when paid every step.
const TRIG_RESYNC_SUBSTEPS: u32 = 1024;

impl Bicycle {
    /// A bicycle of wheelbase `wheelbase_m` for control period `period_s` split into `substeps`.
    pub fn new(
        wheelbase_m: f64,
        actuators: ActuatorConfig,
        period_s: f64,
        substeps: usize,
    ) -> Result<Self, SimError> {
        positive("car.wheelbase_m", wheelbase_m)?;
        positive("period_s", period_s)?;
        if substeps == 0 {
            return Err(SimError::invalid("substeps", "must be at least 1"));
        }
        let h = period_s / substeps as f64;
        Ok(Bicycle {
            wheelbase: wheelbase_m,
            substeps,
            h,
            act: Actuators::new(actuators, h)?,
            q: [0.0; 3],
            yaw_rate: 0.0,
            steering_cmd: 0.0,
            speed_cmd: 0.0,
            tan_angle: 0.0,
            tan_value: 0.0,
            heading_trig: (0.0, 1.0),
            trig_resync_in: 0,
        })
    }

    /// Puts the car at `pose` with speed `v` m/s and wheel angle `steering` rad (rates zero).
    pub fn reset(&mut self, pose: Pose<f64>, speed: f64, steering: f64) {
        self.q = [pose.x, pose.y, pose.theta];
        self.act.reset(steering, speed);
        self.steering_cmd = self.act.steering();
        self.speed_cmd = speed;
        self.tan_angle = self.act.steering();
        self.tan_value = self.tan_angle.tan();
        self.yaw_rate = speed * self.tan_value / self.wheelbase;
        self.heading_trig = self.q[2].sin_cos();
        self.trig_resync_in = TRIG_RESYNC_SUBSTEPS;
    }

    /// Advances one control period with the commands held (steering rad, speed m/s), after
    /// saturating them to the actuator limits. Allocation-free.
    #[inline]
    pub fn step(&mut self, steering_cmd: f64, speed_cmd: f64) {
        let (sc, vc) = self.act.saturate(steering_cmd, speed_cmd);
        self.steering_cmd = sc;
        self.speed_cmd = vc;
        // One division per step instead of one per RK4 stage.
        let inv_l = 1.0 / self.wheelbase;
        for _ in 0..self.substeps {
            let st = self.act.advance(sc, vc);
            let v = st.speed;
            // tan of the wheel angle at the three RK4 instants: from the cached start value by the
            // addition formula (the servo moves milliradians per sub-step); libm after a jump. The
            // chained rounding is a random walk of ~1e-16 per step: ~1e-13 after 10^6 steps.
            // The sub-step starts where the last one ended, so the shift is exactly 0 and
            // tan_shift(t, 0) = t exactly: skip its division (and likewise for a wheel at rest).
            let d0 = st.steering[0] - self.tan_angle;
            let t0 = if d0 == 0.0 {
                self.tan_value
            } else if d0.abs() <= SMALL_ANGLE {
                tan_shift(self.tan_value, d0)
            } else {
                st.steering[0].tan()
            };
            let shift = |to: f64| {
                let d = to - st.steering[0];
                if d == 0.0 {
                    t0
                } else if d.abs() <= SMALL_ANGLE {
                    tan_shift(t0, d)
                } else {
                    to.tan()
                }
            };
            let tan = [t0, shift(st.steering[1]), shift(st.steering[2])];
            self.tan_angle = st.steering[2];
            self.tan_value = tan[2];
            // The stages' headings differ from the start by ~omega h: their sin and cos come
            // from the start's by the addition formula, and so do the end's (carried to the next
            // sub-step and read by the law), with a fresh sin_cos every TRIG_RESYNC_SUBSTEPS.
            let theta0 = self.q[2];
            let (s0, c0) = self.heading_trig;
            // Classical RK4 (the stage formulas and roundings of `integrate::rk4`, bit for bit),
            // written out: theta' = v tan(phi) / l does not depend on the state, so the stage
            // headings follow from the turn rates alone and the stages' positions are never
            // formed.
            let h = self.h;
            let half = 0.5 * h;
            let trig_at = |theta: f64| {
                let d = theta - theta0;
                // The first stage is at theta0 itself (d = 0 exactly), where rotate would return
                // (s0, c0) exactly: skip it.
                if d == 0.0 {
                    (s0, c0)
                } else if d.abs() <= SMALL_ANGLE {
                    rotate(s0, c0, d)
                } else {
                    theta.sin_cos()
                }
            };
            let rates = |k: usize, (s, c): (f64, f64)| [v[k] * c, v[k] * s, v[k] * tan[k] * inv_l];
            let k1 = rates(0, (s0, c0));
            let k2 = rates(1, trig_at(theta0 + half * k1[2]));
            let k3 = rates(1, trig_at(theta0 + half * k2[2]));
            let k4 = rates(2, trig_at(theta0 + h * k3[2]));
            let sixth = h / 6.0;
            for (i, q) in self.q.iter_mut().enumerate() {
                *q += sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            // The end's like the stages' (sin_cos after a large turn), and afresh every
            // TRIG_RESYNC_SUBSTEPS.
            self.trig_resync_in = self.trig_resync_in.saturating_sub(1);
            self.heading_trig = if self.trig_resync_in > 0 {
                trig_at(self.q[2])
            } else {
                self.trig_resync_in = TRIG_RESYNC_SUBSTEPS;
                self.q[2].sin_cos()
            };
        }
        self.yaw_rate = self.act.speed() * self.tan_value * inv_l;
    }

    /// (sin, cos) of the heading, as [`pose`](Self::pose)`().theta.sin_cos()` gives them to
    /// about 1e-14: carried from sub-step to sub-step by the addition formula and taken afresh
    /// from sin_cos every 1024 sub-steps or after a turn of more than 0.05 rad.
    #[inline]
    pub fn heading_trig(&self) -> (f64, f64) {
        self.heading_trig
    }

    /// tan of the actual wheel angle [`steering`](Self::steering) (the integrator's own, carried
    /// by the addition formula between steps: within 1e-14 relative of a fresh tan).
    #[inline]
    pub fn tan_steering(&self) -> f64 {
        self.tan_value
    }

    /// Pose with heading wrapped to (-pi, pi].
    #[inline]
    pub fn pose(&self) -> Pose<f64> {
        Pose::new(self.q[0], self.q[1], wrap_angle(self.q[2]))
    }

    /// Actual speed, m/s.
    #[inline]
    pub fn speed(&self) -> f64 {
        self.act.speed()
    }

    /// Actual front-wheel angle, rad.
    #[inline]
    pub fn steering(&self) -> f64 {
        self.act.steering()
    }

    /// Yaw rate theta' = v tan(phi) / l, rad/s.
    #[inline]
    pub fn yaw_rate(&self) -> f64 {
        self.yaw_rate
    }

    /// Longitudinal acceleration dv/dt of the car, m/s^2 (from the held, saturated speed command).
    #[inline]
    pub fn accel_long(&self) -> f64 {
        self.act.acceleration(self.speed_cmd)
    }

    /// Lateral (centripetal) acceleration v theta', m/s^2.
    #[inline]
    pub fn accel_lat(&self) -> f64 {
        self.act.speed() * self.yaw_rate
    }

    /// The last applied (saturated) commands: steering rad, speed m/s.
    #[inline]
    pub fn applied_commands(&self) -> (f64, f64) {
        (self.steering_cmd, self.speed_cmd)
    }

    /// Wheelbase, m.
    pub fn wheelbase(&self) -> f64 {
        self.wheelbase
    }

    /// The actuators (state and configuration).
    pub fn actuators(&self) -> &Actuators {
        &self.act
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_steering_drives_the_circle_of_radius_l_over_tan() {
        // Start at speed 1 m/s with the wheel at 0.2 rad held: a circle of radius l / tan(0.2).
        let mut car = Bicycle::new(2.0, ActuatorConfig::default(), 1e-3, 1).unwrap();
        car.reset(Pose::new(0.0, 0.0, 0.0), 1.0, 0.2);
        let r = 2.0 / 0.2f64.tan();
        let t_turn = 2.0 * std::f64::consts::PI * r;
        let n = (t_turn / 1e-3).round() as usize;
        for _ in 0..n {
            car.step(0.2, 1.0);
            // Centre of the circle is (0, r): every point stays on it.
            let p = car.pose();
            let d = (p.x * p.x + (p.y - r) * (p.y - r)).sqrt();
            // RK4 at 1 ms on a 9.9 m radius: the radial drift over a turn is ~1e-12 m per step.
            assert!((d - r).abs() < 1e-8, "radius {d} vs {r}");
        }
        assert!((car.accel_lat() - 1.0 / r).abs() < 1e-9);
    }

    #[test]
    fn cached_heading_trig_and_steering_tangent_match_fresh_ones() {
        // At 0.1 s a sub-step turns by up to 0.1 rad, past SMALL_ANGLE: the sin_cos fallback.
        for (period, substeps) in [(1e-3, 1), (1e-3, 3), (0.1, 1)] {
            let mut car = Bicycle::new(2.0, ActuatorConfig::default(), period, substeps).unwrap();
            car.reset(Pose::new(1.0, 2.0, 3.0), 2.0, 0.1);
            let mut worst = (0.0f64, 0.0f64);
            for k in 0..20_000 {
                // Steering swings over +-0.6 rad (steps above SMALL_ANGLE at the start), so the
                // heading wraps several times.
                car.step(0.6 * (k as f64 * 2.0 * period).sin(), 3.0);
                let (s, c) = car.heading_trig();
                let (s1, c1) = car.pose().theta.sin_cos();
                worst.0 = worst.0.max((s - s1).abs()).max((c - c1).abs());
                let t = car.steering().tan();
                worst.1 = worst
                    .1
                    .max((car.tan_steering() - t).abs() / t.abs().max(1.0));
            }
            eprintln!(
                "{period} s, substeps {substeps}: trig {:e}, tan {:e}",
                worst.0, worst.1
            );
            // Both are carried by the addition formulas. The heading's sin and cos round by about
            // an ulp (1.1e-16) a sub-step and start afresh every TRIG_RESYNC_SUBSTEPS: at worst
            // 1024 ulps in a row, 1.1e-13 (measured: a random walk, ~5e-15). The tangent moves by
            // tan_shift, below 1e-14 relative a step.
            assert!(worst.0 < 1.2e-13, "substeps {substeps}: trig {:e}", worst.0);
            assert!(worst.1 < 1e-13, "substeps {substeps}: tan {:e}", worst.1);
        }
    }

    #[test]
    fn substeps_agree_with_single_step() {
        // Exact actuators and RK4 kinematics: 1 and 10 sub-steps differ by O(h^4) only.
        let run = |sub| {
            let mut car = Bicycle::new(2.0, ActuatorConfig::default(), 1e-2, sub).unwrap();
            car.reset(Pose::new(0.0, 0.0, 0.0), 0.0, 0.0);
            for k in 0..1000 {
                car.step(0.3 * (k as f64 * 0.01).sin(), 1.5);
            }
            car.pose()
        };
        let (a, b) = (run(1), run(10));
        // 10 s of driving, 1.5 m/s: positions agree to 1e-6 m (RK4 error at h = 10 ms).
        assert!(
            (a.x - b.x).abs() < 1e-6 && (a.y - b.y).abs() < 1e-6,
            "{a:?} {b:?}"
        );
    }
}
