//! Every car law on a route driven backwards (one reverse leg: 24 m back along -x with a 4 m
//! sideways S-bend, the body facing +x throughout), from 0.3 m / 0.2 m / 0.05 rad off its start:
//! the car ends where the route ends; a law that cannot reverse is refused in one line naming it.

use cybercar_sim::controller::{
    ControllerSpec, CAR_LAW_KINDS, CONTROLLER_KINDS, CONTROLLER_REVERSES,
};
use cybercar_sim::plan::Plan;
use cybercar_sim::runner::Simulation;
use cybercar_sim::{RunLog, Scenario};

fn scenario(kind: &str) -> Scenario {
    let text = format!(
        r#"
name = "reverse-s-bend"
period_s = 0.001
substeps = 1
seed = 1
log_decimation = 10

[path]
waypoints = [{{ x = 24.0, y = 4.0, theta = 0.0, reverse = true }}, {{ x = 12.0, y = 2.0, reverse = true }}, [0.0, 0.0, 0.0]]

[car]
wheelbase_m = 2.0
steering_limit_rad = 1.0

[initial_pose]
x = 24.3
y = 3.8
theta = 0.05

[controller]
kind = "{kind}"
limits = {{ steering_max = 1.0 }}
"#
    );
    Scenario::from_toml(&text, "reverse").unwrap()
}

fn run(sc: &Scenario) -> Result<RunLog, cybercar_sim::SimError> {
    let plan = Plan::for_scenario(sc)?;
    let mut sim = Simulation::new(sc, plan.as_ref())?;
    while sim.step() {}
    Ok(sim.finish())
}

/// The last logged pose (x, y in m, heading in rad; the route ends at (0, 0, 0)) and speed, m/s.
fn final_state(log: &RunLog) -> (f64, f64, f64, f64) {
    let st = log.channel("/state").unwrap();
    let last = |f: &str| *st.field(f).unwrap().last().unwrap();
    (last("x"), last("y"), last("theta"), last("v"))
}

#[test]
fn every_law_that_reverses_ends_the_reverse_route_at_its_end() {
    for (kind, reverses) in CONTROLLER_KINDS.iter().zip(CONTROLLER_REVERSES) {
        if !CAR_LAW_KINDS.contains(kind) || !reverses {
            continue;
        }
        let log = run(&scenario(kind)).unwrap_or_else(|e| panic!("{kind}: {e}"));
        let v = log.channel("/state").unwrap().field("v").unwrap();
        let vmin = v.iter().copied().fold(f64::INFINITY, f64::min);
        let vmax = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (x, y, th, v_end) = final_state(&log);
        eprintln!("{kind}: ends at ({x:.4} m, {y:.4} m, {th:.4} rad), v {v_end:.4} m/s; speed in [{vmin:.3}, {vmax:.3}] m/s");
        // It drove backwards: the speed never above rounding of zero, down to the plan's -1.7 m/s.
        assert!(
            vmax < 1e-6 && vmin < -1.5,
            "{kind}: speed in [{vmin}, {vmax}]"
        );
        if *kind == "path-following-smc" {
            // Path following steers only and drives the planned speed: the 0.3 m start offset
            // along the path stays (it stops 0.3 m short, measured 0.309 m); the lateral offset
            // converges (measured 0.012 m) and the heading error freezes as the speed goes to
            // zero (measured 0.073 rad).
            assert!(
                (x - 0.3).abs() < 0.02 && y.abs() < 0.02 && th.abs() < 0.1,
                "{kind}"
            );
        } else {
            // The laws that track the timing end within 2.5 mm and 1 mrad (measured: 1.9 to
            // 2.3 mm, 0.0 to 0.7 mrad).
            assert!(
                x.hypot(y) < 2.5e-3 && th.abs() < 1e-3,
                "{kind}: {x} {y} {th}"
            );
        }
    }
}

#[test]
fn a_law_that_cannot_reverse_is_refused_naming_it() {
    let sc = scenario("polar-smc");
    let e = run(&sc).unwrap_err().to_string();
    assert!(e.contains("`polar-smc` cannot drive backwards"), "{e}");
    assert_eq!(e.lines().count(), 1);
    assert!(!ControllerSpec::default_for("polar-smc").unwrap().reverses());
}

#[test]
fn agv_dock_backs_into_the_dock_within_5_mm_and_10_mrad() {
    let sc = Scenario::builtin("agv-dock").unwrap();
    let log = run(&sc).unwrap();
    let st = log.channel("/state").unwrap();
    let col = |f: &str| st.field(f).unwrap();
    let last = |f: &str| *col(f).last().unwrap();
    let (x, y, phi) = (last("x"), last("y"), last("phi"));
    let (pos, head) = (x.hypot(y), phi.abs());
    let vmin = col("v").iter().copied().fold(f64::INFINITY, f64::min);
    let vmax = col("v").iter().copied().fold(f64::NEG_INFINITY, f64::max);
    eprintln!(
        "agv-dock: ends at ({x:.5} m, {y:.5} m, {phi:.5} rad); v in [{vmin:.4}, {vmax:.4}] m/s"
    );
    // The dock is the origin, heading 0: the issue's bounds, 5 mm and 0.01 rad (measured:
    // 0.4 mm, 0.45 mrad).
    assert!(pos <= 5e-3 && head <= 0.01, "{pos} m, {head} rad");
    // It backed in: the true speed never above zero (rounding), down to the plan's -0.6 m/s.
    assert!(vmin < -0.5 && vmax < 1e-6, "v in [{vmin}, {vmax}]");
    let reference = log.channel("/reference").unwrap();
    assert!(reference.field("gear").unwrap().iter().all(|&g| g == -1.0));
    // The cascade amplifies rounding (its encoder quantisation; its metrics are not bit-guarded),
    // so the bounds must hold for neighbouring runs too: a last-bit nudge of the mass and a
    // heavier load (printed; measured below 1 mm and 1 mrad).
    for mass in [17.0 * (1.0 + 1e-15), 20.0, 30.0] {
        let mut sc = Scenario::builtin("agv-dock").unwrap();
        sc.agv.as_mut().unwrap().mass_kg = mass;
        let log = run(&sc).unwrap();
        let st = log.channel("/state").unwrap();
        let last = |f: &str| *st.field(f).unwrap().last().unwrap();
        let (pos, head) = (last("x").hypot(last("y")), last("phi").abs());
        eprintln!("agv-dock at {mass} kg: {pos:.5} m, {head:.5} rad");
        assert!(
            pos <= 5e-3 && head <= 0.01,
            "{mass} kg: {pos} m, {head} rad"
        );
    }
}

/// The built-in manoeuvres: their legs (forward, reverse, forward: two cusps), the reference's
/// gear and signed speed on each, and the car's error when each leg ends.
#[test]
fn parallel_park_and_three_point_turn_end_every_leg_at_its_pose() {
    // (name, position bound m, heading bound rad): measured 33 mm / 1.3 mrad (parallel-park, its
    // last 1 m leg ends 33 mm short: the tracking SMC's longitudinal error as it comes to rest)
    // and 4.3 mm / 1.2 mrad (three-point-turn); the bounds leave about 1.5x.
    for (name, pos_max, head_max) in [
        ("parallel-park", 0.05, 0.002),
        ("three-point-turn", 0.0065, 0.002),
    ] {
        let sc = Scenario::builtin(name).unwrap();
        let log = run(&sc).unwrap();
        let reverse: Vec<bool> = log.legs.iter().map(|l| l.reverse).collect();
        assert_eq!(reverse, [false, true, false], "{name}");
        for (i, leg) in log.legs.iter().enumerate() {
            let (pos, head) = (
                leg.final_position_error_m.unwrap(),
                leg.final_heading_error_rad.unwrap(),
            );
            eprintln!("{name} leg {i}: {pos:.5} m, {head:.5} rad");
            assert!(
                pos <= pos_max && head <= head_max,
                "{name} leg {i}: {pos} m, {head} rad"
            );
        }
        assert_eq!(log.legs[0].end_s, log.legs[1].start_s);
        // The reference speed is signed by the gear on every logged sample.
        let r = log.channel("/reference").unwrap();
        let (gear, v) = (r.field("gear").unwrap(), r.field("v").unwrap());
        assert!(gear.iter().zip(v).all(|(g, v)| g * v >= 0.0), "{name}");
        let backing = |t: f64| t > log.legs[1].start_s && t < log.legs[1].end_s;
        for (k, &t) in log.time.iter().enumerate() {
            assert_eq!(gear[k] == -1.0, backing(t), "{name} at {t} s");
        }
    }
    // A law that cannot reverse is refused on them, naming it.
    let mut sc = Scenario::builtin("parallel-park").unwrap();
    sc.controller = ControllerSpec::default_for("polar-smc").unwrap();
    let e = run(&sc).unwrap_err().to_string();
    assert!(e.contains("`polar-smc` cannot drive backwards"), "{e}");
}

/// Every car law that reverses on the manoeuvres from their start (no error, no noise): the
/// closest-point laws track the current leg only (a cusp's reverse leg runs back over the forward
/// one), so each stays on the path through both cusps.
#[test]
fn every_law_that_reverses_drives_both_manoeuvres_through_their_cusps() {
    for name in ["parallel-park", "three-point-turn"] {
        for (kind, reverses) in CONTROLLER_KINDS.iter().zip(CONTROLLER_REVERSES) {
            if !CAR_LAW_KINDS.contains(kind) || !reverses {
                continue;
            }
            let mut sc = Scenario::builtin(name).unwrap();
            sc.controller = ControllerSpec::default_for(kind).unwrap();
            let log = run(&sc).unwrap();
            let ye = log.metrics["max_lateral_error_m"].unwrap();
            // Measured: 0.9 mm to 9.8 mm for the laws that keep the timing, 74 mm and 128 mm
            // for path following (it steers only and lags at each restart); the bounds are
            // about 2x those.
            let bound = if *kind == "path-following-smc" {
                0.25
            } else {
                0.02
            };
            eprintln!("{name} {kind}: max |ye| {ye:.4} m");
            assert!(ye < bound, "{name} {kind}: max |ye| {ye} m");
        }
    }
}
