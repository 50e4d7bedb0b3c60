//! Nothing panics and nothing is NaN: seeded random scenario parameters (initial poses far off
//! the path, any heading, noise, gains, limits, loads, disturbances) either build and run with
//! finite logs and metrics, or are rejected with a typed error. proptest prints the failing case.
//! Enough cases must run (not be rejected) for the property to mean something.

use cybercar_sim::plan::Plan;
use cybercar_sim::plants::agv::Wheel;
use cybercar_sim::runner::Simulation;
use cybercar_sim::scenario::{
    ControllerSpec, DisturbanceKind, DisturbanceSpec, LoadChange, PoseSpec,
};
use cybercar_sim::{RunLog, Scenario};
use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use std::cell::Cell;

/// Runs `sc`; Ok(false) when the plan or simulation rejects it with a typed error (allowed), Ok(true)
/// when it ran and every logged value and every metric that applies is finite.
fn check(sc: &Scenario) -> Result<bool, TestCaseError> {
    let plan = match Plan::for_scenario(sc) {
        Ok(p) => p,
        Err(_) => return Ok(false),
    };
    let mut sim = match Simulation::new(sc, plan.as_ref()) {
        Ok(s) => s,
        Err(_) => return Ok(false),
    };
    while sim.step() {}
    let log: RunLog = sim.finish();
    for ch in &log.channels {
        for (f, col) in ch.fields.iter().zip(&ch.data) {
            prop_assert!(
                col.iter().all(|v| v.is_finite()),
                "{} {}: non-finite",
                ch.topic,
                f
            );
            prop_assert_eq!(col.len(), log.time.len());
        }
    }
    // A metric that applies is a finite number, never null.
    let mut applies = vec![];
    if sc.car.is_some() {
        applies.extend([
            "max_lateral_error_m",
            "rms_lateral_error_m",
            "max_angular_error_rad",
            "overall_rms_accel_m_s2",
            "chattering_index_steering_rad_s",
            "peak_steering_command_rad",
        ]);
    } else {
        applies.extend(["chattering_index_torque_nm_s", "peak_torque_command_nm"]);
        if plan.is_some() {
            // The cascade is judged on the trajectory, not on Soysal's v / phi references.
            applies.extend(["max_lateral_error_m", "rms_lateral_error_m"]);
        } else {
            applies.extend([
                "rms_velocity_error_m_s",
                "rms_direction_error_rad",
                "max_velocity_error_m_s",
                "max_direction_error_rad",
            ]);
        }
    }
    for key in applies {
        let v = log.metrics[key];
        prop_assert!(v.is_some_and(f64::is_finite), "{}: {:?}", key, v);
    }
    Ok(true)
}

/// Cases per property.
const CASES: u32 = 24;

/// Most parameter ranges lie inside the valid domain (only edges such as a zero gain may be
/// rejected), so at least half the cases must run: otherwise the property mostly tests rejection
/// and says nothing about finite runs.
const MIN_ACCEPTED: usize = CASES as usize / 2;

fn runner() -> TestRunner {
    TestRunner::new(ProptestConfig {
        cases: CASES,
        ..ProptestConfig::default()
    })
}

#[test]
fn car_runs_stay_finite() {
    let accepted = Cell::new(0usize);
    let strategy = (
        0usize..4,
        (-10.0f64..60.0, -10.0f64..60.0, -4.0f64..4.0),
        0.0f64..1.0,
        (0.0f64..5.0, 0.0f64..5.0),
        0.05f64..1.5,
        any::<u64>(),
    );
    let result = runner().run(
        &strategy,
        |(case, (x, y, theta), variance, (k, p), limit, seed)| {
            let name = ["solea-a", "solea-d", "solea-f", "solea-g"][case];
            let mut sc = Scenario::builtin(name).unwrap();
            sc.duration_s = Some(4.0);
            sc.seed = seed;
            sc.initial_pose = Some(PoseSpec { x, y, theta });
            sc.noise.variance = variance;
            // The lateral slope, the reaching gains p and the steering limit (the actuator's and
            // the controller's) of each law.
            match &mut sc.controller {
                ControllerSpec::TrackingSmc(c) => {
                    (c.k2, c.gains1.p, c.gains2.p) = (k, p, p);
                    c.limits.steering_max = limit;
                }
                ControllerSpec::PathFollowingSmc(c) => {
                    (c.k, c.gains.p) = (k, p);
                    c.limits.steering_max = limit;
                }
                ControllerSpec::PolarSmc(c) => {
                    (c.gains1.p, c.gains2.p) = (p, p);
                    c.limits.steering_max = limit;
                }
                other => panic!("{} is not a car law", other.kind()),
            }
            sc.car.as_mut().unwrap().steering_limit_rad = limit;
            if check(&sc)? {
                accepted.set(accepted.get() + 1);
            }
            Ok(())
        },
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    let n = accepted.get();
    assert!(n >= MIN_ACCEPTED, "only {n} of {CASES} cases ran");
}

#[test]
fn agv_runs_stay_finite() {
    let accepted = Cell::new(0usize);
    let strategy = (
        any::<bool>(),
        1.0f64..200.0,
        -50.0f64..50.0,
        0.01f64..5.0,
        any::<bool>(),
        // Reaching gain D: the laws need period * D / rho in (0, 2), i.e. D < 10 with the 10 ms
        // period and rho = 0.05; up to 12 keeps a sixth of the cases on that rejection (D up to 50
        // rejected four cases in five, leaving the finite-run property barely tested).
        0.1f64..12.0,
        any::<bool>(),
    );
    let result = runner().run(
        &strategy,
        |(cascade, mass, torque, limit, quantise, d, switching)| {
            let mut sc = Scenario::builtin(if cascade {
                "agv-cascade"
            } else {
                "soysal-fig7"
            })
            .unwrap();
            sc.duration_s = Some(8.0);
            match &mut sc.controller {
                ControllerSpec::Cmsmc(c) => {
                    c.d = [d, d];
                    if switching {
                        sc.controller = ControllerSpec::SwitchingSmc(*c);
                    }
                }
                ControllerSpec::Cascade(c) => c.inner.d = [d, d],
                other => panic!("{} is not an AGV law", other.kind()),
            }
            let agv = sc.agv.as_mut().unwrap();
            agv.mass_kg = mass;
            agv.torque_limit_nm = limit;
            agv.quantise = quantise;
            sc.disturbances = vec![DisturbanceSpec {
                kind: DisturbanceKind::Pulse,
                start_s: 2.0,
                duration_s: 0.5,
                torque_nm: torque,
                wheel: Wheel::Left,
            }];
            sc.loads = vec![LoadChange {
                time_s: 3.0,
                mass_kg: mass * 2.0,
            }];
            if check(&sc)? {
                accepted.set(accepted.get() + 1);
            }
            Ok(())
        },
    );
    if let Err(e) = result {
        panic!("{e}");
    }
    let n = accepted.get();
    assert!(n >= MIN_ACCEPTED, "only {n} of {CASES} cases ran");
}

/// The parameter an `InvalidParameter` error names (panics on anything else).
fn invalid_name(r: Result<Simulation<'_>, cybercar_sim::SimError>) -> String {
    match r {
        Err(cybercar_sim::SimError::InvalidParameter { name, .. }) => name,
        Err(e) => panic!("expected InvalidParameter, got {e}"),
        Ok(_) => panic!("expected InvalidParameter, got a simulation"),
    }
}

#[test]
fn tiny_period_with_default_duration_is_rejected_not_aborted() {
    // No duration_s: the default AGV duration (15 s) over 1e-12 s is 1.5e13 steps.
    let mut sc = Scenario::builtin("soysal-fig5").unwrap();
    sc.duration_s = None;
    sc.period_s = 1e-12;
    assert_eq!(invalid_name(Simulation::new(&sc, None)), "period_s");
    // A car scenario's default duration comes from its plan.
    let mut sc = Scenario::builtin("solea-a").unwrap();
    sc.duration_s = None;
    let plan = Plan::for_scenario(&sc).unwrap();
    sc.period_s = 1e-12;
    assert_eq!(
        invalid_name(Simulation::new(&sc, plan.as_ref())),
        "period_s"
    );
}

#[test]
fn too_many_steps_or_logged_values_name_duration_s() {
    let mut sc = Scenario::builtin("soysal-fig5").unwrap();
    sc.period_s = 1e-3;
    // 1e5 s at 1 ms: 1e8 steps, over MAX_STEPS.
    sc.duration_s = Some(1e5);
    assert_eq!(invalid_name(Simulation::new(&sc, None)), "duration_s");
    // 1e4 s at 1 ms: 1e7 steps (allowed), but 1e7 samples x ~35 columns exceed MAX_LOG_VALUES.
    sc.duration_s = Some(1e4);
    sc.log_decimation = 1;
    assert_eq!(invalid_name(Simulation::new(&sc, None)), "duration_s");
}
