//! Table 4 of Solea & Nunes: the paper's printed values and a parallel run of cases A-G.

use std::collections::BTreeMap;

use crate::error::SimError;
use crate::metrics::TABLE4_KEYS;
use crate::runner;
use crate::scenario::Scenario;

/// Metrics of one run, keyed as the reference file.
pub type Metrics = BTreeMap<String, Option<f64>>;

/// The case letters, in column order.
pub const CASES: [&str; 7] = ["A", "B", "C", "D", "E", "F", "G"];

/// The paper's Table 4, rows in [`TABLE4_KEYS`] order, columns A-G; `None` is the paper's dash.
/// (Column F's r.m.s. lateral error 0.0954 is above its own maximum 0.0435: a misprint in the
/// paper, kept as printed.)
pub const PAPER: [[Option<f64>; 7]; 11] = {
    const N: Option<f64> = None;
    const fn s(x: f64) -> Option<f64> {
        Some(x)
    }
    [
        [s(0.0478), s(2.0000), s(0.0030), N, N, N, s(0.0067)],
        [s(0.0173), s(0.2694), s(0.0009), N, N, N, s(0.0013)],
        [
            s(0.0144),
            s(2.0063),
            s(0.0628),
            s(0.0341),
            s(0.0771),
            s(0.0435),
            s(0.0074),
        ],
        [
            s(0.0039),
            s(0.2656),
            s(0.0206),
            s(0.0099),
            s(0.0240),
            s(0.0954),
            s(0.0014),
        ],
        [
            s(0.0671),
            s(0.6407),
            s(0.0954),
            s(0.1443),
            s(0.2032),
            s(0.1378),
            s(0.0185),
        ],
        [
            s(0.0063),
            s(0.0763),
            s(0.0152),
            s(0.0360),
            s(0.0619),
            s(0.0350),
            s(0.0037),
        ],
        [
            s(0.6071),
            s(0.6044),
            s(0.6071),
            s(0.6758),
            s(0.6873),
            s(0.3493),
            s(0.5704),
        ],
        [
            s(0.1242),
            s(0.1274),
            s(0.1289),
            s(0.1185),
            s(0.1545),
            s(0.1197),
            s(0.1219),
        ],
        [
            s(0.5541),
            s(1.4226),
            s(0.5095),
            s(0.5081),
            s(0.5081),
            s(0.5081),
            s(7.5701),
        ],
        [
            s(0.1662),
            s(0.1694),
            s(0.1514),
            s(0.1537),
            s(0.1537),
            s(0.1537),
            s(0.2303),
        ],
        [
            s(0.2904),
            s(0.2968),
            s(0.2784),
            s(0.2716),
            s(0.3050),
            s(0.2727),
            s(0.3648),
        ],
    ]
};

/// The paper's values as `{metric: {case: value}}`, keyed as the reference file.
pub fn paper() -> BTreeMap<String, BTreeMap<String, Option<f64>>> {
    TABLE4_KEYS
        .iter()
        .zip(PAPER.iter())
        .map(|(k, row)| {
            let cols = CASES
                .iter()
                .zip(row.iter())
                .map(|(c, v)| (c.to_string(), *v))
                .collect();
            (k.to_string(), cols)
        })
        .collect()
}

/// The built-in scenario of a case letter (`"A"` -> `solea-a`).
pub fn scenario_name(case: &str) -> String {
    format!("solea-{}", case.to_ascii_lowercase())
}

/// Runs cases A-G, each on its own thread, and returns `{case: metrics}`.
pub fn run_cases(seed: Option<u64>) -> Result<BTreeMap<String, Metrics>, SimError> {
    let results: Vec<Result<(String, Metrics), SimError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = CASES
            .iter()
            .map(|case| {
                scope.spawn(move || {
                    let mut sc = Scenario::builtin(&scenario_name(case))?;
                    if let Some(s) = seed {
                        sc.seed = s;
                    }
                    // Only the metrics are needed: keep the log small.
                    sc.log_decimation = sc.log_decimation.max(100);
                    let log = runner::run(&sc)?;
                    Ok((case.to_string(), log.metrics))
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(SimError::Worker("a case's thread panicked".into())))
            })
            .collect()
    });
    results.into_iter().collect()
}
