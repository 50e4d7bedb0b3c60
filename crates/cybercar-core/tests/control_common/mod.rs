//! Nominal models the control tests close the loop on: the kinematic bicycle of Solea & Nunes
//! Eq. 12 with ideal actuators, an analytic reference that drives it, RK4.
#![allow(dead_code)]

use cybercar_core::{Pose, RefSample};

/// Plant state: rear-axle pose and speed.
#[derive(Clone, Copy, Debug)]
pub struct Car {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub v: f64,
}

impl Car {
    pub fn pose(&self) -> Pose<f64> {
        Pose::new(self.x, self.y, self.theta)
    }
}

/// A smooth reference with varying speed and curvature (never at rest):
/// v_d = v0 + dv sin(0.4 t), kappa = k_amp sin(0.25 t + k_phase).
/// With `rest_to_rest = Some(T)` the speed is instead v0 sin^2(pi t / T): at rest at 0 and T.
#[derive(Clone, Copy, Debug)]
pub struct Reference {
    pub v0: f64,
    pub dv: f64,
    pub k_amp: f64,
    pub k_phase: f64,
    pub rest_to_rest: Option<f64>,
}

impl Reference {
    pub fn speed(&self, t: f64) -> (f64, f64) {
        if let Some(duration) = self.rest_to_rest {
            let a = std::f64::consts::PI / duration;
            let t = t.clamp(0.0, duration);
            return (
                self.v0 * (a * t).sin().powi(2),
                self.v0 * a * (2.0 * a * t).sin(),
            );
        }
        (
            self.v0 + self.dv * (0.4 * t).sin(),
            0.4 * self.dv * (0.4 * t).cos(),
        )
    }
    pub fn curvature(&self, t: f64) -> (f64, f64) {
        (
            self.k_amp * (0.25 * t + self.k_phase).sin(),
            0.25 * self.k_amp * (0.25 * t + self.k_phase).cos(),
        )
    }
    /// The sample at time t for the reference pose `pose`.
    pub fn sample(&self, t: f64, pose: Pose<f64>, wheelbase: f64) -> RefSample<f64> {
        let (v, a) = self.speed(t);
        let (k, k_dot) = self.curvature(t);
        RefSample {
            t,
            s: 0.0,
            pose,
            v,
            w: v * k,
            curvature: k,
            accel_long: a,
            accel_lat: k * v * v,
            w_dot: a * k + v * k_dot,
            gear: cybercar_core::Gear::Forward,
            steering: (wheelbase * k).atan(),
        }
    }
}

/// One RK4 step of the car (speed ramping at `accel`, steering held at `steering`) and of the
/// reference pose (driven by its own v_d, kappa), from t over dt.
pub fn rk4_step(
    car: &mut Car,
    refpose: &mut Pose<f64>,
    reference: &Reference,
    t: f64,
    dt: f64,
    accel: f64,
    steering: f64,
    wheelbase: f64,
) {
    let f = |tau: f64, s: [f64; 7]| -> [f64; 7] {
        let (vd, _) = reference.speed(t + tau);
        let (kd, _) = reference.curvature(t + tau);
        let v = s[3];
        [
            v * s[2].cos(),
            v * s[2].sin(),
            v * steering.tan() / wheelbase,
            accel,
            vd * s[6].cos(),
            vd * s[6].sin(),
            vd * kd,
        ]
    };
    // Reference heading stored in slot 6, positions in 4, 5.
    let s0 = [
        car.x,
        car.y,
        car.theta,
        car.v,
        refpose.x,
        refpose.y,
        refpose.theta,
    ];
    let add = |a: [f64; 7], b: [f64; 7], h: f64| {
        let mut r = a;
        for i in 0..7 {
            r[i] += h * b[i];
        }
        r
    };
    let k1 = f(0.0, s0);
    let k2 = f(dt / 2.0, add(s0, k1, dt / 2.0));
    let k3 = f(dt / 2.0, add(s0, k2, dt / 2.0));
    let k4 = f(dt, add(s0, k3, dt));
    let mut s = s0;
    for i in 0..7 {
        s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    *car = Car {
        x: s[0],
        y: s[1],
        theta: s[2],
        v: s[3],
    };
    *refpose = Pose::new(s[4], s[5], s[6]);
}
