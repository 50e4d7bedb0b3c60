use super::*;

/// The built-in campus route (two stops), as in the repository.
const CAMPUS: &str = include_str!("../../routes/campus-shuttle.geojson");

fn line(coords: &str) -> String {
    format!(
        r#"{{"type": "Feature", "properties": null, "geometry": {{"type": "LineString", "coordinates": {coords}}}}}"#
    )
}

fn collection(features: &[String]) -> String {
    format!(
        r#"{{"type": "FeatureCollection", "features": [{}]}}"#,
        features.join(", ")
    )
}

fn point(coords: &str, props: &str) -> String {
    format!(
        r#"{{"type": "Feature", "properties": {props}, "geometry": {{"type": "Point", "coordinates": {coords}}}}}"#
    )
}

fn err(text: &str) -> String {
    parse(text, None).unwrap_err().to_string()
}

#[test]
fn the_campus_route_reads_into_metres_with_its_two_stops() {
    let r = parse(CAMPUS, None).unwrap();
    assert_eq!(r.waypoints.len(), 11);
    assert_eq!(r.origin, GeoOrigin::new(40.186, -8.4163).unwrap());
    // The first position is the origin: exactly (0, 0).
    assert_eq!((r.waypoints[0].x, r.waypoints[0].y), (0.0, 0.0));
    assert!(r.waypoints.iter().all(|w| w.theta.is_none()));
    // The file's positions were made from these ENU points (m) by PROJ's topocentric
    // conversion and rounded to 1e-7 deg, 1.1 cm in latitude and 0.85 cm in longitude here:
    // 0.02 m covers the rounding.
    let made = [(60.0, 0.0), (140.0, 20.0), (130.0, 200.0), (30.0, 212.0)];
    for (k, (x, y)) in [1, 3, 8, 10].into_iter().zip(made) {
        let w = &r.waypoints[k];
        assert!(
            (w.x - x).abs() < 0.02 && (w.y - y).abs() < 0.02,
            "vertex {k}: ({}, {}) for ({x}, {y})",
            w.x,
            w.y
        );
    }
    assert_eq!(
        r.stops,
        vec![
            GeoStop {
                waypoint: 3,
                dwell_s: 20.0,
                name: Some("DEEC".into())
            },
            GeoStop {
                waypoint: 8,
                dwell_s: 30.0,
                name: Some("Cantina".into())
            },
        ]
    );
}

#[test]
fn the_inverse_conversion_returns_the_positions() {
    let r = parse(CAMPUS, None).unwrap();
    for (w, [lon, lat]) in r.waypoints.iter().zip(&r.positions) {
        let [lat2, lon2] = r.origin.to_geodetic(w.x, w.y);
        // Up to 250 m from the origin the tangent plane is 5 mm above the ground point and
        // d^3 / (2 R^2) = 2e-7 m beside it: far below 1e-9 deg (0.1 mm).
        assert!(
            (lat2 - lat).abs() < 1e-9 && (lon2 - lon).abs() < 1e-9,
            "{lat}, {lon} -> {lat2}, {lon2}"
        );
    }
}

#[test]
fn a_given_origin_moves_the_frame() {
    let origin = GeoOrigin::new(40.186, -8.4155955).unwrap();
    let r = parse(CAMPUS, Some(origin)).unwrap();
    assert_eq!(r.origin, origin);
    // Vertex 1 is the given origin.
    assert_eq!((r.waypoints[1].x, r.waypoints[1].y), (0.0, 0.0));
    // 60 m east of it lies vertex 0 (to the 0.02 m of the file's rounding).
    assert!(
        (r.waypoints[0].x + 60.0).abs() < 0.02,
        "{}",
        r.waypoints[0].x
    );
}

#[test]
fn an_altitude_is_ignored() {
    let flat = parse(&line("[[7.0, 46.0], [7.001, 46.0]]"), None).unwrap();
    let high = parse(&line("[[7.0, 46.0, 500.0], [7.001, 46.0, 900.0]]"), None).unwrap();
    assert_eq!(flat.waypoints, high.waypoints);
    // 0.001 deg of longitude at 46 deg on WGS84: PROJ's topocentric conversion (pyproj 3.8,
    // `+proj=cart` then `+proj=topocentric`) gives 77.463299098 m east; 1e-6 m is far above
    // the two double-precision computations' difference and far below a car's concern.
    assert!(
        (flat.waypoints[1].x - 77.463_299_098).abs() < 1e-6,
        "{}",
        flat.waypoints[1].x
    );
}

#[test]
fn a_bare_feature_and_a_bare_linestring_read() {
    let f = parse(&line("[[0.0, 0.0], [0.001, 0.0]]"), None).unwrap();
    let g = parse(
        r#"{"type": "LineString", "coordinates": [[0.0, 0.0], [0.001, 0.0]]}"#,
        None,
    )
    .unwrap();
    assert_eq!(f.waypoints, g.waypoints);
    assert!(f.stops.is_empty());
}

#[test]
fn out_of_range_positions_name_the_position() {
    // Longitudes beyond 90 deg: the positions cannot be [lat, lon] either.
    let e = err(&line("[[100.0, 0.0], [100.0, 91.0]]"));
    assert!(
        e.contains("position 1") && e.contains("latitude 91") && e.contains("-90 to 90"),
        "{e}"
    );
    let e = err(&line("[[0.0, 0.0], [181.0, 0.0]]"));
    assert!(!e.contains("look like"), "{e}");
    assert!(
        e.contains("position 1") && e.contains("longitude 181"),
        "{e}"
    );
}

#[test]
fn positions_in_latitude_longitude_order_are_named_as_swapped() {
    // Coimbra written as [lat, lon] with a position beyond 90 deg of "latitude": [-8.4, 140]
    // would be a longitude of 140 deg.
    let e = err(&line("[[40.186, -8.416], [40.187, 140.0]]"));
    assert!(e.contains("look like [latitude, longitude]"), "{e}");
    assert!(e.contains("position 1"), "{e}");
}

#[test]
fn fewer_than_two_distinct_positions_are_refused() {
    assert!(err(&line("[[7.0, 46.0]]")).contains("1 distinct position"));
    assert!(err(&line("[[7.0, 46.0], [7.0, 46.0, 10.0]]")).contains("1 distinct position"));
    assert!(err(&line("[]")).contains("0 distinct position"));
}

#[test]
fn other_geometries_and_a_second_linestring_are_refused() {
    let poly = r#"{"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [[[0,0],[1,0],[1,1],[0,0]]]}}"#;
    let e = err(&collection(&[poly.to_string()]));
    assert!(e.contains("feature 0 is a Polygon"), "{e}");
    let multi = r#"{"type": "Feature", "properties": {}, "geometry": {"type": "MultiLineString", "coordinates": [[[0,0],[1,0]]]}}"#;
    assert!(err(multi).contains("is a MultiLineString"));
    let two = collection(&[
        line("[[0.0, 0.0], [0.001, 0.0]]"),
        line("[[0.0, 0.0], [0.0, 0.001]]"),
    ]);
    let e = err(&two);
    assert!(e.contains("features 0 and 1 are both LineStrings"), "{e}");
    let none = collection(&[point("[0.0, 0.0]", r#"{"stop": true}"#)]);
    assert!(err(&none).contains("no LineString"));
    assert!(err("[1, 2]").starts_with("not GeoJSON"));
}

#[test]
fn a_stop_off_the_route_is_named() {
    // 0.0001 deg of latitude is 11 m: far from every vertex.
    let text = collection(&[
        line("[[0.0, 0.0], [0.001, 0.0]]"),
        point("[0.0005, 0.0001]", r#"{"stop": true, "name": "Gate"}"#),
    ]);
    let e = err(&text);
    assert!(
        e.contains(r#"stop point 1 ("Gate")"#) && e.contains("nearest route vertex"),
        "{e}"
    );
    // Without a name the index names it; 2e-6 deg (0.22 m) off a vertex is on it.
    let text = collection(&[
        line("[[0.0, 0.0], [0.001, 0.0]]"),
        point("[0.001, 0.000002]", r#"{"stop": true}"#),
        point("[0.003, 0.0]", r#"{"stop": true}"#),
    ]);
    let e = err(&text);
    assert!(e.starts_with("stop point 2 is"), "{e}");
}

#[test]
fn stop_properties_are_checked_and_plain_points_ignored() {
    let base = line("[[0.0, 0.0], [0.001, 0.0]]");
    let marker = point("[5.0, 5.0]", r#"{"marker-color": "red"}"#);
    let r = parse(&collection(&[base.clone(), marker]), None).unwrap();
    assert!(r.stops.is_empty());
    let bad = point("[0.001, 0.0]", r#"{"stop": true, "dwell_s": -1}"#);
    let e = err(&collection(&[base.clone(), bad]));
    assert!(e.contains("stop point 1: dwell_s"), "{e}");
    let bad = point("[0.001, 0.0]", r#"{"stop": "yes"}"#);
    assert!(err(&collection(&[base.clone(), bad])).contains("`stop` must be true or false"));
    let ok = point("[0.001, 0.0]", r#"{"stop": true}"#);
    let r = parse(&collection(&[base, ok]), None).unwrap();
    assert_eq!(
        r.stops,
        vec![GeoStop {
            waypoint: 1,
            dwell_s: 0.0,
            name: None
        }]
    );
}

#[test]
fn origins_out_of_range_or_unreadable_are_refused() {
    assert!(GeoOrigin::parse("40.2,-8.4").is_ok());
    assert_eq!(
        GeoOrigin::parse(" 40.5 , -8.25 ").unwrap(),
        GeoOrigin {
            lat_deg: 40.5,
            lon_deg: -8.25
        }
    );
    let e = GeoOrigin::parse("95,0").unwrap_err().to_string();
    assert!(e.contains("latitude 95") && e.starts_with("origin:"), "{e}");
    let e = GeoOrigin::parse("0,-181").unwrap_err().to_string();
    assert!(e.contains("longitude -181"), "{e}");
    assert!(GeoOrigin::parse("40.2").is_err());
    assert!(GeoOrigin::parse("a,b")
        .unwrap_err()
        .to_string()
        .contains("`a`"));
    assert!(GeoOrigin::new(f64::NAN, 0.0).is_err());
}

#[test]
fn geojson_is_told_by_name_or_by_type() {
    let p = std::path::Path::new;
    assert!(is_geojson(p("r.geojson"), ""));
    assert!(is_geojson(p("r.json"), &line("[]")));
    assert!(is_geojson(
        p("r.json"),
        r#"{"type": "FeatureCollection", "features": []}"#
    ));
    assert!(!is_geojson(p("r.json"), r#"{"waypoints": []}"#));
    assert!(!is_geojson(p("r.json"), r#"{"type": "waypoints"}"#));
}

#[test]
fn the_route_writes_back_as_geojson_with_its_stops() {
    let r = parse(CAMPUS, None).unwrap();
    let again = parse(&r.to_geojson(), None).unwrap();
    assert_eq!(again, r);
}
