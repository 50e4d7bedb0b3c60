//! Random waypoint sets for the planner's property tests (tests/planner_props.rs, tests/min_time.rs).
use cybercar::Pose;
use proptest::prelude::*;

/// Up to `max_legs - 1` legs: chord length m, heading change rad, chord direction offset rad.
pub fn legs(max_legs: usize) -> impl Strategy<Value = Vec<(f64, f64, f64)>> {
    prop::collection::vec(
        (
            3.0..25.0f64,
            -std::f64::consts::FRAC_PI_2..std::f64::consts::FRAC_PI_2,
            -0.2..0.2f64,
        ),
        1..max_legs,
    )
}

/// The waypoints of `legs` from the origin with heading `start_heading` rad.
pub fn waypoints(start_heading: f64, legs: &[(f64, f64, f64)]) -> Vec<Pose<f64>> {
    let mut w = vec![Pose::new(0.0, 0.0, start_heading)];
    for &(len, turn, skew) in legs {
        let last = *w.last().unwrap();
        let dir = last.theta + 0.5 * turn + skew;
        w.push(Pose::new(
            last.x + len * dir.cos(),
            last.y + len * dir.sin(),
            cybercar::wrap_angle(last.theta + turn),
        ));
    }
    w
}
