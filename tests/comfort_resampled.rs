//! The plan's comfort figures are the trajectory's: every reported aw_k, the overall aw and the
//! peaks within 1 % of a dense resampling of the planned trajectory, for every plan the planner
//! accepts (paper loop, min-time, peaks-only), on random and adversarial waypoint sets (hairpins,
//! kinks, near-cusps, 1 mm and 1e4 m segments), with the default steering limit and with the
//! loosest one the options allow. Also: on the built-in paths no profile piece needs the
//! subdivided quadrature, so their figures are the plain 8-node rule's bit for bit.
use cybercar::planner::{plan, Objective, PlanError, PlannerConfig};
use cybercar::trajectory::Trajectory;
use cybercar::Pose;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// What a dense resampling measures: per segment (integral of a_long^2, of a_lat^2), and the
/// peaks.
struct Dense {
    long_sq: Vec<f64>,
    lat_sq: Vec<f64>,
    peak_long: f64,
    peak_lat: f64,
}

/// Midpoint samples per profile piece: at least this many, and at most 1 ms apart.
const PER_PIECE: usize = 2000;

fn resample(t: &Trajectory<f64>) -> Dense {
    let mut d = Dense {
        long_sq: vec![],
        lat_sq: vec![],
        peak_long: 0.0,
        peak_lat: 0.0,
    };
    for (seg, placed) in t.segments().iter().zip(t.path().segments()) {
        let c = &placed.curve;
        let h = seg.profile.piece_duration;
        let n = PER_PIECE.max((h / 1e-3).ceil() as usize);
        let dt = h / n as f64;
        let (mut sx, mut sy) = (0.0, 0.0);
        for j in 0..seg.profile.piece_count {
            for i in 0..n {
                // k v^2 as the trajectory's sampler computes it (u from the fast inverse).
                let m = seg.profile.pieces[j].at((i as f64 + 0.5) * dt);
                let lat = c.curvature(c.u_at_arc_length_approx(m.s)) * m.v * m.v;
                sx += m.a * m.a * dt;
                sy += lat * lat * dt;
                d.peak_long = d.peak_long.max(m.a.abs());
                d.peak_lat = d.peak_lat.max(lat.abs());
            }
        }
        d.long_sq.push(sx);
        d.lat_sq.push(sy);
    }
    d
}

fn aw(x: f64, y: f64, dur: f64) -> f64 {
    1.4 * ((x + y) / dur).sqrt()
}

/// The 1 % claim, checked figure by figure. A figure within 1e-6 m/s^2 of the resampled one
/// passes too (a straight segment's aw_y is 0 in both; relative error means nothing there).
fn check(t: &Trajectory<f64>) -> Result<(), TestCaseError> {
    let d = resample(t);
    let close = |got: f64, want: f64| (got - want).abs() <= 0.01 * want.abs() + 1e-6;
    for (k, seg) in t.segments().iter().enumerate() {
        let want = aw(d.long_sq[k], d.lat_sq[k], seg.duration());
        prop_assert!(
            close(seg.comfort.aw, want),
            "aw_{k}: planned {} resampled {want}",
            seg.comfort.aw
        );
    }
    let total = t.total_comfort();
    // The trip's aw is over its moving time (every dwell at a stop excluded; t_fin without stops).
    let want = aw(
        d.long_sq.iter().sum(),
        d.lat_sq.iter().sum(),
        t.moving_time(),
    );
    prop_assert!(
        close(total.aw, want),
        "aw: planned {} resampled {want}",
        total.aw
    );
    prop_assert!(
        close(total.peak_lat, d.peak_lat),
        "peak lateral: planned {} resampled {}",
        total.peak_lat,
        d.peak_lat
    );
    prop_assert!(
        close(total.peak_long, d.peak_long),
        "peak longitudinal: planned {} resampled {}",
        total.peak_long,
        d.peak_long
    );
    Ok(())
}

/// Chord lengths: ordinary, 1 mm, short, and 1e4 m.
fn chord() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => 3.0..25.0f64,
        1 => Just(1e-3),
        1 => 0.05..1.0f64,
        1 => 2e3..1e4f64,
    ]
}

/// Heading changes: gentle, hairpins (~ +-0.8 pi to 0.95 pi) and kinks (up to +-2.5 rad).
fn turn() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1.5..1.5f64,
        1 => (2.5..3.0f64, any::<bool>()).prop_map(|(t, s)| if s { t } else { -t }),
        1 => -2.5..2.5f64,
    ]
}

/// Chord direction off the mean heading: aligned, skewed (kinks), or straight ahead of the
/// start heading while the end heading reverses (near-cusps: offset = -turn / 2).
fn legs() -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    let leg = (
        chord(),
        turn(),
        prop_oneof![3 => -0.2..0.2f64, 1 => -1.2..1.2f64, 1 => Just(f64::NAN)],
    );
    prop::collection::vec(leg, 1..6)
}

fn waypoints(h0: f64, legs: &[(f64, f64, f64)]) -> Vec<Pose<f64>> {
    let mut w = vec![Pose::new(0.0, 0.0, h0)];
    for &(len, turn, skew) in legs {
        let last = *w.last().unwrap();
        // NaN skew marks a near-cusp: the chord along the start heading.
        let dir = if skew.is_nan() {
            last.theta
        } else {
            last.theta + 0.5 * turn + skew
        };
        w.push(Pose::new(
            last.x + len * dir.cos(),
            last.y + len * dir.sin(),
            cybercar::wrap_angle(last.theta + turn),
        ));
    }
    w
}

fn runner(cases: u32) -> TestRunner {
    let config = Config {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(cases),
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &[11; 32]))
}

/// The default limits, and the loosest steering the options allow (1.5 rad on a 0.1 m
/// wheelbase: curvature up to 141 1/m).
fn configs(objective: Objective) -> [PlannerConfig; 2] {
    let base = PlannerConfig {
        objective,
        ..PlannerConfig::default()
    };
    [
        base,
        PlannerConfig {
            steering_max: 1.5,
            wheelbase: 0.1,
            ..base
        },
    ]
}

fn planned_figures_match_the_resampled_trajectory(objective: Objective, cases: u32) {
    let accepted = std::cell::Cell::new(0u32);
    let refined = std::cell::Cell::new(0u32);
    runner(cases)
        .run(&(-3.0..3.0f64, legs()), |(h0, legs)| {
            let w = waypoints(h0, &legs);
            for cfg in configs(objective) {
                match plan(&w, &cfg) {
                    Ok(t) => {
                        accepted.set(accepted.get() + 1);
                        refined.set(refined.get() + refined_pieces(&t));
                        check(&t)?;
                    }
                    Err(
                        PlanError::HeadingReversal { .. }
                        | PlanError::SteeringLimit { .. }
                        | PlanError::Uncomfortable { .. }
                        | PlanError::CoincidentWaypoints { .. },
                    ) => {}
                    Err(e) => return Err(TestCaseError::fail(format!("{e:?}"))),
                }
            }
            Ok(())
        })
        .unwrap();
    // The generators reach the planner's acceptance and its subdivided quadrature.
    println!(
        "{}: {} plans accepted, {} pieces subdivided",
        objective.name(),
        accepted.get(),
        refined.get()
    );
    assert!(accepted.get() > 0);
}

/// Profile pieces the planner's quadrature subdivides, recomputed for every segment of `t`.
fn refined_pieces(t: &Trajectory<f64>) -> u32 {
    t.segments()
        .iter()
        .zip(t.path().segments())
        .map(|(s, p)| cybercar::comfort::segment_integrals(&p.curve, &s.profile).refined_pieces)
        .sum()
}

#[test]
fn paper_loop_figures_are_the_trajectorys() {
    planned_figures_match_the_resampled_trajectory(Objective::Paper, 48);
}

#[test]
fn min_time_figures_are_the_trajectorys() {
    planned_figures_match_the_resampled_trajectory(Objective::MinTime, 24);
}

#[test]
fn peaks_only_figures_are_the_trajectorys() {
    planned_figures_match_the_resampled_trajectory(Objective::PeaksOnly, 24);
}

#[test]
fn built_in_paths_need_no_subdivision_and_match_their_resampling() {
    // Every built-in path as a route: its stops and its legs driven backwards included.
    for name in cybercar::sim::paths::builtin_path_names() {
        let w = cybercar::sim::paths::builtin_waypoints(name).unwrap();
        for objective in [Objective::Paper, Objective::MinTime, Objective::PeaksOnly] {
            let cfg = PlannerConfig {
                objective,
                ..PlannerConfig::default()
            };
            let t = cybercar::planner::route::plan_route::<f64>(&w, &cfg)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(refined_pieces(&t), 0, "{name} {}", objective.name());
            check(&t).unwrap_or_else(|e| panic!("{name} {}: {e}", objective.name()));
        }
    }
}

#[test]
fn a_near_cusp_is_subdivided_and_it_and_a_hairpin_match_their_resampling() {
    use std::f64::consts::PI;
    let cases = [
        // Straight ahead into an end heading of 0.85 pi: a near-cusp (peak curvature ~ 100 1/m).
        (
            "near-cusp",
            vec![
                Pose::new(0.0, 0.0, 0.0),
                Pose::new(10.0, 0.0, 0.0),
                Pose::new(12.0, 0.0, 0.85 * PI),
            ],
        ),
        // A hairpin: 0.95 pi over 1.5 m across.
        (
            "hairpin",
            vec![
                Pose::new(0.0, 0.0, 0.0),
                Pose::new(10.0, 0.0, 0.0),
                Pose::new(10.2, 1.5, 0.95 * PI),
            ],
        ),
    ];
    for (name, w) in &cases {
        // The default steering limit refuses both.
        assert!(
            matches!(
                plan(w, &PlannerConfig::default()),
                Err(PlanError::SteeringLimit { segment: 1, .. })
            ),
            "{name}"
        );
        for objective in [Objective::Paper, Objective::MinTime, Objective::PeaksOnly] {
            let cfg = configs(objective)[1];
            let t = plan(w, &cfg).unwrap_or_else(|e| panic!("{name} {}: {e}", objective.name()));
            if *name == "near-cusp" {
                assert!(refined_pieces(&t) > 0, "{name} {}", objective.name());
            }
            check(&t).unwrap_or_else(|e| panic!("{name} {}: {e}", objective.name()));
        }
    }
}
