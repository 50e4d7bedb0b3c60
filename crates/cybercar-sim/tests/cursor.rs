//! The monotone-time sampling cursor returns what random access returns, on every
//! built-in trajectory at the control rates, forward and after backward jumps; the warm-started
//! closest point agrees with the local-scan one.

use cybercar_core::path::ClosestPointTracker;
use cybercar_core::RefSample;
use cybercar_sim::paths::builtin_path_names;
use cybercar_sim::plan::Plan;
use cybercar_sim::scenario::builtin_names;
use cybercar_sim::Scenario;

/// The plans of every built-in that has a path, with its control period, s.
fn plans() -> Vec<(&'static str, f64, Plan)> {
    let mut out = Vec::new();
    for name in builtin_names() {
        let sc = Scenario::builtin(name).unwrap();
        if let Some(p) = Plan::for_scenario(&sc).unwrap() {
            out.push((name, sc.period_s, p));
        }
    }
    assert!(out.len() >= 8, "built-ins with a path: {}", out.len());
    out
}

/// Largest difference between two samples over every field (positions in m, angles in rad, ...).
fn max_diff(a: &RefSample<f64>, b: &RefSample<f64>) -> f64 {
    let d = [
        a.t - b.t,
        a.s - b.s,
        a.pose.x - b.pose.x,
        a.pose.y - b.pose.y,
        a.pose.theta - b.pose.theta,
        a.v - b.v,
        a.w - b.w,
        a.curvature - b.curvature,
        a.accel_long - b.accel_long,
        a.accel_lat - b.accel_lat,
        a.w_dot - b.w_dot,
        a.steering - b.steering,
    ];
    d.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

#[test]
fn cursor_samples_like_random_access_forward_and_after_backward_jumps() {
    for (name, period, plan) in plans() {
        let traj = plan.trajectory();
        let view = traj.view();
        // The scenario's own rate, 1 kHz and 100 Hz (the control rates in use).
        for dt in [period, 1e-3, 1e-2] {
            let mut cur = view.cursor();
            let n = ((traj.duration() + 1.0) / dt) as u64;
            let mut worst = 0.0f64;
            let mut segments_seen = 0;
            let mut last_seg = usize::MAX;
            for k in 0..=n {
                let t = k as f64 * dt;
                let got = cur.sample(t);
                worst = worst.max(max_diff(&got, &view.sample(t)));
                if cur.segment() != last_seg {
                    segments_seen += 1;
                    last_seg = cur.segment();
                }
                // Every 997 steps jump back by a third of the time so far, sample there, then
                // resume forward: the cursor must fall back to the random-access search.
                if k % 997 == 996 {
                    let back = t * (2.0 / 3.0);
                    worst = worst.max(max_diff(&cur.sample(back), &view.sample(back)));
                    assert_eq!(cur.segment(), view.segment_at(back), "{name}: t {back}");
                }
            }
            // The acceptance bound is 1e-12 m; the cursor evaluates the same expressions as random
            // access on the same segment, so it is exact.
            assert_eq!(worst, 0.0, "{name} at dt {dt}: {worst}");
            assert_eq!(
                segments_seen,
                traj.segments().len(),
                "{name}: every segment visited"
            );
            // The fixed-period iterator (what Python's `Trajectory.sample` reads) walks a cursor.
            let n_it = traj.samples(dt).len();
            for (k, r) in traj.samples(dt).enumerate() {
                let t = if k + 1 == n_it {
                    traj.duration()
                } else {
                    k as f64 * dt
                };
                assert_eq!(r, traj.sample(t), "{name}: samples() at {t}");
            }
            // The motion query agrees too, and the owned form's cursor is the view's.
            let mut c2 = traj.cursor();
            for t in [0.0, 0.5 * traj.duration(), traj.duration(), 0.25] {
                assert_eq!(c2.motion(t), traj.motion(t), "{name}: t {t}");
            }
        }
    }
}

#[test]
fn cursor_handles_times_outside_and_nan_like_random_access() {
    let (_, _, plan) = plans().remove(0);
    let view = plan.trajectory().view();
    let mut cur = view.cursor();
    for t in [
        -1.0,
        1e9,
        f64::NAN,
        3.0,
        -0.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1.0,
    ] {
        let (a, b) = (cur.sample(t), view.sample(t));
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "t {t}");
    }
}

/// solea-d's plan on each built-in waypoint set (the Solea path and the comparison paths).
fn path_plans() -> Vec<(&'static str, Plan)> {
    let base = Scenario::builtin("solea-d").unwrap();
    let out: Vec<_> = builtin_path_names()
        .map(|name| {
            let mut sc = base.clone();
            sc.path.as_mut().expect("solea-d has a path").builtin = Some(name.to_string());
            (name, Plan::for_scenario(&sc).unwrap().expect("a path"))
        })
        .collect();
    assert!(out.len() >= 4, "built-in paths: {}", out.len());
    out
}

#[test]
fn warm_started_closest_point_matches_the_local_scan_on_every_builtin_path() {
    for (name, plan) in path_plans() {
        let path = plan.trajectory().path();
        let mut worst = 0.0f64;
        let mut worst_theta = 0.0f64;
        let mut steps = 0u32;
        // Leg by leg: a route with cusps doubles back on itself, and its closest point is
        // tracked on the current leg (cybercar_sim::leg_tracker); one leg is the whole path.
        for leg in plan.trajectory().legs() {
            let segments = &path.segments()[leg.from..leg.to];
            let (Some(first), Some(last)) = (segments.first(), segments.last()) else {
                continue;
            };
            let (start, end) = (first.s_start, last.s_start + last.curve.length());
            let (mut warm, mut scan) = (
                ClosestPointTracker::from_segments(segments),
                ClosestPointTracker::from_segments(segments),
            );
            // A control point 5 mm further along each step (5 m/s at 1 kHz) wobbling up to 0.5 m
            // either side with a 7 m wavelength: a car weaving about its path.
            let mut s = start;
            while s < end + 0.5 {
                let p = path.point_at(s.min(end));
                let off = 0.5 * (std::f64::consts::TAU * s / 7.0).sin();
                let (sn, cs) = p.pose.theta.sin_cos();
                let (x, y) = (p.pose.x - off * sn, p.pose.y + off * cs);
                let a = warm.update(x, y);
                let b = scan.update_scan(x, y);
                let (la, lb) = (warm.last(), scan.last());
                for d in [
                    a.pose.x - b.pose.x,
                    a.pose.y - b.pose.y,
                    a.s - b.s,
                    la.offset - lb.offset,
                ] {
                    worst = worst.max(d.abs());
                }
                // The warm path carries the heading angle from the last foot point (no atan2), and
                // never to the other side of the +-pi cut (so no wrapping here).
                worst_theta = worst_theta.max((a.pose.theta - b.pose.theta).abs());
                s += 0.005;
                steps += 1;
            }
        }
        // The same foot point as the scan within 1e-9 m (both stop Newton at a step
        // below 1e-12 in u; the curves are tens of metres long at most).
        eprintln!("{name}: {worst:e} m, {worst_theta:e} rad over {steps} steps");
        assert!(worst < 1e-9, "{name}: {worst} m over {steps} steps");
        assert!(
            worst_theta < 1e-9,
            "{name}: {worst_theta} rad over {steps} steps"
        );
    }
}

#[test]
fn heading_trig_from_the_tangent_matches_sin_cos_of_the_heading() {
    for (name, dt, plan) in plans() {
        let traj = plan.trajectory();
        let (mut with, mut plain) = (traj.cursor(), traj.cursor());
        let mut worst = 0.0f64;
        let n = (traj.duration() / dt) as usize + 10;
        for k in 0..n {
            let t = k as f64 * dt;
            let (r, (s, c)) = with.sample_with_heading(t);
            // The sample itself is the plain cursor's, bit for bit.
            assert_eq!(r, plain.sample(t), "{name} at {t} s");
            let (s1, c1) = r.pose.theta.sin_cos();
            worst = worst.max((s - s1).abs()).max((c - c1).abs());
        }
        // The unit tangent dp/du / |dp/du| against sin_cos(atan2(dy, dx)): a few ulps of 1.
        assert!(worst < 1e-15, "{name}: {worst:e}");
    }
}

#[test]
fn the_loop_samples_only_what_the_law_reads_on_unlogged_steps_and_nothing_changes() {
    // On the steps it does not log, the loop leaves out the reference's steering angle (no law
    // reads it), and for path following (ReferenceUse::Motion) the whole geometry. Logging every
    // step (the whole sample every step) must give the same metrics to the bit, and the same rows
    // where both log: tracking, path following with and without look-ahead, the AGV cascade.
    for name in ["solea-c", "solea-d", "solea-f", "agv-cascade"] {
        let sc = Scenario::builtin(name).unwrap();
        assert!(sc.log_decimation > 1, "{name} logs every step");
        let mut every = sc.clone();
        every.log_decimation = 1;
        let (a, b) = (
            cybercar_sim::runner::run(&sc).unwrap(),
            cybercar_sim::runner::run(&every).unwrap(),
        );
        let bits = |m: &std::collections::BTreeMap<String, Option<f64>>| {
            m.iter()
                .map(|(k, v)| (k.clone(), v.map(f64::to_bits)))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&a.metrics), bits(&b.metrics), "{name}");
        let step = sc.log_decimation;
        for (ca, cb) in a.channels.iter().zip(&b.channels) {
            for (col_a, col_b) in ca.data.iter().zip(&cb.data) {
                for (k, v) in col_a.iter().enumerate() {
                    assert!(v.is_finite(), "{name} {}: row {k} is {v}", ca.topic);
                    assert_eq!(
                        v.to_bits(),
                        col_b[k * step].to_bits(),
                        "{name} {}",
                        ca.topic
                    );
                }
            }
        }
    }
}

#[test]
fn sample_for_control_is_the_sample_without_the_steering_angle() {
    for (name, dt, plan) in plans() {
        let traj = plan.trajectory();
        let mut cur = traj.cursor();
        let mut k = 0u32;
        loop {
            let t = f64::from(k) * dt;
            let (lean, trig) = cur.sample_for_control(t);
            let (full, full_trig) = traj.cursor().sample_with_heading(t);
            // The steering angle the control sample leaves out is the trajectory's atan(l kappa).
            let with_steering = lean.with_steering(traj.view().steering_at(lean.curvature));
            assert_eq!(
                format!("{with_steering:?}"),
                format!("{full:?}"),
                "{name} t {t}"
            );
            assert_eq!(trig, full_trig, "{name} t {t}");
            if t > traj.duration() {
                break;
            }
            k += 7;
        }
    }
}
