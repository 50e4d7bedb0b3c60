//! Nothing panics and nothing is NaN: seeded random scenario parameters (initial poses far off
//! the path, any heading, noise, gains, limits, loads, disturbances) either build and run with
//! finite logs and metrics, or are rejected with a typed error. proptest prints the failing case.

use cybercar_sim::plan::Plan;
use cybercar_sim::plants::agv::Wheel;
use cybercar_sim::runner::Simulation;
use cybercar_sim::scenario::{
    ControllerKind, DisturbanceKind, DisturbanceSpec, LoadChange, PoseSpec,
};
use cybercar_sim::{RunLog, Scenario};
use proptest::prelude::*;

fn check(sc: &Scenario) -> Result<(), TestCaseError> {
    let plan = match Plan::for_scenario(sc) {
        Ok(p) => p,
        Err(_) => return Ok(()),
    };
    let mut sim = match Simulation::new(sc, plan.as_ref()) {
        Ok(s) => s,
        Err(_) => return Ok(()),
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
    // A metric that applies is a number: the error rows of a car run are never null.
    if sc.car.is_some() {
        prop_assert!(log.metrics["max_lateral_error_m"].is_some());
        prop_assert!(log.metrics["overall_rms_accel_m_s2"].is_some());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn car_runs_stay_finite(
        case in 0usize..4,
        x in -10.0f64..60.0, y in -10.0f64..60.0, theta in -4.0f64..4.0,
        variance in 0.0f64..1.0,
        k in 0.0f64..5.0, p in 0.0f64..5.0,
        limit in 0.05f64..1.5,
        seed in any::<u64>(),
    ) {
        let name = ["solea-a", "solea-d", "solea-f", "solea-g"][case];
        let mut sc = Scenario::builtin(name).unwrap();
        sc.duration_s = Some(4.0);
        sc.seed = seed;
        sc.initial_pose = Some(PoseSpec { x, y, theta });
        sc.noise.variance = variance;
        sc.controller.k2 = k;
        sc.controller.p1 = p;
        sc.controller.p2 = p;
        sc.car.as_mut().unwrap().steering_limit_rad = limit;
        check(&sc)?;
    }

    #[test]
    fn agv_runs_stay_finite(
        cascade in any::<bool>(),
        mass in 1.0f64..200.0,
        torque in -50.0f64..50.0,
        limit in 0.01f64..5.0,
        quantise in any::<bool>(),
        d in 0.1f64..50.0,
        switching in any::<bool>(),
    ) {
        let mut sc = Scenario::builtin(if cascade { "agv-cascade" } else { "soysal-fig7" }).unwrap();
        sc.duration_s = Some(8.0);
        if switching && !cascade {
            sc.controller.kind = ControllerKind::SwitchingSmc;
        }
        let agv = sc.agv.as_mut().unwrap();
        agv.mass_kg = mass;
        agv.torque_limit_nm = limit;
        agv.quantise = quantise;
        sc.controller.d = [d, d];
        sc.disturbances = vec![DisturbanceSpec {
            kind: DisturbanceKind::Pulse,
            start_s: 2.0,
            duration_s: 0.5,
            torque_nm: torque,
            wheel: Wheel::Left,
        }];
        sc.loads = vec![LoadChange { time_s: 3.0, mass_kg: mass * 2.0 }];
        check(&sc)?;
    }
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
