//! The baseline trackers (pure pursuit, Stanley, Kanayama, LQR) in closed loop on the Solea & Nunes
//! trajectory, and bounded for any finite input in f64, f32 and fixed point.
//!
//! The plant is the sim's car, integrated here (RK4 at the 1 kHz control rate): the kinematic
//! bicycle (Eq. 12, wheelbase 2 m) behind the paper's actuators (Eq. 36): a second-order steering
//! servo wn = 2 pi 5 rad/s, D = 0.7, stopped at +-1 rad, and a first-order speed loop, tau = 0.25 s.
//! Errors are measured as the sim's metrics measure them: x_e, y_e of Eq. 13 against the virtual car,
//! and the rear axle's distance to the path; "converged" is the first instant after which
//! |x_e| and |y_e| stay within 0.05 m (the sim's `converge_position_m`).
//!
//! Planning needs the `alloc` feature: `cargo test -p cybercar-core --features alloc --test
//! control_baselines` (the workspace run enables it through the root crate).
#![cfg(feature = "alloc")]

use std::f64::consts::PI;
use std::sync::OnceLock;

use cybercar_core::control::{
    Kanayama, KanayamaConfig, KanayamaInput, Lqr, LqrConfig, LqrInput, PurePursuit,
    PurePursuitConfig, PurePursuitInput, Stanley, StanleyConfig, StanleyInput, TrackingDeviation,
};
use cybercar_core::example::SOLEA_NUNES_2006;
use cybercar_core::path::ClosestPointTracker;
use cybercar_core::planner::{plan, PlannerConfig};
use cybercar_core::trajectory::Trajectory;
use cybercar_core::{ControlSample, Fix, PathPoint, Pose, Real};
use proptest::prelude::*;

const WHEELBASE: f64 = 2.0;
const PERIOD: f64 = 0.001;
const WN: f64 = 2.0 * PI * 5.0;
const DAMPING: f64 = 0.7;
const STEER_STOP: f64 = 1.0;
const SPEED_LAG: f64 = 0.25;
/// The sim's `converge_position_m`.
const CONVERGE_M: f64 = 0.05;
/// The sim runs the trajectory's duration plus 5 s for a car.
const TAIL_S: f64 = 5.0;

fn trajectory() -> &'static Trajectory<f64> {
    static T: OnceLock<Trajectory<f64>> = OnceLock::new();
    T.get_or_init(|| plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).expect("the paper's plan"))
}

/// Car state: rear-axle pose, wheel angle and rate, speed.
#[derive(Clone, Copy, Debug)]
struct Car {
    s: [f64; 6], // x, y, theta, phi, phi', v
}

impl Car {
    fn at(pose: Pose<f64>) -> Self {
        Car {
            s: [pose.x, pose.y, pose.theta, 0.0, 0.0, 0.0],
        }
    }
    fn pose(&self) -> Pose<f64> {
        Pose::new(self.s[0], self.s[1], self.s[2])
    }
    /// One RK4 step with the commands held; returns (dv/dt, v dtheta/dt) at the step's start.
    fn step(&mut self, steer_cmd: f64, speed_cmd: f64, h: f64) -> (f64, f64) {
        let phi_c = steer_cmd.clamp(-STEER_STOP, STEER_STOP);
        let f = |s: [f64; 6]| -> [f64; 6] {
            let v = s[5];
            [
                v * s[2].cos(),
                v * s[2].sin(),
                v * s[3].tan() / WHEELBASE,
                s[4],
                WN * WN * (phi_c - s[3]) - 2.0 * DAMPING * WN * s[4],
                (speed_cmd - v) / SPEED_LAG,
            ]
        };
        let add = |a: [f64; 6], b: [f64; 6], k: f64| {
            let mut r = a;
            for i in 0..6 {
                r[i] += k * b[i];
            }
            r
        };
        let k1 = f(self.s);
        let k2 = f(add(self.s, k1, h / 2.0));
        let k3 = f(add(self.s, k2, h / 2.0));
        let k4 = f(add(self.s, k3, h));
        for i in 0..6 {
            self.s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        if self.s[3].abs() > STEER_STOP {
            self.s[3] = self.s[3].clamp(-STEER_STOP, STEER_STOP);
            self.s[4] = 0.0;
        }
        (k1[5], self.s[5] * k1[2])
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    PurePursuit,
    Stanley,
    Kanayama,
    Lqr,
}

const KINDS: [Kind; 4] = [Kind::PurePursuit, Kind::Stanley, Kind::Kanayama, Kind::Lqr];

/// What a run measured.
#[derive(Clone, Copy, Debug, Default)]
struct Run {
    /// max |y_e| of Eq. 13, m.
    max_ye: f64,
    /// max |x_e| of Eq. 13, m.
    max_xe: f64,
    /// max distance of the rear axle from the path, m (after the first 0.5 m of path in case B).
    max_path: f64,
    /// 1.4 sqrt(rms(dv/dt)^2 + rms(v theta')^2), m/s^2.
    aw: f64,
    /// First instant after which |x_e|, |y_e| <= 0.05 m, s.
    converge: f64,
    /// max |steering command|, rad.
    peak_steer: f64,
    /// Distance from the final waypoint at the end, m.
    end_miss: f64,
}

/// The four laws' configurations.
#[derive(Clone, Copy, Debug, Default)]
struct Configs {
    pp: PurePursuitConfig,
    st: StanleyConfig,
    ka: KanayamaConfig,
    lqr: LqrConfig,
}

fn run(kind: Kind, start: Option<Pose<f64>>) -> Run {
    run_with(kind, start, &Configs::default())
}

fn run_with(kind: Kind, start: Option<Pose<f64>>, cfg: &Configs) -> Run {
    let traj = trajectory();
    let path = traj.path();
    let mut pp = PurePursuit::<f64>::new(&cfg.pp).unwrap();
    let mut st = Stanley::<f64>::new(&cfg.st).unwrap();
    let mut ka = Kanayama::<f64>::new(&cfg.ka).unwrap();
    let mut lqr = Lqr::<f64>::new(&cfg.lqr).unwrap();
    let mut rear = ClosestPointTracker::new(path);
    let mut front = ClosestPointTracker::new(path);
    let start_pose = start.unwrap_or(traj.sample(0.0).pose);
    let mut car = Car::at(start_pose);
    rear.relocate(start_pose.x, start_pose.y);
    let f0 = st.front_axle(&start_pose);
    front.relocate(f0.x, f0.y);

    let steps = ((traj.duration() + TAIL_S) / PERIOD).round() as usize;
    let mut out = Run::default();
    let (mut sum_ax, mut sum_ay) = (0.0, 0.0);
    let mut last_outside = 0.0;
    for k in 0..steps {
        let t = k as f64 * PERIOD;
        let reference = traj.sample(t).control();
        let pose = car.pose();
        let (v, phi) = (car.s[5], car.s[3]);
        let foot: PathPoint<f64> = rear.update(pose.x, pose.y);
        let (steer, speed) = match kind {
            Kind::PurePursuit => {
                let goal = path.point_at(foot.s + pp.look_ahead(v));
                let o = pp.step(
                    &PurePursuitInput {
                        reference,
                        foot,
                        goal,
                        pose,
                        speed: v,
                    },
                    0.001,
                );
                (o.steering, o.longitudinal.speed)
            }
            Kind::Stanley => {
                let point = if cfg.st.rear_axle_path {
                    foot
                } else {
                    let fa = st.front_axle(&pose);
                    front.update(fa.x, fa.y)
                };
                let o = st.step(
                    &StanleyInput {
                        reference,
                        point,
                        pose,
                        speed: v,
                        steering: phi,
                    },
                    0.001,
                );
                (o.steering, o.longitudinal.speed)
            }
            Kind::Kanayama => {
                let o = ka.step(
                    &KanayamaInput {
                        reference,
                        pose,
                        speed: v,
                        steering: phi,
                        trig: None,
                    },
                    0.001,
                );
                (o.steering, o.speed)
            }
            Kind::Lqr => {
                let o = lqr.step(
                    &LqrInput {
                        reference,
                        foot,
                        pose,
                        speed: v,
                    },
                    0.001,
                );
                (o.steering, o.longitudinal.speed)
            }
        };
        assert!(steer.is_finite() && speed.is_finite());
        let e = TrackingDeviation::new(&reference.pose, &pose, reference.v, reference.w, v, 0.0);
        out.max_ye = out.max_ye.max(e.y.abs());
        out.max_xe = out.max_xe.max(e.x.abs());
        if start.is_none() || foot.s > 0.5 {
            out.max_path = out.max_path.max(rear.last().offset.abs());
        }
        if e.x.abs() > CONVERGE_M || e.y.abs() > CONVERGE_M {
            last_outside = t + PERIOD;
        }
        out.peak_steer = out.peak_steer.max(steer.abs());
        let (ax, ay) = car.step(steer, speed, PERIOD);
        sum_ax += ax * ax;
        sum_ay += ay * ay;
    }
    let n = steps as f64;
    out.aw = 1.4 * (sum_ax / n + sum_ay / n).sqrt();
    out.converge = last_outside;
    let end = SOLEA_NUNES_2006[SOLEA_NUNES_2006.len() - 1];
    let p = car.pose();
    out.end_miss = ((p.x - end.x).powi(2) + (p.y - end.y).powi(2)).sqrt();
    out
}

fn case_a() -> &'static [Run; 4] {
    static R: OnceLock<[Run; 4]> = OnceLock::new();
    R.get_or_init(|| {
        let h: Vec<_> = KINDS
            .iter()
            .map(|&k| std::thread::spawn(move || run(k, None)))
            .collect();
        let r: Vec<Run> = h.into_iter().map(|h| h.join().unwrap()).collect();
        for (k, r) in KINDS.iter().zip(&r) {
            eprintln!("case A {k:?}: {r:?}");
        }
        [r[0], r[1], r[2], r[3]]
    })
}

fn case_b() -> &'static [Run; 4] {
    static R: OnceLock<[Run; 4]> = OnceLock::new();
    R.get_or_init(|| {
        // Table 4 B: the car starts at (1, 9) heading pi/8, the trajectory at (3, 7) heading 0.
        let start = Pose::new(1.0, 9.0, PI / 8.0);
        let h: Vec<_> = KINDS
            .iter()
            .map(|&k| std::thread::spawn(move || run(k, Some(start))))
            .collect();
        let r: Vec<Run> = h.into_iter().map(|h| h.join().unwrap()).collect();
        for (k, r) in KINDS.iter().zip(&r) {
            eprintln!("case B {k:?}: {r:?}");
        }
        [r[0], r[1], r[2], r[3]]
    })
}

#[test]
fn case_a_every_baseline_keeps_the_lateral_error_within_10_cm() {
    for (k, r) in KINDS.iter().zip(case_a()) {
        // The baselines' acceptance bound for case A: max lateral error <= 0.1 m, against the
        // virtual car (Eq. 13) and against the path.
        assert!(r.max_ye <= 0.1, "{k:?}: max |y_e| {} m", r.max_ye);
        assert!(
            r.max_path <= 0.1,
            "{k:?}: max path distance {} m",
            r.max_path
        );
    }
}

#[test]
fn case_a_every_baseline_keeps_the_timing_and_the_comfort() {
    for (k, r) in KINDS.iter().zip(case_a()) {
        // The longitudinal laws follow the virtual car: the along-track error is bounded like
        // the lateral one, and the car stops on the last waypoint.
        assert!(r.max_xe <= 0.1, "{k:?}: max |x_e| {} m", r.max_xe);
        assert!(r.end_miss <= 0.05, "{k:?}: ends {} m from p", r.end_miss);
        // ISO 2631-1 "not uncomfortable" (whole-trip aw < 0.315 m/s^2, the paper's A-F claim).
        assert!(r.aw < 0.315, "{k:?}: aw {} m/s^2", r.aw);
    }
}

#[test]
fn case_b_every_baseline_converges_within_25_s() {
    for (k, r) in KINDS.iter().zip(case_b()) {
        // The baselines' acceptance bound for case B (the paper's B recovers in about 20 s).
        assert!(r.converge <= 25.0, "{k:?}: converged at {} s", r.converge);
        assert!(r.end_miss <= 0.05, "{k:?}: ends {} m from p", r.end_miss);
    }
}

// ---- Bounded for any finite input, in every scalar. ----

fn pose<S: Real>(p: (f64, f64, f64)) -> Pose<S> {
    Pose::new(S::from_f64(p.0), S::from_f64(p.1), S::from_f64(p.2))
}

fn point<S: Real>(p: (f64, f64, f64), kappa: f64, s: f64) -> PathPoint<S> {
    PathPoint {
        pose: pose(p),
        curvature: S::from_f64(kappa),
        s: S::from_f64(s),
    }
}

/// Random inputs: positions within +-1000 m (Fix's range is +-2^31, and squared distances must
/// stay representable: 1000 m gives 4e6 m^2), any heading, speeds -10..10 m/s, curvatures
/// +-10 1/m, accelerations +-20 m/s^2.
#[derive(Clone, Copy, Debug)]
struct Raw {
    car: (f64, f64, f64),
    a: (f64, f64, f64),
    b: (f64, f64, f64),
    kappa: f64,
    s: (f64, f64),
    v: f64,
    v_d: f64,
    acc: f64,
    phi: f64,
}

fn raw() -> impl Strategy<Value = Raw> {
    let p = || (-1000.0..1000.0f64, -1000.0..1000.0f64, -10.0..10.0f64);
    (
        p(),
        p(),
        p(),
        -10.0..10.0f64,
        (0.0..500.0f64, 0.0..500.0f64),
        -10.0..10.0f64,
        0.0..5.0f64,
        -20.0..20.0f64,
        -2.0..2.0f64,
    )
        .prop_map(|(car, a, b, kappa, s, v, v_d, acc, phi)| Raw {
            car,
            a,
            b,
            kappa,
            s,
            v,
            v_d,
            acc,
            phi,
        })
}

/// Every command of every baseline finite and within the default limits (steering +-pi/3, speed
/// [0, 5] m/s).
fn check_bounded<S: Real>(r: &Raw) -> Result<(), TestCaseError> {
    let c = S::from_f64;
    let steer_max = PI / 3.0;
    let reference = ControlSample {
        t: c(1.0),
        s: c(r.s.0),
        pose: pose(r.a),
        v: c(r.v_d),
        w: c(r.v_d * r.kappa),
        curvature: c(r.kappa),
        accel_long: c(r.acc),
        accel_lat: c(r.kappa * r.v_d * r.v_d),
        w_dot: c(r.acc * r.kappa),
        gear: cybercar_core::Gear::Forward,
    };
    let car = pose::<S>(r.car);
    let foot = point::<S>(r.a, r.kappa, r.s.0);
    let other = point::<S>(r.b, -r.kappa, r.s.1);
    let (v, phi) = (c(r.v), c(r.phi));
    let ok = |name: &str, steer: S, speed: S| -> Result<(), TestCaseError> {
        let (p, u) = (steer.to_f64(), speed.to_f64());
        // 1e-6 rad / m/s: Fix rounds pi/3 and the limits to 2^-32; f32 to 1e-7 relative.
        prop_assert!(
            p.is_finite() && p.abs() <= steer_max + 1e-6,
            "{name}: steering {p}"
        );
        prop_assert!(
            u.is_finite() && (-1e-6..=5.0 + 1e-6).contains(&u),
            "{name}: speed {u}"
        );
        Ok(())
    };

    let mut pp = PurePursuit::<S>::new(&PurePursuitConfig::default()).unwrap();
    let o = pp.step(
        &PurePursuitInput {
            reference,
            foot,
            goal: other,
            pose: car,
            speed: v,
        },
        c(0.001),
    );
    ok("pure pursuit", o.steering, o.longitudinal.speed)?;
    // The goal exactly on the car: the chord guard, not a division by zero.
    let o = pp.step(
        &PurePursuitInput {
            reference,
            foot: point::<S>(r.car, r.kappa, r.s.0),
            goal: point::<S>(r.car, r.kappa, r.s.0 + 100.0),
            pose: car,
            speed: v,
        },
        c(0.001),
    );
    prop_assert!(o.guarded);
    ok(
        "pure pursuit (goal on the car)",
        o.steering,
        o.longitudinal.speed,
    )?;

    let mut st = Stanley::<S>::new(&StanleyConfig {
        yaw_damping: 0.2,
        ..StanleyConfig::default()
    })
    .unwrap();
    let o = st.step(
        &StanleyInput {
            reference,
            point: other,
            pose: car,
            speed: v,
            steering: phi,
        },
        c(0.001),
    );
    ok("stanley", o.steering, o.longitudinal.speed)?;

    let mut ka = Kanayama::<S>::new(&KanayamaConfig::default()).unwrap();
    let o = ka.step(
        &KanayamaInput {
            reference,
            pose: car,
            speed: v,
            steering: phi,
            trig: None,
        },
        c(0.001),
    );
    ok("kanayama", o.steering, o.speed)?;

    let mut lqr = Lqr::<S>::new(&LqrConfig::default()).unwrap();
    let o = lqr.step(
        &LqrInput {
            reference,
            foot: other,
            pose: car,
            speed: v,
        },
        c(0.001),
    );
    ok("lqr", o.steering, o.longitudinal.speed)?;
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn bounded_in_f64(r in raw()) {
        check_bounded::<f64>(&r)?;
    }

    #[test]
    fn bounded_in_f32(r in raw()) {
        check_bounded::<f32>(&r)?;
    }

    #[test]
    fn bounded_in_fix(r in raw()) {
        check_bounded::<Fix>(&r)?;
    }
}

#[test]
fn non_finite_inputs_give_limited_commands() {
    let mut input = KanayamaInput::<f64>::default();
    input.pose.x = f64::NAN;
    input.speed = f64::INFINITY;
    input.reference.v = 1.0;
    let mut ka = Kanayama::<f64>::new(&KanayamaConfig::default()).unwrap();
    let o = ka.step(&input, 0.001);
    assert!(o.steering.is_finite() && o.steering.abs() <= PI / 3.0);
    assert_eq!(o.speed, 0.0); // NaN clamps to speed_min

    let mut lqr = Lqr::<f64>::new(&LqrConfig::default()).unwrap();
    let o = lqr.step(
        &LqrInput {
            pose: Pose::new(f64::NAN, 0.0, 0.0),
            speed: f64::NAN,
            ..LqrInput::default()
        },
        0.001,
    );
    assert_eq!(o.steering, 0.0);
    assert_eq!(o.longitudinal.speed, 0.0);
}

/// The pure-pursuit tuning the module docs quote: longer look-aheads cut the turns more, and
/// (0.3 s, 0.7 m) or (0.2 s, 0.8 m) would leave the sim's 0.05 m convergence band nearly or
/// actually exceeded in case A, hence the default (0.2 s, 0.5 m).
#[test]
fn longer_pure_pursuit_look_aheads_cut_the_turns_more() {
    let h: Vec<_> = [(0.3, 0.7), (0.2, 0.8)]
        .into_iter()
        .map(|(k, l_min)| {
            std::thread::spawn(move || {
                let mut c = Configs::default();
                c.pp.look_ahead_gain = k;
                c.pp.look_ahead_min = l_min;
                run_with(Kind::PurePursuit, None, &c).max_ye
            })
        })
        .collect();
    let e: Vec<f64> = h.into_iter().map(|h| h.join().unwrap()).collect();
    let default = case_a()[0].max_ye;
    eprintln!(
        "pure pursuit max |y_e|: default {default}, (0.3, 0.7) {}, (0.2, 0.8) {}",
        e[0], e[1]
    );
    // Measured 0.023, 0.049, 0.051 m (the docs' numbers); 1 mm bands: the run is deterministic,
    // the band only absorbs libm differences between platforms.
    assert!((default - 0.0231).abs() < 1e-3, "default {default}");
    assert!((e[0] - 0.0489).abs() < 1e-3, "(0.3, 0.7): {}", e[0]);
    assert!(
        (e[1] - 0.0509).abs() < 1e-3 && e[1] > CONVERGE_M,
        "(0.2, 0.8): {}",
        e[1]
    );
}

/// The LQR's gains do not grow like 1/v as the speed falls: with weights per second and B
/// proportional to v, a change to arc length as the time scale (ds = v dt) scales Q and r alike,
/// so the continuous gains do not depend on v at all, and the discrete ones (T = 1 ms) only
/// through v T. What v -> 0 slows is the closed loop in time (its poles scale with v).
#[test]
fn lqr_gains_hardly_depend_on_speed() {
    use cybercar_core::control::lqr_gains;
    let cfg = LqrConfig::default();
    let (at_half, _) = lqr_gains(&cfg, 0.5).expect("0.5 m/s designs");
    for v in [0.05, 0.1, 1.0, 2.0, 5.0] {
        let (k, _) = lqr_gains(&cfg, v).expect("designs");
        for i in 0..2 {
            // Measured: within 0.52 % of the 0.5 m/s gains from 0.05 to 5 m/s (k_y near
            // sqrt(q_y / r) = 5 rad/m, the continuous gain); 1 % bounds it.
            let rel = (k[i] - at_half[i]).abs() / at_half[i].abs();
            assert!(
                rel < 1e-2,
                "v {v}: k[{i}] = {} against {}",
                k[i],
                at_half[i]
            );
        }
    }
}
