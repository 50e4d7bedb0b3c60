//! One step of each controller, in f64, f32 and Q31.32 fixed point (`Fix`).
//!
//! Run: `cargo bench --bench control -- --warm-up-time 1 --measurement-time 3`.
//! Target: the trajectory-tracking step in f64 at most 100 ns.
// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use cybercar::control::{
    control_point, Cmsmc, CmsmcConfig, CmsmcInput, PathFollowingConfig, PathFollowingInput,
    PathFollowingSmc, PolarConfig, PolarSmc, Switching, SwitchingSmc, SwitchingSmcInput,
    TrackingConfig, TrackingInput, TrackingSmc, PAPER_LOOK_AHEAD,
};
use cybercar::{ControlSample, Fix, PathPoint, Pose, Real};

fn pose<S: Real>(x: f64, y: f64, t: f64) -> Pose<S> {
    Pose::new(S::from_f64(x), S::from_f64(y), S::from_f64(t))
}

/// A mid-trajectory situation: the car 3 cm behind, 2 cm left, 0.01 rad off, on a 10 m radius.
fn tracking_input<S: Real>() -> TrackingInput<S> {
    let c = S::from_f64;
    TrackingInput {
        reference: ControlSample {
            t: c(12.0),
            s: c(10.0),
            pose: pose(20.0, 7.5, 0.3),
            v: c(1.2),
            w: c(0.12),
            curvature: c(0.1),
            accel_long: c(0.1),
            accel_lat: c(0.144),
            w_dot: c(0.01),
            gear: cybercar::Gear::Forward,
        },
        pose: pose(19.97, 7.53, 0.31),
        speed: c(1.19),
        steering: c(0.2),
        trig: None,
    }
}

fn path_input<S: Real>(look_ahead: f64) -> PathFollowingInput<S> {
    let c = S::from_f64;
    let car = pose::<S>(19.97, 7.53, 0.31);
    let cp = control_point(&car, c(look_ahead));
    PathFollowingInput {
        point: PathPoint {
            pose: Pose::new(cp.x - c(0.006), cp.y + c(0.02), c(0.3)),
            curvature: c(0.1),
            s: c(10.0),
        },
        pose: car,
        speed: c(1.19),
        steering: c(0.2),
        accel: c(0.1),
        trig: None,
    }
}

fn agv_config() -> CmsmcConfig<2, 3> {
    CmsmcConfig {
        g: [[1.0, 0.0, 0.0], [0.0, 1.0, 5.0]],
        b: [[3.75, 3.75], [18.75, -18.75], [0.0, 0.0]],
        d: [2.0, 2.0],
        rho: [0.02, 0.02],
        period: 0.002,
        u_max: [2.0, 2.0],
        switching: Switching::Sign,
        max_condition: 1e6,
    }
}

fn bench_scalar<S: Real>(cr: &mut Criterion, name: &str) {
    let dt = S::from_f64(0.01);

    let mut tracking = TrackingSmc::<S>::new(&TrackingConfig::default()).unwrap();
    let input = tracking_input::<S>();
    cr.bench_function(&format!("tracking/{name}"), |b| {
        b.iter(|| tracking.step(black_box(&input), black_box(dt)))
    });

    let mut eq34 = PathFollowingSmc::<S>::new(&PathFollowingConfig::default()).unwrap();
    let input = path_input::<S>(0.0);
    cr.bench_function(&format!("path_following_eq34/{name}"), |b| {
        b.iter(|| eq34.step(black_box(&input), black_box(dt)))
    });

    let mut eq35 = PathFollowingSmc::<S>::new(&PathFollowingConfig {
        look_ahead: PAPER_LOOK_AHEAD,
        ..PathFollowingConfig::default()
    })
    .unwrap();
    let input = path_input::<S>(PAPER_LOOK_AHEAD);
    cr.bench_function(&format!("path_following_eq35/{name}"), |b| {
        b.iter(|| eq35.step(black_box(&input), black_box(dt)))
    });

    let mut polar = PolarSmc::<S>::new(&PolarConfig::default()).unwrap();
    let input = tracking_input::<S>();
    cr.bench_function(&format!("polar/{name}"), |b| {
        b.iter(|| polar.step(black_box(&input), black_box(dt)))
    });

    let c = S::from_f64;
    let mut cmsmc = Cmsmc::<S, 2, 3>::new(&agv_config()).unwrap();
    let input = CmsmcInput {
        reference: [c(0.5), c(0.1), c(0.3)],
        state: [c(0.49), c(0.11), c(0.29)],
    };
    cr.bench_function(&format!("cmsmc/{name}"), |b| {
        b.iter(|| cmsmc.step(black_box(&input), black_box(c(0.002))))
    });

    let mut switching = SwitchingSmc::<S, 2, 3>::new(&agv_config()).unwrap();
    let input = SwitchingSmcInput {
        reference: [c(0.5), c(0.1), c(0.3)],
        state: [c(0.49), c(0.11), c(0.29)],
        reference_rate: [c(0.1), c(0.5)],
        drift: [c(-2.5), c(0.3)],
    };
    cr.bench_function(&format!("switching_smc/{name}"), |b| {
        b.iter(|| switching.step(black_box(&input), black_box(c(0.002))))
    });
}

/// Calibration on this (shared, loaded) machine: one libm sin and one libm atan in f64, the
/// transcendental calls a tracking step makes six of (2 sin_cos, tan, atan).
fn calibration(c: &mut Criterion) {
    let x = 0.3f64;
    c.bench_function("calibration/libm_sin_f64", |b| {
        b.iter(|| libm::sin(black_box(x)))
    });
    c.bench_function("calibration/libm_atan_f64", |b| {
        b.iter(|| libm::atan(black_box(x)))
    });
}

fn controllers(c: &mut Criterion) {
    bench_scalar::<f64>(c, "f64");
    bench_scalar::<f32>(c, "f32");
    bench_scalar::<Fix>(c, "fix");
}

/// The baselines, one step each in f64 (target <= 100 ns), in the situation of
/// [`tracking_input`]: the rear axle's foot point 2 cm right of the car, the goal / front points
/// ahead on the same 10 m radius.
fn baselines(cr: &mut Criterion) {
    use cybercar::control::{
        Kanayama, KanayamaConfig, KanayamaInput, Lqr, LqrConfig, LqrInput, PurePursuit,
        PurePursuitConfig, PurePursuitInput, Stanley, StanleyConfig, StanleyInput,
    };
    let t = tracking_input::<f64>();
    let on_circle = |ds: f64| {
        // The 10 m radius circle through the reference pose, ds m of arc further.
        let (r, th) = (10.0, 0.3 + ds / 10.0);
        let (cx, cy) = (20.0 - r * 0.3f64.sin(), 7.5 + r * 0.3f64.cos());
        PathPoint {
            pose: Pose::new(cx + r * th.sin(), cy - r * th.cos(), th),
            curvature: 0.1,
            s: 10.0 + ds,
        }
    };
    let foot = on_circle(-0.02);

    let mut pp = PurePursuit::<f64>::new(&PurePursuitConfig::default()).unwrap();
    let goal = on_circle(pp.look_ahead(t.speed) - 0.02);
    let input = PurePursuitInput {
        reference: t.reference,
        foot,
        goal,
        pose: t.pose,
        speed: t.speed,
    };
    cr.bench_function("pure_pursuit/f64", |b| {
        b.iter(|| pp.step(black_box(&input), black_box(0.001)))
    });

    let mut st = Stanley::<f64>::new(&StanleyConfig::default()).unwrap();
    let input = StanleyInput {
        reference: t.reference,
        point: foot,
        pose: t.pose,
        speed: t.speed,
        steering: t.steering,
    };
    cr.bench_function("stanley/f64", |b| {
        b.iter(|| st.step(black_box(&input), black_box(0.001)))
    });
    let mut st_damped = Stanley::<f64>::new(&StanleyConfig {
        yaw_damping: 0.1,
        ..StanleyConfig::default()
    })
    .unwrap();
    cr.bench_function("stanley_yaw_damping/f64", |b| {
        b.iter(|| st_damped.step(black_box(&input), black_box(0.001)))
    });

    let mut ka = Kanayama::<f64>::new(&KanayamaConfig::default()).unwrap();
    let input: KanayamaInput<f64> = t;
    cr.bench_function("kanayama/f64", |b| {
        b.iter(|| ka.step(black_box(&input), black_box(0.001)))
    });

    let mut lqr = Lqr::<f64>::new(&LqrConfig::default()).unwrap();
    let input = LqrInput {
        reference: t.reference,
        foot,
        pose: t.pose,
        speed: t.speed,
    };
    cr.bench_function("lqr/f64", |b| {
        b.iter(|| lqr.step(black_box(&input), black_box(0.001)))
    });
}

criterion_group!(benches, calibration, controllers, baselines);
criterion_main!(benches);
