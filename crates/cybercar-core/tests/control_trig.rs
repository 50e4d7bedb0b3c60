//! Issue 14: the tracking law with the step's sines, cosines and tangent given
//! ([`TrackingSmc::step_with`]) is the same law as [`TrackingSmc::step`], which computes them.
use cybercar_core::control::{TrackingConfig, TrackingInput, TrackingSmc, TrackingTrig};
use cybercar_core::{Pose, RefSample};
use proptest::prelude::*;

/// A reference and a car near it: errors within 2 m and 1 rad, headings anywhere in +-20 rad
/// (the angle-difference formulas must not care about the 2 pi wrap), speeds 0.5-5 m/s.
fn input() -> impl Strategy<Value = TrackingInput<f64>> {
    (
        (-1e3..1e3f64, -1e3..1e3f64, -20.0..20.0f64),
        (-2.0..2.0f64, -2.0..2.0f64, -1.0..1.0f64),
        (0.5..5.0f64, -0.5..0.5f64, -2.0..2.0f64, -0.5..0.5f64),
    )
        .prop_map(
            |((x, y, th), (ex, ey, eth), (v, curvature, accel, steering))| {
                let (s, c) = th.sin_cos();
                TrackingInput {
                    reference: RefSample {
                        pose: Pose::new(x, y, th),
                        v,
                        w: v * curvature,
                        curvature,
                        accel_long: accel,
                        accel_lat: curvature * v * v,
                        w_dot: accel * curvature,
                        steering: (2.0 * curvature).atan(),
                        ..RefSample::default()
                    },
                    pose: Pose::new(x + c * ex - s * ey, y + s * ex + c * ey, th + eth),
                    speed: v,
                    steering,
                }
            },
        )
}

proptest! {
    #[test]
    fn step_with_the_trig_given_agrees_with_step(inp in input()) {
        let mut cfg = TrackingConfig::default();
        // Both the clamped (|steering| > 0.4) and the unclamped branch of the tangent.
        cfg.limits.steering_max = 0.4;
        let mut a = TrackingSmc::<f64>::new(&cfg).unwrap();
        let mut b = a;
        let trig = TrackingTrig::of(&inp);
        for _ in 0..3 {
            let (oa, ob) = (a.step(&inp, 0.001), b.step_with(&inp, &trig, 0.001));
            // sin(theta_e) by the angle-difference formula differs from sin_cos(theta_e) by a few
            // ulps; the law scales that by its gains and 1 / cos(theta_e) <= 1.9 here, so the
            // commands agree to ~1e-14. 1e-12 leaves a hundredfold margin.
            prop_assert!((oa.speed - ob.speed).abs() <= 1e-12, "{oa:?} vs {ob:?}");
            prop_assert!((oa.steering - ob.steering).abs() <= 1e-12, "{oa:?} vs {ob:?}");
            prop_assert!((oa.error.theta - ob.error.theta).abs() <= 1e-15);
        }
    }
}
