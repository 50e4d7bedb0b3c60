//! A synthetic run log for tests and examples: a circle driven at 1 m/s, with the channels a car
//! run logs.

use std::collections::BTreeMap as Map;

use cybercar_sim::{Channel, RunLog, VehicleKind};

/// A circle driven at 1 m/s, sampled every `dt` for `n` samples.
pub fn synthetic_log(n: usize, dt: f64) -> RunLog {
    let time: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let radius = 10.0;
    let th: Vec<f64> = time.iter().map(|t| t / radius).collect();
    let x: Vec<f64> = th.iter().map(|a| radius * a.sin()).collect();
    let y: Vec<f64> = th.iter().map(|a| radius * (1.0 - a.cos())).collect();
    let heading: Vec<f64> = th.clone();
    let ch = |topic: &str, fields: &[&str], data: Vec<Vec<f64>>| Channel {
        topic: topic.into(),
        fields: fields.iter().map(|s| s.to_string()).collect(),
        data,
    };
    RunLog {
        scenario: "synthetic-circle".into(),
        vehicle: VehicleKind::Car,
        time: time.clone(),
        channels: vec![
            ch(
                "/reference",
                &["x", "y", "theta", "v", "w"],
                vec![
                    x.clone(),
                    y.clone(),
                    heading.clone(),
                    vec![1.0; n],
                    vec![0.1; n],
                ],
            ),
            ch(
                "/state",
                &["x", "y", "theta", "v"],
                vec![x.clone(), y.clone(), heading, vec![1.0; n]],
            ),
            ch(
                "/errors",
                &["x_e", "y_e"],
                vec![vec![0.01; n], vec![-0.02; n]],
            ),
        ],
        planned_path: x.iter().zip(&y).map(|(a, b)| [*a, *b]).collect(),
        waypoints: vec![[0.0, 0.0, 0.0], [10.0, 10.0, std::f64::consts::FRAC_PI_2]],
        metrics: Map::new(),
        geo: None,
        legs: Vec::new(),
    }
}
