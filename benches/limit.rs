//! The closed loop against the limit on this machine (`bare_smc_step`), all in one bench run so
//! the ratios mean something on a loaded machine.
//!
//! - `bare_smc_step`: the reference for the limit, an SMC-like step written out by hand: read a
//!   precomputed reference, the error transform (one sin/cos), the two sliding surfaces with a
//!   saturation, the commands (one atan), a first-order actuator and a kinematic bicycle (one tan,
//!   one sin/cos), Euler. No project code.
//! - `closed_loop_step_solea_c` / `_solea_d`: one `Simulation::step` (reference, law, noise,
//!   bicycle with actuators, metric projections, metrics, log), 10 s into the run.
//! - `closest_point_update` (warm start) and `closest_point_update_scan` (the local scan it
//!   is compared with), a query 5 mm further each call, weaving 0.5 m about the path.
//! - `reference_sample_random` / `_cursor`: the trajectory sampled at 1 kHz;
//!   `reference_sample_incremental` / `_for_control_cursor`: what a control law reads (no
//!   steering angle), stepped by the incremental reference and by the cursor.
//! - `whole_run_solea_a` / `_solea_d`, `table4_seven_cases_serial` (CPU time of the seven), and
//!   `seeded_run_solea_c_10s` (one seed run alone: runs per second = 1 / its time) and
//!   `_shared` (one seed as `cybercar sweep` runs it: the plan and the reference table shared).
// criterion_group! generates an undocumented pub fn.
#![allow(missing_docs)]
use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use cybercar::core::trajectory::{SampledReference, MAX_TABLE_BYTES};
use cybercar::sim::plan::Plan;
use cybercar::sim::runner::{self, Simulation};
use cybercar::sim::Scenario;

/// The hand-written SMC-like loop: state of the plant and gains.
struct Bare {
    x: f64,
    y: f64,
    th: f64,
    v: f64,
    phi: f64,
}

/// One reference sample of the bare loop: x, y (m), theta (rad), v (m/s), w (rad/s).
type BareRef = [f64; 5];

impl Bare {
    #[inline(never)]
    fn step(&mut self, r: &BareRef, dt: f64) -> (f64, f64) {
        const L: f64 = 2.0; // wheelbase, m
        const K: [f64; 3] = [1.0, 1.5, 0.8]; // surface gains
        const P: [f64; 2] = [0.5, 0.3]; // reaching gains
        const TAU: f64 = 0.1; // actuator time constant, s
        let (s, c) = self.th.sin_cos();
        let (dx, dy) = (r[0] - self.x, r[1] - self.y);
        let xe = c * dx + s * dy;
        let ye = -s * dx + c * dy;
        let mut the = r[2] - self.th;
        if the > std::f64::consts::PI {
            the -= std::f64::consts::TAU;
        } else if the < -std::f64::consts::PI {
            the += std::f64::consts::TAU;
        }
        let tan_phi = self.phi.tan();
        let w = self.v * tan_phi / L;
        let (st, ct) = the.sin_cos();
        let s1 = -self.v + r[3] * ct + ye * w + K[0] * xe;
        let s2 = r[3] * st - xe * w + K[1] * ye + K[2] * the;
        let sat = |z: f64| (z / 0.05).clamp(-1.0, 1.0);
        let v_c = (r[3] * ct + K[0] * xe + P[0] * sat(s1)).clamp(0.0, 6.0);
        let w_c = r[4] + K[1] * ye * r[3] + P[1] * sat(s2);
        let phi_c = (L * w_c / v_c.max(0.1)).atan().clamp(-0.6, 0.6);
        // First-order actuators, kinematic bicycle, Euler.
        self.v += (v_c - self.v) * dt / TAU;
        self.phi += (phi_c - self.phi) * dt / TAU;
        self.x += self.v * c * dt;
        self.y += self.v * s * dt;
        self.th += w * dt;
        (xe, ye)
    }
}

fn bare_refs(plan: &Plan) -> Vec<BareRef> {
    (0..20_000)
        .map(|k| {
            let r = plan.sample(10.0 + k as f64 * 1e-3);
            [r.pose.x, r.pose.y, r.pose.theta, r.v, r.w]
        })
        .collect()
}

/// Times `n` steps of `sim` per batch, 10 s (10 000 steps) into a fresh run.
fn sim_steps(sc: &Scenario, plan: &Plan, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    let mut left = iters;
    while left > 0 {
        let mut sim = Simulation::new(sc, Some(plan)).expect("builds");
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
}

fn limit(c: &mut Criterion) {
    let sc_c = Scenario::builtin("solea-c").expect("built-in");
    let plan_c = Plan::for_scenario(&sc_c).expect("plans").expect("path");
    let sc_d = Scenario::builtin("solea-d").expect("built-in");
    let plan_d = Plan::for_scenario(&sc_d).expect("plans").expect("path");
    let mut g = c.benchmark_group("limit");

    let refs = bare_refs(&plan_c);
    let r0 = refs[0];
    let mut bare = Bare {
        x: r0[0],
        y: r0[1] + 0.1,
        th: r0[2],
        v: r0[3],
        phi: 0.0,
    };
    let mut i = 0usize;
    g.bench_function("bare_smc_step", |b| {
        b.iter(|| {
            i = if i + 1 < refs.len() { i + 1 } else { 0 };
            if i == 0 {
                (bare.x, bare.y, bare.th, bare.v) = (r0[0], r0[1] + 0.1, r0[2], r0[3]);
            }
            black_box(bare.step(black_box(&refs[i]), 1e-3))
        })
    });

    g.bench_function("closed_loop_step_solea_c", |b| {
        b.iter_custom(|n| sim_steps(&sc_c, &plan_c, n))
    });
    g.bench_function("closed_loop_step_solea_d", |b| {
        b.iter_custom(|n| sim_steps(&sc_d, &plan_d, n))
    });

    // Closest point: queries 5 mm apart weaving 0.5 m (7 m wavelength) about solea-d's path.
    let path = plan_d.trajectory().path();
    let queries: Vec<(f64, f64)> = (0..((path.length() / 0.005) as usize))
        .map(|k| {
            let s = k as f64 * 0.005;
            let p = path.point_at(s);
            let off = 0.5 * (std::f64::consts::TAU * s / 7.0).sin();
            let (sn, cs) = p.pose.theta.sin_cos();
            (p.pose.x - off * sn, p.pose.y + off * cs)
        })
        .collect();
    for (name, warm) in [
        ("closest_point_update", true),
        ("closest_point_update_scan", false),
    ] {
        let mut tr = plan_d.tracker();
        let mut j = 0usize;
        g.bench_function(name, |b| {
            b.iter(|| {
                j += 1;
                if j == queries.len() {
                    j = 0;
                    tr.reset();
                }
                let (x, y) = queries[j];
                if warm {
                    black_box(tr.update(black_box(x), black_box(y)))
                } else {
                    black_box(tr.update_scan(black_box(x), black_box(y)))
                }
            })
        });
    }

    let traj = plan_c.trajectory();
    let mut t = 0.0;
    g.bench_function("reference_sample_random", |b| {
        b.iter(|| {
            t = if t > traj.duration() { 0.0 } else { t + 1e-3 };
            black_box(traj.sample(black_box(t)))
        })
    });
    let mut cur = traj.cursor();
    let mut t = 0.0;
    g.bench_function("reference_sample_cursor", |b| {
        b.iter(|| {
            t = if t > traj.duration() { 0.0 } else { t + 1e-3 };
            black_box(cur.sample(black_box(t)))
        })
    });
    let mut inc = traj.view().incremental(1e-3);
    let end = (traj.duration() / 1e-3) as u64;
    let mut k = 0u64;
    g.bench_function("reference_sample_incremental", |b| {
        b.iter(|| {
            k = if k > end { 0 } else { k + 1 };
            black_box(inc.control_sample(black_box(k)))
        })
    });
    let mut cur = traj.cursor();
    let mut t = 0.0;
    g.bench_function("reference_sample_for_control_cursor", |b| {
        b.iter(|| {
            t = if t > traj.duration() { 0.0 } else { t + 1e-3 };
            black_box(cur.sample_for_control(black_box(t)))
        })
    });
    g.finish();

    let mut g = c.benchmark_group("limit_runs");
    g.sample_size(10);
    for name in ["solea-a", "solea-d"] {
        let sc = Scenario::builtin(name).expect("built-in");
        g.bench_function(format!("whole_run_{name}"), |b| {
            b.iter(|| black_box(runner::run(&sc).expect("runs")))
        });
    }
    // Table 4's seven cases one after the other (their CPU time; the CLI runs them in threads),
    // keeping the log small as `table4::run_cases` does.
    let cases: Vec<Scenario> = "abcdefg"
        .chars()
        .map(|k| {
            let mut sc = Scenario::builtin(&format!("solea-{k}")).expect("built-in");
            sc.log_decimation = sc.log_decimation.max(100);
            sc
        })
        .collect();
    g.bench_function("table4_seven_cases_serial", |b| {
        b.iter(|| {
            for sc in &cases {
                black_box(runner::run(sc).expect("runs"));
            }
        })
    });
    // One run of a seed sweep: solea-c cut to 10 s, metrics only, a new seed each run.
    let mut sc = sc_c.clone();
    sc.duration_s = Some(10.0);
    sc.log_decimation = 1000;
    let mut seed = 0u64;
    g.bench_function("seeded_run_solea_c_10s", |b| {
        b.iter(|| {
            seed = (seed + 1) % 1000;
            sc.seed = seed;
            black_box(runner::run(&sc).expect("runs").metrics)
        })
    });
    // The same seed run as `cybercar sweep` runs it: the combination's plan and its reference
    // table shared by every seed (built once, outside the timing).
    let plan_10 = Plan::for_scenario(&sc).expect("plans").expect("path");
    let steps = Simulation::new(&sc, Some(&plan_10))
        .expect("builds")
        .steps();
    let table = SampledReference::new(
        plan_10.trajectory().view(),
        sc.period_s,
        steps,
        MAX_TABLE_BYTES,
    )
    .expect("fits");
    g.bench_function("seeded_run_solea_c_10s_shared", |b| {
        b.iter(|| {
            seed = (seed + 1) % 1000;
            sc.seed = seed;
            let sim = Simulation::new(&sc, Some(&plan_10)).expect("builds");
            let sim = sim.share_reference(&table).expect("serves");
            black_box(sim.run_to_end().expect("runs").metrics)
        })
    });
    g.finish();
}

criterion_group!(benches, limit);
criterion_main!(benches);
