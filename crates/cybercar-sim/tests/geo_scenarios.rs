//! Scenarios on geographic routes: `[path] waypoints_file` (relative to the scenario file),
//! `[path] origin`, the built-in `campus-shuttle`, and the route in the run log.
use cybercar_sim::plan::Plan;
use cybercar_sim::Scenario;

/// The built-in route file, as the repository has it.
const ROUTE: &str = include_str!("../routes/campus-shuttle.geojson");

/// A scenario TOML of the built-in's other tables with `path` as its `[path]` table.
fn with_path(path: &str) -> String {
    let base = cybercar_sim::scenario::builtin_source("campus-shuttle").unwrap();
    base.replace("builtin = \"campus-shuttle\"", path)
}

/// A directory of this test's own with the route file in it.
fn dir_with_route(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("cybercar-geo-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("routes")).unwrap();
    std::fs::write(dir.join("routes/route.geojson"), ROUTE).unwrap();
    dir
}

#[test]
fn a_waypoints_file_is_read_relative_to_the_scenario_file() {
    let dir = dir_with_route("relative");
    let file = dir.join("shuttle.toml");
    std::fs::write(
        &file,
        with_path("waypoints_file = \"routes/route.geojson\""),
    )
    .unwrap();
    // Loaded by its path from elsewhere (the test's working directory is the crate's).
    let sc = Scenario::load(file.to_str().unwrap()).unwrap();
    let from_file = Plan::for_scenario(&sc).unwrap().unwrap();
    let builtin = Plan::for_scenario(&Scenario::builtin("campus-shuttle").unwrap())
        .unwrap()
        .unwrap();
    // The same route: the same posed waypoints and trajectory, bit for bit.
    assert_eq!(from_file.waypoints(), builtin.waypoints());
    assert_eq!(
        from_file.trajectory().duration(),
        builtin.trajectory().duration()
    );
    assert_eq!(from_file.geo(), builtin.geo());
    let geo = from_file.geo().unwrap();
    assert_eq!((geo.origin.lat_deg, geo.origin.lon_deg), (40.186, -8.4163));
    assert_eq!(geo.stops.len(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_origin_moves_the_frame() {
    let dir = dir_with_route("origin");
    let file = dir.join("shuttle.toml");
    std::fs::write(
        &file,
        with_path("waypoints_file = \"routes/route.geojson\"\norigin = [40.186, -8.4155955]"),
    )
    .unwrap();
    let sc = Scenario::load(file.to_str().unwrap()).unwrap();
    let plan = Plan::for_scenario(&sc).unwrap().unwrap();
    let w = plan.waypoints();
    // Vertex 1 is the origin; vertex 0 lies 60 m west (0.02 m: the file's 1e-7 deg rounding).
    assert_eq!((w[1][0], w[1][1]), (0.0, 0.0));
    assert!((w[0][0] + 60.0).abs() < 0.02, "{}", w[0][0]);
    assert_eq!(plan.geo().unwrap().origin.lon_deg, -8.4155955);
    // The built-in takes an origin too.
    let text = cybercar_sim::scenario::builtin_source("campus-shuttle")
        .unwrap()
        .replace(
            "builtin = \"campus-shuttle\"",
            "builtin = \"campus-shuttle\"\norigin = [40.186, -8.4155955]",
        );
    let sc = Scenario::from_toml(&text, "t").unwrap();
    let again = Plan::for_scenario(&sc).unwrap().unwrap();
    assert_eq!(again.waypoints(), plan.waypoints());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_route_tables_name_the_key() {
    let err = |path: &str| {
        Scenario::from_toml(&with_path(path), "t")
            .unwrap_err()
            .to_string()
    };
    let e = err("waypoints_file = \"/nonexistent/route.geojson\"");
    assert!(
        e.contains("path.waypoints_file") && e.contains("/nonexistent/route.geojson: cannot read"),
        "{e}"
    );
    let e = err("builtin = \"solea\"\norigin = [40.0, -8.0]");
    assert!(
        e.contains("path.origin") && e.contains("geographic route"),
        "{e}"
    );
    let e = err("builtin = \"campus-shuttle\"\norigin = [91.0, -8.0]");
    assert!(
        e.contains("path.origin") && e.contains("latitude 91"),
        "{e}"
    );
    let e = err("builtin = \"solea\"\nwaypoints_file = \"r.geojson\"");
    assert!(e.contains("give one of"), "{e}");
    // A route file of the wrong order of coordinates names the file and the trap.
    let dir = dir_with_route("bad");
    let bad = dir.join("swapped.geojson");
    std::fs::write(
        &bad,
        r#"{"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": [[35.68, 139.76], [35.69, 139.77]]}}"#,
    )
    .unwrap();
    let file = dir.join("swapped.toml");
    std::fs::write(&file, with_path("waypoints_file = \"swapped.geojson\"")).unwrap();
    let e = Scenario::load(file.to_str().unwrap())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("path.waypoints_file") && e.contains("look like [latitude, longitude]"),
        "{e}"
    );
    // Far from its origin a route leaves the metric range, named as such.
    let e = err("builtin = \"campus-shuttle\"\norigin = [40.186, 10.0]");
    assert!(
        e.contains("m from the origin") && e.contains("outside"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_run_log_carries_the_route_and_a_metric_one_none() {
    let log = cybercar_sim::runner::run(&Scenario::builtin("campus-shuttle").unwrap()).unwrap();
    let geo = log.geo.as_ref().unwrap();
    assert_eq!(geo.waypoints.len(), log.waypoints.len());
    let json = serde_json::to_value(&log).unwrap();
    assert_eq!(json["geo"]["origin"]["lat"], 40.186);
    let metric = cybercar_sim::runner::run(&Scenario::builtin("soysal-fig5").unwrap()).unwrap();
    assert!(metric.geo.is_none());
    assert!(serde_json::to_value(&metric).unwrap().get("geo").is_none());
}
