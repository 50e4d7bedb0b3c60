//! `route.png` of a geographic route: the planned path (and a run's driven one) in the route's
//! east-north-up frame (x east, y north, m from the origin), every vertex numbered, and each stop
//! ringed and named with its dwell time.

use cybercar_core::reference::RefSample;
use cybercar_sim::geo::GeoRoute;
use cybercar_sim::RunLog;

use super::signals::{thin, Lookup};
use super::{xy, Figure, Panel, Series, SeriesKind, MAX_POINTS};

/// Radius of the ring drawn round a stop, m (a bus-stop's few metres, visible at route scale).
const STOP_RING_M: f64 = 4.0;

/// The route figure of a plan: `route` from trajectory samples (ascending `t`) and the posed
/// waypoints (x m, y m, theta rad; the route's vertices in order).
pub fn route_figure(
    samples: &[RefSample<f64>],
    waypoints: &[[f64; 3]],
    route: &GeoRoute,
) -> Figure {
    let x: Vec<f64> = samples.iter().map(|s| s.pose.x).collect();
    let y: Vec<f64> = samples.iter().map(|s| s.pose.y).collect();
    figure(xy(&x, &y), None, waypoints, route)
}

/// The route figure of a run on a geographic route (`None` for other runs): the planned path,
/// the driven one, the vertices and the stops.
pub fn run_route_figure(log: &RunLog, l: &Lookup) -> Option<Figure> {
    let route = log.geo.as_ref()?;
    let planned: Vec<(f64, f64)> = log.planned_path.iter().map(|p| (p[0], p[1])).collect();
    let driven = xy(l.state("x")?, l.state("y")?);
    let mut f = figure(
        thin(&planned, MAX_POINTS),
        Some(driven),
        &log.waypoints,
        route,
    );
    f.title = format!("{}: {}", log.scenario, f.title);
    Some(f)
}

fn figure(
    planned: Vec<(f64, f64)>,
    driven: Option<Vec<(f64, f64)>>,
    waypoints: &[[f64; 3]],
    route: &GeoRoute,
) -> Figure {
    let mut series = vec![Series {
        label: "planned path".into(),
        points: planned,
        kind: SeriesKind::Desired,
    }];
    if let Some(points) = driven {
        series.push(Series {
            label: "driven".into(),
            points,
            kind: SeriesKind::Real,
        });
    }
    for (i, stop) in route.stops.iter().enumerate() {
        let Some([cx, cy, _]) = waypoints.get(stop.waypoint).copied() else {
            continue;
        };
        let ring = (0..=48)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 48.0;
                (cx + STOP_RING_M * a.cos(), cy + STOP_RING_M * a.sin())
            })
            .collect();
        series.push(Series {
            label: format!("stop at {}: {}", stop.waypoint, stop_label(stop)),
            points: ring,
            kind: SeriesKind::Other(i + 2),
        });
    }
    let markers = waypoints
        .iter()
        .enumerate()
        .map(|(k, w)| {
            let label = match route.stops.iter().find(|s| s.waypoint == k) {
                Some(s) => format!("{k} {}", stop_label(s)),
                None => k.to_string(),
            };
            (w[0], w[1], label)
        })
        .collect();
    let o = route.origin;
    Figure {
        name: "route".into(),
        title: format!(
            "route from {:.6} deg {}, {:.6} deg {} (WGS84 east-north-up)",
            o.lat_deg.abs(),
            if o.lat_deg < 0.0 { 'S' } else { 'N' },
            o.lon_deg.abs(),
            if o.lon_deg < 0.0 { 'W' } else { 'E' },
        ),
        panels: vec![Panel {
            title: format!("{} vertices, {} stops", waypoints.len(), route.stops.len()),
            x_desc: "east [m]".into(),
            y_desc: "north [m]".into(),
            series,
            markers,
            equal_axes: true,
        }],
    }
}

/// `DEEC, dwell 20 s` (or `dwell 20 s` for a stop without a name).
fn stop_label(s: &cybercar_sim::geo::GeoStop) -> String {
    match &s.name {
        Some(n) => format!("{n}, dwell {} s", s.dwell_s),
        None => format!("dwell {} s", s.dwell_s),
    }
}
