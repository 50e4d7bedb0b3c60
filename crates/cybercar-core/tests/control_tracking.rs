//! Closed-loop properties of the trajectory-tracking SMC (Solea & Nunes Eq. 19-28) on the nominal
//! kinematic bicycle (Eq. 12, ideal actuators, RK4), from seeded random initial errors.
mod control_common;
use control_common::*;
use cybercar_core::control::{TrackingConfig, TrackingInput, TrackingSmc};
use cybercar_core::{Fix, Pose, Real, RefSample};
use proptest::prelude::*;

/// Control period of the closed-loop runs, s.
const DT: f64 = 0.01;

/// Bound on how fast the sample-and-hold mismatch of ds/dt grows within one period, m/s^3. With
/// the commands held over dt, s' differs from the reaching law R(s) by at most M dt, where M is the
/// rate of change of the terms the held commands stand for (w_d', v_d'', kappa' v^2 ...). For the
/// references below (|dv_d/dt| <= 0.12 m/s^2, |kappa'| <= 0.05 /m/s, speeds <= 2 m/s) and errors
/// within the region they stay below 1 m/s^3. V = |s|^2/2 can then rise over a step only while
/// |s| <= M dt / q (inside the discretisation floor), and by at most |s| M dt^2 <= M^2 dt^3 / q.
const HOLD_RATE: f64 = 1.0;

/// Steering limit of the property runs, rad (see the region of the property).
const WIDE_STEERING: f64 = 1.5;

/// What one closed-loop run records.
struct Run {
    /// V = s^T s / 2 at each sample.
    lyapunov: Vec<f64>,
    /// The decrease rate the reaching law prescribes, -dV/dt = q|s|^2 + p s.sw(s), at each sample.
    prescribed: Vec<f64>,
    /// (xe, ye, theta_e) at each sample.
    errors: Vec<[f64; 3]>,
    /// Whether a guard or a command limit was ever active (the reaching law is then not claimed).
    limited: bool,
}

#[derive(Clone, Copy, Debug)]
struct Case {
    /// Initial xe, ye (m), theta_e (rad).
    e0: [f64; 3],
    /// Initial speed, m/s.
    v0: f64,
    reference: Reference,
}

fn initial_car(e0: [f64; 3], v0: f64, refpose: Pose<f64>) -> Car {
    let (s, c) = refpose.theta.sin_cos();
    Car {
        x: refpose.x + c * e0[0] - s * e0[1],
        y: refpose.y + s * e0[0] + c * e0[1],
        theta: refpose.theta + e0[2],
        v: v0,
    }
}

/// Closes the loop of the controller in scalar `S` around the f64 plant.
fn run<S: Real>(case: &Case, t_end: f64) -> Run {
    let mut cfg = TrackingConfig::default();
    cfg.limits.steering_max = WIDE_STEERING;
    let l = cfg.wheelbase;
    let mut c = TrackingSmc::<S>::new(&cfg).unwrap();
    let mut refpose = Pose::new(0.0f64, 0.0, 0.0);
    let mut car = initial_car(case.e0, case.v0, refpose);
    let mut steering = (l * case.reference.curvature(0.0).0).atan();
    let mut run = Run {
        lyapunov: Vec::new(),
        prescribed: Vec::new(),
        errors: Vec::new(),
        limited: false,
    };
    let conv = |x: f64| S::from_f64(x);
    let n = (t_end / DT).round() as usize;
    for k in 0..n {
        let t = k as f64 * DT;
        let r = case.reference.sample(t, refpose, l);
        let sample = RefSample {
            t: conv(r.t),
            s: conv(r.s),
            pose: Pose::new(conv(r.pose.x), conv(r.pose.y), conv(r.pose.theta)),
            v: conv(r.v),
            w: conv(r.w),
            curvature: conv(r.curvature),
            accel_long: conv(r.accel_long),
            accel_lat: conv(r.accel_lat),
            w_dot: conv(r.w_dot),
            gear: r.gear,
            steering: conv(r.steering),
        };
        let p = car.pose();
        let out = c.step(
            &TrackingInput {
                reference: sample.control(),
                pose: Pose::new(conv(p.x), conv(p.y), conv(p.theta)),
                speed: conv(car.v),
                steering: conv(steering),
                trig: None,
            },
            conv(DT),
        );
        run.limited |= out.limited || out.guarded;
        let (s1, s2) = (out.s1.to_f64(), out.s2.to_f64());
        run.lyapunov.push(0.5 * (s1 * s1 + s2 * s2));
        // The paper's switching: sat(s / 0.5); q = p = 1.
        let sw = |s: f64| (s / 0.5).clamp(-1.0, 1.0);
        run.prescribed
            .push(s1 * s1 + s1 * sw(s1) + s2 * s2 + s2 * sw(s2));
        run.errors.push([
            out.error.x.to_f64(),
            out.error.y.to_f64(),
            out.error.theta.to_f64(),
        ]);
        // Ideal actuators: the speed ramps to the new command over the period, the steering angle
        // is the command.
        let accel = (out.speed.to_f64() - car.v) / DT;
        steering = out.steering.to_f64();
        rk4_step(
            &mut car,
            &mut refpose,
            &case.reference,
            t,
            DT,
            accel,
            steering,
            l,
        );
    }
    run
}

fn case_strategy() -> impl Strategy<Value = Case> {
    (
        -1.0..1.0f64,
        -0.3..0.3f64,
        -0.3..0.3f64,
        -0.2..0.2f64,
        1.0..1.5f64,
        0.0..0.3f64,
        -0.2..0.2f64,
        0.0..6.3f64,
    )
        .prop_map(|(xe, ye, th, dv0, v0, dv, k_amp, k_phase)| Case {
            e0: [xe, ye, th],
            v0: v0 + dv0,
            reference: Reference {
                v0,
                dv,
                k_amp,
                k_phase,
                rest_to_rest: None,
            },
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Region: |xe| < 1 m, |ye| < 0.3 m, |theta_e| < 0.3 rad, initial speed within 0.2 m/s of the
    /// reference's, reference speed 1.0-1.8 m/s and curvature up to 0.2 /m. The claim needs no limit to bind
    /// (asserted). With the paper's q2 = p2 = 1 the steering needs |R(s2)| = 3|s2| <= v^2 tan(phi_max)
    /// / l: at 0.8 m/s and the default 60 deg that is |s2| < 0.18 m/s, a region of a few cm and
    /// degrees; the test widens the steering limit to 1.5 rad (an actuator property, not the law's)
    /// to cover errors ten times larger,
    /// so the reaching law holds: V' = -q|s|^2 - p s.sw(s) < 0, and V is monotone up to the hold
    /// error (HOLD_RATE); the errors then converge along s = 0 (xe at rate k1 = 0.25/s).
    #[test]
    fn lyapunov_decreases_and_errors_converge(case in case_strategy()) {
        let run = run::<f64>(&case, 40.0);
        prop_assert!(!run.limited, "a limit or guard was active: the region is too large");
        let floor = HOLD_RATE * HOLD_RATE * DT.powi(3); // q = 1
        for k in 0..run.lyapunov.len() - 1 {
            // At least half the prescribed decrease is realised over each period, up to the hold
            // floor (the other half is the margin for the O(dt^2) hold error of larger |s|).
            let change = run.lyapunov[k + 1] - run.lyapunov[k];
            let bound = -0.5 * DT * run.prescribed[k] + floor;
            prop_assert!(change <= bound,
                "V changed by {change:e} > {bound:e} at step {k} (V = {:e})", run.lyapunov[k]);
        }
        // After 40 s the surfaces have settled (rate q + 2p = 3/s) and xe decays at k1 = 0.25/s from
        // at most 1 m: e^-10 = 4.5e-5 m, plus the residual of s at the discretisation floor,
        // M dt / q = 0.01 m/s. ye, theta_e follow s2 = 0 at rate ~k2. 0.01 covers both.
        let last = run.errors.last().unwrap();
        prop_assert!(last[0].abs() < 0.01 && last[1].abs() < 0.01 && last[2].abs() < 0.01,
            "errors at 40 s: {last:?}");
    }
}

/// The same closed loop (f64 plant) with the controller in f32 and in Q31.32 fixed point: the
/// error signals each controller sees agree with the f64 controller's at every step.
#[test]
fn f32_and_fixed_point_agree_with_f64() {
    let case = Case {
        e0: [0.6, -0.25, 0.2],
        v0: 1.0,
        reference: Reference {
            v0: 1.2,
            dv: 0.2,
            k_amp: 0.15,
            k_phase: 0.5,
            rest_to_rest: None,
        },
    };
    // f32: the run covers about 50 m, where an f32 coordinate's ulp is 3.8e-6 m (2^-18) and an
    // angle's (near pi) 2.4e-7 rad. The loop contracts (rates 0.25-3 /s), so the rounding entering
    // each step does not accumulate: the error signals differ by a few ulp. Bounds: 2e-5 m, 2e-6 rad.
    // Fix: Q31.32 resolves 2.3e-10; its table-and-polynomial sin/cos/atan are good to 1e-8
    // (scalar.rs) and multiply arguments of a few m or rad. Bounds: 2e-7 m, 2e-7 rad.
    let f64_run = run::<f64>(&case, 40.0);
    for (name, other, tol) in [
        ("f32", run::<f32>(&case, 40.0), [2e-5, 2e-5, 2e-6]),
        ("Fix", run::<Fix>(&case, 40.0), [2e-7, 2e-7, 2e-7]),
    ] {
        let mut worst = [0.0f64; 3];
        for (a, b) in f64_run.errors.iter().zip(&other.errors) {
            for i in 0..3 {
                worst[i] = worst[i].max((a[i] - b[i]).abs());
            }
        }
        println!("{name}: largest |difference| of (xe, ye, theta_e) = {worst:?}");
        for i in 0..3 {
            assert!(worst[i] <= tol[i], "{name}: {worst:?} above {tol:?}");
        }
    }
    // And the run converged, so the comparison covers the transient and the settled loop.
    let last = f64_run.errors.last().unwrap();
    assert!(last.iter().all(|e| e.abs() < 0.01), "{last:?}");
}

/// The trajectory starts and ends at rest (v_d = 1.5 sin^2(pi t / 30) m/s on a curving path), the
/// car starts on it at rest: the loop passes through v_r = 0 twice. Below the speed floor the
/// steering holds phi_d, which is exact on the reference, so the errors stay at the
/// discretisation level throughout and the car comes to rest on the goal.
#[test]
fn rest_to_rest_run_stays_on_the_reference() {
    let case = Case {
        e0: [0.0, 0.0, 0.0],
        v0: 0.0,
        reference: Reference {
            v0: 1.5,
            dv: 0.0,
            k_amp: 0.15,
            k_phase: 0.0,
            rest_to_rest: Some(30.0),
        },
    };
    // 32 s: two seconds at rest after the end.
    let run = run::<f64>(&case, 32.0);
    let mut worst = [0.0f64; 3];
    for e in &run.errors {
        for i in 0..3 {
            worst[i] = worst[i].max(e[i].abs());
        }
    }
    println!(
        "largest |xe|, |ye|, |theta_e|: {worst:?}; last {:?}",
        run.errors.last()
    );
    // A requirement rather than a derived bound: a quarter of Table 4 A's r.m.s. lateral error
    // (3.9 mm with actuator lags; here the actuators are ideal and only the 10 ms hold remains).
    assert!(worst.iter().all(|&e| e < 1e-3), "{worst:?}");
}
