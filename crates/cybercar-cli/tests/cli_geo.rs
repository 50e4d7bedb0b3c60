//! GeoJSON routes end to end on the real binary: `cybercar plan --waypoints ROUTE.geojson` (the
//! origin in `--json`, `--origin`, `route.png`, one line and exit 2 for each bad route) and
//! `cybercar run campus-shuttle --figures`.
use std::path::PathBuf;

mod common;
use common::{cybercar, json_of};

/// The built-in scenario's route (Coimbra, Polo II; two stops).
fn campus() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../cybercar-sim/routes/campus-shuttle.geojson")
}

fn scratch(name: &str, contents: &str) -> PathBuf {
    common::scratch_in("geo", name, contents)
}

/// One line on stderr and exit 2; returns the line.
fn refused(args: &[&str]) -> String {
    let out = cybercar(args);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(out.stdout.is_empty());
    err
}

fn feature(geometry: &str) -> String {
    format!(r#"{{"type": "Feature", "properties": {{}}, "geometry": {geometry}}}"#)
}

#[test]
fn a_geojson_route_plans_in_metres_and_reports_its_origin() {
    let route = campus();
    let doc = json_of(&cybercar(&[
        "plan",
        "--waypoints",
        route.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(doc["origin"]["lat"], 40.186);
    assert_eq!(doc["origin"]["lon"], -8.4163);
    let w = doc["waypoints"].as_array().unwrap();
    assert_eq!(w.len(), 11);
    // The origin is the first position, and every heading was chosen.
    assert_eq!(
        (w[0]["x"].as_f64(), w[0]["y"].as_f64()),
        (Some(0.0), Some(0.0))
    );
    assert!(w.iter().all(|p| p["theta"].as_f64().unwrap().is_finite()));
    // The route was drawn about 30 m east, 212 m north at its end (within the file's
    // 1e-7 deg rounding, 0.02 m).
    assert!((w[10]["x"].as_f64().unwrap() - 30.0).abs() < 0.02);
    assert!((w[10]["y"].as_f64().unwrap() - 212.0).abs() < 0.02);
    // 454 m of path: longer than the 451 m of chords, by the curves through the vertices.
    let s = doc["total"]["s"].as_f64().unwrap();
    assert!((451.0..460.0).contains(&s), "{s}");
    assert!(doc["total"]["aw"].as_f64().unwrap() <= 0.28);
    // The same route read as `.json` by its type is the same plan.
    let text = std::fs::read_to_string(&route).unwrap();
    let as_json = scratch("route.json", &text);
    let again = json_of(&cybercar(&[
        "plan",
        "--waypoints",
        as_json.to_str().unwrap(),
        "--json",
    ]));
    assert_eq!(again, doc);
}

#[test]
fn metric_waypoints_have_a_null_origin() {
    let doc = json_of(&cybercar(&["plan", "--example", "solea", "--json"]));
    assert!(doc["origin"].is_null());
}

#[test]
fn a_given_origin_moves_the_frame() {
    let route = campus();
    let doc = json_of(&cybercar(&[
        "plan",
        "--waypoints",
        route.to_str().unwrap(),
        "--origin",
        "40.186,-8.4155955",
        "--json",
    ]));
    assert_eq!(doc["origin"]["lon"], -8.4155955);
    let w = doc["waypoints"].as_array().unwrap();
    // Vertex 1 is the given origin; vertex 0 lies 60 m west of it (0.02 m: the rounding).
    assert_eq!(w[1]["x"].as_f64(), Some(0.0));
    assert!((w[0]["x"].as_f64().unwrap() + 60.0).abs() < 0.02);
    // A negative latitude is a value, not a flag; the frame moves, the path's length does not
    // change by more than the tangent plane's distortion (< 1e-6 relative here).
    let far = json_of(&cybercar(&[
        "plan",
        "--waypoints",
        route.to_str().unwrap(),
        "--origin",
        "40.1861,-8.4150",
        "--json",
    ]));
    let (a, b) = (
        doc["total"]["s"].as_f64().unwrap(),
        far["total"]["s"].as_f64().unwrap(),
    );
    assert!(((a - b) / a).abs() < 1e-6, "{a} {b}");
}

#[test]
fn bad_origins_are_one_line_and_exit_2() {
    let route = campus();
    let r = route.to_str().unwrap();
    let e = refused(&["plan", "--waypoints", r, "--origin", "-95,3"]);
    assert!(e.contains("latitude -95"), "{e}");
    let e = refused(&["plan", "--waypoints", r, "--origin", "40,200"]);
    assert!(e.contains("longitude 200"), "{e}");
    let e = refused(&["plan", "--waypoints", r, "--origin", "40"]);
    assert!(e.contains("LAT,LON"), "{e}");
    let e = refused(&["plan", "--example", "solea", "--origin", "40,-8"]);
    assert!(e.contains("GeoJSON routes only"), "{e}");
    let metric = scratch(
        "metric.json",
        r#"{"waypoints": [{"x": 0, "y": 0}, {"x": 10, "y": 0}]}"#,
    );
    let e = refused(&[
        "plan",
        "--waypoints",
        metric.to_str().unwrap(),
        "--origin",
        "40,-8",
    ]);
    assert!(e.contains("GeoJSON routes only"), "{e}");
}

#[test]
fn bad_routes_are_one_line_naming_what_is_wrong_and_exit_2() {
    let line = |c: &str| feature(&format!(r#"{{"type": "LineString", "coordinates": {c}}}"#));
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "lat.geojson",
            line("[[100.0, 0.0], [100.0, 95.0]]"),
            "position 1 of the LineString: latitude 95 deg is outside -90 to 90",
        ),
        (
            "lon.geojson",
            line("[[0.0, 0.0], [-180.5, 0.0]]"),
            "longitude -180.5 deg is outside -180 to 180",
        ),
        (
            "swapped.geojson",
            line("[[35.68, 139.76], [35.69, 139.77]]"),
            "look like [latitude, longitude]",
        ),
        (
            "one.geojson",
            line("[[7.0, 46.0], [7.0, 46.0]]"),
            "1 distinct position(s)",
        ),
        (
            "polygon.geojson",
            feature(r#"{"type": "Polygon", "coordinates": [[[0,0],[0.001,0],[0,0.001],[0,0]]]}"#),
            "feature 0 is a Polygon",
        ),
        (
            "two.geojson",
            format!(
                r#"{{"type": "FeatureCollection", "features": [{}, {}]}}"#,
                line("[[0.0, 0.0], [0.001, 0.0]]"),
                line("[[0.0, 0.0], [0.0, 0.001]]")
            ),
            "features 0 and 1 are both LineStrings",
        ),
        (
            "offroute.geojson",
            format!(
                r#"{{"type": "FeatureCollection", "features": [{}, {{"type": "Feature", "properties": {{"stop": true, "name": "Gate"}}, "geometry": {{"type": "Point", "coordinates": [0.0004, 0.0001]}}}}]}}"#,
                line("[[0.0, 0.0], [0.001, 0.0]]")
            ),
            r#"stop point 1 ("Gate") is 45.9 m from the nearest route vertex (position 0)"#,
        ),
    ];
    for (name, text, want) in cases {
        let p = scratch(name, &text);
        let e = refused(&["plan", "--waypoints", p.to_str().unwrap()]);
        assert!(e.contains(name) && e.contains(want), "{name}: {e}");
    }
}

#[test]
fn plan_figures_of_a_route_add_the_route_with_its_stops() {
    let dir = std::env::temp_dir().join(format!("cybercar-cli-geo-fig-{}", std::process::id()));
    let route = campus();
    let out = cybercar(&[
        "plan",
        "--waypoints",
        route.to_str().unwrap(),
        "--figures",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = std::fs::read(dir.join("route.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // IHDR: width and height, big-endian, at bytes 16..24: the figures' 1200 x 800 px.
    assert_eq!(&png[16..24], &[0, 0, 4, 176, 0, 0, 3, 32]);
    // A metric plan writes no route figure.
    let metric_dir = dir.join("metric");
    let out = cybercar(&[
        "plan",
        "--example",
        "solea",
        "--figures",
        metric_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    assert!(metric_dir.join("path.png").exists());
    assert!(!metric_dir.join("route.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_run_on_a_route_writes_its_route_figure() {
    let dir = std::env::temp_dir().join(format!("cybercar-cli-geo-run-{}", std::process::id()));
    let out = cybercar(&[
        "run",
        "campus-shuttle",
        "--figures",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "accelerations.png",
            "errors.png",
            "path.png",
            "route.png",
            "steering.png",
            "velocity.png"
        ]
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The tracking SMC stays on the planned path: within 2 mm (1.77 mm measured, through both stops).
    assert!(doc["metrics"]["max_lateral_error_m"].as_f64().unwrap() < 2e-3);
    std::fs::remove_dir_all(&dir).unwrap();
}
