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
//! that waypoint ([`split_legs`]); the body keeps its heading through the cusp (a heading left
//! to the planner there is the one the leg before ends with). The route planner
//! ([`super::route::plan_route`]) plans each leg from rest to rest and joins them: the vehicle
//! stops at every cusp, and a cusp that is also a stop waits its `dwell_s` there. The quintics
//! have zero curvature at every waypoint, so the reference steering angle is 0 on both sides of
//! a cusp: the reference never turns the wheels at standstill (give the cusp a `dwell_s` to let
//! a slow steering actuator settle before the next leg). `reverse` on the last waypoint (no leg
//! follows it) is [`PlanError::ReverseAtEnd`].

use alloc::vec::Vec;

use super::{pose_waypoints, Waypoint};
use crate::angle::wrap_angle;
use crate::error::PlanError;
use crate::reference::{Gear, Pose};

/// One single-direction leg of a route: waypoints `first ..= first + travel.len() - 1` of the
/// route, driven in `gear`.
#[derive(Clone, Debug, PartialEq)]
pub struct DirectionLeg {
    /// The route's index of the leg's first waypoint.
    pub first: usize,
    /// The direction the leg is driven in.
    pub gear: Gear,
    /// The leg's waypoints as the path runs through them: x, y in m and the direction of
    /// travel in rad (the body heading + pi on a reverse leg).
    pub travel: Vec<Pose<f64>>,
}

impl DirectionLeg {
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

/// The route's single-direction legs, in order: a new leg starts at every waypoint whose
/// `reverse` differs from the one before it (a cusp), and shares that waypoint with the leg it
/// ends. Headings not given are chosen per leg along its direction of travel.
///
/// Errors: fewer than two waypoints, `reverse` on the last waypoint, and those of
/// [`pose_waypoints`] (non-finite, coincident, no heading where the path doubles back), each
/// naming the route's waypoint.
pub fn split_legs(points: &[Waypoint]) -> Result<Vec<DirectionLeg>, PlanError> {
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
        let mut leg: Vec<Waypoint> = points[first..=last]
            .iter()
            .map(|w| Waypoint {
                theta: w.theta.map(|t| body_heading(t, gear)),
                ..w.clone()
            })
            .collect();
        // At a cusp the body keeps its heading: a heading left to the planner there is the one
        // the leg before ends with, so that both legs meet in one pose.
        if let (Some(prev), Some(w)) = (legs.last(), leg.first_mut()) {
            if w.theta.is_none() {
                let prev: &DirectionLeg = prev;
                let end = prev.travel.last().map_or(0.0, |p| p.theta);
                w.theta = Some(body_heading(body_heading(end, prev.gear), gear));
            }
        }
        let travel = pose_waypoints(&leg).map_err(|e| e.counted_from(first))?;
        legs.push(DirectionLeg {
            first,
            gear,
            travel,
        });
        first = last;
    }
    Ok(legs)
}

/// The route's waypoints with their body headings (rad): the given ones kept, the others chosen
/// per single-direction leg along its travel ([`split_legs`]; a forward route poses exactly as
/// [`pose_waypoints`] does). Errors: those of [`split_legs`].
pub fn body_poses(points: &[Waypoint]) -> Result<Vec<Pose<f64>>, PlanError> {
    let legs = split_legs(points)?;
    let mut poses = Vec::with_capacity(points.len());
    for (l, leg) in legs.iter().enumerate() {
        // Consecutive legs share their cusp waypoint: it is listed once.
        poses.extend(leg.body_poses().into_iter().skip(usize::from(l > 0)));
    }
    Ok(poses)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::route::plan_route;
    use crate::planner::{plan, Objective, PlannerConfig};
    use core::f64::consts::{FRAC_PI_2, PI};

    fn wp(x: f64, y: f64, theta: Option<f64>, reverse: bool) -> Waypoint {
        Waypoint {
            x,
            y,
            theta,
            reverse,
            ..Waypoint::default()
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
        let traj = plan_route::<f64>(&points, &cfg).unwrap();
        let posed = pose_waypoints(&points).unwrap();
        assert_eq!(body_poses(&points).unwrap(), posed);
        assert_eq!(traj.segments(), plan(&posed, &cfg).unwrap().segments());
    }

    #[test]
    fn a_reverse_leg_plans_on_travel_poses_and_samples_the_body_heading() {
        for objective in [Objective::Paper, Objective::MinTime] {
            let cfg = PlannerConfig {
                objective,
                ..PlannerConfig::default()
            };
            let traj = plan_route::<f64>(&backing(), &cfg).unwrap();
            let poses = body_poses(&backing()).unwrap();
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
            assert!(traj.legs().iter().all(|l| l.reverse));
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
    fn a_cusp_splits_into_legs_that_meet_at_rest_in_one_pose() {
        let points = [
            wp(0.0, 0.0, Some(0.0), false),
            wp(8.0, 0.0, None, true),
            wp(0.0, 3.0, Some(0.0), false),
        ];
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
        // The cusp's heading, left to the planner, is the first leg's end heading (its chord,
        // 0 rad), kept by the body on the reverse leg (travel pi).
        assert_eq!(legs[0].body_poses()[1], legs[1].body_poses()[0]);
        assert_eq!(legs[1].travel[0].theta, PI);
        for objective in [Objective::Paper, Objective::MinTime] {
            let cfg = PlannerConfig {
                objective,
                ..PlannerConfig::default()
            };
            let t = plan_route::<f64>(&points, &cfg).unwrap();
            let l = t.legs();
            assert_eq!(l.len(), 2, "{objective:?}");
            assert_eq!((l[0].from, l[0].to, l[0].reverse), (0, 1, false));
            assert_eq!((l[1].from, l[1].to, l[1].reverse), (1, 2, true));
            // At rest at the cusp, in its pose, and no stop reported there (it is not one).
            let cusp = t.sample(l[0].t_end_s);
            assert_eq!(cusp.v, 0.0);
            assert!((cusp.pose.x - 8.0).abs() < 1e-9 && cusp.pose.theta.abs() < 1e-9);
            assert!(t.stops().is_empty());
            assert!(t.sample(0.5 * (l[1].t_start_s + l[1].t_end_s)).v < 0.0);
            assert!(t.sample(0.5 * l[0].t_end_s).v > 0.0);
            assert_eq!(l[0].t_end_s, l[1].t_start_s);
        }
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
