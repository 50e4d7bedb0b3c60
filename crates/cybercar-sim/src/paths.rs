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
//! | `campus-shuttle` | a GeoJSON route on the Polo II campus, Coimbra, two stops (`routes/`) | 454.1 m, 250.0 s (50 s waiting) |
//! | `parallel-park` | past a 6 m gap, back into it through an S, forward 1 m (two cusps) | 22.8 m, 37.0 s |
//! | `three-point-turn` | forward left, back right, forward the other way in a 10 m street (two cusps) | 25.2 m, 44.3 s |
//!
//! A waypoint of a file may carry the route fields of [`cybercar_core::planner::Waypoint`]
//! (`stop`, `dwell_s`, `name`, `speed_max`, `reverse`): [`builtin_waypoints`] keeps them,
//! [`builtin_path`] gives the posed waypoints (body headings).
//! `campus-shuttle` is geographic ([`crate::geo`]): [`builtin_route`] gives its origin and stops,
//! and its waypoints are in the east-north-up frame of its first position (or of `[path]
//! origin`).
//!
//! Every path starts and ends at rest (the planner's trajectories do) and keeps the car's
//! 2 m wheelbase within the 1 rad steering limit with the default planner settings; none closes on
//! itself, so a whole-path closest-point search from the start finds the start.

use cybercar_core::example::SOLEA_NUNES_2006;
use cybercar_core::planner::Waypoint;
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
    ("parallel-park", include_str!("../paths/parallel-park.json")),
    (
        "three-point-turn",
        include_str!("../paths/three-point-turn.json"),
    ),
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
    #[serde(default)]
    reverse: bool,
}

#[derive(Deserialize)]
struct File {
    waypoints: Vec<Record>,
}

/// The waypoints of a built-in path with their route fields (stops of a geographic route, the
/// legs driven backwards); [`SimError::InvalidParameter`] on `path.builtin` for an unknown name.
pub fn builtin_waypoints(name: &str) -> Result<Vec<Waypoint>, SimError> {
    if name == "solea" {
        return Ok(SOLEA_NUNES_2006
            .iter()
            .map(|&p| Waypoint::from(p))
            .collect());
    }
    if let Some(route) = builtin_route(name, None)? {
        return Ok(route.waypoints);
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
        .map(|w| Waypoint {
            reverse: w.reverse,
            ..Waypoint::posed(w.x, w.y, w.theta)
        })
        .collect())
}

/// The posed waypoints of a built-in path (x, y in m; theta the body heading, rad);
/// [`SimError::InvalidParameter`] on `path.builtin` for an unknown name.
pub fn builtin_path(name: &str) -> Result<Vec<Pose<f64>>, SimError> {
    Ok(cybercar_core::planner::body_poses(&builtin_waypoints(
        name,
    )?)?)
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
                "parallel-park",
                "three-point-turn",
                "campus-shuttle"
            ]
        );
        let cfg = cybercar_core::planner::PlannerConfig::default();
        for name in names {
            let w = builtin_waypoints(name).unwrap();
            let t = cybercar_core::planner::route::plan_route::<f64>(&w, &cfg).unwrap();
            // The manoeuvres: four waypoints, three legs meeting at rest (two cusps).
            if name == "parallel-park" || name == "three-point-turn" {
                assert_eq!(w.len(), 4, "{name}");
                let legs: Vec<bool> = t.legs().iter().map(|l| l.reverse).collect();
                assert_eq!(legs, [false, true, false], "{name}");
                assert!(t.duration() > 20.0, "{name}: {} s", t.duration());
            } else {
                assert!(w.len() >= 6, "{name}: {} waypoints", w.len());
                assert!(t.duration() > 40.0, "{name}: {} s", t.duration());
            }
            assert_eq!(builtin_path(name).unwrap().len(), w.len());
        }
        let e = builtin_path("oval").unwrap_err().to_string();
        assert!(
            e.contains("path.builtin") && e.contains("campus-loop"),
            "{e}"
        );
    }
}
