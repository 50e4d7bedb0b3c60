//! What each result of the simulator promises, and how this file guards it. Table 3 (every segment
//! line, the total, the waypoint speeds) and the metrics of every built-in scenario (Table 4's
//! `solea-*`, the Soysal figures `soysal-*`, the AGV cascade) are guarded three ways, strictest
//! first:
//!
//! 1. **Bit identity** (`every_value_keeps_its_bits`): every value has the f64 bits recorded in
//!    `tests/data/golden_exact.json`, except `agv-cascade`'s (guarded by 3). That is the promise of
//!    a change that is not meant to move any result: a refactor, a new metric, a feature beside
//!    the loop. A change that is meant to move rounding (a faster reference sample, a warm-started
//!    closest point, sines carried by the addition formulas instead of recomputed) re-blesses
//!    this file in the same commit and must still pass 2 and 3:
//!
//!    ```sh
//!    CYBERCAR_BLESS_EXACT=1 cargo test --test golden
//!    ```
//!
//!    The file also records `agv-cascade`'s bits; the test reports whether they still hold
//!    without failing on them.
//! 2. **1e-9** (`table3_table4_and_agv_metrics_are_unchanged_to_1e_9`): every value except
//!    `agv-cascade`'s within 1e-9 (absolute, or relative above 1) of `tests/data/golden.json`.
//!    That is the promise of a change of rounding: it moves a result by a few ulps, which these
//!    closed loops carry into their metrics without amplifying them (a relative 1e-15 nudge of a
//!    plant parameter moves none by more than 2.1e-14: `rounding_sized_changes_stay_far_below_the_tolerance`),
//!    so a change beyond 1e-9 is a change of the model. Only a commit that means to change a
//!    model re-blesses it, and says which entries moved and why:
//!
//!    ```sh
//!    CYBERCAR_BLESS_GOLDEN=1 cargo test --test golden
//!    ```
//!
//!    `golden.json` keeps `agv-cascade`'s entries as the record of one run; they are not compared.
//! 3. **Statistics** (`tests/cascade_ensemble.rs`): `agv-cascade`'s quantised wheel encoder turns a
//!    last-bit change into a different count, a different torque step and a different trajectory,
//!    and moves its metrics by up to 19 % under the same 1e-15 nudge. One run of it promises
//!    nothing to 1e-9; its distribution over rounding does: an ensemble of nudged runs must match
//!    a measured mean and standard deviation of every metric, and every member the physical bounds
//!    (lateral error below 1 mm, r.m.s. errors, the torque's chattering index).
//!
//! Both files store each value as its f64 bits in hex beside its decimal (for people). Every
//! built-in must be in both files: the commit that adds one adds its entries and leaves every
//! other entry as it is, with the bless variable set to `new`
//! (`CYBERCAR_BLESS_GOLDEN=new CYBERCAR_BLESS_EXACT=new cargo test --test golden`). A new metric
//! may appear without a bless (the bit-identity test lists it); a metric that does not apply
//! (null) may vanish; no stored value may move or vanish.
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::OnceLock;

use cybercar::example::SOLEA_NUNES_2006;
use cybercar::planner::{plan, PlannerConfig};
use cybercar::sim::runner;
use cybercar::sim::scenario::builtin_names;
use cybercar::sim::Scenario;

/// Set to re-write `tests/data/golden.json` from the current code.
const BLESS_GOLDEN_ENV: &str = "CYBERCAR_BLESS_GOLDEN";

/// Set to re-write `tests/data/golden_exact.json` from the current code.
const BLESS_EXACT_ENV: &str = "CYBERCAR_BLESS_EXACT";

/// The bound on a change of rounding: absolute, or relative above 1. Rounding-sized changes move
/// the guarded values by at most 2.1e-14 (`rounding_sized_changes_stay_far_below_the_tolerance`).
const TOL: f64 = 1e-9;

/// Built-ins whose closed loop amplifies rounding: the cascade's encoder quantisation turns a
/// last-bit difference into a different torque step, and from there a different trajectory. They
/// are guarded by their ensemble statistics (`tests/cascade_ensemble.rs`) and, for `agv-dock`,
/// by its docking bounds (`crates/cybercar-sim/tests/reverse.rs`), not by 1 and 2.
const CHAOTIC: [&str; 2] = ["agv-cascade", "agv-dock"];

/// Whether `key` (`<built-in>/<metric>`) belongs to a [`CHAOTIC`] built-in.
fn is_chaotic(key: &str) -> bool {
    CHAOTIC.iter().any(|name| {
        key.strip_prefix(name)
            .is_some_and(|rest| rest.starts_with('/'))
    })
}

fn data_path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(file)
}

/// Every value this file guards, by a key that names it (`table3/seg03/t`, `solea-a/<metric>`).
/// `None` is a metric the scenario does not report. Computed once for all tests of this file.
fn current_values() -> &'static BTreeMap<String, Option<f64>> {
    static VALUES: OnceLock<BTreeMap<String, Option<f64>>> = OnceLock::new();
    VALUES.get_or_init(compute_values)
}

fn compute_values() -> BTreeMap<String, Option<f64>> {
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

/// Writes every current value to `file`.
fn bless(file: &str) {
    write_entries(file, BTreeMap::new());
}

/// Adds the current values of the keys `file` does not hold yet (a new built-in), keeping every
/// stored entry as it is.
fn bless_new(file: &str) {
    write_entries(file, read_entries(file));
}

fn write_entries(file: &str, mut entries: BTreeMap<String, Entry>) {
    for (k, v) in current_values() {
        entries.entry(k.clone()).or_insert_with(|| Entry {
            bits: v.map(|x| format!("{:016x}", x.to_bits())),
            value: *v,
        });
    }
    let text = serde_json::to_string_pretty(&entries).expect("serialises");
    std::fs::write(data_path(file), text + "\n").expect("golden file written");
}

/// Blesses `file` if `env` is set: `new` adds only the keys the file does not hold, anything else
/// rewrites every entry. Returns whether it blessed.
fn bless_if_asked(env: &str, file: &str) -> bool {
    match std::env::var(env) {
        Ok(mode) if mode == "new" => bless_new(file),
        Ok(_) => bless(file),
        Err(_) => return false,
    }
    true
}

fn read_entries(file: &str) -> BTreeMap<String, Entry> {
    let text = std::fs::read_to_string(data_path(file))
        .unwrap_or_else(|e| panic!("tests/data/{file} is readable: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("tests/data/{file} parses: {e}"))
}

/// The values stored in `file`, decoded from their bits.
fn stored(file: &str) -> BTreeMap<String, Option<f64>> {
    read_entries(file)
        .into_iter()
        .map(|(k, e)| {
            let v = e.bits.map(|b| {
                f64::from_bits(u64::from_str_radix(&b, 16).expect("16 hex digits of an f64"))
            });
            (k, v)
        })
        .collect()
}

/// The stored values of `file` against the current ones.
struct Comparison {
    /// One line per stored value that moved (beyond the tolerance) or vanished.
    diffs: Vec<String>,
    /// Stored values compared.
    compared: usize,
    /// Of those, bit-identical now.
    identical: usize,
    /// The largest difference, absolute or relative above 1.
    worst: f64,
}

/// Compares the stored values `keep` selects with the current ones: within `tol` (absolute, or
/// relative above 1), or bit-identical when `tol` is `None`.
fn compare(
    stored: &BTreeMap<String, Option<f64>>,
    keep: impl Fn(&str) -> bool,
    tol: Option<f64>,
) -> Comparison {
    let now = current_values();
    let mut c = Comparison {
        diffs: Vec::new(),
        compared: 0,
        identical: 0,
        worst: 0.0,
    };
    for (key, want) in stored.iter().filter(|(k, _)| keep(k)) {
        c.compared += 1;
        match now.get(key) {
            // A metric that does not apply (null) may be dropped from the output.
            None if want.is_none() => c.identical += 1,
            None => c.diffs.push(format!("{key}: missing now (was {want:?})")),
            Some(got) => {
                let same = match (got, want) {
                    (Some(g), Some(w)) => {
                        c.identical += usize::from(g.to_bits() == w.to_bits());
                        let d = (g - w).abs() / w.abs().max(1.0);
                        c.worst = c.worst.max(d);
                        match tol {
                            Some(tol) => d <= tol,
                            None => g.to_bits() == w.to_bits(),
                        }
                    }
                    (None, None) => {
                        c.identical += 1;
                        true
                    }
                    _ => false,
                };
                if !same {
                    c.diffs.push(format!("{key}: {got:?} now, {want:?} stored"));
                }
            }
        }
    }
    c
}

/// Guards against an empty or truncated file passing vacuously: Table 3's 15 segments x 5
/// values, 5 totals and 16 waypoint speeds, and every built-in `keep` selects.
fn assert_complete(
    stored: &BTreeMap<String, Option<f64>>,
    file: &str,
    keep: impl Fn(&str) -> bool,
) {
    let table3 = stored.keys().filter(|k| k.starts_with("table3/")).count();
    assert_eq!(
        table3,
        15 * 5 + 5 + 16,
        "tests/data/{file}: Table 3 entries"
    );
    for name in builtin_names() {
        let prefix = format!("{name}/");
        if keep(&prefix) {
            assert!(
                stored.keys().any(|k| k.starts_with(&prefix)),
                "tests/data/{file} has no entries of the built-in {name}: bless it"
            );
        }
    }
}

/// Table 3 and every built-in but the [`CHAOTIC`] ones within [`TOL`] of `tests/data/golden.json`.
#[test]
fn table3_table4_and_agv_metrics_are_unchanged_to_1e_9() {
    const FILE: &str = "golden.json";
    if bless_if_asked(BLESS_GOLDEN_ENV, FILE) {
        return;
    }
    let stored = stored(FILE);
    let keep = |k: &str| !is_chaotic(k);
    let c = compare(&stored, keep, Some(TOL));
    eprintln!(
        "{} of {} values within {TOL:e} bit-identical; largest difference {:e}",
        c.identical, c.compared, c.worst
    );
    assert!(
        c.diffs.is_empty(),
        "{} values moved beyond {TOL:e}:\n{}",
        c.diffs.len(),
        c.diffs.join("\n")
    );
    assert_complete(&stored, FILE, keep);
}

/// Every value but the [`CHAOTIC`] built-ins' has the bits of `tests/data/golden_exact.json`:
/// results no change is allowed to move stay bit-identical. A change that is meant to move
/// rounding re-blesses the file (`CYBERCAR_BLESS_EXACT=1`) in the same commit, and keeps the
/// 1e-9 guard and the cascade's ensemble. The cascade's recorded bits are reported, not asserted.
#[test]
fn every_value_keeps_its_bits() {
    const FILE: &str = "golden_exact.json";
    if bless_if_asked(BLESS_EXACT_ENV, FILE) {
        return;
    }
    let stored = stored(FILE);
    let c = compare(&stored, |k| !is_chaotic(k), None);
    let chaotic = compare(&stored, is_chaotic, None);
    eprintln!(
        "{} of {} values bit-identical; the chaotic built-ins' {} of {} (not asserted)",
        c.identical, c.compared, chaotic.identical, chaotic.compared
    );
    let now = current_values();
    let new: Vec<&String> = now.keys().filter(|k| !stored.contains_key(*k)).collect();
    if !new.is_empty() {
        eprintln!("{} values not in {FILE} yet: {new:?}", new.len());
    }
    assert!(
        c.diffs.is_empty(),
        "{} values changed bits (re-bless with {BLESS_EXACT_ENV}=1 only if the change is meant to move rounding):\n{}",
        c.diffs.len(),
        c.diffs.join("\n")
    );
    assert_complete(&stored, FILE, |_| true);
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

/// What makes 1e-9 the right guard: a change of rounding size (here a plant parameter moved by a
/// relative 1e-15, a few ulps) moves every built-in's metrics by far less (measured: at most
/// 2.1e-14, solea-b), so a change above 1e-9 is a change of the model, not of rounding.
/// Except the [`CHAOTIC`] cascade, where the same perturbation moves its largest lateral jerk by
/// 19 %: one run of it is one draw of a distribution, which `tests/cascade_ensemble.rs` guards.
/// Stated both ways, so that a built-in that starts amplifying rounding, or a cascade made robust
/// (which could then join the 1e-9 guard), shows up here.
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
