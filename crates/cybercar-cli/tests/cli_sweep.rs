//! `cybercar sweep` on the real binary: JSON / CSV / table output, determinism across thread
//! counts, and typed errors for bad `--set` keys.

use std::process::{Command, Output};

fn sweep(args: &[&str], threads: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cybercar"));
    // 20 s of the trajectory keep the debug build's runs short; --set is under test too.
    c.arg("sweep").args(args).args(["--set", "duration_s=20"]);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c.output().unwrap()
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

#[test]
fn json_has_the_distribution_of_every_metric() {
    let out = sweep(&["solea-c", "--seeds", "6", "--json"], None);
    let text = ok(&out);
    // stderr is a pipe here, not a terminal: no progress bar, only the one-line summary.
    let err = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err:?}");
    assert!(lines[0].starts_with("sweep: 6 runs in "), "{err:?}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["scenario"], "solea-c");
    assert_eq!(v["seeds"], 6);
    let combos = v["combinations"].as_array().unwrap();
    assert_eq!(combos.len(), 1);
    assert_eq!(combos[0]["runs"], 6);
    assert_eq!(combos[0]["failed"], 0);
    let metrics = combos[0]["metrics"].as_object().unwrap();
    assert!(!metrics.is_empty());
    let mut some = 0;
    for (name, m) in metrics {
        if m.is_null() {
            continue;
        }
        some += 1;
        let (mean, p95, max) = (
            m["mean"].as_f64().unwrap(),
            m["p95"].as_f64().unwrap(),
            m["max"].as_f64().unwrap(),
        );
        // A metric that applies to case C applies to every run: none was dropped.
        assert_eq!(m["n"].as_u64().unwrap(), 6, "{name}");
        // Mean and p95 never exceed the maximum (1e-12 relative: rounding of the mean's sum).
        assert!(
            mean <= max * (1.0 + 1e-12) + 1e-300 && p95 <= max,
            "{name}: {m}"
        );
    }
    assert!(some >= 5, "most Table 4 metrics apply to case C");
    assert_eq!(
        metrics["duration_s"]["max"], 20.0,
        "--set duration_s reached the runs"
    );
}

#[test]
fn the_result_is_the_same_on_one_thread_and_on_two() {
    let one = ok(&sweep(&["solea-c", "--seeds", "4", "--json"], Some("1")));
    let two = ok(&sweep(&["solea-c", "--seeds", "4", "--json"], Some("2")));
    assert_eq!(one, two);
}

#[test]
fn set_sweeps_every_combination_and_csv_lists_them() {
    let text = ok(&sweep(
        &[
            "solea-c",
            "--seeds",
            "2",
            "--set",
            "noise.variance=0,0.1",
            "--csv",
        ],
        None,
    ));
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("combination,metric,n,mean,p95,max"));
    let labels: std::collections::BTreeSet<&str> =
        lines.map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(
        labels.into_iter().collect::<Vec<_>>(),
        vec![
            "duration_s=20;noise.variance=0",
            "duration_s=20;noise.variance=0.1"
        ]
    );
}

#[test]
fn the_table_is_aligned() {
    let text = ok(&sweep(&["solea-c", "--seeds", "2"], None));
    let rows: Vec<&str> = text
        .lines()
        .skip_while(|l| !l.trim_start().starts_with("metric"))
        .collect();
    assert!(rows.len() > 3, "{text}");
    let width = rows[0].len();
    for r in &rows {
        assert_eq!(r.len(), width, "row {r:?} in\n{text}");
    }
}

#[test]
fn an_unknown_key_is_an_input_error_naming_it() {
    let o = sweep(
        &["solea-c", "--seeds", "2", "--set", "noise.varience=1"],
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("noise.varience"), "{err}");
    let o = sweep(
        &["solea-c", "--seeds", "2", "--set", "noise.variance=loud"],
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("noise.variance=loud"), "{err}");
}

/// Exit code 2 and a one-line message containing `needle`.
fn input_error(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "{o:?}");
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(needle), "{err}");
    assert!(o.stdout.is_empty(), "{o:?}");
}

#[test]
fn seeds_above_one_million_are_refused() {
    let o = sweep(&["solea-c", "--seeds", "1000001"], None);
    input_error(&o, "1000001");
}

#[test]
fn seeds_past_u64_max_are_an_input_error() {
    let max = u64::MAX.to_string();
    let o = sweep(&["solea-c", "--seeds", "2", "--first-seed", &max], None);
    input_error(&o, "--first-seed");
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
    // The last seed itself may be u64::MAX.
    let o = sweep(
        &["solea-c", "--seeds", "1", "--first-seed", &max, "--json"],
        None,
    );
    let v: serde_json::Value = serde_json::from_str(&ok(&o)).unwrap();
    assert_eq!(v["combinations"][0]["runs"], 1);
}

#[test]
fn too_many_runs_in_total_are_an_input_error() {
    // 1 000 000 seeds x 11 values = 11 000 000 runs, above the 10 000 000 bound.
    let o = sweep(
        &[
            "solea-c",
            "--seeds",
            "1000000",
            "--set",
            "noise.variance=0,1,2,3,4,5,6,7,8,9,10",
        ],
        None,
    );
    input_error(&o, "10000000 runs");
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
}

#[test]
fn too_many_combinations_are_an_input_error_before_any_is_generated() {
    // 216^3 = 10 077 696 combinations at one seed, above the 10 000 000 runs bound. Refused from
    // the value counts, before ten million scenarios are built.
    let values: Vec<String> = (0..216).map(|i| format!("{}", i as f64 * 1e-4)).collect();
    let a = format!("noise.variance={}", values.join(","));
    let b = format!("noise.mean={}", values.join(","));
    let c = format!("noise.hold_s={}", values.join(","));
    let o = sweep(
        &[
            "solea-c", "--seeds", "1", "--set", &a, "--set", &b, "--set", &c,
        ],
        None,
    );
    input_error(&o, "10000000 runs");
    assert_eq!(String::from_utf8_lossy(&o.stderr).lines().count(), 1);
}
