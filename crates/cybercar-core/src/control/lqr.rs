//! A discrete LQR on the linearised lateral error model of the kinematic bicycle, scheduled on
//! speed: the fourth baseline.
//!
//! **Model.** The rear axle's offset e_y from its closest path point (positive left) and the
//! heading error e_theta = theta - theta_p obey, for small errors at speed v,
//!
//! ```text
//! e_y'     = v sin(e_theta)                      ~ v e_theta
//! e_theta' = v (tan(phi) / l - kappa_p)          ~ (v / l) delta,   delta = phi - atan(l kappa_p)
//! ```
//!
//! (the linearisation drops the sec^2 of the feed-forward angle, 1 + (l kappa_p)^2: 1 on straights,
//! 2.7 at the Solea & Nunes path's tightest turns, where the reference steering angle reaches
//! 0.92 rad; there the model understates the steering's effect on e_theta' by that factor, which
//! the feedback absorbs).
//! The steering actuator's lag is not modelled: its 5 Hz servo is ten times faster than the
//! lateral loop. Discretised exactly with a zero-order hold over the control period T:
//!
//! ```text
//! A = [1  vT; 0  1],   B = [v^2 T^2 / (2 l);  v T / l]
//! ```
//!
//! **Gains.** The cost sum (x' Q x + r delta^2) T with Q = diag(q_y, q_theta) (weights per second,
//! so the gains hardly depend on T and approach the continuous LQR's as T -> 0). The discrete
//! algebraic Riccati equation is solved in f64 at construction, by the structure-preserving
//! doubling algorithm (quadratic convergence even at T = 1 ms, where the plain Riccati iteration
//! needs ~10^4 steps), for [`LQR_TABLE_SPEEDS`] speeds evenly spaced over
//! [speed_table_min, speed_table_max]; K = (r + B'PB)^-1 B'PA. Every closed loop A - BK is checked
//! to be stable.
//!
//! **Run time.** K is interpolated linearly on the measured speed (held at the table's ends), and
//!
//! ```text
//! phi = atan(l kappa_p) - k_y e_y - k_theta e_theta
//! ```
//!
//! The speed command is the [`LongitudinalLaw`]'s (the LQR is lateral only).
//!
//! **Singularities.** At v -> 0 the model loses controllability (B = 0), but the gains do not
//! grow: with weights per second and B proportional to v, arc length as the time scale
//! (ds = v dt) scales Q and r alike, so the continuous gains are independent of v (k_y ->
//! sqrt(q_y / r)) and the discrete ones move only with v T (measured: within 0.52 % from 0.05 to
//! 5 m/s, `lqr_gains_hardly_depend_on_speed`); what slows is the loop in time, whose poles scale
//! with v. Below speed_table_min (> 0 by validation) the gains of speed_table_min are held. No division at run time. The steering is clamped to +-steering_max; a
//! NaN from a non-finite input becomes 0.
//!
//! **Default tuning** (Bryson's rule, then our tuning on the Solea & Nunes path with the sim's car):
//! q_y = 25 1/(m^2 s) (0.2 m of lateral error weighs like 1 rad of steering), q_theta = 1
//! 1/(rad^2 s), r = 1 1/(rad^2 s), T = 1 ms (the sim's control rate), table 0.5 .. 5 m/s.

use nalgebra::{Matrix2, Vector2};

use super::config::{non_negative, positive, CarLimits, Limits};
use super::longitudinal::{
    wheelbase, LongitudinalConfig, LongitudinalInput, LongitudinalLaw, LongitudinalOutput,
};
use super::ConfigError;
use crate::angle::wrap_angle;
use crate::reference::{ControlSample, PathPoint, Pose};
use crate::scalar::Real;

/// Number of speeds in the LQR's gain table.
pub const LQR_TABLE_SPEEDS: usize = 16;

/// Doubling iterations allowed (each doubles the horizon: 64 cover 2^64 periods).
const SDA_MAX_ITERATIONS: usize = 64;

/// Relative change of P below which the doubling iteration has converged.
const SDA_TOLERANCE: f64 = 1e-13;

/// Weights and options of [`Lqr`], in f64.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct LqrConfig {
    /// Wheelbase l, m (> 0). Default 2 (the sim's car).
    pub wheelbase: f64,
    /// q_y, weight of the lateral error, 1/(m^2 s) (>= 0). Default 25.
    pub q_lateral: f64,
    /// q_theta, weight of the heading error, 1/(rad^2 s) (>= 0). Default 1.
    pub q_heading: f64,
    /// r, weight of the steering correction delta, 1/(rad^2 s) (> 0). Default 1.
    pub r_steering: f64,
    /// Control period T the gains are designed for, s, in (0, 1]. Default 0.001 (the sim's 1 kHz).
    pub period: f64,
    /// Lowest speed of the gain table, m/s (> 0); below it its gains are held. Default 0.5.
    pub speed_table_min: f64,
    /// Highest speed of the gain table, m/s (> speed_table_min). Default 5.
    pub speed_table_max: f64,
    /// The speed law.
    pub longitudinal: LongitudinalConfig,
    /// Actuator limits (steering_max and the speed limits are used).
    pub limits: CarLimits,
}

impl Default for LqrConfig {
    fn default() -> Self {
        LqrConfig {
            wheelbase: 2.0,
            q_lateral: 25.0,
            q_heading: 1.0,
            r_steering: 1.0,
            period: 0.001,
            speed_table_min: 0.5,
            speed_table_max: 5.0,
            longitudinal: LongitudinalConfig::default(),
            limits: CarLimits::default(),
        }
    }
}

impl LqrConfig {
    /// Checks every parameter (the Riccati solution is checked by [`Lqr::new`]).
    pub fn validate(&self) -> Result<(), ConfigError> {
        wheelbase(self.wheelbase)?;
        non_negative("q_lateral", self.q_lateral)?;
        non_negative("q_heading", self.q_heading)?;
        positive("r_steering", self.r_steering)?;
        positive("period", self.period)?;
        if self.period > 1.0 {
            return Err(ConfigError::OutOfRange {
                parameter: "period",
                range: "(0, 1] s",
            });
        }
        positive("speed_table_min", self.speed_table_min)?;
        positive("speed_table_max", self.speed_table_max)?;
        if self.speed_table_min >= self.speed_table_max {
            return Err(ConfigError::LimitsOrder {
                lower: "speed_table_min",
                upper: "speed_table_max",
            });
        }
        self.longitudinal.validate()?;
        self.limits.validate()
    }

    /// Speed of table entry `i`, m/s.
    fn table_speed(&self, i: usize) -> f64 {
        let span = self.speed_table_max - self.speed_table_min;
        self.speed_table_min + span * i as f64 / (LQR_TABLE_SPEEDS - 1) as f64
    }
}

/// The LQR gains [k_y (rad/m), k_theta (rad/rad)] of `config`'s weights at speed `speed` (m/s,
/// > 0), from the discrete Riccati equation; also the closed-loop poles' largest modulus.
pub fn lqr_gains(config: &LqrConfig, speed: f64) -> Result<([f64; 2], f64), ConfigError> {
    config.validate()?;
    positive("speed", speed)?;
    let (t, l, v) = (config.period, config.wheelbase, speed);
    let a = Matrix2::new(1.0, v * t, 0.0, 1.0);
    let b = Vector2::new(v * v * t * t / (2.0 * l), v * t / l);
    let q = Matrix2::new(config.q_lateral * t, 0.0, 0.0, config.q_heading * t);
    let r = config.r_steering * t;
    let p = riccati(a, b, q, r)?;
    let pb = p * b;
    let k = (pb.transpose() * a) / (r + b.dot(&pb));
    let gains = [k[(0, 0)], k[(0, 1)]];
    // Closed loop A - BK: both eigenvalues inside the unit circle iff |det| < 1 and
    // |trace| < 1 + det (Jury's test for a 2x2).
    let cl = a - b * k;
    let (tr, det) = (cl.trace(), cl.determinant());
    let disc = tr * tr - 4.0 * det;
    let radius = if disc >= 0.0 {
        let s = libm::sqrt(disc);
        libm::fabs(0.5 * (tr + s)).max(libm::fabs(0.5 * (tr - s)))
    } else {
        libm::sqrt(det)
    };
    let stable = det.abs() < 1.0 && tr.abs() < 1.0 + det;
    if !(stable && gains[0].is_finite() && gains[1].is_finite()) {
        return Err(ConfigError::OutOfRange {
            parameter: "q_lateral, q_heading, r_steering",
            range: "weights whose Riccati solution stabilises the lateral loop",
        });
    }
    Ok((gains, radius))
}

/// The stabilising solution P of P = A'PA - A'PB (r + B'PB)^-1 B'PA + Q, by the
/// structure-preserving doubling algorithm (Chu, Fan, Lin & Wang 2004).
fn riccati(
    a: Matrix2<f64>,
    b: Vector2<f64>,
    q: Matrix2<f64>,
    r: f64,
) -> Result<Matrix2<f64>, ConfigError> {
    // A tiny r_steering makes G = B B^T / r overflow or I + G H singular: the weight at fault
    // is r_steering (relative to the q weights).
    let singular = ConfigError::OutOfRange {
        parameter: "r_steering",
        range: "a weight for which B B^T / r_steering stays finite and I + G H invertible",
    };
    let (mut ak, mut g, mut h) = (a, b * b.transpose() / r, q);
    for _ in 0..SDA_MAX_ITERATIONS {
        let w = Matrix2::identity() + g * h;
        let w_inv = w.try_inverse().ok_or(singular)?;
        let wa = w_inv * ak;
        let h_next = h + ak.transpose() * h * wa;
        let g_next = g + ak * w_inv * g * ak.transpose();
        ak *= wa;
        let change = (h_next - h).abs().max();
        h = h_next;
        g = g_next;
        if !h.iter().all(|x| x.is_finite()) {
            return Err(singular);
        }
        if change <= SDA_TOLERANCE * h.abs().max() {
            return Ok(h);
        }
    }
    // Slow convergence means closed-loop poles near the unit circle: a weight ratio
    // r_steering / q far from 1 or a period so short that A is nearly the identity.
    Err(ConfigError::OutOfRange {
        parameter: "q_lateral, q_heading, r_steering, period",
        range: "weights and a period for which the Riccati doubling converges in 64 steps",
    })
}

/// What [`Lqr::step`] reads.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LqrInput<S> {
    /// The trajectory reference at this instant (for the speed law).
    pub reference: ControlSample<S>,
    /// The path point closest to the rear axle.
    pub foot: PathPoint<S>,
    /// Measured rear-axle pose.
    pub pose: Pose<S>,
    /// Measured speed v, m/s.
    pub speed: S,
}

/// One step's result, term by term.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LqrOutput<S> {
    /// Lateral error e_y of the rear axle, m (positive: left of the path).
    pub lateral_error: S,
    /// Heading error e_theta = theta - theta_p, rad.
    pub heading_error: S,
    /// Scheduled gain k_y, rad/m.
    pub k_lateral: S,
    /// Scheduled gain k_theta, rad/rad.
    pub k_heading: S,
    /// Feed-forward atan(l kappa_p), rad.
    pub steering_feedforward: S,
    /// Feedback -k_y e_y - k_theta e_theta, rad.
    pub steering_feedback: S,
    /// Steering command after the limit, rad.
    pub steering: S,
    /// The speed law's terms and speed command.
    pub longitudinal: LongitudinalOutput<S>,
    /// A command limit (steering or speed) was active.
    pub limited: bool,
}

/// The speed-scheduled discrete LQR with a longitudinal law, over scalar `S`. Stateless.
#[derive(Clone, Copy, Debug)]
pub struct Lqr<S> {
    wheelbase: S,
    speed_table_min: S,
    inv_speed_step: S,
    gains: [[S; 2]; LQR_TABLE_SPEEDS],
    limits: Limits<S>,
    longitudinal: LongitudinalLaw<S>,
}

impl<S: Real> Lqr<S> {
    /// Validates `config`, solves the Riccati equation at every table speed and converts the
    /// gains to `S`.
    pub fn new(config: &LqrConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let mut gains = [[S::zero(); 2]; LQR_TABLE_SPEEDS];
        for (i, g) in gains.iter_mut().enumerate() {
            let (k, _) = lqr_gains(config, config.table_speed(i))?;
            *g = [S::from_f64(k[0]), S::from_f64(k[1])];
        }
        let step = config.table_speed(1) - config.table_speed(0);
        Ok(Lqr {
            wheelbase: S::from_f64(config.wheelbase),
            speed_table_min: S::from_f64(config.speed_table_min),
            inv_speed_step: S::from_f64(1.0 / step),
            gains,
            limits: Limits::new(&config.limits),
            longitudinal: LongitudinalLaw::new(&config.longitudinal, &config.limits)?,
        })
    }

    /// The gains [k_y, k_theta] at speed `speed` (m/s): linear between table entries, held at the
    /// ends.
    #[inline]
    pub fn gains(&self, speed: S) -> [S; 2] {
        let x = (speed - self.speed_table_min) * self.inv_speed_step;
        let i = x.floor_index(LQR_TABLE_SPEEDS - 2);
        let frac = (x - S::from_index(i)).clamp(S::zero(), S::one());
        let (lo, hi) = (self.gains[i], self.gains[i + 1]);
        [
            lo[0] + frac * (hi[0] - lo[0]),
            lo[1] + frac * (hi[1] - lo[1]),
        ]
    }

    /// One control period. Never fails; allocation-free.
    /// (The gains are designed for the configured `period`; `dt`, s, is not used.)
    pub fn step(&mut self, input: &LqrInput<S>, _dt: S) -> LqrOutput<S> {
        let pose = &input.pose;
        let foot = &input.foot;
        let (sin_f, cos_f) = foot.pose.theta.sin_cos();
        let lateral_error = -sin_f * (pose.x - foot.pose.x) + cos_f * (pose.y - foot.pose.y);
        let heading_error = wrap_angle(pose.theta - foot.pose.theta);
        let [k_lateral, k_heading] = self.gains(input.speed);
        let steering_feedforward = (self.wheelbase * foot.curvature).atan();
        let steering_feedback = -(k_lateral * lateral_error + k_heading * heading_error);
        let steering_raw = steering_feedforward + steering_feedback;
        let steering = self.limits.steering(steering_raw, S::zero());

        let longitudinal = self.longitudinal.step(&LongitudinalInput {
            reference: input.reference,
            pose: *pose,
            speed: input.speed,
        });
        LqrOutput {
            lateral_error,
            heading_error,
            k_lateral,
            k_heading,
            steering_feedforward,
            steering_feedback,
            steering,
            longitudinal,
            limited: steering != steering_raw || longitudinal.limited,
        }
    }
}

crate::law_terms!(LqrOutput<S>, |o| {
    lateral_error "m" = o.lateral_error,
    heading_error "rad" = o.heading_error,
    k_lateral "rad/m" = o.k_lateral,
    k_heading "" = o.k_heading,
    steering_feedforward "rad" = o.steering_feedforward,
    steering_feedback "rad" = o.steering_feedback,
    steering "rad" = o.steering,
    along_error "m" = o.longitudinal.along_error,
    speed_error "m/s" = o.longitudinal.speed_error,
    speed_feedforward "m/s" = o.longitudinal.speed_feedforward,
    speed_feedback "m/s" = o.longitudinal.speed_feedback,
    speed "m/s" = o.longitudinal.speed,
    limited "flag" = flag(o.limited),
});

impl<S: Real> super::Law<S> for Lqr<S> {
    type Input = LqrInput<S>;
    type Output = LqrOutput<S>;
    type Config = LqrConfig;
    fn design_period(config: &LqrConfig) -> Option<f64> {
        Some(config.period)
    }
    fn from_config(config: &LqrConfig) -> Result<Self, super::ConfigError> {
        Self::new(config)
    }
    #[inline]
    fn step(&mut self, input: &LqrInput<S>, dt: S) -> LqrOutput<S> {
        Lqr::step(self, input, dt)
    }
}

impl<S: Copy> super::CarCommands<S> for LqrOutput<S> {
    fn steering_command(&self) -> S {
        self.steering
    }
    fn speed_command(&self) -> Option<S> {
        Some(self.longitudinal.speed)
    }
}

impl<S: Real> super::ReadsFootPoint<S> for Lqr<S> {
    #[inline]
    fn input(car: &super::CarInput<S>, foot: PathPoint<S>) -> LqrInput<S> {
        LqrInput {
            reference: car.reference,
            foot,
            pose: car.pose,
            speed: car.speed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn riccati_solution_satisfies_the_dare() {
        let cfg = LqrConfig {
            period: 0.01,
            ..LqrConfig::default()
        };
        let (t, l, v) = (cfg.period, cfg.wheelbase, 1.5);
        let a = Matrix2::new(1.0, v * t, 0.0, 1.0);
        let b = Vector2::new(v * v * t * t / (2.0 * l), v * t / l);
        let q = Matrix2::new(cfg.q_lateral * t, 0.0, 0.0, cfg.q_heading * t);
        let r = cfg.r_steering * t;
        let p = riccati(a, b, q, r).unwrap();
        let pb = p * b;
        let rhs = a.transpose() * p * a
            - (a.transpose() * pb) * (pb.transpose() * a) / (r + b.dot(&pb))
            + q;
        // Residual relative to |P|: the doubling stops at 1e-13 relative change; 1e-10 leaves
        // room for the rounding of the products at |P| ~ 10^2.
        assert!((rhs - p).abs().max() <= 1e-10 * p.abs().max());
    }

    #[test]
    fn small_period_gains_approach_the_continuous_lqr() {
        // Continuous LQR of e_y' = v e_theta, e_theta' = (v/l) delta with q_theta = 0 is a
        // double integrator in e_y: k_y = sqrt(q_y / r) exactly, independent of v.
        let cfg = LqrConfig {
            q_heading: 0.0,
            ..LqrConfig::default()
        };
        let ([k_y, _], radius) = lqr_gains(&cfg, 1.5).unwrap();
        // Discretisation at T = 1 ms moves the gain by O(T * closed-loop bandwidth) ~ 1e-2
        // relative at most; 2 % bound.
        assert!((k_y - 5.0).abs() < 0.1, "k_y = {k_y}");
        assert!(radius < 1.0);
    }

    #[test]
    fn gains_interpolate_and_hold_at_the_ends() {
        let cfg = LqrConfig::default();
        let lqr = Lqr::<f64>::new(&cfg).unwrap();
        let (k0, _) = lqr_gains(&cfg, 0.5).unwrap();
        assert_eq!(lqr.gains(0.0), k0);
        assert_eq!(lqr.gains(0.5), k0);
        let (k_end, _) = lqr_gains(&cfg, 5.0).unwrap();
        assert_eq!(lqr.gains(50.0), k_end);
        let mid = lqr.gains(0.5 + 0.15);
        let (k1, _) = lqr_gains(&cfg, 0.8).unwrap();
        assert!((mid[0] - 0.5 * (k0[0] + k1[0])).abs() < 1e-12);
    }

    #[test]
    fn rejects_an_empty_speed_table() {
        let cfg = LqrConfig {
            speed_table_max: 0.5,
            ..LqrConfig::default()
        };
        assert_eq!(
            Lqr::<f64>::new(&cfg).err(),
            Some(ConfigError::LimitsOrder {
                lower: "speed_table_min",
                upper: "speed_table_max"
            })
        );
    }
    #[test]
    fn extreme_steering_weights_name_the_weight_at_fault() {
        for (r, parameter) in [
            (1e-300, "r_steering"),
            (1e-30, "r_steering"),
            (1e30, "q_lateral, q_heading, r_steering"),
            (1e300, "q_lateral, q_heading, r_steering, period"),
        ] {
            let cfg = LqrConfig {
                r_steering: r,
                ..LqrConfig::default()
            };
            match Lqr::<f64>::new(&cfg).err() {
                Some(ConfigError::OutOfRange { parameter: p, .. }) => {
                    assert_eq!(p, parameter, "r_steering {r:e}")
                }
                other => panic!("r_steering {r:e}: {other:?}"),
            }
        }
    }
}
