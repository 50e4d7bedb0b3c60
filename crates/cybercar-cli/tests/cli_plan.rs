//! `cybercar plan` end to end: the real binary, its stdout, stderr and exit codes.
use std::path::PathBuf;
use std::process::Output;

mod common;
use common::cybercar;

/// The paper's reference file (a copy of ../shared/reference/solea-nunes-2006.json).
fn reference_file() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/solea-nunes-2006.json")
}

fn scratch(name: &str, contents: &str) -> PathBuf {
    common::scratch_in("plan", name, contents)
}

/// The run's one-line JSON object (stdout holds exactly one line).
fn json_of(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout.clone()).unwrap();
    // Exactly one JSON object on stdout.
    assert_eq!(text.trim().lines().count(), 1);
    serde_json::from_str(text.trim()).expect("stdout is one JSON document")
}

#[test]
fn json_from_the_reference_file_matches_the_built_in_example() {
    let file = reference_file();
    let from_file = json_of(&cybercar(&[
        "plan",
        "--waypoints",
        file.to_str().unwrap(),
        "--json",
    ]));
    let built_in = json_of(&cybercar(&["plan", "--example", "solea", "--json"]));
    assert_eq!(from_file, built_in);
    let segments = from_file["segments"].as_array().unwrap();
    assert_eq!(segments.len(), 15);
    for seg in segments {
        for key in ["s", "t", "awx", "awy", "aw"] {
            assert!(seg[key].as_f64().is_some(), "segment key {key}");
        }
        assert!(seg["aw"].as_f64().unwrap() < 0.4);
    }
    let total = &from_file["total"];
    // s_fin within 0.1 % of the paper's 148.79 m; overall aw under ISO's 0.315.
    assert!((total["s"].as_f64().unwrap() - 148.79).abs() < 0.1488);
    assert!(total["aw"].as_f64().unwrap() < 0.315);
    let t_sum: f64 = segments.iter().map(|s| s["t"].as_f64().unwrap()).sum();
    // t_fin is the sum of the t_k (rounding of 15 additions).
    assert!((total["t"].as_f64().unwrap() - t_sum).abs() < 1e-9);
}

#[test]
fn table_has_table3_layout() {
    let out = cybercar(&["plan", "--example", "solea"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert!(lines[0]
        .split_whitespace()
        .eq(["no", "s_k", "t_k", "awx_k", "awy_k", "aw_k"]));
    // 2 header lines, 15 segments, the total line, the s_fin/t_fin line.
    assert_eq!(lines.len(), 2 + 15 + 2);
    let first: Vec<&str> = lines[2].split_whitespace().collect();
    assert_eq!(first[0], "1");
    assert_eq!(first[1], "17.00");
    assert!(lines[17].starts_with("Total r.m.s. acceler."));
    assert!(lines[18].starts_with("s_fin = 148.78"), "{}", lines[18]);
}

#[test]
fn toml_files_are_read_and_extra_keys_ignored() {
    let p = scratch(
        "two.toml",
        "title = \"demo\"\n[[waypoints]]\nname = \"a\"\nx = 0.0\ny = 0.0\ntheta = 0.0\n\
         [[waypoints]]\nx = 10.0\ny = 0.0\ntheta = 0.0\ncolour = 3\n",
    );
    let v = json_of(&cybercar(&[
        "plan",
        "--waypoints",
        p.to_str().unwrap(),
        "--json",
    ]));
    let s = v["segments"][0]["s"].as_f64().unwrap();
    // A straight quintic between collinear poses is the chord itself (quadrature to 1e-12).
    assert!((s - 10.0).abs() < 1e-9);
}

/// Runs a bad input and checks: exit 2, nothing on stdout, one line on stderr naming `needle`.
fn rejects(args: &[&str], needle: &str) {
    let out = cybercar(args);
    assert_eq!(out.status.code(), Some(2), "args {args:?}");
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(err.contains(needle), "{err:?} should mention {needle:?}");
}

#[test]
fn bad_inputs_exit_2_with_one_line() {
    let one = scratch(
        "one.json",
        r#"{"waypoints": [{"x": 0, "y": 0, "theta": 0}]}"#,
    );
    rejects(
        &["plan", "--waypoints", one.to_str().unwrap()],
        "at least two waypoints",
    );

    let same = scratch(
        "same.json",
        r#"{"waypoints": [{"x": 0, "y": 0, "theta": 0}, {"x": 5, "y": 0, "theta": 0},
            {"x": 5, "y": 0, "theta": 1}]}"#,
    );
    rejects(
        &["plan", "--waypoints", same.to_str().unwrap()],
        "waypoints 1 and 2",
    );

    let reverse = scratch(
        "reverse.json",
        r#"{"waypoints": [{"x": 0, "y": 0, "theta": 0}, {"x": 10, "y": 0, "theta": 3.14159265}]}"#,
    );
    rejects(
        &["plan", "--waypoints", reverse.to_str().unwrap()],
        "segment 0",
    );

    let nan = scratch(
        "nan.toml",
        "[[waypoints]]\nx = 0.0\ny = 0.0\ntheta = 0.0\n[[waypoints]]\nx = nan\ny = 1.0\ntheta = 0.0\n",
    );
    rejects(
        &["plan", "--waypoints", nan.to_str().unwrap()],
        "waypoint 1",
    );

    let broken = scratch("broken.json", r#"{"waypoints": [{"x": 0, "y": 0}"#);
    rejects(
        &["plan", "--waypoints", broken.to_str().unwrap()],
        "broken.json",
    );

    let missing_key = scratch("nokey.json", r#"{"points": []}"#);
    rejects(
        &["plan", "--waypoints", missing_key.to_str().unwrap()],
        "waypoints",
    );

    rejects(
        &["plan", "--waypoints", "/nonexistent/w.json"],
        "cannot read",
    );
    rejects(
        &["plan", "--example", "solea", "--wheelbase", "-1"],
        "wheelbase",
    );
}

#[test]
fn min_time_objective_and_its_options() {
    let out = cybercar(&[
        "plan",
        "--example",
        "solea",
        "--objective",
        "min-time",
        "--aw-total",
        "0.28",
        "--json",
    ]);
    let doc = json_of(&out);
    let t = doc["total"]["t"].as_f64().unwrap();
    let aw = doc["total"]["aw"].as_f64().unwrap();
    // The min-time acceptance bound (optimum 124.6 s + 2 %) and the whole-trip bound.
    assert!(t <= 127.0 && aw <= 0.28, "t {t} aw {aw}");
    let out = cybercar(&[
        "plan",
        "--example",
        "solea",
        "--objective",
        "min-time",
        "--speed-max",
        "1.0",
        "--json",
    ]);
    assert!(json_of(&out)["total"]["t"].as_f64().unwrap() > t);
    for (opt, value) in [
        ("--aw-total", "nan"),
        ("--speed-max", "0"),
        ("--jerk-max", "-1"),
    ] {
        rejects(
            &[
                "plan",
                "--example",
                "solea",
                "--objective",
                "min-time",
                opt,
                value,
            ],
            opt,
        );
    }
}

#[test]
fn waypoints_without_a_heading_get_the_chord_weighted_tangent_and_the_json_reports_it() {
    // Headings left out at 0, 1, 3 and 4; pinned at 2.
    let file = scratch(
        "unposed.json",
        r#"{"waypoints": [{"x": 0, "y": 0}, {"x": 20, "y": 0}, {"x": 30, "y": 10, "theta": 1.5},
            {"x": 30, "y": 30}, {"x": 10, "y": 40}]}"#,
    );
    let v = json_of(&cybercar(&[
        "plan",
        "--json",
        "--waypoints",
        file.to_str().unwrap(),
    ]));
    let theta: Vec<f64> = v["waypoints"]
        .as_array()
        .expect("the posed waypoints")
        .iter()
        .map(|w| w["theta"].as_f64().unwrap())
        .collect();
    // The first from its chord (along +x); waypoint 1 from Bessel's tangent: the unit chords
    // (1, 0) and (1, 1)/sqrt 2 weighted by the other chord's length, 10 sqrt 2 and 20.
    let (l0, l1) = (20.0f64, 200.0f64.sqrt());
    let m = (
        (l1 + l0 / 2f64.sqrt()) / (l0 + l1),
        (l0 / 2f64.sqrt()) / (l0 + l1),
    );
    assert_eq!(theta[0], 0.0);
    // 1e-15 rad: the same arithmetic in another order.
    assert!((theta[1] - m.1.atan2(m.0)).abs() < 1e-15, "{}", theta[1]);
    assert_eq!(theta[2], 1.5);
    // The last from its chord (10, 40) - (30, 30).
    assert!(
        (theta[4] - (10.0f64).atan2(-20.0)).abs() < 1e-15,
        "{}",
        theta[4]
    );
    assert!(v["total"]["aw"].as_f64().unwrap() < 0.4);
    // A waypoint where the path doubles back has no tangent: it must be given one.
    let back = scratch(
        "back.json",
        r#"{"waypoints": [{"x": 0, "y": 0}, {"x": 5, "y": 0}, {"x": 0, "y": 0}]}"#,
    );
    rejects(
        &["plan", "--waypoints", back.to_str().unwrap()],
        "waypoint 1: the path doubles back",
    );
}

#[test]
fn a_waypoint_file_with_a_cusp_plans_its_legs_and_refuses_reverse_on_the_last() {
    // Forward 10 m, then back 8 m and 3 m aside: two legs meeting at rest at waypoint 1.
    let file = scratch(
        "cusp.json",
        r#"{"waypoints": [{"x": 0.0, "y": 0.0, "theta": 0.0}, {"x": 10.0, "y": 0.0, "reverse": true}, {"x": 2.0, "y": -3.0, "theta": 0.0}]}"#,
    );
    let out = cybercar(&["plan", "--waypoints", file.to_str().unwrap(), "--json"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let legs = doc["legs"].as_array().unwrap();
    assert_eq!(legs.len(), 2);
    assert_eq!(
        (legs[0]["to"].as_u64(), legs[0]["reverse"].as_bool()),
        (Some(1), Some(false))
    );
    assert_eq!(
        (legs[1]["from"].as_u64(), legs[1]["reverse"].as_bool()),
        (Some(1), Some(true))
    );
    assert_eq!(legs[0]["t_end_s"], legs[1]["t_start_s"]);
    // The cusp keeps the body heading of the first leg's end (its chord: 0 rad).
    assert_eq!(doc["waypoints"][1]["theta"].as_f64(), Some(0.0));
    assert!(doc["stops"].as_array().unwrap().is_empty());

    let file = scratch(
        "reverse_last.json",
        r#"{"waypoints": [{"x": 12.0, "y": 2.0, "theta": 0.0}, {"x": 0.0, "y": 0.0, "theta": 0.0, "reverse": true}]}"#,
    );
    let out = cybercar(&["plan", "--waypoints", file.to_str().unwrap(), "--json"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("waypoint 1 is the last and says reverse"),
        "{err}"
    );
}
