//! The incremental reference the loop steps stays within 1e-12 m and 1e-12 rad of the
//! random-access sample on every built-in trajectory at its control period (the longest one
//! included), and a run reading a shared precomputed table computes what a run stepping its own
//! reference computes, bit for bit.

use cybercar_core::trajectory::{SampledReference, MAX_TABLE_BYTES};
use cybercar_sim::plan::Plan;
use cybercar_sim::runner::{Simulation, SETTLE_S};
use cybercar_sim::scenario::builtin_names;
use cybercar_sim::Scenario;

/// Largest |incremental - random access| over the steps of a run of `plan` at `dt` s, to
/// `SETTLE_S` past the end: (x, y and arc length, m; heading, rad; speed, m/s, and
/// acceleration, m/s^2).
fn drift(plan: &Plan, dt: f64) -> (f64, f64, f64, u64) {
    let traj = plan.trajectory();
    let mut inc = traj.view().incremental(dt);
    let n = ((traj.duration() + SETTLE_S) / dt) as u64;
    let (mut m, mut r, mut v) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..n {
        let (c, _) = inc.control_sample(k);
        let s = traj.sample(k as f64 * dt);
        m = m
            .max((c.pose.x - s.pose.x).abs())
            .max((c.pose.y - s.pose.y).abs())
            .max((c.s - s.s).abs());
        r = r.max((c.pose.theta - s.pose.theta).abs());
        v = v
            .max((c.v - s.v).abs())
            .max((c.accel_long - s.accel_long).abs());
    }
    (m, r, v, n)
}

#[test]
fn drift_stays_below_1e_12_m_and_rad_on_every_built_in() {
    let mut longest = (0.0, "");
    for name in builtin_names() {
        let sc = Scenario::builtin(name).unwrap();
        let Some(plan) = Plan::for_scenario(&sc).unwrap() else {
            continue;
        };
        let (m, r, v, n) = drift(&plan, sc.period_s);
        println!("{name}: {n} steps, drift {m:.2e} m, {r:.2e} rad, {v:.2e} m/s (m/s^2)");
        // The incremental reference's contract: 1e-12 m and 1e-12 rad (and its speed and
        // acceleration alike).
        assert!(m < 1e-12 && r < 1e-12 && v < 1e-12, "{name}");
        if plan.trajectory().duration() > longest.0 {
            longest = (plan.trajectory().duration(), name);
        }
    }
    println!(
        "longest built-in trajectory: {} ({} s)",
        longest.1, longest.0
    );
    assert!(
        longest.0 > 100.0,
        "the longest built-in lasts {} s",
        longest.0
    );
}

#[test]
fn a_shared_table_gives_the_same_run_bit_for_bit() {
    for name in ["solea-c", "solea-d", "agv-cascade"] {
        let mut sc = Scenario::builtin(name).unwrap();
        sc.seed = 7;
        let plan = Plan::for_scenario(&sc).unwrap().unwrap();
        let own = Simulation::new(&sc, Some(&plan))
            .unwrap()
            .run_to_end()
            .unwrap();
        let sim = Simulation::new(&sc, Some(&plan)).unwrap();
        let view = plan.trajectory().view();
        let table = SampledReference::new(view, sc.period_s, sim.steps(), MAX_TABLE_BYTES)
            .expect("fits in 64 MB");
        let shared = sim.share_reference(&table).unwrap().run_to_end().unwrap();
        assert_eq!(
            format!("{:?}", own.metrics),
            format!("{:?}", shared.metrics)
        );
        assert_eq!(format!("{own:?}"), format!("{shared:?}"), "{name}");
        // A table of the wrong period is refused.
        let other = SampledReference::new(view, sc.period_s * 2.0, 10, MAX_TABLE_BYTES).unwrap();
        let err = Simulation::new(&sc, Some(&plan))
            .unwrap()
            .share_reference(&other)
            .unwrap_err();
        assert!(err.to_string().contains("reference table"), "{err}");
    }
}
