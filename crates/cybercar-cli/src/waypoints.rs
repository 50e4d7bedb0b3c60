//! Reading waypoint files: JSON or TOML with a top-level `waypoints` array of {x, y, theta};
//! a waypoint's `theta` may be left out, and the planner chooses it
//! ([`cybercar_core::planner::headings`]).

use std::path::Path;

use cybercar_core::Pose;
use serde::Deserialize;

/// One waypoint as written in a file (other keys, e.g. `name`, are ignored).
#[derive(Debug, Deserialize)]
struct WaypointRecord {
    x: f64,
    y: f64,
    #[serde(default)]
    theta: Option<f64>,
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
    /// A waypoint says `reverse`: `plan --waypoints` plans forward routes.
    #[error(
        "{path}: waypoint {waypoint} says reverse; plan --waypoints plans forward routes (a reversing route runs as a scenario's [path] waypoints)"
    )]
    Reverse {
        /// The file.
        path: String,
        /// The first reversing waypoint.
        waypoint: usize,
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

/// Checks the waypoints (count, coordinates, headings) and `--wheelbase` against the ranges a
/// scenario's `path.waypoints` and `car.wheelbase_m` declare.
pub fn check_ranges(
    points: &[Pose<f64>],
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
    for (i, p) in points.iter().enumerate() {
        check_all(
            PathSpec::WAYPOINT_RANGES,
            &cybercar_sim::scenario::PathWaypoint::posed(p.x, p.y, p.theta),
            &format!("waypoint {i}"),
        )?;
    }
    Ok(())
}

/// Reads the waypoints of `path`: TOML if the name ends in `.toml`, JSON otherwise.
pub fn read(path: &Path) -> Result<Vec<Pose<f64>>, WaypointFileError> {
    let shown = path.display().to_string();
    let text =
        cybercar_sim::input_file::read_bounded(path).map_err(|source| WaypointFileError::Read {
            path: shown.clone(),
            source,
        })?;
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
    let points: Vec<cybercar_core::planner::Waypoint> = file
        .waypoints
        .into_iter()
        .map(|w| cybercar_core::planner::Waypoint {
            x: w.x,
            y: w.y,
            theta: w.theta,
            reverse: w.reverse,
        })
        .collect();
    if let Some(i) = points.iter().position(|w| w.reverse) {
        return Err(WaypointFileError::Reverse {
            path: shown,
            waypoint: i,
        });
    }
    cybercar_core::planner::pose_waypoints(&points).map_err(|source| WaypointFileError::Waypoints {
        path: shown,
        source,
    })
}
