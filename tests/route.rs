//! Routes with stops, speed zones and a moving start (planner::route), through the core planner
//! for both objectives: the dwell gaps sample at rest, each leg keeps the comfort budget, zones
//! cap the speed, a dwell survives the export blob, and a re-plan from a moving state joins
//! without a jump.

use cybercar::example::SOLEA_NUNES_2006;
use cybercar::export::{encode, TrajectoryBuf};
use cybercar::planner::route::{join, plan_route};
use cybercar::planner::{plan, Objective, PlanError, PlannerConfig, Waypoint};
use cybercar::trajectory::Trajectory;
use cybercar::Pose;

/// The Solea waypoints with stops at d (3, 10 s), h (7, 20 s) and l (11, no wait).
fn three_stops() -> Vec<Waypoint> {
    let mut w: Vec<Waypoint> = SOLEA_NUNES_2006.iter().map(|&p| p.into()).collect();
    for (i, dwell, name) in [(3, 10.0, "d"), (7, 20.0, "h"), (11, 0.0, "l")] {
        w[i].stop = true;
        w[i].dwell_s = dwell;
        w[i].name = Some(name.to_string());
    }
    w
}

fn config(objective: Objective) -> PlannerConfig {
    PlannerConfig {
        objective,
        ..PlannerConfig::default()
    }
}

/// Every time of interest: a dense grid (0.0137 s apart, no common period with the pieces),
/// every segment start and 0.1 ms either side of it.
fn times(t: &Trajectory<f64>) -> Vec<f64> {
    let mut v: Vec<f64> = (0..20_000).map(|k| -1.0 + k as f64 * 0.0137).collect();
    for s in t.segments() {
        v.extend([s.t_start, s.t_start - 1e-4, s.t_start + 1e-4]);
    }
    v.extend([0.0, t.duration(), t.duration() + 3.0]);
    v.retain(|x| *x <= t.duration() + 5.0);
    v
}

#[test]
fn three_stops_rest_in_every_dwell_and_keep_each_legs_budget() {
    for objective in [Objective::Paper, Objective::MinTime] {
        let route = three_stops();
        let t = plan_route::<f64>(&route, &config(objective)).unwrap();
        let legs = t.legs();
        assert_eq!(
            legs.iter().map(|l| (l.from, l.to)).collect::<Vec<_>>(),
            [(0, 3), (3, 7), (7, 11), (11, 15)]
        );
        let stops = t.stops();
        assert_eq!(stops.len(), 3);
        for (s, (i, dwell, name)) in
            stops
                .iter()
                .zip([(3, 10.0, "d"), (7, 20.0, "h"), (11, 0.0, "l")])
        {
            assert_eq!((s.waypoint, s.name.as_deref()), (i, Some(name)));
            // Rounding of one addition of numbers of order 100 s.
            assert!((s.depart_s - s.arrive_s - dwell).abs() < 1e-12);
        }
        for (l, s) in legs.windows(2).zip(stops) {
            assert_eq!((l[0].t_end_s, l[1].t_start_s), (s.arrive_s, s.depart_s));
        }
        // Each leg is the planner's own trip through its waypoints, shifted in time.
        let mut aw = Vec::new();
        for leg in legs {
            let alone = plan(&SOLEA_NUNES_2006[leg.from..=leg.to], &config(objective)).unwrap();
            let shifted = &t.segments()[leg.from..leg.to];
            for (a, b) in alone.segments().iter().zip(shifted) {
                assert_eq!(a.profile, b.profile);
                assert_eq!(a.t_start + leg.t_start_s, b.t_start);
                assert!(b.comfort.aw < 0.4, "segment aw {}", b.comfort.aw);
            }
            // Paper: the whole-trip target 0.28 per leg; min-time: the bound 0.28 per leg.
            assert!(
                alone.total_comfort().aw <= 0.28,
                "{}",
                alone.total_comfort().aw
            );
            aw.push((alone.total_comfort(), alone.duration()));
        }
        // The trip's figures are over the moving time: the legs' time-weighted squares.
        let moving: f64 = aw.iter().map(|a| a.1).sum();
        let awx2: f64 = aw.iter().map(|(c, d)| c.awx * c.awx * d).sum::<f64>() / moving;
        let awy2: f64 = aw.iter().map(|(c, d)| c.awy * c.awy * d).sum::<f64>() / moving;
        let total = t.total_comfort();
        // Rounding of a handful of sums over four legs.
        assert!((total.aw - 1.4 * (awx2 + awy2).sqrt()).abs() < 1e-12);
        assert!((t.moving_time() - moving).abs() < 1e-9);
        assert!((t.duration() - moving - 30.0).abs() < 1e-9);
        eprintln!(
            "{}: legs aw {:?}, trip aw {:.4} over {:.2} s moving, t_fin {:.2} s",
            objective.name(),
            aw.iter()
                .map(|a| (a.0.aw * 1e4).round() / 1e4)
                .collect::<Vec<_>>(),
            total.aw,
            moving,
            t.duration()
        );
        // In every dwell: at rest at the stop, and the cursor samples the same.
        let mut cursor = t.cursor();
        for time in times(&t) {
            let s = t.sample(time);
            assert_eq!(cursor.sample(time), s, "cursor at {time}");
            if let Some(stop) = stops
                .iter()
                .find(|s| time >= s.arrive_s && time <= s.depart_s)
            {
                let p = SOLEA_NUNES_2006[stop.waypoint];
                assert_eq!(
                    (s.v, s.accel_long, s.accel_lat, s.w, s.w_dot),
                    (0.0, 0.0, 0.0, 0.0, 0.0)
                );
                // The quintic's end meets the waypoint to its arc-length rounding (2e-7 in u).
                assert!((s.pose.x - p.x).abs() < 1e-5 && (s.pose.y - p.y).abs() < 1e-5);
                if time < stop.depart_s {
                    // Waiting (at the departure instant the jerk of the next leg begins).
                    assert_eq!(t.motion(time).jerk, 0.0);
                }
            }
        }
    }
}

#[test]
fn a_dwell_gap_survives_the_export_blob() {
    let t = plan_route::<f64>(&three_stops(), &config(Objective::Paper)).unwrap();
    let blob = encode(&t.view());
    let buf = TrajectoryBuf::<f64, 16, 4096>::from_blob(&blob).unwrap();
    let v = buf.view();
    assert_eq!(v, t.view());
    for time in times(&t) {
        assert_eq!(v.sample(time), t.sample(time), "t = {time}");
    }
    let wait = t.stops()[1].arrive_s + 5.0;
    assert_eq!(v.sample(wait).v, 0.0);
}

#[test]
fn speed_zones_cap_their_segments_in_both_objectives() {
    for objective in [Objective::Paper, Objective::MinTime] {
        let free = plan(&SOLEA_NUNES_2006, &config(objective)).unwrap();
        let mut route = three_stops();
        // 0.8 m/s from a to d and from h to l.
        for i in [0, 1, 2, 7, 8, 9, 10] {
            route[i].speed_max = Some(0.8);
        }
        let zoned = plan_route::<f64>(&route, &config(objective)).unwrap();
        for (k, s) in zoned.segments().iter().enumerate() {
            let cap = route[k].speed_max.unwrap_or(f64::INFINITY);
            assert!(
                s.profile.max_speed() <= cap,
                "segment {k}: {}",
                s.profile.max_speed()
            );
        }
        let unzoned = plan_route::<f64>(&three_stops(), &config(objective)).unwrap();
        assert!(zoned.duration() > unzoned.duration());
        eprintln!(
            "{}: no stops {:.2} s, 3 stops {:.2} s ({:.2} s moving), 3 stops + zones {:.2} s ({:.2} s moving)",
            objective.name(),
            free.duration(),
            unzoned.duration(),
            unzoned.moving_time(),
            zoned.duration(),
            zoned.moving_time()
        );
    }
}

#[test]
fn a_replan_from_halfway_along_solea_joins_without_a_jump() {
    for objective in [Objective::Paper, Objective::MinTime, Objective::PeaksOnly] {
        replan_from_halfway(config(objective));
    }
}

fn replan_from_halfway(cfg: PlannerConfig) {
    let first = plan(&SOLEA_NUNES_2006, &cfg).unwrap();
    let t_half = 0.5 * first.duration();
    let here = first.sample(t_half);
    let k = first.segment_at(t_half);
    let mut route = vec![Pose::new(here.pose.x, here.pose.y, here.pose.theta)];
    route.extend_from_slice(&SOLEA_NUNES_2006[k + 1..]);
    let moving = PlannerConfig {
        start_speed: here.v,
        start_accel: here.accel_long,
        ..cfg
    };
    let second = plan(&route, &moving).unwrap();
    let start = second.sample(0.0);
    let (dv, da) = (
        (start.v - here.v).abs(),
        (start.accel_long - here.accel_long).abs(),
    );
    eprintln!(
        "{}: join at t = {t_half:.3} s (v {:.4} m/s, dv/dt {:.4} m/s^2): jumps {dv:e} m/s, {da:e} m/s^2; the re-plan {:.2} s, aw {:.4}",
        cfg.objective.name(),
        here.v,
        here.accel_long,
        second.duration(),
        second.total_comfort().aw
    );
    assert!(dv < 1e-9 && da < 1e-9);
    assert!(here.v > 0.1, "halfway the vehicle moves: {}", here.v);
    // The pose is the same point, and the motion is C1 just after the join: over 1 ms the
    // speed moves by |a| 1e-3 plus the jerk's share, never a step.
    assert!(
        (start.pose.x - here.pose.x).abs() < 1e-12 && (start.pose.y - here.pose.y).abs() < 1e-12
    );
    let next = second.sample(1e-3);
    assert!((next.v - start.v).abs() < 1e-3 * (start.accel_long.abs() + 0.01));
    if cfg.objective != Objective::PeaksOnly {
        assert!(second.segments().iter().all(|s| s.comfort.aw < 0.4));
    }
    assert!(second
        .segments()
        .iter()
        .all(|s| s.comfort.peak_long <= 0.6 && s.comfort.peak_lat <= 0.6));
    // Both plans sampled either side of the join: the same speed to the step's change.
    let before = first.sample(t_half - 1e-6);
    assert!((before.v - start.v).abs() < 1e-6);
}

#[test]
fn a_moving_start_is_sampled_at_zero_and_before() {
    // From c, on the 9 m straight before the quarter turn at d.
    let cfg = PlannerConfig {
        start_speed: 1.0,
        start_accel: 0.1,
        ..PlannerConfig::default()
    };
    let t = plan(&SOLEA_NUNES_2006[2..], &cfg).unwrap();
    for time in [0.0, -1.0] {
        let s = t.sample(time);
        assert_eq!((s.v, s.accel_long), (1.0, 0.1), "t = {time}");
    }
    assert_eq!(t.waypoint_speeds()[0], 1.0);
    assert!(t.segments().iter().all(|s| s.comfort.aw < 0.4));
    // A stop at the first waypoint contradicts it; a negative speed is out of range.
    let mut w: Vec<Waypoint> = SOLEA_NUNES_2006[3..].iter().map(|&p| p.into()).collect();
    w[0].stop = true;
    assert_eq!(
        plan_route::<f64>(&w, &cfg).unwrap_err(),
        PlanError::InvalidWaypoint {
            waypoint: 0,
            field: "stop"
        }
    );
    for (field, bad) in [
        (
            "start_speed",
            PlannerConfig {
                start_speed: -0.1,
                ..cfg
            },
        ),
        (
            "start_speed",
            PlannerConfig {
                start_speed: f64::NAN,
                ..cfg
            },
        ),
        (
            "start_accel",
            PlannerConfig {
                start_speed: 0.0,
                start_accel: -0.1,
                ..cfg
            },
        ),
        (
            "start_accel",
            PlannerConfig {
                start_accel: 11.0,
                ..cfg
            },
        ),
    ] {
        assert_eq!(
            plan(&SOLEA_NUNES_2006, &bad).unwrap_err(),
            PlanError::InvalidConfig { field }
        );
    }
}

#[test]
fn join_carries_segments_over_and_refuses_what_does_not_fit() {
    let a = plan(&SOLEA_NUNES_2006[..4], &PlannerConfig::default()).unwrap();
    let b = plan(&SOLEA_NUNES_2006[3..], &PlannerConfig::default()).unwrap();
    let j = join(vec![a.clone(), b.clone()], &[0.0]).unwrap();
    assert_eq!(j.segments().len(), 15);
    assert_eq!(j.segments()[3].t_start, a.duration());
    assert_eq!(j.segments()[3].profile, b.segments()[0].profile);
    assert_eq!(j.stops()[0].arrive_s, j.stops()[0].depart_s);
    assert_eq!(
        join(vec![a.clone(), b.clone()], &[]).unwrap_err(),
        PlanError::InvalidJoin { leg: 2 }
    );
    assert_eq!(
        join(vec![a.clone(), b.clone()], &[-1.0]).unwrap_err(),
        PlanError::InvalidJoin { leg: 0 }
    );
    let moving = plan(
        &SOLEA_NUNES_2006[3..],
        &PlannerConfig {
            start_speed: 1.0,
            ..PlannerConfig::default()
        },
    )
    .unwrap();
    assert_eq!(
        join(vec![a, moving], &[1.0]).unwrap_err(),
        PlanError::InvalidJoin { leg: 1 }
    );
}

#[test]
fn stops_at_the_ends_wait_before_departure_and_are_reported_at_arrival() {
    let mut w = three_stops();
    w[0].stop = true;
    w[0].dwell_s = 4.0;
    w[0].name = Some("depot".to_string());
    w[15].stop = true;
    w[15].dwell_s = 60.0;
    let t = plan_route::<f64>(&w, &PlannerConfig::default()).unwrap();
    let plain = plan_route::<f64>(&three_stops(), &PlannerConfig::default()).unwrap();
    // Everything 4 s later; the last stop does not lengthen the trajectory.
    assert!((t.duration() - plain.duration() - 4.0).abs() < 1e-9);
    let (first, last) = (&t.stops()[0], &t.stops()[4]);
    assert_eq!(
        (first.waypoint, first.arrive_s, first.depart_s),
        (0, 0.0, 4.0)
    );
    assert_eq!((last.waypoint, last.arrive_s), (15, t.duration()));
    assert_eq!(last.depart_s, t.duration() + 60.0);
    assert_eq!(t.legs()[0].t_start_s, 4.0);
    let mut cursor = t.cursor();
    for time in [0.0, 1.0, 3.999, 4.0] {
        let s = t.sample(time);
        assert_eq!(cursor.sample(time), s);
        assert_eq!((s.v, s.accel_long), (0.0, 0.0), "t = {time}");
        if time < 4.0 {
            // Waiting (at the departure instant the first leg's jerk begins).
            assert_eq!(t.motion(time).jerk, 0.0);
        }
        assert_eq!((s.pose.x, s.pose.y), (3.0, 7.0));
    }
    assert!(t.sample(4.5).v > 0.0);
}

#[test]
fn a_cast_route_still_waits_in_its_dwells() {
    let t = plan_route::<f64>(&three_stops(), &PlannerConfig::default()).unwrap();
    let f = t.cast::<f32>();
    assert_eq!(f.stops().len(), 3);
    for s in t.stops().iter().filter(|s| s.depart_s > s.arrive_s) {
        for frac in [0.01, 0.5, 0.99] {
            let time = s.arrive_s + frac * (s.depart_s - s.arrive_s);
            let r = f.sample(time as f32);
            assert_eq!(
                (r.v, r.accel_long, r.accel_lat),
                (0.0, 0.0, 0.0),
                "t = {time}"
            );
        }
    }
    let blob = encode(&f.view());
    let buf = TrajectoryBuf::<f32, 16, 4096>::from_blob(&blob).unwrap();
    let wait = (t.stops()[0].arrive_s + 5.0) as f32;
    assert_eq!(buf.view().sample(wait), f.sample(wait));
    assert_eq!(buf.view().sample(wait).v, 0.0);
}
