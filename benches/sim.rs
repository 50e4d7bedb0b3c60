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

fn parts(c: &mut Criterion) {
    // The parts of one step, to see where its time goes.
    let sc = Scenario::builtin("solea-c").expect("built-in");
    let plan = Plan::for_scenario(&sc).expect("plans").expect("has a path");
    let mut g = c.benchmark_group("step_parts");
    let mut t = 20.0;
    g.bench_function("reference_sample", |b| {
        b.iter(|| {
            t = if t > 120.0 { 20.0 } else { t + 1e-3 };
            black_box(plan.sample(black_box(t)))
        })
    });
    let car = sc.car.expect("car");
    let mut plant =
        cybercar::sim::plants::bicycle::Bicycle::new(2.0, car.actuators(), 1e-3, 1).expect("plant");
    plant.reset(plan.sample(20.0).pose, 1.0, 0.0);
    let mut k = 0u32;
    g.bench_function("bicycle_step", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            plant.step(black_box(0.3 * ((k % 100) as f64 * 0.01)), black_box(1.0));
        })
    });
    let mut noise = cybercar::sim::noise::InputNoise::new(&sc.noise, 1e-3, 1).expect("noise");
    g.bench_function("noise_sample", |b| b.iter(|| black_box(noise.sample())));
    g.finish();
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

criterion_group!(benches, closed_loop_step, parts, whole_run);
criterion_main!(benches);
