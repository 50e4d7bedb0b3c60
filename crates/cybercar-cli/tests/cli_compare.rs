//! `cybercar compare` on the real binary: the JSON rows (shape, order, seed means) equal the
//! library's `cybercar_sim::compare::compare` bit for bit whatever the thread count (Python's
//! `cybercar.compare` is that function), waypoint files as paths, CSV, figures, typed errors.
//!
//! Runs use the chicane (the shortest built-in path, 60 s simulated) and few controllers: the
//! debug build takes about a second a run.

use std::process::{Command, Output};

use cybercar_sim::compare::{compare, CompareSpec};

fn cybercar(args: &[&str], threads: Option<&str>) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_cybercar"));
    c.arg("compare").args(args);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c.output().unwrap()
}

fn ok(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn json_rows_are_the_librarys_whatever_the_thread_count() {
    let args = [
        "--controllers",
        "stanley,kanayama",
        "--paths",
        "chicane",
        "--cases",
        "A,C",
        "--seeds",
        "2",
        "--json",
    ];
    let text = ok(&cybercar(&args, Some("1")));
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rows = v["rows"].as_array().unwrap();
    // Controller-major, then path, then case.
    let order: Vec<(String, String, String)> = rows
        .iter()
        .map(|r| {
            (
                r["controller"].as_str().unwrap().to_string(),
                r["path"].as_str().unwrap().to_string(),
                r["case"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let want = [
        ("stanley", "A"),
        ("stanley", "C"),
        ("kanayama", "A"),
        ("kanayama", "C"),
    ];
    assert_eq!(order.len(), want.len());
    for ((c, p, k), (wc, wk)) in order.iter().zip(want) {
        assert_eq!((c.as_str(), p.as_str(), k.as_str()), (wc, "chicane", wk));
    }
    // The library on two threads: the same rows, bit for bit (JSON parsed with float_roundtrip).
    let spec = CompareSpec::new(
        Some(&strings(&["stanley", "kanayama"])),
        Some(&strings(&["A", "C"])),
        Some(&strings(&["chicane"])),
        2,
    )
    .unwrap();
    let lib =
        serde_json::to_value(serde_json::json!({ "rows": compare(&spec, 2).unwrap() })).unwrap();
    assert_eq!(v, lib);
    let m = &rows[0]["metrics"];
    assert!(m["max_lateral_error_m"].as_f64().unwrap() <= 0.1, "{m}");
    // Case A has no noise: both seeds give the same run, so the mean is that run's value; in
    // case C the seeds differ, and so do the chattering indices of A and C.
    assert_ne!(
        rows[0]["metrics"]["chattering_index_steering_rad_s"],
        rows[1]["metrics"]["chattering_index_steering_rad_s"]
    );
}

#[test]
fn a_waypoint_file_is_a_path_named_by_its_stem() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("my-chicane.json");
    let builtin = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../cybercar-sim/paths/chicane.json"
    );
    std::fs::copy(builtin, &file).unwrap();
    let paths = format!("chicane,{}", file.display());
    let text = ok(&cybercar(
        &[
            "--controllers",
            "lqr",
            "--paths",
            &paths,
            "--cases",
            "A",
            "--csv",
        ],
        None,
    ));
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(
        lines[0].starts_with("controller,path,case,"),
        "{}",
        lines[0]
    );
    assert!(lines[0].contains(",max_lateral_error_m,"), "{}", lines[0]);
    assert!(lines[1].starts_with("lqr,chicane,A,"), "{}", lines[1]);
    assert!(lines[2].starts_with("lqr,my-chicane,A,"), "{}", lines[2]);
    // The same waypoints plan the same trajectory: every metric is equal.
    let tail = |l: &str| l.splitn(4, ',').nth(3).unwrap().to_string();
    assert_eq!(tail(lines[1]), tail(lines[2]));
}

#[test]
fn the_table_and_the_figures() {
    let dir = tempfile::tempdir().unwrap();
    let figs = dir.path().join("figs");
    let out = cybercar(
        &[
            "--controllers",
            "pure-pursuit",
            "--paths",
            "chicane",
            "--cases",
            "B",
            "--figures",
            figs.to_str().unwrap(),
        ],
        None,
    );
    let text = ok(&out);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 2, "{text}");
    assert!(lines[0].contains("max|ye| m") && lines[0].contains("converge s"));
    assert!(lines[1].starts_with("pure-pursuit"), "{}", lines[1]);
    let png = std::fs::read(figs.join("compare-chicane-B.png")).unwrap();
    // The PNG signature.
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("wrote 1 figures"), "{err}");
}

#[test]
fn bad_input_is_one_line_and_exit_code_2() {
    for (args, needle) in [
        (vec!["--controllers", "pid"], "`pid` is not a car law"),
        (vec!["--controllers", "cmsmc"], "`cmsmc` is not a car law"),
        (vec!["--cases", "A,Z"], "unknown case `Z`"),
        (vec!["--paths", "nowhere.json"], "`nowhere.json` is neither"),
    ] {
        let o = cybercar(&args, None);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{err}");
        assert!(
            lines[0].starts_with("error: ") && lines[0].contains(needle),
            "{err}"
        );
    }
    let o = cybercar(&["--seeds", "0"], None);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn paths_are_checked_before_any_run_and_failures_print_one_line() {
    let dir = std::env::temp_dir().join(format!("cybercar-compare-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A heading reversal the quintic cannot join: the planner refuses it.
    let reversal = dir.join("reversal.json");
    std::fs::write(
        &reversal,
        r#"{"waypoints": [{"x": 0, "y": 0, "theta": 0}, {"x": 10, "y": 0, "theta": 3.14159}]}"#,
    )
    .unwrap();
    let not_a_dir = dir.join("a-file");
    std::fs::write(&not_a_dir, "x").unwrap();
    let reversal = reversal.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--paths", reversal, "--controllers", "stanley"],
            "does not plan",
        ),
        (
            vec!["--paths", "chicane,chicane"],
            "two paths are named `chicane`",
        ),
        (
            vec![
                "--paths",
                "chicane",
                "--controllers",
                "stanley",
                "--cases",
                "A",
                "--figures",
                not_a_dir.to_str().unwrap(),
            ],
            "a-file",
        ),
    ] {
        let o = cybercar(&args, None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        // One line: the error, not a summary before it.
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.starts_with("error: ") && err.contains(needle), "{err}");
        // "does not plan" is the check made before any run (a run's own planning error reads
        // differently); nothing reached stdout.
        assert!(o.stdout.is_empty(), "{args:?}: output before the error");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_reverse_path_compares_the_laws_that_reverse_and_refuses_the_others() {
    let dir = std::env::temp_dir().join(format!("cybercar-cli-compare-rev-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("dock.json");
    std::fs::write(
        &file,
        r#"{"waypoints": [{"x": 24.0, "y": 4.0, "theta": 0.0, "reverse": true}, {"x": 12.0, "y": 2.0, "reverse": true}, {"x": 0.0, "y": 0.0, "theta": 0.0}]}"#,
    )
    .unwrap();
    let f = file.to_str().unwrap();
    let o = cybercar(
        &[
            "--paths",
            f,
            "--controllers",
            "tracking-smc,lqr",
            "--cases",
            "A",
            "--json",
        ],
        None,
    );
    let out: serde_json::Value = serde_json::from_str(&ok(&o)).unwrap();
    for row in out["rows"].as_array().unwrap() {
        // Case A on the reverse S-bend: both within 2 mm of the path (measured 1.3 and 0.7 mm).
        let ye = row["metrics"]["max_lateral_error_m"].as_f64().unwrap();
        assert!(ye < 2e-3, "{row}");
    }
    let o = cybercar(
        &[
            "--paths",
            f,
            "--controllers",
            "tracking-smc,polar-smc",
            "--cases",
            "A",
        ],
        None,
    );
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("`polar-smc` cannot drive backwards"), "{err}");
}
