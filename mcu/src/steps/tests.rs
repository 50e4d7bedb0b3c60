use super::*;
use crate::reads::CarIn;

/// The example situation every step's generated test runs: the benches' mid-trajectory one (a
/// car 3 cm off a gently curving path at 1.2 m/s), field by field of every input wire; the AGV's
/// states follow the car's speed, turn rate and heading.
pub(crate) fn example(field: &str) -> f64 {
    match field {
        "ref_t" | "t" => 12.0,
        "ref_s" => 10.0,
        "ref_x" => 20.0,
        "ref_y" => 7.5,
        "ref_theta" | "ref_phi" => 0.3,
        "ref_v" => 1.2,
        "ref_w" | "ref_phi_dot" | "state_turn_rate" => 0.12,
        "ref_curvature" | "foot_curvature" | "goal_curvature" | "point_curvature" => 0.1,
        "ref_accel_long" | "accel" | "ref_rate_v" => 0.1,
        "ref_accel_lat" => 0.144,
        "ref_w_dot" => 0.01,
        "foot_x" | "point_x" => 19.98,
        "foot_y" | "point_y" => 7.50,
        "foot_theta" | "point_theta" => 0.305,
        "foot_s" | "point_s" => 9.97,
        "goal_x" => 20.73,
        "goal_y" => 7.74,
        "goal_theta" => 0.38,
        "goal_s" => 10.71,
        "x" => 19.97,
        "y" => 7.53,
        "theta" | "phi" => 0.31,
        "speed" | "state_speed" | "v" => 1.19,
        "phi_dot" => 0.11,
        "steering" | "state_steering" => 0.2,
        "dt" => 0.01,
        "u_prev_r" => 0.5,
        "u_prev_l" => 0.4,
        "eps_prev_v" => 0.01,
        "eps_prev_phi" => 0.06,
        "ref_rate_phi" => 0.61,
        "drift_v" => -2.975,
        "drift_phi" => 0.33,
        _ => panic!("no example value for the input field {field}"),
    }
}

#[test]
fn steps_are_named_once_and_every_law_has_its_steps() {
    let names = steps()
        .map(|s| s.name)
        .collect::<std::collections::BTreeSet<_>>();
    assert_eq!(names.len(), steps().count(), "a step is listed twice");
    // Every registry line but the one that reads the planned trajectory has a step, named after
    // it: the registry's kind in snake case.
    macro_rules! lines {
        ($($(#[$d:meta])* $v:ident $kind:literal $variant:ident($law:ident, $cfg:ident) via $via:ident, reverses $reverses:literal;)*) => {
            [$(($kind, stringify!($via))),*]
        };
    }
    for (kind, via) in cybercar_core::for_each_law!(lines) {
        let of_law = steps().filter(|s| s.law == kind).collect::<Vec<_>>();
        if via == "agv_trajectory" {
            assert!(of_law.is_empty(), "{kind}");
            continue;
        }
        assert!(!of_law.is_empty(), "{kind} has no step");
        for s in of_law {
            assert!(s.name.starts_with(&kind.replace('-', "_")), "{}", s.name);
            assert!(s.name.ends_with(s.scalar), "{}", s.name);
        }
    }
}

#[test]
fn every_f32_step_but_the_switching_law_has_a_budget() {
    // The measured budgets; the switching law is measured for the chattering comparison only.
    for s in steps().filter(|s| s.scalar == "f32") {
        assert_eq!(s.budget.is_none(), s.law == "switching-smc", "{}", s.name);
    }
    assert_eq!(tracking_smc_f32::INFO.budget, Some(1500));
    assert_eq!(tracking_smc_fix::INFO.budget, Some(6000));
    assert_eq!(tracking_smc_f32::INFO.text_limit, Some(6 * 1024));
    assert_eq!(path_following_smc_eq35_f32::INFO.budget, Some(2000));
    assert_eq!(polar_smc_f32::INFO.budget, Some(2000));
    assert_eq!(cmsmc_f32::INFO.budget, Some(250));
    assert_eq!(trajectory_sample_f32::INFO.budget, Some(500));
}

#[test]
fn outputs_are_the_declared_terms() {
    let names = |t: &[Term]| t.iter().map(|t| t.name).collect::<Vec<_>>();
    assert_eq!(
        names(tracking_smc_f32::INFO.outputs),
        names(<TrackingOutput<f32> as LawOutput<f32>>::TERMS)
    );
    assert_eq!(names(tracking_smc_fix::INFO.outputs)[15], "steering");
    // One wire scalar per term: 4 bytes in f32, 8 in Fix (Q31.32 bits).
    assert_eq!(
        core::mem::size_of::<tracking_smc_fix::Out>(),
        8 * tracking_smc_fix::TERMS.len()
    );
    assert_eq!(
        core::mem::size_of::<cmsmc_f32::Out>(),
        4 * cmsmc_f32::TERMS.len()
    );
    assert_eq!(
        core::mem::size_of::<tracking_smc_f32::In>(),
        4 * tracking_smc_f32::INFO
            .inputs
            .split(',')
            .filter(|f| !f.is_empty())
            .count()
    );
}

#[test]
fn look_ahead_is_the_control_points() {
    assert_eq!((path_following_smc_eq34_f32::INFO.look_ahead)(), 0.0);
    assert_eq!((path_following_smc_eq35_fix::INFO.look_ahead)(), 1.5);
    assert_eq!((tracking_smc_f32::INFO.look_ahead)(), 0.0);
}

#[test]
fn flash_trajectory_samples_like_the_planned_one() {
    use cybercar_core::example::SOLEA_NUNES_2006;
    use cybercar_core::planner::{plan, PlannerConfig};
    let traj = plan(&SOLEA_NUNES_2006, &PlannerConfig::default())
        .expect("Solea plans")
        .cast::<f32>();
    assert_eq!(crate::solea::TRAJECTORY.duration(), traj.duration());
    let mut ctrl = trajectory_sample_f32::init().expect("no configuration");
    let terms = trajectory_sample_f32::TERMS;
    for k in 0..=200 {
        // Across the whole duration and past both ends, bit for bit.
        let t = traj.duration() * (k as f32 / 190.0) - 1.0;
        let mut out = trajectory_sample_f32::Out::default();
        trajectory_sample_f32::run(&mut ctrl, &crate::reads::SampleIn { t }, &mut out);
        let r = traj.sample(t);
        let get = |n| out.get(terms, n).expect("a sample term");
        assert_eq!(
            ["s", "x", "y", "theta", "v", "w", "curvature", "steering"].map(get),
            [
                r.s,
                r.pose.x,
                r.pose.y,
                r.pose.theta,
                r.v,
                r.w,
                r.curvature,
                r.steering
            ],
            "t = {t}"
        );
    }
}

#[test]
fn tracking_step_on_the_bench_input_matches_the_core() {
    // The benches' mid-trajectory situation: the harness gives the core's step exactly.
    let input = CarIn::<f32>::from_fn(|f| example(f) as f32);
    let mut out = tracking_smc_f32::Out::default();
    let mut ctrl = tracking_smc_f32::init().expect("the paper's config");
    tracking_smc_f32::run(&mut ctrl, &input, &mut out);
    let mut smc = TrackingSmc::<f32>::new(&TrackingConfig::default()).expect("default config");
    smc.state = TrackingState {
        speed: 1.19,
        initialized: true,
    };
    let (car, dt) = crate::reads::reference::input::<f32, TrackingSmc<f32>>(&input);
    assert_eq!(dt, 0.01);
    let core = smc.step(&car, dt);
    let terms = tracking_smc_f32::TERMS;
    assert_eq!(out.get(terms, "steering"), Some(core.steering));
    assert_eq!(out.get(terms, "speed"), Some(core.speed));
    assert_eq!(out.get(terms, "s2"), Some(core.s2));
    assert_eq!(out.get(terms, "guarded"), Some(0.0));
}
