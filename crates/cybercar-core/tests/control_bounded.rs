//! Every controller returns finite commands within its configured limits for any finite input,
//! including the singular points: v_r = 0, theta_e = +-pi/2, v_r cos(theta_e) + k0 sgn(ye) = 0.
use cybercar_core::control::{
    CarLimits, Cmsmc, CmsmcConfig, CmsmcInput, PathFollowingConfig, PathFollowingInput,
    PathFollowingSmc, PolarConfig, PolarSmc, Switching, SwitchingSmc, SwitchingSmcInput,
    TrackingConfig, TrackingInput, TrackingSmc, PAPER_LOOK_AHEAD,
};
use cybercar_core::{Fix, PathPoint, Pose, Real, RefSample};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

fn pose() -> impl Strategy<Value = Pose<f64>> {
    (-1e3..1e3f64, -1e3..1e3f64, -20.0..20.0f64).prop_map(|(x, y, t)| Pose::new(x, y, t))
}

/// Speeds with v = 0 and tiny speeds drawn often.
fn speed() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), -1e-3..1e-3f64, -20.0..20.0f64]
}

/// Headings relative to the reference with +-pi/2 drawn often.
fn rel_heading() -> impl Strategy<Value = f64> {
    prop_oneof![Just(FRAC_PI_2), Just(-FRAC_PI_2), -4.0..4.0f64]
}

fn reference() -> impl Strategy<Value = RefSample<f64>> {
    (
        pose(),
        speed(),
        -5.0..5.0f64,
        -2.0..2.0f64,
        -10.0..10.0f64,
        -10.0..10.0f64,
    )
        .prop_map(|(pose, v, w, curvature, accel_long, w_dot)| RefSample {
            t: 0.0,
            s: 0.0,
            pose,
            v,
            w,
            curvature,
            accel_long,
            accel_lat: curvature * v * v,
            w_dot,
            gear: cybercar_core::Gear::Forward,
            steering: 0.0,
        })
}

fn conv_pose<S: Real>(p: &Pose<f64>) -> Pose<S> {
    Pose::new(S::from_f64(p.x), S::from_f64(p.y), S::from_f64(p.theta))
}

fn conv_ref<S: Real>(r: &RefSample<f64>) -> RefSample<S> {
    let c = S::from_f64;
    RefSample {
        t: c(r.t),
        s: c(r.s),
        pose: conv_pose(&r.pose),
        v: c(r.v),
        w: c(r.w),
        curvature: c(r.curvature),
        accel_long: c(r.accel_long),
        accel_lat: c(r.accel_lat),
        w_dot: c(r.w_dot),
        gear: r.gear,
        steering: c(r.steering),
    }
}

/// Within [lo, hi] and finite. The limits are compared as the controller holds them, rounded to
/// `S` (pi/3 in f32 is 4e-8 above its f64 value).
fn within<S: Real>(x: S, lo: f64, hi: f64) -> bool {
    let (lo, hi) = (S::from_f64(lo).to_f64(), S::from_f64(hi).to_f64());
    let x = x.to_f64();
    x.is_finite() && x >= lo && x <= hi
}

/// Every term finite. `within` alone cannot see a NaN inside a law: `Real::clamp` maps NaN to the
/// low bound, so the unclamped terms are checked too.
fn all_finite<S: Real>(terms: &[S]) -> bool {
    terms.iter().all(|t| t.to_f64().is_finite())
}

fn check_tracking<S: Real>(
    r: &RefSample<f64>,
    pose: &Pose<f64>,
    v: f64,
    phi: f64,
    dt: f64,
    steps: usize,
) -> Result<(), TestCaseError> {
    let cfg = TrackingConfig::default();
    let lim = CarLimits::default();
    let mut c = TrackingSmc::<S>::new(&cfg).unwrap();
    let input = TrackingInput {
        reference: conv_ref(r).control(),
        pose: conv_pose(pose),
        speed: S::from_f64(v),
        steering: S::from_f64(phi),
        trig: None,
    };
    for _ in 0..steps {
        let out = c.step(&input, S::from_f64(dt));
        prop_assert!(
            within(out.steering, -lim.steering_max, lim.steering_max),
            "{out:?}"
        );
        prop_assert!(within(out.accel, -lim.accel_max, lim.accel_max), "{out:?}");
        prop_assert!(within(out.speed, lim.speed_min, lim.speed_max), "{out:?}");
        let e = out.error;
        prop_assert!(
            all_finite(&[
                e.x,
                e.y,
                e.theta,
                e.x_dot,
                e.y_dot,
                e.theta_dot,
                out.s1,
                out.s2,
                out.accel_equivalent,
                out.accel_switching,
                out.turn_rate_equivalent,
                out.turn_rate_switching,
                out.steering_feedforward,
                out.law_weight,
            ]),
            "{out:?}"
        );
    }
    Ok(())
}

fn check_polar<S: Real>(
    r: &RefSample<f64>,
    pose: &Pose<f64>,
    v: f64,
    phi: f64,
    dt: f64,
) -> Result<(), TestCaseError> {
    let cfg = PolarConfig::default();
    let lim = cfg.limits;
    let mut c = PolarSmc::<S>::new(&cfg).unwrap();
    let input = TrackingInput {
        reference: conv_ref(r).control(),
        pose: conv_pose(pose),
        speed: S::from_f64(v),
        steering: S::from_f64(phi),
        trig: None,
    };
    for _ in 0..3 {
        let out = c.step(&input, S::from_f64(dt));
        prop_assert!(
            within(out.steering, -lim.steering_max, lim.steering_max),
            "{out:?}"
        );
        prop_assert!(within(out.accel, -lim.accel_max, lim.accel_max), "{out:?}");
        prop_assert!(within(out.speed, lim.speed_min, lim.speed_max), "{out:?}");
        prop_assert!(out.turn_rate.is_finite(), "{out:?}");
        prop_assert!(
            all_finite(&[
                out.rho_e,
                out.phi_e,
                out.theta_e,
                out.s1,
                out.s2,
                out.accel_equivalent,
                out.accel_switching,
                out.turn_accel_equivalent,
                out.turn_accel_switching,
                out.steering_feedforward,
                out.law_weight,
            ]),
            "{out:?}"
        );
    }
    Ok(())
}

fn check_path<S: Real>(
    look_ahead: f64,
    point: &Pose<f64>,
    curvature: f64,
    pose: &Pose<f64>,
    v: f64,
    phi: f64,
    accel: f64,
    dt: f64,
) -> Result<(), TestCaseError> {
    let cfg = PathFollowingConfig {
        look_ahead,
        path_rotation: look_ahead == 0.0,
        ..PathFollowingConfig::default()
    };
    let lim = cfg.limits;
    let mut c = PathFollowingSmc::<S>::new(&cfg).unwrap();
    let input = PathFollowingInput {
        point: PathPoint {
            pose: conv_pose(point),
            curvature: S::from_f64(curvature),
            s: S::zero(),
        },
        pose: conv_pose(pose),
        speed: S::from_f64(v),
        steering: S::from_f64(phi),
        accel: S::from_f64(accel),
        trig: None,
    };
    for _ in 0..3 {
        let out = c.step(&input, S::from_f64(dt));
        prop_assert!(
            within(out.steering, -lim.steering_max, lim.steering_max),
            "{out:?}"
        );
        prop_assert!(
            within(
                out.steering_rate,
                -lim.steering_rate_max,
                lim.steering_rate_max
            ),
            "{out:?}"
        );
        let e = out.error;
        prop_assert!(
            all_finite(&[
                e.y,
                e.theta,
                e.y_dot,
                e.theta_dot,
                e.s_dot,
                out.s,
                out.law_equivalent,
                out.law_switching,
                out.steering_feedforward,
                out.law_weight,
            ]),
            "{out:?}"
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn tracking_commands_are_finite_and_limited(
        r in reference(),
        offset in (-50.0..50.0f64, -50.0..50.0f64),
        rel in rel_heading(),
        v in speed(),
        phi in -3.0..3.0f64,
        dt in 1e-4..0.2f64,
    ) {
        let pose = Pose::new(r.pose.x + offset.0, r.pose.y + offset.1, r.pose.theta + rel);
        check_tracking::<f64>(&r, &pose, v, phi, dt, 3)?;
        check_tracking::<f32>(&r, &pose, v, phi, dt, 3)?;
        check_tracking::<Fix>(&r, &pose, v, phi, dt, 3)?;
    }

    /// The polar baseline, with the car and the reference anywhere, the pole (origin) included.
    #[test]
    fn polar_commands_are_finite_and_limited(
        r in reference(),
        offset in prop_oneof![Just((0.0, 0.0)), (-50.0..50.0f64, -50.0..50.0f64)],
        at_pole in any::<bool>(),
        rel in rel_heading(),
        v in speed(),
        phi in -3.0..3.0f64,
        dt in 1e-4..0.2f64,
    ) {
        let (x, y) = if at_pole { (0.0, 0.0) } else { (r.pose.x + offset.0, r.pose.y + offset.1) };
        let pose = Pose::new(x, y, r.pose.theta + rel);
        check_polar::<f64>(&r, &pose, v, phi, dt)?;
        check_polar::<f32>(&r, &pose, v, phi, dt)?;
        check_polar::<Fix>(&r, &pose, v, phi, dt)?;
    }

    #[test]
    fn tracking_on_the_reference_at_rest_with_ye_negative(ye in -1.0..0.0f64, dt in 1e-3..0.1f64) {
        // v_r cos(theta_e) + k0 sgn(ye) = -k0 sat(ye/0.5) when v_r = 0: the divisor guard's case.
        let r = RefSample { pose: Pose::new(0.0, 0.0, 0.0), ..RefSample::default() };
        let pose = Pose::new(0.0, ye, 0.0);
        check_tracking::<f64>(&r, &pose, 0.0, 0.0, dt, 5)?;
    }

    #[test]
    fn path_following_commands_are_finite_and_limited(
        point in pose(),
        curvature in -2.0..2.0f64,
        offset in (-5.0..5.0f64, -5.0..5.0f64),
        rel in rel_heading(),
        v in speed(),
        phi in -3.0..3.0f64,
        accel in -5.0..5.0f64,
        dt in 1e-4..0.2f64,
        look_ahead in prop_oneof![Just(0.0), Just(PAPER_LOOK_AHEAD), 0.1..5.0f64],
    ) {
        let pose = Pose::new(point.x + offset.0, point.y + offset.1, point.theta + rel);
        check_path::<f64>(look_ahead, &point, curvature, &pose, v, phi, accel, dt)?;
        check_path::<f32>(look_ahead, &point, curvature, &pose, v, phi, accel, dt)?;
        check_path::<Fix>(look_ahead, &point, curvature, &pose, v, phi, accel, dt)?;
    }

    /// Both AGV laws, fed arbitrary finite states (including steps, which kick Eq. 29's
    /// difference term), keep every torque within +-u_max.
    #[test]
    fn agv_torques_are_finite_and_limited(
        states in proptest::collection::vec((-1e3..1e3f64, -1e3..1e3f64, -1e3..1e3f64), 1..6),
        reference in (-1e3..1e3f64, -1e3..1e3f64, -1e3..1e3f64),
        model in (-1e4..1e4f64, -1e4..1e4f64, -1e4..1e4f64, -1e4..1e4f64),
    ) {
        check_agv::<f64>(&states, reference, model)?;
        check_agv::<f32>(&states, reference, model)?;
        check_agv::<Fix>(&states, reference, model)?;
    }
}

fn agv_config() -> CmsmcConfig<2, 3> {
    CmsmcConfig {
        g: [[1.0, 0.0, 0.0], [0.0, 1.0, 5.0]],
        b: [[3.75, 3.75], [18.75, -18.75], [0.0, 0.0]],
        d: [2.0, 2.0],
        rho: [0.02, 0.02],
        period: 0.002,
        u_max: [2.0, 1.5],
        switching: Switching::Sign,
        max_condition: 1e6,
    }
}

fn check_agv<S: Real>(
    states: &[(f64, f64, f64)],
    r: (f64, f64, f64),
    m: (f64, f64, f64, f64),
) -> Result<(), TestCaseError> {
    let cfg = agv_config();
    let mut c = Cmsmc::<S, 2, 3>::new(&cfg).unwrap();
    let mut s = SwitchingSmc::<S, 2, 3>::new(&cfg).unwrap();
    let c3 = |v: (f64, f64, f64)| [S::from_f64(v.0), S::from_f64(v.1), S::from_f64(v.2)];
    for &x in states {
        let out = c.step(
            &CmsmcInput {
                reference: c3(r),
                state: c3(x),
            },
            S::from_f64(0.001),
        );
        let sw = s.step(
            &SwitchingSmcInput {
                reference: c3(r),
                state: c3(x),
                reference_rate: [S::from_f64(m.0), S::from_f64(m.1)],
                drift: [S::from_f64(m.2), S::from_f64(m.3)],
            },
            S::from_f64(0.001),
        );
        for (i, lim) in cfg.u_max.iter().enumerate() {
            prop_assert!(within(out.u[i], -lim, *lim), "{out:?}");
            prop_assert!(within(sw.u[i], -lim, *lim), "{sw:?}");
        }
        for o in [&out, &sw] {
            prop_assert!(all_finite(&o.eps), "{o:?}");
            prop_assert!(all_finite(&o.u_equivalent), "{o:?}");
            prop_assert!(all_finite(&o.u_switching), "{o:?}");
        }
    }
    Ok(())
}
