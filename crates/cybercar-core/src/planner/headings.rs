//! Headings for waypoints given without one: the planner chooses them from the neighbouring
//! points, and keeps every heading that is given.
//!
//! **The rule.** At an interior waypoint P_i with chords d0 = P_i - P_(i-1) (length l0) and
//! d1 = P_(i+1) - P_i (length l1), the heading is the direction of Bessel's chord-weighted tangent
//!
//! ```text
//! m_i = (l1 d0 / l0 + l0 d1 / l1) / (l0 + l1)
//! ```
//!
//! the unit chord on each side weighted by the length of the other, so that a short chord next to
//! a long one decides the direction where the points are dense (the quintic's end tangents have
//! the chord's length: a heading that follows the short chord keeps it from looping). At the first
//! and the last waypoint the heading is its segment's chord direction. Where the two chords point
//! exactly opposite ways (the path doubles back on itself) there is no tangent: the waypoint needs
//! a heading of its own, and the error names it. A chosen heading that makes a quintic loop or
//! cusp is refused by the planner's own checks, naming the segment, as for given headings.

use alloc::vec::Vec;

use crate::error::PlanError;
use crate::reference::Pose;

/// A waypoint of a route: x, y in m, the heading in rad if it is pinned, and what the vehicle
/// does there ([`crate::planner::route`]): stop and wait, and the top speed from it to the next
/// waypoint. Not `Copy` (the stop's name is a `String`); build one with [`Waypoint::at`] or
/// [`Waypoint::posed`] and set the route fields by name.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Waypoint {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// The heading, rad (the body heading, also on a reverse leg); `None`: chosen by the rule
    /// of the [module docs](self), along the direction of travel.
    pub theta: Option<f64>,
    /// The vehicle comes to rest here, waits `dwell_s` and goes on (the route splits into legs
    /// here). Default false.
    #[cfg_attr(feature = "serde", serde(default))]
    pub stop: bool,
    /// The wait at a stop, s (finite, >= 0; default 0; ignored without `stop`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub dwell_s: f64,
    /// The stop's name (reported with the stop; default none).
    #[cfg_attr(feature = "serde", serde(default))]
    pub name: Option<alloc::string::String>,
    /// The top speed from this waypoint to the next, m/s (at least 1e-3; `None`, the default:
    /// only the planner's `speed_max`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub speed_max: Option<f64>,
    /// The leg from this waypoint to the next is driven backwards ([`super::legs`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub reverse: bool,
}

impl Waypoint {
    /// A waypoint at x, y (m) whose heading the planner chooses, without a stop or a zone.
    pub fn at(x: f64, y: f64) -> Self {
        Waypoint {
            x,
            y,
            ..Waypoint::default()
        }
    }

    /// A waypoint at x, y (m) with the heading `theta` (rad), without a stop or a zone.
    pub fn posed(x: f64, y: f64, theta: f64) -> Self {
        Waypoint {
            x,
            y,
            theta: Some(theta),
            ..Waypoint::default()
        }
    }
}

impl From<Pose<f64>> for Waypoint {
    fn from(p: Pose<f64>) -> Self {
        Waypoint::posed(p.x, p.y, p.theta)
    }
}

/// The posed waypoints: every given heading kept, every other chosen by the rule of the
/// [module docs](self). Errors: fewer than two waypoints, a non-finite coordinate or heading,
/// two consecutive waypoints at one place, or a waypoint without a heading where the path
/// doubles back (naming it).
pub fn pose_waypoints(points: &[Waypoint]) -> Result<Vec<Pose<f64>>, PlanError> {
    let n = points.len();
    if n < 2 {
        return Err(PlanError::TooFewWaypoints { count: n });
    }
    for (i, p) in points.iter().enumerate() {
        let finite = p.x.is_finite() && p.y.is_finite() && p.theta.is_none_or(f64::is_finite);
        if !finite {
            return Err(PlanError::NonFinite { waypoint: i });
        }
    }
    // Unit chords and their lengths; a zero chord is two waypoints at one place.
    let mut chords = Vec::with_capacity(n - 1);
    for i in 1..n {
        let (dx, dy) = (points[i].x - points[i - 1].x, points[i].y - points[i - 1].y);
        let l = libm::hypot(dx, dy);
        if l.is_nan() || l <= 0.0 {
            return Err(PlanError::CoincidentWaypoints { waypoint: i });
        }
        chords.push((dx / l, dy / l, l));
    }
    let mut out = Vec::with_capacity(n);
    for (i, p) in points.iter().enumerate() {
        let theta = match p.theta {
            Some(t) => t,
            None => {
                let (ux, uy) = if i == 0 {
                    (chords[0].0, chords[0].1)
                } else if i == n - 1 {
                    (chords[n - 2].0, chords[n - 2].1)
                } else {
                    let (a, b) = (chords[i - 1], chords[i]);
                    let (l0, l1) = (a.2, b.2);
                    (
                        (l1 * a.0 + l0 * b.0) / (l0 + l1),
                        (l1 * a.1 + l0 * b.1) / (l0 + l1),
                    )
                };
                // Opposite unit chords of equal weight cancel: no tangent there. A relative
                // 1e-12 is rounding of the sum of two unit vectors.
                if libm::hypot(ux, uy) <= 1e-12 {
                    return Err(PlanError::NoHeading { waypoint: i });
                }
                libm::atan2(uy, ux)
            }
        };
        out.push(Pose::new(p.x, p.y, theta));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn free(x: f64, y: f64) -> Waypoint {
        Waypoint::at(x, y)
    }

    #[test]
    fn on_a_line_every_chosen_heading_is_the_line_and_pinned_ones_are_kept() {
        let w = [
            free(0.0, 0.0),
            free(1.0, 1.0),
            Waypoint::posed(3.0, 3.0, 0.3),
            free(7.0, 7.0),
        ];
        let p = pose_waypoints(&w).unwrap();
        for i in [0, 1, 3] {
            // atan2(1, 1) = pi/4 to rounding of the weighted unit chords (1 ulp of pi/4).
            assert!(
                (p[i].theta - core::f64::consts::FRAC_PI_4).abs() < 1e-15,
                "{i}"
            );
        }
        assert_eq!(p[2].theta, 0.3);
        assert_eq!((p[3].x, p[3].y), (7.0, 7.0));
    }

    #[test]
    fn on_a_circle_the_chosen_headings_are_its_tangents() {
        // Unevenly spaced points on a circle of radius 10 m: Bessel's tangent is within
        // O(h^2 / r^2) of the true tangent, 0.005 rad here with chords of 1 to 2 m.
        let angles = [0.0f64, 0.1, 0.3, 0.4, 0.6, 0.7];
        let w: Vec<Waypoint> = angles
            .iter()
            .map(|a| free(10.0 * a.cos(), 10.0 * a.sin()))
            .collect();
        let p = pose_waypoints(&w).unwrap();
        for (i, a) in angles.iter().enumerate().skip(1).take(angles.len() - 2) {
            let tangent = a + core::f64::consts::FRAC_PI_2;
            assert!((p[i].theta - tangent).abs() < 5e-3, "{i}: {}", p[i].theta);
        }
    }

    #[test]
    fn a_point_where_the_path_doubles_back_needs_a_heading() {
        let w = [free(0.0, 0.0), free(5.0, 0.0), free(0.0, 0.0)];
        assert_eq!(
            pose_waypoints(&w),
            Err(PlanError::NoHeading { waypoint: 1 })
        );
        let two = [free(0.0, 0.0), free(0.0, 0.0)];
        assert_eq!(
            pose_waypoints(&two),
            Err(PlanError::CoincidentWaypoints { waypoint: 1 })
        );
        assert_eq!(
            pose_waypoints(&[free(0.0, 0.0)]),
            Err(PlanError::TooFewWaypoints { count: 1 })
        );
    }
}
