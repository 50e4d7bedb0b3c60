//! Built-in waypoint sets: the paper's path (`solea`, Fig. 2 with the reference file's
//! corrections) and three of ours for the controller comparison, stored as waypoint files under
//! `crates/cybercar-sim/paths/` (the format `cybercar plan --waypoints` reads: a top-level
//! `waypoints` array of `{x m, y m, theta rad}`).
//!
//! | name | what | length, planned time |
//! |---|---|---|
//! | `solea` | Solea & Nunes Fig. 2 | 160 m |
//! | `rounded-rectangle` | a 23 m x 16 m block, 3 m corner turns, not closed | 70.4 m, 66.7 s |
//! | `chicane` | a 70 m straight with two opposite 3 m lane changes over 12 m | 71.0 m, 55.0 s |
//! | `campus-loop` | straight, 45 deg bend, curve, U-turn at the top, back down | 81.7 m, 79.8 s |
//! | `campus-shuttle` | a GeoJSON route on the Polo II campus, Coimbra, two stops (`routes/`) | 454.1 m, 193.7 s |
//!
//! `campus-shuttle` is geographic ([`crate::geo`]): [`builtin_route`] gives its origin and stops,
//! and its waypoints are in the east-north-up frame of its first position (or of `[path]
//! origin`).
//!
//! Every path starts and ends at rest (the planner's trajectories do) and keeps the car's
//! 2 m wheelbase within the 1 rad steering limit with the default planner settings; none closes on
//! itself, so a whole-path closest-point search from the start finds the start.

use cybercar_core::example::SOLEA_NUNES_2006;
use cybercar_core::Pose;
use serde::Deserialize;

use crate::error::SimError;

/// The built-in paths: name, waypoint file text (`solea` is the core's constant).
const FILES: &[(&str, &str)] = &[
    (
        "rounded-rectangle",
        include_str!("../paths/rounded-rectangle.json"),
    ),
    ("chicane", include_str!("../paths/chicane.json")),
    ("campus-loop", include_str!("../paths/campus-loop.json")),
];

/// The built-in geographic routes: name, GeoJSON text.
const ROUTES: &[(&str, &str)] = &[(
    "campus-shuttle",
    include_str!("../routes/campus-shuttle.geojson"),
)];

/// Names of the built-in paths, the paper's first.
pub fn builtin_path_names() -> impl Iterator<Item = &'static str> {
    core::iter::once("solea")
        .chain(FILES.iter().map(|(n, _)| *n))
        .chain(ROUTES.iter().map(|(n, _)| *n))
}

/// The geographic route of a built-in path in the frame of `origin` (default its first
/// position); `None` for a metric one.
pub fn builtin_route(
    name: &str,
    origin: Option<crate::geo::GeoOrigin>,
) -> Result<Option<crate::geo::GeoRoute>, SimError> {
    let Some((_, text)) = ROUTES.iter().find(|(n, _)| *n == name) else {
        return Ok(None);
    };
    crate::geo::parse(text, origin)
        .map(Some)
        .map_err(|e| SimError::invalid("path.builtin", format!("{name}: {e}")))
}

#[derive(Deserialize)]
struct Record {
    x: f64,
    y: f64,
    theta: f64,
}

#[derive(Deserialize)]
struct File {
    waypoints: Vec<Record>,
}

/// The waypoints of a built-in path; [`SimError::InvalidParameter`] on `path.builtin` for an
/// unknown name.
pub fn builtin_path(name: &str) -> Result<Vec<Pose<f64>>, SimError> {
    if name == "solea" {
        return Ok(SOLEA_NUNES_2006.to_vec());
    }
    if let Some(route) = builtin_route(name, None)? {
        return Ok(cybercar_core::planner::pose_waypoints(&route.waypoints)?);
    }
    let unknown = || {
        let known: Vec<&str> = builtin_path_names().collect();
        SimError::invalid(
            "path.builtin",
            format!("unknown path `{name}` (known: {})", known.join(", ")),
        )
    };
    let text = FILES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(unknown)?;
    let file: File = serde_json::from_str(text).map_err(|e| SimError::Parse {
        origin: format!("built-in path {name}"),
        message: e.to_string(),
        source: None,
    })?;
    Ok(file
        .waypoints
        .into_iter()
        .map(|w| Pose::new(w.x, w.y, w.theta))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_path_reads_and_plans() {
        let names: Vec<_> = builtin_path_names().collect();
        assert_eq!(
            names,
            [
                "solea",
                "rounded-rectangle",
                "chicane",
                "campus-loop",
                "campus-shuttle"
            ]
        );
        for name in names {
            let w = builtin_path(name).unwrap();
            assert!(w.len() >= 6, "{name}: {} waypoints", w.len());
            let cfg = cybercar_core::planner::PlannerConfig::default();
            let t = cybercar_core::planner::plan(&w, &cfg).unwrap();
            assert!(t.duration() > 40.0, "{name}: {} s", t.duration());
        }
        let e = builtin_path("oval").unwrap_err().to_string();
        assert!(
            e.contains("path.builtin") && e.contains("campus-loop"),
            "{e}"
        );
    }
}
