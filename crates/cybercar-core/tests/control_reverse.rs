//! The trajectory-tracking SMC (Solea & Nunes Eqs. 13-28) driving backwards: a circle driven at
//! constant v_r < 0 and constant w_r, built by hand, tracked from an initial offset by the
//! kinematic bicycle (rear-axle reference point, ideal actuators).

use cybercar_core::control::{CarInput, Kanayama, KanayamaConfig, TrackingConfig, TrackingSmc};
use cybercar_core::{ControlSample, Gear, Pose};

const L: f64 = 2.0; // wheelbase, m (the law's default)
const DT: f64 = 1e-3; // s

/// The reverse circle at t: body heading theta0 + w t, moving at v < 0 (against the heading).
fn circle(t: f64, v: f64, w: f64) -> ControlSample<f64> {
    let th = w * t;
    // x' = v cos(theta), y' = v sin(theta) from (0, 0, 0).
    let (x, y) = ((v / w) * th.sin(), -(v / w) * (th.cos() - 1.0));
    ControlSample {
        t,
        pose: Pose::new(x, y, cybercar_core::angle::wrap_angle(th)),
        v,
        w,
        curvature: w / v,
        accel_lat: w * v,
        gear: Gear::Reverse,
        ..ControlSample::default()
    }
}

/// Errors of the car against the reference in the reference's body frame (x along its heading).
fn errors(r: &Pose<f64>, car: &Pose<f64>) -> (f64, f64, f64) {
    let (dx, dy) = (car.x - r.x, car.y - r.y);
    let (s, c) = r.theta.sin_cos();
    (
        c * dx + s * dy,
        -s * dx + c * dy,
        cybercar_core::angle::wrap_angle(car.theta - r.theta),
    )
}

/// Runs `law` (input to speed and steering commands, m/s and rad) on the reverse circle from
/// an offset of 0.3 m behind the body (ahead in the direction of travel), 0.4 m to the left and
/// 0.1 rad, for 40 s; returns the final errors (x, y in m, theta in rad, in the reference's body
/// frame) and the largest of them after 30 s.
fn backwards_circle(mut law: impl FnMut(&CarInput<f64>) -> (f64, f64)) -> ((f64, f64, f64), f64) {
    let (v, w) = (-1.0, -0.1); // m/s, rad/s: a 10 m radius backwards
    let r0 = circle(0.0, v, w).pose;
    let mut car = Pose::new(r0.x - 0.3, r0.y + 0.4, r0.theta + 0.1);
    let (mut speed, mut steering) = (v, 0.0);
    let mut worst_late: f64 = 0.0;
    let n = 40_000;
    for k in 0..n {
        let t = k as f64 * DT;
        let input = CarInput {
            reference: circle(t, v, w),
            pose: car,
            speed,
            steering,
            trig: None,
        };
        (speed, steering) = law(&input);
        assert!(speed <= 0.0, "t {t}: the command drives backwards, {speed}");
        // Exact integration of the bicycle over the step at constant v, phi (ideal actuators).
        let wr = speed * steering.tan() / L;
        let th1 = car.theta + wr * DT;
        let (dx, dy) = if wr.abs() > 1e-12 {
            (
                (speed / wr) * (th1.sin() - car.theta.sin()),
                -(speed / wr) * (th1.cos() - car.theta.cos()),
            )
        } else {
            (speed * car.theta.cos() * DT, speed * car.theta.sin() * DT)
        };
        car = Pose::new(car.x + dx, car.y + dy, th1);
        if t > 30.0 {
            let (ex, ey, et) = errors(&circle(t + DT, v, w).pose, &car);
            worst_late = worst_late.max(ex.abs()).max(ey.abs()).max(et.abs());
        }
    }
    (errors(&circle(n as f64 * DT, v, w).pose, &car), worst_late)
}

#[test]
fn the_tracking_smc_converges_on_a_circle_driven_backwards() {
    let mut law = TrackingSmc::<f64>::new(&TrackingConfig::default()).unwrap();
    let ((ex, ey, et), late) = backwards_circle(|i| {
        let o = law.step(i, DT);
        (o.speed, o.steering)
    });
    eprintln!("tracking-smc: final ({ex:.3e}, {ey:.3e}, {et:.3e}), worst after 30 s {late:.3e}");
    // The offset of 0.3 m / 0.4 m / 0.1 rad decays on the surfaces s1 = s2 = 0 (time constants
    // 1 / k1 = 4 s and 1 / k2 = 2 s once there): after 40 s, below 0.1 mm and 0.01 mrad
    // (measured: 1.5e-5 m, 9e-10 m, 1.5e-6 rad).
    assert!(
        ex.abs() < 1e-4 && ey.abs() < 1e-4 && et.abs() < 1e-5,
        "{ex} {ey} {et}"
    );
    assert!(late < 1e-3, "{late}");
}

#[test]
fn kanayamas_law_converges_on_a_circle_driven_backwards() {
    let mut law = Kanayama::<f64>::new(&KanayamaConfig::default()).unwrap();
    let ((ex, ey, et), late) = backwards_circle(|i| {
        let o = law.step(i, DT);
        (o.speed, o.steering)
    });
    eprintln!("kanayama: final ({ex:.3e}, {ey:.3e}, {et:.3e}), worst after 30 s {late:.3e}");
    // Kanayama's gains (K_x 1/s, K_y 1/m^2, K_theta 1/m at v_d = 1 m/s) contract the offset to
    // rounding within 30 s (measured: 2e-13 m, 3e-14 m, 3e-14 rad; 7e-13 after 30 s).
    assert!(
        ex.abs() < 1e-9 && ey.abs() < 1e-9 && et.abs() < 1e-9,
        "{ex} {ey} {et}"
    );
    assert!(late < 1e-9, "{late}");
}
