//! `cybercar plan` on routes: stops, speed zones and a moving start from the real binary; the
//! JSON's legs and stops, and every bad route field as one line and exit 2.
use std::path::PathBuf;
use std::process::Output;

mod common;
use common::{cybercar, json_of};

/// The worked example of docs/planner.md.
fn example() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/route-three-stops.json")
}

fn scratch(name: &str, contents: &str) -> PathBuf {
    common::scratch_in("route", name, contents)
}

/// One line on stderr, exit 2, nothing on stdout; the line.
fn refused(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(out.stdout.is_empty());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    err
}

#[test]
fn the_worked_example_reports_its_legs_and_stops() {
    let file = example();
    for objective in ["paper", "min-time"] {
        let doc = json_of(&cybercar(&[
            "plan",
            "--waypoints",
            file.to_str().unwrap(),
            "--objective",
            objective,
            "--json",
        ]));
        let legs = doc["legs"].as_array().unwrap();
        let spans: Vec<(u64, u64)> = legs
            .iter()
            .map(|l| (l["from"].as_u64().unwrap(), l["to"].as_u64().unwrap()))
            .collect();
        assert_eq!(spans, [(0, 3), (3, 7), (7, 11), (11, 15)]);
        let stops = doc["stops"].as_array().unwrap();
        let names: Vec<&str> = stops.iter().map(|s| s["name"].as_str().unwrap()).collect();
        assert_eq!(names, ["d: north gate", "h: library", "l: crossing"]);
        for (s, dwell) in stops.iter().zip([10.0, 20.0, 0.0]) {
            let wait = s["depart_s"].as_f64().unwrap() - s["arrive_s"].as_f64().unwrap();
            // Rounding of one addition of numbers of order 100 s.
            assert!((wait - dwell).abs() < 1e-12, "{wait}");
        }
        for (l, s) in legs.windows(2).zip(stops) {
            assert_eq!(l[0]["t_end_s"], s["arrive_s"]);
            assert_eq!(l[1]["t_start_s"], s["depart_s"]);
        }
        assert!(doc["segments"]
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s["aw"].as_f64().unwrap() < 0.4));
        // t_fin counts the 30 s of dwell; the trip's aw is over the moving time.
        let t_fin = doc["total"]["t"].as_f64().unwrap();
        assert_eq!(t_fin, legs[3]["t_end_s"].as_f64().unwrap());
        assert!(doc["total"]["aw"].as_f64().unwrap() <= 0.28);
    }
    // The table names the stops and the moving time; without stops it has neither.
    let out = cybercar(&["plan", "--waypoints", file.to_str().unwrap()]);
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("4 legs, moving 176.0663 s"), "{table}");
    assert!(
        table.contains("stop at waypoint 7 (h: library): 78.61 s -> 98.61 s"),
        "{table}"
    );
    let plain = cybercar(&["plan", "--example", "solea"]);
    assert!(!String::from_utf8(plain.stdout).unwrap().contains("legs"));
    // Without stops the JSON has one leg and no stops.
    let plain = json_of(&cybercar(&["plan", "--example", "solea", "--json"]));
    assert_eq!(plain["legs"].as_array().unwrap().len(), 1);
    assert!(plain["stops"].as_array().unwrap().is_empty());
}

#[test]
fn a_moving_start_plans_from_its_speed_and_refuses_contradictions() {
    let straight = scratch(
        "straight.json",
        r#"{"waypoints": [{"x": 0, "y": 0, "theta": 0}, {"x": 30, "y": 0}, {"x": 60, "y": 5}]}"#,
    );
    let doc = json_of(&cybercar(&[
        "plan",
        "--waypoints",
        straight.to_str().unwrap(),
        "--start-speed",
        "1.5",
        "--start-accel",
        "0.05",
        "--json",
    ]));
    assert!(doc["segments"].as_array().unwrap().len() == 2);
    let e = refused(&cybercar(&[
        "plan",
        "--waypoints",
        straight.to_str().unwrap(),
        "--start-speed",
        "-1",
    ]));
    assert!(e.contains("--start-speed") && e.contains("range"), "{e}");
    let first_stop = scratch(
        "first-stop.json",
        r#"{"waypoints": [{"x": 0, "y": 0, "theta": 0, "stop": true}, {"x": 30, "y": 0}]}"#,
    );
    let e = refused(&cybercar(&[
        "plan",
        "--waypoints",
        first_stop.to_str().unwrap(),
        "--start-speed",
        "1",
    ]));
    assert!(
        e.contains("waypoint 0") && e.contains("moving start"),
        "{e}"
    );
}

#[test]
fn bad_route_fields_are_one_line_naming_the_waypoint() {
    for (record, wanted) in [
        (
            r#"{"x": 30, "y": 0, "stop": true, "dwell_s": -1}"#,
            "dwell_s",
        ),
        (r#"{"x": 30, "y": 0, "speed_max": 0}"#, "speed_max"),
        (r#"{"x": 30, "y": 0, "speed_max": -2}"#, "speed_max"),
    ] {
        let text = format!(
            r#"{{"waypoints": [{{"x": 0, "y": 0, "theta": 0}}, {record}, {{"x": 60, "y": 5}}]}}"#
        );
        let file = scratch("bad.json", &text);
        let e = refused(&cybercar(&["plan", "--waypoints", file.to_str().unwrap()]));
        assert!(e.contains("waypoint 1") && e.contains(wanted), "{e}");
    }
    let toml = scratch(
        "bad.toml",
        "[[waypoints]]\nx = 0.0\ny = 0.0\n[[waypoints]]\nx = 30.0\ny = 0.0\nstop = true\ndwell_s = nan\n",
    );
    let e = refused(&cybercar(&["plan", "--waypoints", toml.to_str().unwrap()]));
    assert!(e.contains("waypoint 1") && e.contains("dwell_s"), "{e}");
}
