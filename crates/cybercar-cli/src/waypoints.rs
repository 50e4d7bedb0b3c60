//! Reading waypoint files: JSON or TOML with a top-level `waypoints` array of {x, y, theta};
//! a waypoint's `theta` may be left out, and the planner chooses it
//! ([`cybercar_core::planner::headings`]); `stop`, `dwell_s`, `name` and `speed_max` make a
//! route with stops and speed zones ([`cybercar_core::planner::route`]). A GeoJSON route (a name
//! ending in `.geojson`, or JSON whose `"type"` is `Feature` or `FeatureCollection`) is read by
//! [`cybercar_sim::geo`] into metric waypoints of its local east-north-up frame, its stop Points
//! marked on their vertices.

use std::path::Path;

use cybercar_core::planner::Waypoint;
use cybercar_core::Pose;
use serde::Deserialize;

/// One waypoint as written in a file (other keys are ignored).
#[derive(Debug, Deserialize)]
struct WaypointRecord {
    x: f64,
    y: f64,
    #[serde(default)]
    theta: Option<f64>,
    #[serde(default)]
    stop: bool,
    #[serde(default)]
    dwell_s: f64,
    #[serde(default)]
    name: Option<String>,
    #[serde(default)]
    speed_max: Option<f64>,
    #[serde(default)]
    reverse: bool,
}

/// The file's shape (other top-level keys are ignored).
#[derive(Debug, Deserialize)]
struct WaypointFile {
    waypoints: Vec<WaypointRecord>,
}

/// What went wrong reading a waypoint file (one line each).
#[derive(Debug, thiserror::Error)]
pub enum WaypointFileError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid JSON / TOML of the expected shape.
    #[error("{path}: not a waypoint file ({format}): {message}")]
    Parse {
        /// The file.
        path: String,
        /// "JSON" or "TOML".
        format: &'static str,
        /// The parser's message, on one line.
        message: String,
    },
    /// The file is GeoJSON but not a route (or `--origin` is out of range).
    #[error("{path}: {source}")]
    Geo {
        /// The file.
        path: String,
        /// What is wrong, naming the position or point.
        source: cybercar_sim::geo::GeoError,
    },
    /// `--origin` was given for a metric waypoint file.
    #[error(
        "{path}: --origin applies to GeoJSON routes only; this file's waypoints are in metres"
    )]
    OriginOfMetric {
        /// The file.
        path: String,
    },
    /// The waypoints cannot be posed (a heading to choose where the path doubles back, two at
    /// one place, too few).
    #[error("{path}: {source}")]
    Waypoints {
        /// The file.
        path: String,
        /// What is wrong, naming the waypoint.
        source: cybercar_core::planner::PlanError,
    },
}

/// Checks the waypoints (count, coordinates, headings, dwell times, speed zones; `route[i]`
/// posed as `points[i]`) and `--wheelbase` against the ranges a scenario's `path.waypoints`
/// and `car.wheelbase_m` declare.
pub fn check_ranges(
    points: &[Pose<f64>],
    route: &[Waypoint],
    wheelbase: Option<f64>,
) -> Result<(), cybercar_sim::SimError> {
    use cybercar_sim::ranges::{check_all, MAX_WAYPOINTS};
    use cybercar_sim::scenario::{CarConfig, PathSpec};
    if let Some(l) = wheelbase {
        cybercar_sim::range_of!(CarConfig, wheelbase_m).check("--wheelbase", l)?;
    }
    if points.len() > MAX_WAYPOINTS {
        return Err(cybercar_sim::SimError::invalid(
            "waypoints",
            format!("{} waypoints, at most {MAX_WAYPOINTS}", points.len()),
        ));
    }
    for (i, (p, w)) in points.iter().zip(route).enumerate() {
        let record = cybercar_sim::scenario::PathWaypoint {
            dwell_s: Some(w.dwell_s),
            speed_max: w.speed_max,
            ..cybercar_sim::scenario::PathWaypoint::posed(p.x, p.y, p.theta)
        };
        check_all(PathSpec::WAYPOINT_RANGES, &record, &format!("waypoint {i}"))?;
    }
    Ok(())
}

/// A waypoint file as read: the waypoints (stops and zones included) and, for a GeoJSON route,
/// the route (its origin and stops).
#[derive(Debug)]
pub struct Route {
    /// The waypoints as read, m and rad (headings not given are left to the planner).
    pub waypoints: Vec<Waypoint>,
    /// The geographic route, `None` for a metric waypoint file.
    pub geo: Option<cybercar_sim::geo::GeoRoute>,
}

/// Reads the waypoints of `path`: a GeoJSON route (in the frame of `origin`, default its first
/// position), TOML if the name ends in `.toml`, JSON otherwise; checked to pose
/// ([`cybercar_core::planner::body_poses`]).
pub fn read_route(
    path: &Path,
    origin: Option<cybercar_sim::geo::GeoOrigin>,
) -> Result<Route, WaypointFileError> {
    let shown = path.display().to_string();
    let text =
        cybercar_sim::input_file::read_bounded(path).map_err(|source| WaypointFileError::Read {
            path: shown.clone(),
            source,
        })?;
    let posable = |points: Vec<Waypoint>| {
        cybercar_core::planner::body_poses(&points)
            .map(|_| points)
            .map_err(|source| WaypointFileError::Waypoints {
                path: shown.clone(),
                source,
            })
    };
    if cybercar_sim::geo::is_geojson(path, &text) {
        let geo =
            cybercar_sim::geo::parse(&text, origin).map_err(|source| WaypointFileError::Geo {
                path: shown.clone(),
                source,
            })?;
        return Ok(Route {
            waypoints: posable(geo.waypoints.clone())?,
            geo: Some(geo),
        });
    }
    if origin.is_some() {
        return Err(WaypointFileError::OriginOfMetric { path: shown });
    }
    let is_toml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    let one_line = |s: String| s.split_whitespace().collect::<Vec<_>>().join(" ");
    let file: WaypointFile = if is_toml {
        toml::from_str(&text).map_err(|e| WaypointFileError::Parse {
            path: shown.clone(),
            format: "TOML",
            message: one_line(e.message().to_string()),
        })?
    } else {
        serde_json::from_str(&text).map_err(|e| WaypointFileError::Parse {
            path: shown.clone(),
            format: "JSON",
            message: one_line(e.to_string()),
        })?
    };
    let points: Vec<Waypoint> = file
        .waypoints
        .into_iter()
        .map(|w| Waypoint {
            x: w.x,
            y: w.y,
            theta: w.theta,
            stop: w.stop,
            dwell_s: w.dwell_s,
            name: w.name,
            speed_max: w.speed_max,
            reverse: w.reverse,
        })
        .collect();
    Ok(Route {
        waypoints: posable(points)?,
        geo: None,
    })
}
