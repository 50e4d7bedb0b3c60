//! Routes with a direction: waypoints that say `reverse`, split into single-direction legs.
//!
//! A [`Waypoint`] with `reverse: true` starts a leg driven backwards: from it to the next
//! waypoint the vehicle moves against its body heading. Every waypoint's `theta` is the body
//! heading, in either gear. A leg is planned as any forward route is, on its **travel poses**:
//! the path's tangent is the direction of travel, so on a reverse leg each given heading becomes
//! theta + pi, and a heading the planner chooses follows the chords (the direction of travel) as
//! in [`super::headings`]. The leg's trajectory is then marked [`Gear::Reverse`]: its samples
//! carry the body heading (tangent + pi), a negative speed and the signed curvature w / v
//! ([`crate::trajectory::TrajectoryRef::sample`]). Both objectives plan a reverse leg exactly as
//! they plan the same path forwards: the comfort figures are those of the travel.
//!
//! A route whose direction changes at a waypoint (a cusp) splits there into legs that share
//! that waypoint ([`split_legs`]); each leg plans apart with [`plan_leg`], from rest to rest.
//! [`plan_route`] plans a route that runs in one direction (every waypoint but the last reverse,
//! or none) and refuses a cusp, naming its waypoint ([`PlanError::DirectionChange`]). `reverse`
//! on the last waypoint (no leg follows it) is [`PlanError::ReverseAtEnd`].

use alloc::vec::Vec;

use super::{plan, pose_waypoints, PlannerConfig, Waypoint};
use crate::angle::wrap_angle;
use crate::error::PlanError;
use crate::reference::{Gear, Pose};
use crate::scalar::Real;
use crate::trajectory::Trajectory;

/// One single-direction leg of a route: waypoints `first ..= first + travel.len() - 1` of the
/// route, driven in `gear`.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    /// The route's index of the leg's first waypoint.
    pub first: usize,
    /// The direction the leg is driven in.
    pub gear: Gear,
    /// The leg's waypoints as the path runs through them: x, y in m and the direction of
    /// travel in rad (the body heading + pi on a reverse leg).
    pub travel: Vec<Pose<f64>>,
}

impl Leg {
    /// The route's index of the leg's last waypoint.
    pub fn last(&self) -> usize {
        self.first + self.travel.len().saturating_sub(1)
    }

    /// The leg's waypoints with the body heading, rad (the travel direction + pi in reverse).
    pub fn body_poses(&self) -> Vec<Pose<f64>> {
        self.travel
            .iter()
            .map(|p| Pose::new(p.x, p.y, body_heading(p.theta, self.gear)))
            .collect()
    }
}

/// The body heading of travel direction `theta` (rad) in `gear`.
fn body_heading(theta: f64, gear: Gear) -> f64 {
    match gear {
        Gear::Forward => theta,
        Gear::Reverse => wrap_angle(theta + core::f64::consts::PI),
    }
}

/// `e` with its waypoint or segment index counted from the route's start, for a leg whose first
/// waypoint is the route's `first`.
fn shifted(e: PlanError, first: usize) -> PlanError {
    match e {
        PlanError::NonFinite { waypoint } => PlanError::NonFinite {
            waypoint: waypoint + first,
        },
        PlanError::CoincidentWaypoints { waypoint } => PlanError::CoincidentWaypoints {
            waypoint: waypoint + first,
        },
        PlanError::NoHeading { waypoint } => PlanError::NoHeading {
            waypoint: waypoint + first,
        },
        PlanError::HeadingReversal { segment } => PlanError::HeadingReversal {
            segment: segment + first,
        },
        PlanError::Uncomfortable { segment } => PlanError::Uncomfortable {
            segment: segment + first,
        },
        PlanError::SteeringLimit {
            segment,
            curvature,
            limit,
        } => PlanError::SteeringLimit {
            segment: segment + first,
            curvature,
            limit,
        },
        other => other,
    }
}

/// The route's single-direction legs, in order: a new leg starts at every waypoint whose
/// `reverse` differs from the one before it (a cusp), and shares that waypoint with the leg it
/// ends. Headings not given are chosen per leg along its direction of travel.
///
/// Errors: fewer than two waypoints, `reverse` on the last waypoint, and those of
/// [`pose_waypoints`] (non-finite, coincident, no heading where the path doubles back), each
/// naming the route's waypoint.
pub fn split_legs(points: &[Waypoint]) -> Result<Vec<Leg>, PlanError> {
    let n = points.len();
    if n < 2 {
        return Err(PlanError::TooFewWaypoints { count: n });
    }
    if points[n - 1].reverse {
        return Err(PlanError::ReverseAtEnd { waypoint: n - 1 });
    }
    let mut legs = Vec::new();
    let mut first = 0;
    while first + 1 < n {
        let gear = if points[first].reverse {
            Gear::Reverse
        } else {
            Gear::Forward
        };
        // The leg runs to the next waypoint whose leg has the other gear, or to the end.
        let mut last = first + 1;
        while last + 1 < n && points[last].reverse == points[first].reverse {
            last += 1;
        }
        let leg: Vec<Waypoint> = points[first..=last]
            .iter()
            .map(|w| Waypoint {
                theta: w.theta.map(|t| body_heading(t, gear)),
                ..*w
            })
            .collect();
        let travel = pose_waypoints(&leg).map_err(|e| shifted(e, first))?;
        legs.push(Leg {
            first,
            gear,
            travel,
        });
        first = last;
    }
    Ok(legs)
}

/// Plans one single-direction leg with the planner of [`plan`] on its travel poses (both
/// objectives, from rest to rest), marked with the leg's gear. Errors name the route's segments.
pub fn plan_leg<S: Real>(leg: &Leg, config: &PlannerConfig) -> Result<Trajectory<S>, PlanError> {
    let f = S::from_f64;
    let poses: Vec<Pose<S>> = leg
        .travel
        .iter()
        .map(|p| Pose::new(f(p.x), f(p.y), f(p.theta)))
        .collect();
    let traj = plan(&poses, config).map_err(|e| shifted(e, leg.first))?;
    Ok(match leg.gear {
        Gear::Forward => traj,
        Gear::Reverse => traj.with_gear(Gear::Reverse),
    })
}

/// Plans a route that runs in one direction (every waypoint but the last `reverse`, or none),
/// returning the trajectory and the waypoints with their body headings (rad). A forward route
/// plans exactly as [`pose_waypoints`] then [`plan`] do.
///
/// Errors: [`PlanError::DirectionChange`] naming the first cusp, [`PlanError::ReverseAtEnd`],
/// and those of [`split_legs`] and [`plan`].
pub fn plan_route<S: Real>(
    points: &[Waypoint],
    config: &PlannerConfig,
) -> Result<(Trajectory<S>, Vec<Pose<f64>>), PlanError> {
    let legs = split_legs(points)?;
    if let Some(cusp) = legs.get(1) {
        return Err(PlanError::DirectionChange {
            waypoint: cusp.first,
        });
    }
    let Some(leg) = legs.first() else {
        return Err(PlanError::TooFewWaypoints {
            count: points.len(),
        });
    };
    let traj = plan_leg(leg, config)?;
    Ok((traj, leg.body_poses()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::Objective;
    use core::f64::consts::{FRAC_PI_2, PI};

    fn wp(x: f64, y: f64, theta: Option<f64>, reverse: bool) -> Waypoint {
        Waypoint {
            x,
            y,
            theta,
            reverse,
        }
    }

    /// A reverse S-bend: backing 12 m along -x and 3 m sideways, the body facing +x throughout.
    fn backing() -> [Waypoint; 3] {
        [
            wp(12.0, 3.0, Some(0.0), true),
            wp(6.0, 1.5, None, true),
            wp(0.0, 0.0, Some(0.0), false),
        ]
    }

    #[test]
    fn a_forward_route_plans_exactly_as_before() {
        let points = [
            wp(0.0, 0.0, Some(0.0), false),
            wp(10.0, 2.0, None, false),
            wp(20.0, 0.0, Some(-0.2), false),
        ];
        let cfg = PlannerConfig::default();
        let (traj, poses) = plan_route::<f64>(&points, &cfg).unwrap();
        let posed = pose_waypoints(&points).unwrap();
        assert_eq!(poses, posed);
        assert_eq!(traj, plan(&posed, &cfg).unwrap());
    }

    #[test]
    fn a_reverse_leg_plans_on_travel_poses_and_samples_the_body_heading() {
        for objective in [Objective::Paper, Objective::MinTime] {
            let cfg = PlannerConfig {
                objective,
                ..PlannerConfig::default()
            };
            let (traj, poses) = plan_route::<f64>(&backing(), &cfg).unwrap();
            // Given body headings are kept; the chosen one follows the chords, + pi.
            assert_eq!((poses[0].theta, poses[2].theta), (0.0, 0.0));
            let chord = libm::atan2(-3.0, -12.0);
            assert!((poses[1].theta - wrap_angle(chord + PI)).abs() < 1e-12);
            // The same path forwards from the travel poses: the same profile and comfort.
            let travel: Vec<Pose<f64>> = split_legs(&backing()).unwrap()[0].travel.clone();
            let fwd = plan(&travel, &cfg).unwrap();
            assert_eq!(traj.duration(), fwd.duration());
            assert_eq!(traj.total_comfort(), fwd.total_comfort());
            assert!(traj.segments().iter().all(|s| s.gear == Gear::Reverse));
            let (start, end) = (traj.sample(0.0), traj.sample(traj.duration()));
            // The start and end stand at the waypoints with the body heading (the quintic
            // meets its end poses to rounding: 1e-9 m and rad).
            assert!((start.pose.x - 12.0).abs() < 1e-9 && (start.pose.y - 3.0).abs() < 1e-9);
            assert!(start.pose.theta.abs() < 1e-9 && end.pose.theta.abs() < 1e-9);
            assert!(end.pose.x.abs() < 1e-9 && end.pose.y.abs() < 1e-9);
            let mid = traj.sample(0.5 * traj.duration());
            assert!(
                mid.v < -0.1 && mid.gear == Gear::Reverse,
                "{objective:?}: {mid:?}"
            );
            for i in 0..=200 {
                let r = traj.sample(traj.duration() * f64::from(i) / 200.0);
                assert!(r.v <= 0.0 && r.pose.theta.abs() < FRAC_PI_2);
            }
        }
    }

    #[test]
    fn a_cusp_is_refused_naming_its_waypoint_and_splits_into_legs() {
        let points = [
            wp(0.0, 0.0, Some(0.0), false),
            wp(8.0, 0.0, Some(0.0), true),
            wp(0.0, 3.0, Some(0.0), false),
        ];
        let e = plan_route::<f64>(&points, &PlannerConfig::default()).unwrap_err();
        assert_eq!(e, PlanError::DirectionChange { waypoint: 1 });
        assert!(e
            .to_string()
            .starts_with("waypoint 1: the route changes direction"));
        // The per-leg pieces a multi-leg planner joins: two legs sharing waypoint 1.
        let legs = split_legs(&points).unwrap();
        assert_eq!(legs.len(), 2);
        assert_eq!(
            (legs[0].first, legs[0].last(), legs[0].gear),
            (0, 1, Gear::Forward)
        );
        assert_eq!(
            (legs[1].first, legs[1].last(), legs[1].gear),
            (1, 2, Gear::Reverse)
        );
        assert_eq!(legs[1].body_poses()[0], Pose::new(8.0, 0.0, 0.0));
        assert_eq!(legs[1].travel[0].theta, PI);
        let back = plan_leg::<f64>(&legs[1], &PlannerConfig::default()).unwrap();
        assert!(back.sample(0.5 * back.duration()).v < 0.0);
    }

    #[test]
    fn reverse_on_the_last_waypoint_is_an_error_naming_it() {
        let mut points = backing();
        points[2].reverse = true;
        let e = plan_route::<f64>(&points, &PlannerConfig::default()).unwrap_err();
        assert_eq!(e, PlanError::ReverseAtEnd { waypoint: 2 });
        assert_eq!(
            e.to_string(),
            "waypoint 2 is the last and says reverse, but no leg follows it"
        );
    }

    #[test]
    fn a_leg_error_names_the_routes_waypoint() {
        let points = [
            wp(0.0, 0.0, Some(0.0), false),
            wp(5.0, 0.0, Some(0.0), true),
            wp(5.0, 0.0, Some(0.0), true),
            wp(0.0, 0.0, Some(0.0), false),
        ];
        assert_eq!(
            split_legs(&points).unwrap_err(),
            PlanError::CoincidentWaypoints { waypoint: 2 }
        );
    }
}
