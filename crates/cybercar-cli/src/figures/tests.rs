//! Figures from synthetic run logs: which files, their size, and that they decode as PNGs.
use super::*;
use crate::mcap_log::synthetic::synthetic_log;
use cybercar_sim::Channel;
use std::sync::atomic::Ordering;

fn car_log() -> RunLog {
    let mut log = synthetic_log(2001, 0.01);
    let n = log.time.len();
    let steer: Vec<f64> = log.time.iter().map(|t| 0.3 * (0.5 * t).sin()).collect();
    log.channels.push(Channel {
        topic: "/command".into(),
        fields: vec!["v".into(), "steering".into()],
        data: vec![vec![1.0; n], steer.clone()],
    });
    log.channels[1].fields.push("steering".into());
    log.channels[1].data.push(steer);
    log
}

fn agv_log() -> RunLog {
    let n = 1501;
    let time: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
    let v_ref: Vec<f64> = time.iter().map(|t| 0.5 * (0.5 * t).sin()).collect();
    let phi_ref: Vec<f64> = time.iter().map(|t| 0.8 * (0.3 * t).sin()).collect();
    let lag = |s: &[f64]| -> Vec<f64> { s.iter().map(|v| 0.95 * v).collect() };
    let ch = |topic: &str, fields: &[&str], data: Vec<Vec<f64>>| Channel {
        topic: topic.into(),
        fields: fields.iter().map(|s| s.to_string()).collect(),
        data,
    };
    RunLog {
        scenario: "synthetic-agv".into(),
        vehicle: VehicleKind::Agv,
        time: time.clone(),
        channels: vec![
            ch(
                "/reference",
                &["v", "phi"],
                vec![v_ref.clone(), phi_ref.clone()],
            ),
            ch(
                "/state",
                &["x", "y", "phi", "v", "phi_dot"],
                vec![
                    vec![0.0; n],
                    vec![0.0; n],
                    lag(&phi_ref),
                    lag(&v_ref),
                    vec![0.0; n],
                ],
            ),
            ch(
                "/command",
                &[
                    "torque_right",
                    "torque_left",
                    "torque_right_applied",
                    "disturbance_left",
                    "speed",
                ],
                vec![
                    vec![0.4; n],
                    vec![-0.4; n],
                    vec![0.3; n],
                    vec![0.0; n],
                    vec![0.5; n],
                ],
            ),
            ch(
                "/errors",
                &["e_v", "e_phi"],
                vec![vec![0.01; n], vec![0.02; n]],
            ),
        ],
        planned_path: vec![],
        waypoints: vec![],
        metrics: Default::default(),
        geo: None,
        legs: Vec::new(),
    }
}

fn names(figs: &[Figure]) -> Vec<&str> {
    figs.iter().map(|f| f.name.as_str()).collect()
}

/// Width and height from a PNG's IHDR chunk, after checking the signature.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&bytes[16..20]), be(&bytes[20..24]))
}

#[test]
fn car_runs_get_the_five_figures_of_solea_and_nunes() {
    let figs = run_figures(&car_log()).unwrap();
    assert_eq!(
        names(&figs),
        vec!["path", "velocity", "accelerations", "errors", "steering"]
    );
    // Desired against real, and units on every axis.
    for f in &figs {
        for p in &f.panels {
            assert!(
                p.y_desc.contains('[') && p.x_desc.contains('['),
                "{}",
                p.y_desc
            );
        }
    }
    let vel = &figs[1].panels[0];
    let labels: Vec<&str> = vel.series.iter().map(|s| s.label.as_str()).collect();
    assert_eq!(labels, vec!["desired", "real"]);
    // The derived real yaw rate of the 10 m circle at 1 m/s is 0.1 rad/s.
    let w = &figs[1].panels[1].series[1];
    for (_, v) in &w.points {
        // Central differences of a linear heading: exact to rounding (1e-9).
        assert!((v - 0.1).abs() < 1e-9, "{v}");
    }
    assert_eq!(figs[0].panels[0].markers.len(), 2);
}

#[test]
fn agv_runs_get_the_figures_of_soysal() {
    let figs = run_figures(&agv_log()).unwrap();
    assert_eq!(
        names(&figs),
        vec!["velocity", "direction", "motors", "errors"]
    );
    // One panel per wheel; the all-zero disturbance and the speed command are left out.
    let motors = &figs[2].panels;
    let titles: Vec<&str> = motors.iter().map(|p| p.title.as_str()).collect();
    assert_eq!(titles, vec!["right motor", "left motor"]);
    assert_eq!(motors[0].y_desc, "torque [N m]");
    let right: Vec<(&str, SeriesKind)> = motors[0]
        .series
        .iter()
        .map(|s| (s.label.as_str(), s.kind))
        .collect();
    assert_eq!(
        right,
        vec![
            ("command", SeriesKind::Desired),
            ("applied", SeriesKind::Real)
        ]
    );
    assert_eq!(motors[1].series.len(), 1);
    let mut with_path = agv_log();
    with_path.planned_path = vec![[0.0, 0.0], [1.0, 1.0]];
    assert_eq!(run_figures(&with_path).unwrap()[0].name, "path");
}

#[test]
fn figures_are_pngs_of_the_stated_size() {
    let dir = tempfile::tempdir().unwrap();
    let out = std::env::var_os("CYBERCAR_KEEP_FIGURES")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| dir.path().join("figs"));
    let figs = run_figures(&car_log()).unwrap();
    let written = write_figures(&figs, &out, &AtomicBool::new(false)).unwrap();
    assert_eq!(written.len(), 5);
    let mut listed: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    listed.sort();
    assert_eq!(
        listed,
        vec![
            "accelerations.png",
            "errors.png",
            "path.png",
            "steering.png",
            "velocity.png"
        ]
    );
    for p in &written {
        let bytes = std::fs::read(p).unwrap();
        assert_eq!(png_size(&bytes), FIGURE_SIZE, "{}", p.display());
        let img = image::load_from_memory_with_format(&bytes, image::ImageFormat::Png)
            .unwrap()
            .to_rgb8();
        // Something was drawn: a good share of the pixels are not white (axes, text, lines).
        let ink = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(ink > 10_000, "{}: only {ink} non-white pixels", p.display());
        // The red of the real series is present where the figure has one.
        let has_real = figs
            .iter()
            .find(|f| p.ends_with(format!("{}.png", f.name)))
            .unwrap()
            .panels
            .iter()
            .any(|pa| pa.series.iter().any(|s| s.kind == SeriesKind::Real));
        let red = img.pixels().any(|p| p.0 == [210, 30, 30]);
        assert_eq!(red, has_real, "{}", p.display());
    }
}

#[test]
fn an_interrupt_writes_no_figure() {
    let dir = tempfile::tempdir().unwrap();
    let flag = AtomicBool::new(false);
    flag.store(true, Ordering::SeqCst);
    let figs = run_figures(&car_log()).unwrap();
    let e = write_figures(&figs, dir.path(), &flag).unwrap_err();
    assert!(matches!(e, FigureError::Interrupted(_)));
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn a_failure_after_the_first_figure_leaves_no_figure() {
    let dir = tempfile::tempdir().unwrap();
    let mut figs = run_figures(&car_log()).unwrap();
    assert!(figs.len() >= 2);
    // The second figure's target lies in a directory that does not exist: its temporary file
    // cannot be created, after the first figure has been rendered.
    figs[1].name = "missing/sub".into();
    let e = write_figures(&figs, dir.path(), &AtomicBool::new(false)).unwrap_err();
    assert!(matches!(e, FigureError::Output(_)), "{e}");
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}

#[test]
fn a_reverse_plan_draws_its_gear_under_the_speeds() {
    use cybercar_core::reference::Pose;
    let sample = |k: usize, gear| RefSample {
        t: k as f64 * 0.1,
        pose: Pose::new(-(k as f64) * 0.1, 0.0, std::f64::consts::PI),
        v: -1.0,
        gear,
        ..RefSample::default()
    };
    let rev: Vec<RefSample<f64>> = (0..50)
        .map(|k| sample(k, cybercar_core::Gear::Reverse))
        .collect();
    let figs = plan_figures(&rev, &[[0.0, 0.0, 0.0], [-5.0, 0.0, 0.0]]);
    let velocity = figs.iter().find(|f| f.name == "velocity").unwrap();
    assert_eq!(velocity.panels.len(), 3);
    assert_eq!(velocity.panels[2].series[0].points[0].1, -1.0);
    // Forward only: no gear panel.
    let fwd: Vec<RefSample<f64>> = (0..50)
        .map(|k| sample(k, cybercar_core::Gear::Forward))
        .collect();
    let figs = plan_figures(&fwd, &[[0.0, 0.0, 0.0], [-5.0, 0.0, 0.0]]);
    assert_eq!(
        figs.iter()
            .find(|f| f.name == "velocity")
            .unwrap()
            .panels
            .len(),
        2
    );
}

#[test]
fn plan_figures_cover_path_velocity_and_accelerations() {
    use cybercar_core::reference::Pose;
    let samples: Vec<RefSample<f64>> = (0..500)
        .map(|k| {
            let t = k as f64 * 0.02;
            RefSample {
                t,
                s: 0.5 * t * t,
                pose: Pose::new(0.5 * t * t, 0.0, 0.0),
                v: t,
                w: 0.0,
                curvature: 0.0,
                accel_long: 1.0,
                accel_lat: 0.0,
                w_dot: 0.0,
                steering: 0.0,
                gear: cybercar_core::Gear::Forward,
            }
        })
        .collect();
    let figs = plan_figures(&samples, &[[0.0, 0.0, 0.0], [50.0, 0.0, 0.0]]);
    assert_eq!(names(&figs), vec!["path", "velocity", "accelerations"]);
    let dir = tempfile::tempdir().unwrap();
    let written = write_figures(&figs, dir.path(), &AtomicBool::new(false)).unwrap();
    for p in written {
        assert_eq!(png_size(&std::fs::read(p).unwrap()), FIGURE_SIZE);
    }
}

#[test]
fn a_malformed_log_is_an_error_not_a_figure() {
    let mut log = car_log();
    log.channels[0].data[0].pop();
    assert!(matches!(run_figures(&log), Err(FigureError::Log(_))));
    // A signal that does not apply (NaN) is left out, not drawn.
    let mut log = car_log();
    log.channels[2].data[1] = vec![f64::NAN; log.time.len()];
    let figs = run_figures(&log).unwrap();
    let errors = figs.iter().find(|f| f.name == "errors").unwrap();
    let labels: Vec<&str> = errors
        .panels
        .iter()
        .flat_map(|p| p.series.iter().map(|s| s.label.as_str()))
        .collect();
    assert_eq!(labels, vec!["x_e"]);
}
