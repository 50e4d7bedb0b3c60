//! End-to-end runs of the real `cybercar` binary: run, list, table4 and their errors.

use std::process::Command;

fn cybercar(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_cybercar"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("cybercar-cli-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn list_controllers_names_every_kind_with_its_vehicle() {
    let (code, out, _) = cybercar(&["list", "--controllers"]);
    assert_eq!(code, 0);
    let rows: Vec<Vec<&str>> = out
        .lines()
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(
        rows.len(),
        cybercar_sim::controller::CONTROLLER_KINDS.len(),
        "{out}"
    );
    for (kind, vehicle, direction) in [
        ("tracking-smc", "car", "reverses"),
        ("kanayama", "car", "reverses"),
        ("lqr", "car", "reverses"),
        ("polar-smc", "car", "forward-only"),
        ("cmsmc", "agv", "forward-only"),
        ("cascade", "agv", "reverses"),
    ] {
        assert!(
            rows.contains(&vec![kind, vehicle, direction]),
            "{kind} {vehicle} {direction} missing from:\n{out}"
        );
    }
}

#[test]
fn list_names_every_builtin() {
    let (code, out, _) = cybercar(&["list"]);
    assert_eq!(code, 0);
    for name in [
        "solea-a",
        "solea-b",
        "solea-c",
        "solea-d",
        "solea-e",
        "solea-f",
        "solea-g",
        "soysal-fig5",
        "soysal-fig6",
        "soysal-fig7",
        "soysal-fig8",
        "agv-cascade",
        "agv-dock",
    ] {
        assert!(
            out.lines().any(|l| l.starts_with(name)),
            "{name} missing from:\n{out}"
        );
    }
}

#[test]
fn run_json_is_one_object_with_every_metric_key() {
    let (code, out, err) = cybercar(&["run", "soysal-fig5", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    assert_eq!(v["scenario"], "soysal-fig5");
    let m = v["metrics"].as_object().unwrap();
    for k in cybercar_sim::metrics::TABLE4_KEYS
        .iter()
        .chain(cybercar_sim::metrics::EXTRA_KEYS.iter())
        .chain(cybercar_sim::metrics::COMFORT_KEYS.iter())
    {
        assert!(m.contains_key(*k), "missing {k}");
    }
    // No accelerations in Soysal's velocity / direction experiment: no comfort class.
    assert_eq!(v["comfort_class"], serde_json::json!({}));
    // Table 4's rows do not apply to Soysal's velocity / direction experiment: null.
    assert!(m["max_lateral_error_m"].is_null());
    assert!(m["rms_velocity_error_m_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn seed_changes_noise_and_repeats_exactly() {
    let a = cybercar(&["run", "solea-c", "--json", "--seed", "5"]);
    let b = cybercar(&["run", "solea-c", "--json", "--seed", "5"]);
    let c = cybercar(&["run", "solea-c", "--json", "--seed", "6"]);
    assert_eq!(a.0, 0, "{}", a.2);
    assert_eq!(a.1, b.1, "same seed, same output");
    assert_ne!(a.1, c.1, "another seed, other noise");
}

#[test]
fn table_output_is_aligned() {
    let (code, out, err) = cybercar(&["run", "soysal-fig6"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<&str> = out.lines().skip(1).collect();
    // Only the metrics an AGV reference run reports: the velocity and direction
    // errors, torque peaks and chattering, convergence, duration, recovery: no rows of `-`.
    assert!(rows.len() >= 8, "{out}");
    assert!(rows.iter().all(|r| !r.trim_end().ends_with('-')), "{out}");
    assert!(!out.contains("max_lateral_error_m"), "{out}");
    assert!(out.contains("rms_velocity_error_m_s"), "{out}");
    // Values are right-aligned in one column: every row has the same length.
    let len = rows[0].len();
    assert!(rows.iter().all(|r| r.len() == len), "{out}");
}

#[test]
fn a_paper_case_prints_the_papers_value_beside_ours() {
    let (code, out, err) = cybercar(&["run", "solea-d"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.lines().nth(1).unwrap().contains("paper (D)"), "{out}");
    // Table 4 column D: max lateral error 0.0341 m (the paper's printed value).
    let row = out
        .lines()
        .find(|l| l.trim_start().starts_with("max_lateral_error_m"))
        .unwrap();
    assert!(row.trim_end().ends_with("0.0341"), "{row}");
    // Path following: the longitudinal rows do not apply and are not printed.
    assert!(!out.contains("longitudinal_error"), "{out}");
    assert!(out.lines().all(|l| !l.trim_end().ends_with(" -")), "{out}");
}

#[test]
fn malformed_file_names_field_and_line_and_exits_2() {
    let p = temp_file(
        "bad.toml",
        "name = \"bad\"\n[agv]\nmass_kg = 17.0\nwheel_radious_m = 0.1\n[controller]\nkind = \"cmsmc\"\n",
    );
    let (code, out, err) = cybercar(&["run", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(out.is_empty(), "no partial output: {out}");
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(
        err.contains("wheel_radious_m") && err.contains("line 4"),
        "{err}"
    );
}

#[test]
fn invalid_value_names_the_field() {
    let p = temp_file(
        "neg.toml",
        "name = \"neg\"\nperiod_s = -0.01\n[agv]\n[controller]\nkind = \"cmsmc\"\n[reference]\nvelocity = { kind = \"constant\", offset = 0.3 }\ndirection = { kind = \"constant\" }\n",
    );
    let (code, _, err) = cybercar(&["run", p.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("period_s"), "{err}");
}

#[test]
fn reversing_errors_are_one_line_and_exit_2() {
    let base =
        "name = \"rev\"\nperiod_s = 0.001\n[car]\nwheelbase_m = 2.0\nsteering_limit_rad = 1.0\n";
    for (kind, waypoints, expected) in [
        (
            "polar-smc",
            "[{ x = 12.0, y = 2.0, theta = 0.0, reverse = true }, [0.0, 0.0, 0.0]]",
            "`polar-smc` cannot drive backwards",
        ),
        (
            "tracking-smc",
            "[[0.0, 0.0, 0.0], { x = 12.0, y = 2.0, theta = 0.0, reverse = true }]",
            "waypoint 1 is the last and says reverse",
        ),
    ] {
        let text = format!(
            "{base}[path]\nwaypoints = {waypoints}\n[controller]\nkind = \"{kind}\"\nlimits = {{ steering_max = 1.0 }}\n"
        );
        let p = temp_file(&format!("rev-{kind}.toml"), &text);
        let (code, out, err) = cybercar(&["run", p.to_str().unwrap()]);
        assert_eq!(code, 2, "{err}");
        assert!(out.is_empty(), "{out}");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
        assert!(err.contains(expected), "{err}");
    }
}

#[test]
fn unknown_scenario_exits_2() {
    let (code, out, err) = cybercar(&["run", "no-such-scenario"]);
    assert_eq!(code, 2);
    assert!(out.is_empty());
    assert!(
        err.contains("no-such-scenario") && err.starts_with("error:"),
        "{err}"
    );
}

#[test]
fn table4_json_has_every_case_and_the_paper() {
    let (code, out, err) = cybercar(&["table4", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    for case in ["A", "B", "C", "D", "E", "F", "G"] {
        let m = v["cases"][case]
            .as_object()
            .unwrap_or_else(|| panic!("case {case}"));
        assert!(m["overall_rms_accel_m_s2"].as_f64().unwrap() > 0.0);
    }
    // The paper's values keyed as the reference file's "metrics" object: metric -> case.
    assert_eq!(v["paper"]["overall_rms_accel_m_s2"]["A"], 0.2904);
    assert!(v["paper"]["max_longitudinal_error_m"]["D"].is_null());
    // Path following has no longitudinal error: null in ours too.
    assert!(v["cases"]["D"]["max_longitudinal_error_m"].is_null());
    // Beyond the paper's table: the feed-forward columns, each cell's ratio to the paper (F's angle
    // from the car's heading error), the r.m.s. window and the configuration.
    for case in ["D-ff", "E-ff", "F-ff"] {
        assert!(v["cases"][case].is_object(), "case {case}");
    }
    assert_eq!(v["rms_window"], "trajectory");
    assert_eq!(v["configuration"], "built-in");
    let f_car = v["cases"]["F"]["max_angular_error_at_car_rad"]
        .as_f64()
        .unwrap();
    let r = v["ratios"]["max_angular_error_rad"]["F"].as_f64().unwrap();
    // The ratio is ours / the paper's 0.1378, computed from the same f64: equal to rounding.
    assert!((r - f_car / 0.1378).abs() < 1e-12, "{r} vs {f_car}");
    let within = v["verdict"]["within"].as_array().unwrap().len();
    let outside = v["verdict"]["outside"].as_array().unwrap().len();
    assert_eq!(within + outside, 12);
}

#[test]
fn table4_replica_has_the_same_json_shape() {
    let (code, out, err) = cybercar(&["table4", "--json", "--replica"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    assert_eq!(v["configuration"], "replica");
    for key in [
        "cases",
        "paper",
        "ratios",
        "verdict",
        "rms_window",
        "cell_sources",
    ] {
        assert!(!v[key].is_null(), "{key}");
    }
    // The replica runs at 10 ms; the r.m.s. window is the trajectory's 138.2 s.
    let w = v["cases"]["A"]["rms_window_s"].as_f64().unwrap();
    let d = v["cases"]["A"]["duration_s"].as_f64().unwrap();
    // The 5 s rest tail is outside the window (to one 10 ms step).
    assert!(
        (d - w - 5.0).abs() <= 0.01 + 1e-9,
        "window {w}, duration {d}"
    );
}
