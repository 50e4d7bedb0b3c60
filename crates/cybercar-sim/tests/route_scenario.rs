//! `[path]` routes: inline-table waypoints with stops and speed zones, a moving start, their
//! errors (naming the waypoint and the field), and a run that starts moving without a transient.

use cybercar_sim::plan::Plan;
use cybercar_sim::runner::run;
use cybercar_sim::scenario::{builtin_source, PathWaypoint, Scenario};

/// solea-a with its `[path]` replaced by `path` (the lines after `[path]`).
fn with_path(path: &str) -> String {
    builtin_source("solea-a")
        .unwrap()
        .replace("builtin = \"solea\"", path)
}

const ROUTE: &str = r#"waypoints = [
    [3.0, 7.0, 0.0],
    { x = 20.0, y = 7.0, theta = 0.0, speed_max = 0.8 },
    { x = 22.0, y = 9.0, theta = 1.5707963267948966, stop = true, dwell_s = 5.0, name = "c" },
    [22.0, 18.0, 1.5707963267948966],
]"#;

#[test]
fn inline_tables_plan_stops_and_zones_and_serialise_back_as_given() {
    let sc = Scenario::from_toml(&with_path(ROUTE), "t").unwrap();
    let w = sc.path.as_ref().unwrap().waypoints.clone().unwrap();
    assert_eq!(w[0], PathWaypoint::posed(3.0, 7.0, 0.0));
    assert!(w[2].table && w[2].stop == Some(true) && w[2].dwell_s == Some(5.0));
    assert_eq!(w[2].name.as_deref(), Some("c"));
    let plan = Plan::for_scenario(&sc).unwrap().unwrap();
    let t = plan.trajectory();
    let stop = &t.stops()[0];
    assert_eq!((stop.waypoint, stop.name.as_deref()), (2, Some("c")));
    // Rounding of one addition of numbers of order 10 s.
    assert!((stop.depart_s - stop.arrive_s - 5.0).abs() < 1e-12);
    assert_eq!(plan.sample(stop.arrive_s + 2.5).v, 0.0);
    assert!(t.segments()[1].profile.max_speed() <= 0.8);
    // Arrays stay arrays, tables tables, with the keys given.
    let text = toml::to_string(&sc).unwrap();
    let again: Scenario = toml::from_str(&text).unwrap();
    assert_eq!(again.path.unwrap().waypoints.unwrap(), w);
    assert!(
        text.contains("dwell_s = 5.0") && !text.contains("stop = false"),
        "{text}"
    );
}

#[test]
fn bad_route_fields_name_the_waypoint_and_the_field() {
    for (bad, field) in [
        ("dwell_s = -1.0", "path.waypoints[2].dwell_s"),
        ("dwell_s = nan", "path.waypoints[2].dwell_s"),
        ("speed_max = 0.0", "path.waypoints[2].speed_max"),
        ("speed_max = nan", "path.waypoints[2].speed_max"),
    ] {
        let text = with_path(&ROUTE.replace("dwell_s = 5.0", bad));
        let e = Scenario::from_toml(&text, "t").unwrap_err().to_string();
        assert!(e.contains(field), "{bad}: {e}");
    }
    let unknown = with_path(&ROUTE.replace("dwell_s = 5.0", "dwell = 5.0"));
    let e = Scenario::from_toml(&unknown, "t").unwrap_err().to_string();
    assert!(e.contains("waypoint 2") && e.contains("`dwell`"), "{e}");
    let no_y = with_path(&ROUTE.replace("{ x = 20.0, y = 7.0,", "{ x = 20.0,"));
    let e = Scenario::from_toml(&no_y, "t").unwrap_err().to_string();
    assert!(e.contains("waypoint 1") && e.contains("`y`"), "{e}");
    let negative = with_path(&format!("{ROUTE}\nstart_speed = -1.0"));
    let e = Scenario::from_toml(&negative, "t").unwrap_err().to_string();
    assert!(e.contains("path.start_speed"), "{e}");
    let moving_stop = with_path(&format!(
        "{}\nstart_speed = 1.0",
        ROUTE.replace(
            "[3.0, 7.0, 0.0]",
            "{ x = 3.0, y = 7.0, theta = 0.0, stop = true }"
        )
    ));
    let sc = Scenario::from_toml(&moving_stop, "t");
    let e = match sc {
        Ok(sc) => Plan::for_scenario(&sc).unwrap_err().to_string(),
        Err(e) => e.to_string(),
    };
    assert!(
        e.contains("waypoint 0") && e.contains("moving start"),
        "{e}"
    );
}

#[test]
fn a_moving_start_runs_without_a_start_transient() {
    // From c on the 9 m straight at 1 m/s, accelerating at 0.05 m/s^2, tracked 20 s.
    let path = r#"waypoints = [[22.0, 9.0, 1.5707963267948966], [22.0, 18.0, 1.5707963267948966], [20.0, 20.0, 3.141592653589793], [10.0, 20.0, 3.141592653589793]]
start_speed = 1.0
start_accel = 0.05"#;
    let text = with_path(path).replace(
        "log_decimation = 10",
        "log_decimation = 10\nduration_s = 20.0",
    );
    let sc = Scenario::from_toml(&text, "t").unwrap();
    let plan = Plan::for_scenario(&sc).unwrap().unwrap();
    let r0 = plan.sample(0.0);
    assert_eq!((r0.v, r0.accel_long), (1.0, 0.05));
    let log = run(&sc).unwrap();
    let m = |k: &str| log.metrics[k].unwrap();
    // The car starts at the planned speed: no step to follow, so the longitudinal error stays
    // below what the same law keeps from rest on the whole Solea path (solea-a: 0.0265 m in
    // tests/data/golden.json) and the longitudinal acceleration at the plan's (|a| <= 0.6 by
    // the planner's peak bound; a car at rest under a 1 m/s reference would need ~1 m/s within
    // the speed lag's 0.25 s, ~4 m/s^2).
    assert!(
        m("max_longitudinal_error_m") < 0.0265,
        "{}",
        m("max_longitudinal_error_m")
    );
    assert!(
        m("max_longitudinal_accel_m_s2") < 0.6,
        "{}",
        m("max_longitudinal_accel_m_s2")
    );
    eprintln!(
        "moving start: max long. error {:.2e} m, max long. accel {:.3} m/s^2, overall rms {:.4} m/s^2",
        m("max_longitudinal_error_m"),
        m("max_longitudinal_accel_m_s2"),
        m("overall_rms_accel_m_s2")
    );
}
