//! Soysal's AGV experiments (Figs. 5-8), the chattering comparison, load and disturbance
//! robustness, and the agv-cascade scenario.
use cybercar::sim::runner;
use cybercar::sim::scenario::ControllerKind;
use cybercar::sim::table4::Metrics;
use cybercar::sim::Scenario;

fn run(sc: &Scenario) -> Metrics {
    runner::run(sc)
        .unwrap_or_else(|e| panic!("{}: {e}", sc.name))
        .metrics
}

fn builtin(name: &str) -> Metrics {
    run(&Scenario::builtin(name).unwrap())
}

fn get(m: &Metrics, k: &str) -> f64 {
    m[k].unwrap_or_else(|| panic!("{k} is null"))
}

#[test]
fn velocity_and_direction_converge_in_every_figure() {
    for fig in ["soysal-fig5", "soysal-fig7", "soysal-fig8"] {
        let m = builtin(fig);
        // Converged: |e_v| < 0.02 m/s and |e_phi| < 0.02 rad (metrics.converge_*) from then on until
        // the disturbance; the AGV starts at rest against a 0.4 m/s reference.
        let t = get(&m, "time_to_converge_s");
        assert!(t < 3.0, "{fig}: converges after {t} s");
        // Over the whole run (start transient included) the r.m.s. errors stay small against the
        // references' 0.15 m/s and 0.5 rad amplitudes.
        let ev = get(&m, "rms_velocity_error_m_s");
        let ephi = get(&m, "rms_direction_error_rad");
        assert!(
            ev < 0.03 && ephi < 0.03,
            "{fig}: rms e_v {ev}, e_phi {ephi}"
        );
    }
}

#[test]
fn square_wave_steps_settle_within_half_a_second() {
    // Fig. 6: the velocity reference steps by 0.3 m/s every 3 s; after each step the velocity error
    // is back inside 0.02 m/s within 0.5 s and stays there until the next step.
    let sc = Scenario::builtin("soysal-fig6").unwrap();
    let log = runner::run(&sc).unwrap();
    let e = log.channel("/errors").unwrap().field("velocity").unwrap();
    let t = &log.time;
    let period = sc.reference.unwrap().velocity.period_s;
    let mut step = 0.0;
    while step < t[t.len() - 1] {
        let worst = t
            .iter()
            .zip(e)
            .filter(|(ti, _)| **ti >= step + 0.5 && **ti < step + period / 2.0)
            .map(|(_, ei)| ei.abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 0.02,
            "step at {step} s: |e_v| {worst} m/s after 0.5 s"
        );
        step += period / 2.0;
    }
    let m = log.metrics;
    assert!(get(&m, "rms_direction_error_rad") < 0.01);
}

#[test]
fn quantisation_and_period_drive_the_chattering() {
    // Without the encoder the continuous law hardly moves its command between samples; with it,
    // Eq. 29's difference term turns count steps into torque steps (GB)^-1 q / T^2, so at 1 kHz
    // (same D and rho: the same reaching rates) it chatters far more than at the 10 ms default.
    let sc = Scenario::builtin("soysal-fig5").unwrap();
    let base = get(&run(&sc), "chattering_index_torque_nm_s");
    let mut ideal = sc.clone();
    ideal.agv.as_mut().unwrap().quantise = false;
    let ideal = get(&run(&ideal), "chattering_index_torque_nm_s");
    let mut fast = sc.clone();
    fast.period_s = 0.001;
    fast.substeps = 1;
    let fast = get(&run(&fast), "chattering_index_torque_nm_s");
    assert!(ideal < 0.2 * base, "ideal {ideal} vs quantised {base}");
    assert!(fast > 10.0 * base, "1 kHz {fast} vs 10 ms {base}");
}

#[test]
fn continuous_mode_chatters_a_tenth_of_the_switching_law() {
    let sc = Scenario::builtin("soysal-fig5").unwrap();
    let cont = run(&sc);
    let mut sw = sc.clone();
    sw.controller.kind = ControllerKind::SwitchingSmc;
    let disc = run(&sw);
    let (c, d) = (
        get(&cont, "chattering_index_torque_nm_s"),
        get(&disc, "chattering_index_torque_nm_s"),
    );
    assert!(c <= 0.1 * d, "continuous {c} N m/s vs switching {d} N m/s");
    // At comparable tracking error: within a factor of 2 either way.
    let (ec, ed) = (
        get(&cont, "rms_velocity_error_m_s"),
        get(&disc, "rms_velocity_error_m_s"),
    );
    assert!(ec < 2.0 * ed && ed < 2.0 * ec, "rms e_v {ec} vs {ed}");
}

#[test]
fn heavy_load_error_below_twice_the_light_one() {
    let light = builtin("soysal-fig7");
    let heavy = builtin("soysal-fig8");
    for k in ["rms_velocity_error_m_s", "rms_direction_error_rad"] {
        let (l, h) = (get(&light, k), get(&heavy, k));
        assert!(h < 2.0 * l, "{k}: 30 kg {h} vs 17 kg {l}");
    }
}

#[test]
fn recovers_from_the_disturbance_within_one_second() {
    for fig in ["soysal-fig7", "soysal-fig8"] {
        let m = builtin(fig);
        // disturbance_recovery_s: from the end of the pulse until the error's 0.5 s r.m.s. is back
        // within 5 % of the second before it (see cybercar_sim::metrics).
        let r = get(&m, "disturbance_recovery_s");
        assert!(r <= 1.0, "{fig}: recovery {r} s");
    }
}

#[test]
fn cascade_tracks_the_solea_trajectory() {
    let m = builtin("agv-cascade");
    let e = get(&m, "max_lateral_error_m");
    assert!(e <= 0.1, "max lateral error {e} m");
}

#[test]
fn load_change_mid_run_is_rejected_by_the_controller() {
    // 17 kg -> 30 kg at 4 s (cargo put on the moving AGV): the run differs from the unloaded one,
    // and its errors stay below twice those of the unloaded run.
    let sc = Scenario::builtin("soysal-fig5").unwrap();
    let base = run(&sc);
    let mut loaded = sc.clone();
    loaded.loads = vec![cybercar::sim::scenario::LoadChange {
        time_s: 4.0,
        mass_kg: 30.0,
    }];
    let m = run(&loaded);
    for k in ["rms_velocity_error_m_s", "rms_direction_error_rad"] {
        let (b, l) = (get(&base, k), get(&m, k));
        assert!(l != b, "{k}: the load change had no effect");
        assert!(l < 2.0 * b, "{k}: loaded {l} vs {b}");
    }
}
