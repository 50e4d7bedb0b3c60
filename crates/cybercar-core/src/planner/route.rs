//! Routes: stops with dwell times, speed zones and a moving start, on top of the planner.
//!
//! # Stops and legs
//! A [`Waypoint`] with `stop: true` brings the vehicle to rest there; it waits `dwell_s` s and
//! goes on. The route splits at its interior stops into legs, and each leg is planned rest to
//! rest exactly as [`plan`](super::plan) plans a whole trip (the paper loop with its
//! whole-trip step, or min-time with its whole-trip bound, per leg). [`join`] lays the legs end
//! to end in one [`Trajectory`]: the segments keep every field but `t_start`, which is shifted
//! by the leg's start, and a dwell is a gap between the last segment of one leg and the first
//! of the next. Sampling in the gap returns the vehicle at rest at the stop (v = 0, every
//! acceleration 0, the stop's pose).
//!
//! A route without a stop is one leg, planned by [`plan`](super::plan) itself: bit for bit the
//! same trajectory (Table 3 unchanged). A stop on the first waypoint delays the departure by its
//! dwell (only at rest: with a moving start it is an error); a stop on the last waypoint is
//! reported (arriving at t_fin) but does not lengthen the trajectory, which ends at rest there.
//!
//! # Comfort
//! Each leg's aw_k and whole-leg aw are the planner's, over the leg's own moving time. The trip's
//! figures ([`Trajectory::total_comfort`]) are over the moving time only, every dwell excluded:
//! awx^2 = sum over legs of awx_l^2 T_l / sum T_l (likewise awy), aw by Eq. 3, the peaks the
//! largest of the legs'. So the trip's aw is a time-weighted mean of the legs': below the
//! whole-trip target (or bound) when every leg is.
//!
//! # Speed zones
//! A waypoint's `speed_max` (m/s) caps the speed from it to the next waypoint, with the
//! planner's `speed_max` (the lower of the two holds): the paper loop caps the segment's
//! waypoint speeds by it and lengthens the segment while its profile exceeds it, as it does for
//! `PlannerConfig::speed_max`; min-time bounds the grid nodes of the segment by it (a waypoint's
//! node by the lower of its two segments').
//!
//! # Cusps
//! A waypoint with `reverse: true` starts a leg driven backwards ([`super::legs`]); the route
//! splits at every direction change as at a stop (the vehicle rests there; a cusp that is also
//! a stop waits its dwell), and a reverse leg is planned on its travel poses and marked
//! reverse. A cusp is a rest in [`Trajectory::legs`] (each with `reverse`), not a stop.
//!
//! # A moving start
//! `PlannerConfig::start_speed` and `start_accel` are the speed and dv/dt at t = 0 (the first
//! leg only; every later leg starts at rest). See the planner's module docs.

use alloc::string::String;
use alloc::vec::Vec;

use super::legs::split_legs;
use super::owned::plan_leg;
use super::{PlanError, PlannerConfig, Waypoint};
use crate::comfort::ComfortIntegrals;
use crate::path::Path;
use crate::reference::{Gear, Pose};
use crate::scalar::Real;
use crate::trajectory::{Leg, SegmentPlan, Stop, Trajectory};

/// Lowest accepted waypoint `speed_max`, m/s (the lower end of the planner's `speed_max`).
pub const MIN_ZONE_SPEED: f64 = 1e-3;

/// Checks the route fields of every waypoint (`dwell_s`, `speed_max`, and a stop on the first
/// waypoint of a moving start); the error names the waypoint and the field.
pub fn check_waypoints(points: &[Waypoint], config: &PlannerConfig) -> Result<(), PlanError> {
    for (i, w) in points.iter().enumerate() {
        if !(w.dwell_s.is_finite() && w.dwell_s >= 0.0) {
            return Err(PlanError::InvalidWaypoint {
                waypoint: i,
                field: "dwell_s",
            });
        }
        // NaN is refused too: it is not >= the minimum.
        if w.speed_max
            .is_some_and(|v| v.is_nan() || v < MIN_ZONE_SPEED)
        {
            return Err(PlanError::InvalidWaypoint {
                waypoint: i,
                field: "speed_max",
            });
        }
    }
    if points.first().is_some_and(|w| w.stop) && config.moving_start() {
        return Err(PlanError::InvalidWaypoint {
            waypoint: 0,
            field: "stop",
        });
    }
    Ok(())
}

/// Plans a route: split at every direction change into single-direction stretches posed along
/// their travel ([`split_legs`]), each split again at its stops into legs, each leg planned as
/// [`plan`](super::plan) plans a trip (on its travel poses, with the waypoints' speed zones;
/// a reverse leg marked [`Gear::Reverse`]), and joined ([`join`]): at rest at every stop (its
/// dwell) and every cusp. The stops carry their names. Errors name the waypoint or the segment
/// of the whole route.
///
/// ```
/// use cybercar_core::planner::{route::plan_route, PlannerConfig, Waypoint};
///
/// let mut stop = Waypoint::at(40.0, 0.0);
/// stop.stop = true;
/// stop.dwell_s = 20.0;
/// stop.name = Some("station".into());
/// let route = [Waypoint::posed(0.0, 0.0, 0.0), stop, Waypoint::at(80.0, 10.0)];
/// let t = plan_route::<f64>(&route, &PlannerConfig::default())?;
/// let s = &t.stops()[0];
/// assert_eq!((s.waypoint, s.depart_s - s.arrive_s), (1, 20.0));
/// let waiting = t.sample(s.arrive_s + 10.0);
/// assert_eq!((waiting.v, waiting.accel_long), (0.0, 0.0));
/// assert_eq!(t.legs().len(), 2);
/// # Ok::<(), cybercar_core::planner::PlanError>(())
/// ```
pub fn plan_route<S: Real>(
    points: &[Waypoint],
    config: &PlannerConfig,
) -> Result<Trajectory<S>, PlanError> {
    config.validate()?;
    check_waypoints(points, config)?;
    if points.len() > super::MAX_WAYPOINTS {
        return Err(PlanError::TooManyWaypoints {
            count: points.len(),
            max: super::MAX_WAYPOINTS,
        });
    }
    // The single-direction stretches, each with its travel poses (the cusps' headings pinned).
    let directions = split_legs(points)?;
    let n = points.len();
    let zones: Vec<f64> = points[..n - 1]
        .iter()
        .map(|w| w.speed_max.unwrap_or(f64::INFINITY))
        .collect();
    let has_zones = zones.iter().any(|z| z.is_finite());
    // Leg boundaries: the ends, every cusp (the stretches' ends) and every interior stop.
    let mut legs = Vec::new();
    let mut dwells: Vec<f64> = Vec::new();
    for d in &directions {
        let mut cuts = Vec::with_capacity(d.travel.len());
        cuts.push(d.first);
        cuts.extend((d.first + 1..d.last()).filter(|&i| points[i].stop));
        cuts.push(d.last());
        for pair in cuts.windows(2) {
            let (from, to) = (pair[0], pair[1]);
            let leg_config = if from == 0 {
                *config
            } else {
                PlannerConfig {
                    start_speed: 0.0,
                    start_accel: 0.0,
                    ..*config
                }
            };
            let poses: Vec<Pose<S>> = d.travel[from - d.first..=to - d.first]
                .iter()
                .map(|p| Pose::new(S::from_f64(p.x), S::from_f64(p.y), S::from_f64(p.theta)))
                .collect();
            let leg_zones = has_zones.then(|| &zones[from..to]);
            let leg = plan_leg(&poses, leg_zones, &leg_config).map_err(|e| e.counted_from(from))?;
            legs.push(if d.gear.is_reverse() {
                leg.with_gear(Gear::Reverse)
            } else {
                leg
            });
            if to < n - 1 {
                // A stop waits its dwell; a cusp that is not a stop turns round at once.
                dwells.push(if points[to].stop {
                    points[to].dwell_s
                } else {
                    0.0
                });
            }
        }
    }
    let start_dwell = if points[0].stop {
        points[0].dwell_s
    } else {
        0.0
    };
    let joined = if legs.len() == 1 && start_dwell == 0.0 {
        legs.pop().ok_or(PlanError::TooFewWaypoints { count: n })?
    } else {
        join_from(start_dwell, legs, &dwells)?
    };
    // The stops of the route: the joins' (names from the waypoints), the first and last
    // waypoint's when marked.
    let mut stops: Vec<Stop> = Vec::new();
    if points[0].stop {
        stops.push(Stop {
            waypoint: 0,
            name: points[0].name.clone(),
            arrive_s: 0.0,
            depart_s: start_dwell,
        });
    }
    for mut s in joined.stops().iter().cloned() {
        // Every join is a rest; the route's stops are the ones its waypoints ask for (a cusp
        // alone is a rest in the legs, not a stop).
        let Some(w) = points.get(s.waypoint).filter(|w| w.stop) else {
            continue;
        };
        s.name.clone_from(&w.name);
        stops.push(s);
    }
    if points[n - 1].stop {
        let t_fin = joined.duration().to_f64();
        stops.push(Stop {
            waypoint: n - 1,
            name: points[n - 1].name.clone(),
            arrive_s: t_fin,
            depart_s: t_fin + points[n - 1].dwell_s,
        });
    }
    let legs = joined.legs().to_vec();
    Ok(joined.with_route(legs, stops))
}

/// Joins legs planned one by one into one trajectory: leg l + 1 starts `dwell_s[l]` s after
/// leg l ends (a stop at their shared waypoint; 0 for a cusp or a stop without a wait). Every
/// segment keeps all its fields but `t_start`, which is shifted by its leg's start; the path is
/// the legs' curves end to end (the caller makes the legs meet: the last pose of one is the
/// first of the next); the waypoint speeds are the legs', their shared waypoints once. Each
/// input's own legs and stops are carried over, shifted; a stop is added at every join (without
/// a name). The total comfort is over the moving time (module docs).
///
/// Errors ([`PlanError::InvalidJoin`]): no legs, `dwell_s` not one shorter than `legs`, a dwell
/// negative or not finite, a leg after the first that does not start at rest.
pub fn join<S: Real>(
    legs: Vec<Trajectory<S>>,
    dwell_s: &[f64],
) -> Result<Trajectory<S>, PlanError> {
    join_from(0.0, legs, dwell_s)
}

/// [`join`] with the first leg starting at `start_s` s (a dwell at the first waypoint).
fn join_from<S: Real>(
    start_s: f64,
    legs: Vec<Trajectory<S>>,
    dwell_s: &[f64],
) -> Result<Trajectory<S>, PlanError> {
    if legs.is_empty() || dwell_s.len() + 1 != legs.len() {
        return Err(PlanError::InvalidJoin { leg: legs.len() });
    }
    if let Some(l) = dwell_s.iter().position(|d| !(d.is_finite() && *d >= 0.0)) {
        return Err(PlanError::InvalidJoin { leg: l });
    }
    for (l, leg) in legs.iter().enumerate().skip(1) {
        let rest = leg.segments().first().is_some_and(|s| {
            s.profile.knot_speed[0] == S::zero() && s.profile.knot_accel[0] == S::zero()
        });
        if !rest {
            return Err(PlanError::InvalidJoin { leg: l });
        }
    }
    let wheelbase = legs[0].wheelbase();
    let mut curves = Vec::new();
    let mut segments: Vec<SegmentPlan<S>> = Vec::new();
    let mut speeds: Vec<S> = Vec::new();
    let mut out_legs: Vec<Leg> = Vec::new();
    let mut stops: Vec<Stop> = Vec::new();
    let mut total = ComfortIntegrals::<S>::default();
    let mut offset = S::from_f64(start_s);
    let mut first_waypoint = 0usize;
    for (l, leg) in legs.iter().enumerate() {
        let shift_s = offset.to_f64();
        curves.extend(leg.path().segments().iter().map(|p| p.curve));
        let mut end = offset;
        for seg in leg.segments() {
            let moved = SegmentPlan {
                t_start: seg.t_start + offset,
                ..*seg
            };
            end = moved.t_start + moved.duration();
            segments.push(moved);
        }
        let skip = usize::from(l > 0);
        speeds.extend(leg.waypoint_speeds().iter().skip(skip).copied());
        // Each inner leg's times from its shifted segments (the stops' times come from the
        // same sums, so a leg ends exactly when its stop begins).
        for inner in leg.legs() {
            let (from, to) = (inner.from + first_waypoint, inner.to + first_waypoint);
            let (Some(a), Some(b)) = (
                segments.get(from),
                to.checked_sub(1).and_then(|i| segments.get(i)),
            ) else {
                return Err(PlanError::InvalidJoin { leg: l });
            };
            out_legs.push(Leg {
                from,
                to,
                t_start_s: a.t_start.to_f64(),
                t_end_s: (b.t_start + b.duration()).to_f64(),
                reverse: inner.reverse,
            });
        }
        for s in leg.stops() {
            stops.push(Stop {
                waypoint: s.waypoint + first_waypoint,
                arrive_s: s.arrive_s + shift_s,
                depart_s: s.depart_s + shift_s,
                ..s.clone()
            });
        }
        // The leg's moving time and square integrals from its own figures.
        let c = leg.total_comfort();
        let moving = S::from_f64(leg.moving_time());
        total = total.then(ComfortIntegrals {
            duration: moving,
            long_sq: c.awx * c.awx * moving,
            lat_sq: c.awy * c.awy * moving,
            peak_long: c.peak_long,
            peak_lat: c.peak_lat,
            refined_pieces: 0,
        });
        first_waypoint += leg.segments().len();
        if let Some(&d) = dwell_s.get(l) {
            let depart = end + S::from_f64(d);
            stops.push(Stop {
                waypoint: first_waypoint,
                name: None::<String>,
                arrive_s: end.to_f64(),
                depart_s: depart.to_f64(),
            });
            offset = depart;
        }
    }
    let joined = Trajectory::from_parts(
        Path::from_curves(curves),
        segments,
        speeds,
        wheelbase,
        total.comfort(),
    );
    Ok(joined.with_route(out_legs, stops))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::example::SOLEA_NUNES_2006;
    use crate::planner::{plan, Objective};

    fn solea() -> Vec<Waypoint> {
        SOLEA_NUNES_2006
            .iter()
            .map(|&p| Waypoint::from(p))
            .collect()
    }

    #[test]
    fn a_route_without_stops_is_the_planners_trip_bit_for_bit() {
        for objective in [Objective::Paper, Objective::MinTime] {
            let cfg = PlannerConfig {
                objective,
                ..PlannerConfig::default()
            };
            let a = plan_route::<f64>(&solea(), &cfg).unwrap();
            let b = plan(&SOLEA_NUNES_2006, &cfg).unwrap();
            assert_eq!(a, b);
            assert_eq!(a.legs().len(), 1);
            assert!(a.stops().is_empty());
        }
    }

    #[test]
    fn each_bad_route_field_is_a_typed_error_naming_the_waypoint() {
        let cfg = PlannerConfig::default();
        let mut w = solea();
        w[3].stop = true;
        w[3].dwell_s = -1.0;
        assert_eq!(
            plan_route::<f64>(&w, &cfg).unwrap_err(),
            PlanError::InvalidWaypoint {
                waypoint: 3,
                field: "dwell_s"
            }
        );
        w[3].dwell_s = f64::NAN;
        assert!(plan_route::<f64>(&w, &cfg).is_err());
        w[3].dwell_s = 1.0;
        for bad in [0.0, -2.0, f64::NAN] {
            w[5].speed_max = Some(bad);
            let e = plan_route::<f64>(&w, &cfg).unwrap_err();
            assert_eq!(
                e,
                PlanError::InvalidWaypoint {
                    waypoint: 5,
                    field: "speed_max"
                }
            );
            assert!(e.to_string().starts_with("waypoint 5: speed_max"));
        }
        w[5].speed_max = None;
        w[0].stop = true;
        let moving = PlannerConfig {
            start_speed: 1.0,
            ..cfg
        };
        assert_eq!(
            plan_route::<f64>(&w, &moving).unwrap_err(),
            PlanError::InvalidWaypoint {
                waypoint: 0,
                field: "stop"
            }
        );
    }
}
