//! Bit-identity of the results no open issue is allowed to move: Table 3 (every segment line, the
//! total, the waypoint speeds) and the metrics of every built-in scenario (Table 4 A-G, the AGV
//! experiments, the cascade), each compared by its f64 bits with `tests/data/golden.json`.
//!
//! The file was written from main before the MCU, interface, comfort and performance work began.
//! An issue that is allowed to change a value (issue 12: D-F's law and the r.m.s. window) re-blesses
//! it in the same commit that changes the value, and says which entries moved and why:
//!
//! ```sh
//! CYBERCAR_BLESS_GOLDEN=1 cargo test --test golden
//! ```
//!
//! The comparison is to 1e-9 (absolute, or relative above 1), as issue 14 sets it: the
//! performance work changes roundings, not the models. Its warm-started closest point stops
//! Newton (or one Halley step) at a foot point that can differ in the last bits from the scanned
//! one, and carries the path's heading angle from the last foot point by a series instead of
//! atan2; the loop takes sines and cosines from the path tangent and from the plant's
//! integrator, which carries them from step to step by the addition formulas (Eq. 13's rotation
//! and theta_e by the angle-difference formulas). Each moves a result by a few ulps, which a
//! closed loop carries into its metrics (measured: below 3e-13 relative; the test prints the
//! largest). The reference sample's arithmetic and the tracking law's are untouched: the
//! agv-cascade scenario amplifies any rounding change into percent-sized changes of its metrics
//! (`rounding_sized_changes_stay_far_below_the_tolerance`), so its entries hold only while its
//! loop stays bit-identical. The test also reports how many values are still bit-identical.
use std::collections::BTreeMap;
use std::path::PathBuf;

use cybercar::example::SOLEA_NUNES_2006;
use cybercar::planner::{plan, PlannerConfig};
use cybercar::sim::runner;
use cybercar::sim::scenario::builtin_names;
use cybercar::sim::Scenario;

const BLESS_ENV: &str = "CYBERCAR_BLESS_GOLDEN";

/// Issue 14's bound on any guarded value's change: absolute, or relative above 1.
const TOL: f64 = 1e-9;

fn golden_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/golden.json")
}

/// Every value this test guards, by a key that names it (`table3/seg03/t`, `solea-a/<metric>`).
/// `None` is a metric the scenario does not report.
fn current_values() -> BTreeMap<String, Option<f64>> {
    let mut out = BTreeMap::new();
    let traj =
        plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).expect("the paper's example plans");
    for (k, s) in traj.segments().iter().enumerate() {
        let key = |f: &str| format!("table3/seg{:02}/{f}", k + 1);
        out.insert(key("s"), Some(s.length));
        out.insert(key("t"), Some(s.duration()));
        out.insert(key("awx"), Some(s.comfort.awx));
        out.insert(key("awy"), Some(s.comfort.awy));
        out.insert(key("aw"), Some(s.comfort.aw));
    }
    let total = traj.total_comfort();
    out.insert("table3/total/s".into(), Some(traj.length()));
    out.insert("table3/total/t".into(), Some(traj.duration()));
    out.insert("table3/total/awx".into(), Some(total.awx));
    out.insert("table3/total/awy".into(), Some(total.awy));
    out.insert("table3/total/aw".into(), Some(total.aw));
    for (i, v) in traj.waypoint_speeds().iter().enumerate() {
        out.insert(format!("table3/waypoint_speed{i:02}"), Some(*v));
    }

    let names: Vec<&str> = builtin_names().collect();
    let logs: Vec<(String, BTreeMap<String, Option<f64>>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = names
            .iter()
            .map(|name| {
                scope.spawn(move || {
                    let mut sc = Scenario::builtin(name).expect("built-in loads");
                    // Metrics use every step whatever the decimation: keep the log small.
                    sc.log_decimation = sc.log_decimation.max(100);
                    let log = runner::run(&sc).expect("built-in runs");
                    (name.to_string(), log.metrics)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("run thread"))
            .collect()
    });
    for (name, metrics) in logs {
        for (k, v) in metrics {
            out.insert(format!("{name}/{k}"), v);
        }
    }
    out
}

/// Stored as the f64's bits in hex (exact) beside its decimal (for people).
#[derive(serde::Serialize, serde::Deserialize)]
struct Entry {
    bits: Option<String>,
    value: Option<f64>,
}

#[test]
fn table3_table4_and_agv_metrics_are_unchanged_to_1e_9() {
    let now = current_values();
    if std::env::var_os(BLESS_ENV).is_some() {
        let file: BTreeMap<&String, Entry> = now
            .iter()
            .map(|(k, v)| {
                (
                    k,
                    Entry {
                        bits: v.map(|x| format!("{:016x}", x.to_bits())),
                        value: *v,
                    },
                )
            })
            .collect();
        let text = serde_json::to_string_pretty(&file).expect("serialises");
        std::fs::write(golden_path(), text + "\n").expect("golden file written");
        return;
    }
    let text = std::fs::read_to_string(golden_path()).expect("tests/data/golden.json exists");
    let golden: BTreeMap<String, Entry> = serde_json::from_str(&text).expect("golden file parses");
    let mut diffs = Vec::new();
    let mut worst = 0.0f64;
    let mut identical = 0usize;
    for (key, entry) in &golden {
        let want = entry
            .bits
            .as_ref()
            .map(|b| f64::from_bits(u64::from_str_radix(b, 16).expect("hex bits")));
        match now.get(key) {
            // A metric that did not apply (null) may be dropped from the output (issue 13).
            None if want.is_none() => {}
            None => diffs.push(format!("{key}: missing now (was {want:?})")),
            Some(got) => {
                let same = match (got, want) {
                    (Some(g), Some(w)) => {
                        identical += usize::from(g.to_bits() == w.to_bits());
                        let d = (g - w).abs() / w.abs().max(1.0);
                        worst = worst.max(d);
                        d <= TOL
                    }
                    (None, None) => true,
                    _ => false,
                };
                if !same {
                    diffs.push(format!("{key}: {got:?} now, {want:?} in the golden file"));
                }
            }
        }
    }
    eprintln!(
        "{identical} of {} guarded values bit-identical; largest difference {worst:e} (allowed {TOL:e})",
        golden.len()
    );
    // New metrics may appear (issue 12 adds some); none of the guarded ones may move or vanish.
    assert!(
        diffs.is_empty(),
        "{} guarded values changed:\n{}",
        diffs.len(),
        diffs.join("\n")
    );
    // Guard against an empty or truncated golden file passing vacuously: 15 segments x 5 values,
    // 5 totals, 16 waypoint speeds, and at least 12 built-ins with metrics.
    assert!(
        golden.len() >= 15 * 5 + 5 + 16 + 12,
        "golden file has {} entries",
        golden.len()
    );
}

/// The largest change between two metric maps, absolute or relative above 1 (the golden test's
/// measure), and the key it is at.
fn largest_change(
    a: &BTreeMap<String, Option<f64>>,
    b: &BTreeMap<String, Option<f64>>,
) -> (String, f64) {
    let mut worst = (String::new(), 0.0f64);
    for (k, v) in a {
        let d = match (v, b.get(k)) {
            (Some(x), Some(Some(y))) => (x - y).abs() / x.abs().max(1.0),
            (None, Some(None)) => 0.0,
            // A metric that appears, vanishes or turns NaN is an unbounded change.
            _ => f64::INFINITY,
        };
        // A NaN difference counts as the largest.
        if d.is_nan() || d > worst.1 {
            worst = (k.clone(), d);
        }
    }
    worst
}

/// Built-ins whose closed loop amplifies rounding: the cascade's encoder quantisation turns a
/// last-bit difference into a different torque step, and from there a different trajectory.
const CHAOTIC: [&str; 1] = ["agv-cascade"];

/// What makes 1e-9 the right guard: a change of rounding size (here a plant parameter moved by a
/// relative 1e-15, a few ulps) moves every built-in's metrics by far less (measured: at most
/// 2.1e-14, solea-b), so a change above 1e-9 is a change of the model, not of rounding.
/// Except the cascade, where the same perturbation moves its largest lateral jerk by 19 %: for it the
/// golden entry holds only while its loop's arithmetic (reference sampling included) stays the
/// same to the last bit, and the performance work keeps it so.
#[test]
fn rounding_sized_changes_stay_far_below_the_tolerance() {
    const NUDGE: f64 = 1e-15;
    let results: Vec<(String, (String, f64))> = std::thread::scope(|scope| {
        let handles: Vec<_> = builtin_names()
            .map(|name| {
                scope.spawn(move || {
                    let mut sc = Scenario::builtin(name).expect("built-in loads");
                    sc.log_decimation = sc.log_decimation.max(100);
                    let base = runner::run(&sc).expect("built-in runs").metrics;
                    if let Some(car) = sc.car.as_mut() {
                        car.speed_time_constant_s *= 1.0 + NUDGE;
                    }
                    if let Some(agv) = sc.agv.as_mut() {
                        agv.mass_kg *= 1.0 + NUDGE;
                    }
                    let nudged = runner::run(&sc).expect("nudged built-in runs").metrics;
                    (name.to_string(), largest_change(&base, &nudged))
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("run thread"))
            .collect()
    });
    assert!(results.len() >= 12, "{} built-ins", results.len());
    for (name, (key, change)) in results {
        eprintln!("{name}: largest change {change:e} ({key})");
        if CHAOTIC.contains(&name.as_str()) {
            // Stated so that a cascade made robust shows up here (and can join the others).
            assert!(
                change > TOL,
                "{name} no longer amplifies rounding: {change:e} ({key})"
            );
        } else {
            // 1000x below the tolerance, 50x above the largest change measured.
            assert!(
                change < 1e-3 * TOL,
                "{name}: a 1e-15 nudge moved {key} by {change:e}"
            );
        }
    }
}
