//! Simulator benchmarks: one closed-loop step (controller + plant + noise + metrics + log) and the
//! whole solea-a run at 1 kHz.
// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]
use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use cybercar::sim::plan::Plan;
use cybercar::sim::runner::{self, Simulation};
use cybercar::sim::Scenario;

fn closed_loop_step(c: &mut Criterion) {
    // Case C: the tracking SMC with the input noise on, i.e. every part of a step.
    let sc = Scenario::builtin("solea-c").expect("built-in");
    let plan = Plan::for_scenario(&sc).expect("plans").expect("has a path");
    c.bench_function("closed_loop_step_solea_c", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut left = iters;
            while left > 0 {
                let mut sim = Simulation::new(&sc, Some(&plan)).expect("builds");
                // Start timing 10 s in, where the car is moving and turning.
                for _ in 0..10_000 {
                    sim.step();
                }
                let n = left.min(100_000);
                let t0 = Instant::now();
                for _ in 0..n {
                    black_box(sim.step());
                }
                total += t0.elapsed();
                left -= n;
            }
            total
        })
    });
}

fn whole_run(c: &mut Criterion) {
    let sc = Scenario::builtin("solea-a").expect("built-in");
    let mut g = c.benchmark_group("whole_run");
    g.sample_size(10);
    g.bench_function("solea_a_1khz", |b| {
        b.iter(|| black_box(runner::run(&sc).expect("runs")))
    });
    g.finish();
}

criterion_group!(benches, closed_loop_step, whole_run);
criterion_main!(benches);
