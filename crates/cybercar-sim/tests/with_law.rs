//! A law of the caller's in the simulator: `Simulation::with_law` / `with_agv_law` run the same
//! loop as `run`, so the built-in laws passed in as values give `run`'s metrics to the bit.

use cybercar_sim::compare::{self, Case, ComparePath};
use cybercar_sim::laws::{AgvContext, AgvLaw, AgvLawInput, CarCommand, CarLaw, CarLawInput};
use cybercar_sim::plan::Plan;
use cybercar_sim::runner::{self, car_context, Simulation};
use cybercar_sim::scenario::builtin_names;
use cybercar_sim::{RunLog, Scenario, SimError};

/// A user type around a built-in law: only the trait's required methods, so the loop sees a law
/// of the caller's, not the registry's.
#[derive(Debug)]
struct Delegate<L>(L);

impl CarLaw for Delegate<Box<dyn CarLaw + '_>> {
    fn term_names(&self) -> Vec<String> {
        self.0.term_names()
    }
    fn step(
        &mut self,
        input: &mut CarLawInput<'_, '_, '_>,
        terms: Option<&mut [f64]>,
    ) -> CarCommand {
        self.0.step(input, terms)
    }
    fn metric_frame(&self) -> cybercar_sim::laws::MetricFrame {
        self.0.metric_frame()
    }
    fn reverses(&self) -> bool {
        self.0.reverses()
    }
}

impl AgvLaw for Delegate<Box<dyn AgvLaw>> {
    fn term_names(&self) -> Vec<String> {
        self.0.term_names()
    }
    fn step(
        &mut self,
        input: &mut AgvLawInput<'_, '_, '_, '_>,
        terms: Option<&mut [f64]>,
    ) -> cybercar_sim::laws::AgvCommand {
        self.0.step(input, terms)
    }
}

/// `sc` run with its own `[controller]` built by hand and passed in as a value.
fn run_wrapped(sc: &Scenario) -> Result<RunLog, SimError> {
    let plan = Plan::for_scenario(sc)?;
    let sim = if sc.car.is_some() {
        let law = sc.controller.car_law(&car_context(sc, plan.as_ref())?)?;
        Simulation::with_law(sc, plan.as_ref(), Box::new(Delegate(law)))?
    } else {
        let agv = sc.agv.expect("an AGV scenario has [agv]");
        let law = sc.controller.agv_law(&AgvContext {
            agv: &agv,
            reference: sc.reference.as_ref(),
            planned: plan.is_some(),
            period_s: sc.period_s,
        })?;
        Simulation::with_agv_law(sc, plan.as_ref(), Box::new(Delegate(law)))?
    };
    sim.run_to_end()
}

#[test]
fn every_builtin_law_passed_as_a_value_gives_runs_metrics_and_log_to_the_bit() {
    let mut checked = 0;
    for name in builtin_names() {
        let sc = Scenario::builtin(name).unwrap();
        let want = runner::run(&sc).unwrap();
        let got = run_wrapped(&sc).unwrap();
        assert_eq!(got.metrics.len(), want.metrics.len(), "{name}");
        for (k, v) in &want.metrics {
            // Bit-identical: the same loop, the same arithmetic, in the same order.
            assert_eq!(
                got.metrics[k].map(f64::to_bits),
                v.map(f64::to_bits),
                "{name} {k}"
            );
        }
        assert_eq!(got.time, want.time, "{name}");
        for (a, b) in got.channels.iter().zip(&want.channels) {
            assert_eq!((&a.topic, &a.fields), (&b.topic, &b.fields), "{name}");
            assert_eq!(a.data, b.data, "{name} {}", a.topic);
        }
        checked += 1;
    }
    assert!(checked >= 10, "{checked} built-in scenarios");
}

/// Drives straight at the planned speed: a law with no terms.
#[derive(Debug)]
struct Straight;

impl CarLaw for Straight {
    fn term_names(&self) -> Vec<String> {
        Vec::new()
    }
    fn step(&mut self, input: &mut CarLawInput<'_, '_, '_>, _: Option<&mut [f64]>) -> CarCommand {
        CarCommand {
            steering: 0.0,
            speed: input.reference.motion().0,
        }
    }
}

#[test]
fn a_car_law_for_an_agv_scenario_is_an_error_naming_the_controller() {
    let sc = Scenario::builtin("soysal-fig5").unwrap();
    let e = runner::run_with_law(&sc, Box::new(Straight))
        .unwrap_err()
        .to_string();
    assert!(e.contains("controller") && e.contains("AGV"), "{e}");
}

#[test]
fn a_users_law_in_the_trajectory_frame_runs_on_a_path_following_scenario() {
    // solea-d's kind reports the rear axle's error; a law measured against the trajectory
    // reports the trajectory's errors instead, and the run is checked for those.
    let sc = Scenario::builtin("solea-d").unwrap();
    let log = runner::run_with_law(&sc, Box::new(Straight)).unwrap();
    assert!(log.metrics["max_longitudinal_error_m"].is_some());
    // Straight ahead on a curved path: metres off, not the SMC's centimetres.
    assert!(log.metrics["max_lateral_error_m"].unwrap() > 1.0);
}

#[test]
fn a_comparison_row_of_a_users_law_equals_the_kinds_row_for_the_same_law() {
    let path = ComparePath::from_arg("solea").unwrap();
    for case in [Case::A, Case::C] {
        let sc = compare::scenario("tracking-smc", &path, case, 1).unwrap();
        let want = compare::run_metrics(&sc, 1).unwrap();
        let plan = Plan::for_scenario(&sc).unwrap();
        let law = sc
            .controller
            .car_law(&car_context(&sc, plan.as_ref()).unwrap())
            .unwrap();
        let got = compare::run_metrics_with_law(&sc, 1, Box::new(Delegate(law))).unwrap();
        assert_eq!(got, want, "{case:?}");
    }
}

#[test]
fn an_agv_law_for_a_car_scenario_is_an_error_naming_the_controller() {
    let agv = Scenario::builtin("soysal-fig5").unwrap();
    let cfg = agv.agv.unwrap();
    let law = agv
        .controller
        .agv_law(&AgvContext {
            agv: &cfg,
            reference: agv.reference.as_ref(),
            planned: false,
            period_s: agv.period_s,
        })
        .unwrap();
    let car = Scenario::builtin("solea-a").unwrap();
    let e = runner::run_with_agv_law(&car, law).unwrap_err().to_string();
    assert!(
        e.contains("controller") && e.contains("car scenario"),
        "{e}"
    );
}

#[test]
fn stepping_by_hand_reads_the_true_state_and_the_metrics_so_far() {
    let sc = Scenario::builtin("solea-a").unwrap();
    let plan = Plan::for_scenario(&sc).unwrap();
    let law = sc
        .controller
        .car_law(&car_context(&sc, plan.as_ref()).unwrap())
        .unwrap();
    let mut sim = Simulation::with_law(&sc, plan.as_ref(), law).unwrap();
    let start = sim.car_state().unwrap();
    // On the trajectory's start at its planned speed (the scenario has no initial pose error).
    let r0 = plan.as_ref().unwrap().sample(0.0);
    assert_eq!(
        (start.pose, start.speed, start.steering),
        (r0.pose, r0.v, 0.0)
    );
    for _ in 0..1000 {
        assert!(sim.step());
    }
    assert_eq!(sim.steps_taken(), 1000);
    assert_eq!(sim.time(), 1000.0 * sc.period_s);
    let so_far = sim.metrics();
    while sim.step() {}
    let at_end = sim.metrics();
    let log = sim.finish_checked().unwrap();
    assert_eq!(at_end, log.metrics);
    assert_ne!(so_far, at_end);
    assert_eq!(log.metrics, runner::run(&sc).unwrap().metrics);
}
