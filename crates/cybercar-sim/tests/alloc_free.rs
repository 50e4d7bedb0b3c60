//! The step loop allocates nothing: `stats_alloc` counts the allocations made while every built-in
//! scenario steps. (One test in this binary, so no other test thread allocates meanwhile.)

use std::alloc::System;

use cybercar_sim::plan::Plan;
use cybercar_sim::runner::Simulation;
use cybercar_sim::scenario::{builtin_names, Scenario};
use stats_alloc::{Region, StatsAlloc, INSTRUMENTED_SYSTEM};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

#[test]
fn every_builtin_steps_without_allocating() {
    for name in builtin_names() {
        let mut sc = Scenario::builtin(name).unwrap();
        // 3 s of each (AGV 300 steps, cars 3000): past start-up and many log samples.
        sc.duration_s = Some(3.0);
        let plan = Plan::for_scenario(&sc).unwrap();
        let mut sim = Simulation::new(&sc, plan.as_ref()).unwrap();
        let region = Region::new(GLOBAL);
        let mut steps = 0u32;
        while sim.step() {
            steps += 1;
        }
        let change = region.change();
        assert_eq!(
            change.allocations + change.reallocations,
            0,
            "{name}: allocations during {steps} steps: {change:?}"
        );
        assert!(steps >= 300, "{name}: only {steps} steps");
    }
}
