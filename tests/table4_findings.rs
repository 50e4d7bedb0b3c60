//! Issue 12's findings about Table 4, on today's built-ins with the *printed* path-following laws
//! (`controller.path_rotation = false`: Eq. 34 / 35 without the curvature feed-forward), as the
//! study `scripts/table4_study.py` measured them (1 ms, sat(s / 0.5), steering noise held 10 ms).
//!
//! - The paper's finding that trajectory tracking (A, C) keeps smaller lateral and orientation
//!   errors than path following (D, E), and has the higher overall r.m.s. acceleration ("more
//!   nervous"), holds with the printed laws (measured, seed 1: A 0.0042 m / 0.016 rad / aw 0.2784,
//!   D 0.159 m / 0.110 rad / aw 0.2707; C 0.018 m / 0.032 rad / aw 0.2934, E 0.167 m / 0.118 rad /
//!   aw 0.2860). Per axis it does not: D's r.m.s. lateral acceleration (0.1241) is above A's (0.1229).
//! - F's printed angular error (0.1378 rad) is the car's, not the control point's: at the rear axle
//!   it is 0.244 rad (1.77x), at the look-ahead point 0.726 rad (5.3x).
use std::collections::BTreeMap;
use std::sync::OnceLock;

use cybercar::sim::runner;
use cybercar::sim::scenario::ControllerSpec;
use cybercar::sim::Scenario;

type Metrics = BTreeMap<String, Option<f64>>;

fn printed(case: &str) -> Metrics {
    let mut sc = Scenario::builtin(&format!("solea-{case}")).expect("built-in");
    if let ControllerSpec::PathFollowingSmc(cfg) = &mut sc.controller {
        cfg.path_rotation = false;
    }
    sc.log_decimation = 1000;
    runner::run(&sc).expect("runs").metrics
}

/// A, C, D, E, F with the printed laws, run once (in parallel threads).
fn cases() -> &'static BTreeMap<&'static str, Metrics> {
    static CASES: OnceLock<BTreeMap<&'static str, Metrics>> = OnceLock::new();
    CASES.get_or_init(|| {
        std::thread::scope(|s| {
            let hs: Vec<_> = ["a", "c", "d", "e", "f"]
                .into_iter()
                .map(|c| s.spawn(move || (c, printed(c))))
                .collect();
            hs.into_iter().map(|h| h.join().expect("thread")).collect()
        })
    })
}

fn metric(case: &str, key: &str) -> f64 {
    cases()[case][key].unwrap_or_else(|| panic!("{case}: {key} is null"))
}

#[test]
fn tracking_has_smaller_errors_and_higher_accelerations_than_printed_path_following() {
    for (tracking, following) in [("a", "d"), ("c", "e")] {
        for key in ["max_lateral_error_m", "max_angular_error_rad"] {
            let (t, f) = (metric(tracking, key), metric(following, key));
            // Measured ratios f / t: 37 and 6.8 (A-D), 9.1 and 3.6 (C-E): a factor 2 margin.
            assert!(2.0 * t < f, "{key}: {tracking} {t} vs {following} {f}");
        }
        let key = "overall_rms_accel_m_s2";
        let (t, f) = (metric(tracking, key), metric(following, key));
        // Measured: A above D by 0.0077, C above E by 0.0074 (2.6-2.8 %).
        assert!(t > f, "{key}: {tracking} {t} vs {following} {f}");
    }
}

#[test]
fn f_angle_reproduces_at_the_car_not_at_the_control_point() {
    // Table 4 F: 0.1378 rad. The study's factor-2 criterion at the car (measured 1.77x); the
    // control point's heading error misses it by more than 4x (measured 5.27x).
    let paper = 0.1378;
    let car = metric("f", "max_angular_error_at_car_rad");
    let cp = metric("f", "max_angular_error_rad");
    assert!((0.5..2.0).contains(&(car / paper)), "at the car {car}");
    assert!(cp / paper > 4.0, "control point {cp}");
    // Path following without look-ahead: the control point is the rear axle, the two agree.
    let d_car = metric("d", "max_angular_error_at_car_rad");
    assert!((d_car - metric("d", "max_angular_error_rad")).abs() < 1e-12);
}

#[test]
fn weighted_comfort_is_far_below_the_unweighted_value() {
    // The manoeuvre's accelerations lie mostly below Wd's 0.4 Hz band limit: the weighted overall
    // value is a fraction of the paper's unweighted one (measured 0.04 against 0.26-0.29), and
    // both class as "not uncomfortable" (index 0).
    for c in ["a", "c", "d", "e", "f"] {
        let w = metric(c, "overall_rms_accel_weighted_m_s2");
        let u = metric(c, "overall_rms_accel_m_s2");
        assert!(w > 0.0 && w < 0.5 * u, "{c}: weighted {w}, unweighted {u}");
        assert_eq!(metric(c, "comfort_class_index_weighted"), 0.0, "{c}");
        assert_eq!(metric(c, "comfort_class_index_unweighted"), 0.0, "{c}");
    }
}
