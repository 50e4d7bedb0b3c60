//! The controller comparison (`cybercar compare`, `cybercar.compare(...)`): every car law on every
//! path for Table 4's cases A, B and C, each law with its documented defaults (`[controller]`
//! holding only `kind`).
//!
//! One run of the comparison is the scenario [`scenario`] builds:
//! - the car of the built-ins: wheelbase 2 m, steering actuator stopped at 1 rad, 1 kHz;
//! - the path planned with the default planner settings;
//! - case **A**: the car starts on the trajectory's start pose, no noise;
//! - case **B**: Table 4 B's initial pose error, carried to any path in the frame of its start
//!   pose: on the paper's path the car starts at (1, 9, pi/8) and the trajectory at (3, 7, 0), so
//!   the car starts [`CASE_B_OFFSET`] = 2 m behind, 2 m to the left of and pi/8 rad to the left of
//!   the start pose (x0 + dx cos th0 - dy sin th0, y0 + dx sin th0 + dy cos th0, th0 + dth);
//!   on the paper's path this is (1, 9, pi/8) exactly;
//! - case **C**: Table 4 C's input disturbance, [`NoiseConfig::paper`] (mean 0, variance 0.05,
//!   held 10 ms, on the steering command), seeded per run.
//!
//! Rows come in controller-major, then path, then case order; a row's metrics are the means over
//! its seeds ([`mean_metrics`]: finite values only, the mean `sum / n` of the values sorted
//! ascending, the arithmetic of `cybercar sweep`'s means, so the CLI and [`compare`] agree to the
//! bit). Seeds are `1 ..= seeds` (the built-ins use seed 1).

use std::collections::BTreeMap;
use std::path::Path;

use cybercar_core::{wrap_angle, Pose};
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::noise::NoiseConfig;
use crate::paths::{builtin_path, builtin_waypoints};
use crate::scenario::{CarConfig, ControllerSpec, PathSpec, PoseSpec, Scenario};

pub use crate::log::Metrics;

/// Every car law, in the order rows are printed: the papers' SMCs, then the baselines.
pub use crate::controller::CAR_LAW_KINDS as COMPARE_CONTROLLERS;

/// The default paths: the paper's and ours ([`crate::paths`]).
pub const COMPARE_PATHS: &[&str] = &["solea", "rounded-rectangle", "chicane", "campus-loop"];

/// Case B's initial pose error in the frame of the path's start pose: (behind m, left m, rad).
/// From Table 4 B: the car at (1, 9, pi/8), the trajectory's start at (3, 7, 0).
pub const CASE_B_OFFSET: (f64, f64, f64) = (-2.0, 2.0, core::f64::consts::FRAC_PI_8);

/// Most runs one comparison may take (rows x seeds).
pub const MAX_COMPARE_RUNS: u64 = 10_000_000;

/// The first seed of a comparison (seeds `FIRST_SEED .. FIRST_SEED + seeds`).
pub const FIRST_SEED: u64 = 1;

/// One of Table 4's cases the comparison runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub enum Case {
    /// No initial error, no noise.
    A,
    /// Table 4 B's initial pose error (see [`CASE_B_OFFSET`]).
    B,
    /// Table 4 C's input noise.
    C,
}

impl Case {
    /// Every case, in order.
    pub const ALL: [Case; 3] = [Case::A, Case::B, Case::C];

    /// "A", "B" or "C".
    pub fn name(self) -> &'static str {
        match self {
            Case::A => "A",
            Case::B => "B",
            Case::C => "C",
        }
    }

    /// Parses "A", "B" or "C" (either case).
    pub fn parse(s: &str) -> Result<Case, SimError> {
        match s.trim() {
            "A" | "a" => Ok(Case::A),
            "B" | "b" => Ok(Case::B),
            "C" | "c" => Ok(Case::C),
            other => Err(SimError::invalid(
                "cases",
                format!("unknown case `{other}` (known: A, B, C)"),
            )),
        }
    }
}

/// A path of the comparison: a name for the rows and its waypoints.
#[derive(Clone, Debug, PartialEq)]
pub struct ComparePath {
    /// The built-in name, or a file's stem.
    pub name: String,
    /// Whether `name` is a built-in (the scenario then says `builtin = name`).
    pub builtin: bool,
    /// Waypoints (x m, y m, theta rad: the body heading).
    pub waypoints: Vec<Pose<f64>>,
    /// `reverse[i]`: the leg from waypoint i to the next is driven backwards.
    pub reverse: Vec<bool>,
}

impl ComparePath {
    /// Whether any leg of the path is driven backwards.
    pub fn drives_backwards(&self) -> bool {
        self.reverse.iter().any(|&r| r)
    }
}

#[derive(Deserialize)]
struct WaypointRecord {
    x: f64,
    y: f64,
    #[serde(default)]
    theta: Option<f64>,
    #[serde(default)]
    reverse: bool,
}

#[derive(Deserialize)]
struct WaypointFile {
    waypoints: Vec<WaypointRecord>,
}

impl ComparePath {
    /// A built-in path name ([`crate::paths`]), or else a waypoint file (JSON, or TOML when the
    /// name ends in `.toml`, with a top-level `waypoints` array of `{x, y, theta}`, `theta`
    /// optional, as `cybercar plan --waypoints` reads), named by its file stem.
    pub fn from_arg(arg: &str) -> Result<ComparePath, SimError> {
        if let (Ok(w), Ok(route)) = (builtin_path(arg), builtin_waypoints(arg)) {
            return Ok(ComparePath {
                name: arg.to_string(),
                builtin: true,
                waypoints: w,
                reverse: route.iter().map(|w| w.reverse).collect(),
            });
        }
        let path = Path::new(arg);
        if !path.exists() {
            let known: Vec<&str> = crate::paths::builtin_path_names().collect();
            return Err(SimError::invalid(
                "paths",
                format!(
                    "`{arg}` is neither a built-in path ({}) nor a file",
                    known.join(", ")
                ),
            ));
        }
        let text = crate::input_file::read_bounded(path).map_err(|e| SimError::Io {
            path: arg.to_string(),
            source: std::sync::Arc::new(e),
        })?;
        let parse = |message: String| SimError::Parse {
            origin: arg.to_string(),
            message,
            source: None,
        };
        let is_toml = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        let file: WaypointFile = if is_toml {
            toml::from_str(&text).map_err(|e| parse(e.message().trim_end().replace('\n', " ")))?
        } else {
            serde_json::from_str(&text).map_err(|e| parse(e.to_string()))?
        };
        let name = path
            .file_stem()
            .map_or_else(|| arg.to_string(), |s| s.to_string_lossy().into_owned());
        let free: Vec<cybercar_core::planner::Waypoint> = file
            .waypoints
            .into_iter()
            .map(|w| cybercar_core::planner::Waypoint {
                theta: w.theta,
                reverse: w.reverse,
                ..cybercar_core::planner::Waypoint::at(w.x, w.y)
            })
            .collect();
        // The waypoints with their body headings (a reverse on the last waypoint is an error
        // naming it); the direction of each leg rides with the scenario's waypoints.
        let waypoints = cybercar_core::planner::body_poses(&free)
            .map_err(|e| SimError::invalid("paths", format!("{arg}: {e}")))?;
        let reverse: Vec<bool> = free.iter().map(|w| w.reverse).collect();
        Ok(ComparePath {
            name,
            builtin: false,
            waypoints,
            reverse,
        })
    }
}

/// The initial pose of `case` on a path starting at `start`: `None` (the trajectory's start)
/// except in case B ([`CASE_B_OFFSET`] in the start pose's frame).
pub fn initial_pose(start: Pose<f64>, case: Case) -> Option<PoseSpec> {
    match case {
        Case::B => {
            let (dx, dy, dth) = CASE_B_OFFSET;
            let (s, c) = start.theta.sin_cos();
            Some(PoseSpec {
                x: start.x + dx * c - dy * s,
                y: start.y + dx * s + dy * c,
                theta: wrap_angle(start.theta + dth),
            })
        }
        Case::A | Case::C => None,
    }
}

/// The scenario of one comparison run: `kind` with its defaults on `path` in `case` (see the
/// module docs), seed `seed`.
pub fn scenario(
    kind: &str,
    path: &ComparePath,
    case: Case,
    seed: u64,
) -> Result<Scenario, SimError> {
    let controller = ControllerSpec::default_for(kind)
        .filter(|c| !c.is_agv_law())
        .ok_or_else(|| {
            SimError::invalid(
                "controllers",
                format!(
                    "`{kind}` is not a car law (known: {})",
                    COMPARE_CONTROLLERS.join(", ")
                ),
            )
        })?;
    if path.drives_backwards() && !controller.reverses() {
        return Err(SimError::invalid(
            "controllers",
            format!(
                "`{kind}` cannot drive backwards, and path `{}` has a leg driven in reverse",
                path.name
            ),
        ));
    }
    let start = *path
        .waypoints
        .first()
        .ok_or_else(|| SimError::invalid("paths", format!("{}: no waypoints", path.name)))?;
    let path_spec = if path.builtin {
        PathSpec {
            builtin: Some(path.name.clone()),
            ..PathSpec::default()
        }
    } else {
        PathSpec {
            waypoints: Some(
                path.waypoints
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        let posed = crate::scenario::PathWaypoint::posed(p.x, p.y, p.theta);
                        if path.reverse.get(i).copied().unwrap_or(false) {
                            crate::scenario::PathWaypoint {
                                reverse: Some(true),
                                table: true,
                                ..posed
                            }
                        } else {
                            posed
                        }
                    })
                    .collect(),
            ),
            ..PathSpec::default()
        }
    };
    let sc = Scenario {
        name: format!("compare {kind} {} {}", path.name, case.name()),
        description: String::new(),
        period_s: 1e-3,
        substeps: 1,
        duration_s: None,
        seed,
        log_decimation: 10,
        path: Some(path_spec),
        reference: None,
        car: Some(CarConfig {
            wheelbase_m: 2.0,
            steering_limit_rad: 1.0,
            ..CarConfig::default()
        }),
        agv: None,
        controller,
        initial_pose: initial_pose(start, case),
        noise: match case {
            Case::C => NoiseConfig::paper(),
            Case::A | Case::B => NoiseConfig::default(),
        },
        disturbances: Vec::new(),
        loads: Vec::new(),
        metrics: Default::default(),
    };
    sc.validate()?;
    Ok(sc)
}

/// What to compare.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareSpec {
    /// Controller kinds (default [`COMPARE_CONTROLLERS`]).
    pub controllers: Vec<String>,
    /// Cases (default A, B, C).
    pub cases: Vec<Case>,
    /// Paths (default [`COMPARE_PATHS`]).
    pub paths: Vec<ComparePath>,
    /// Seeds per row, >= 1 (seeds `FIRST_SEED ..`).
    pub seeds: u64,
}

impl CompareSpec {
    /// From the CLI's and Python's arguments: `None` takes the defaults. Checks every name.
    pub fn new(
        controllers: Option<&[String]>,
        cases: Option<&[String]>,
        paths: Option<&[String]>,
        seeds: u64,
    ) -> Result<CompareSpec, SimError> {
        let controllers: Vec<String> = match controllers {
            Some(c) => c.iter().map(|s| s.trim().to_string()).collect(),
            None => COMPARE_CONTROLLERS.iter().map(|s| s.to_string()).collect(),
        };
        let cases: Vec<Case> = match cases {
            Some(c) => c.iter().map(|s| Case::parse(s)).collect::<Result<_, _>>()?,
            None => Case::ALL.to_vec(),
        };
        let paths: Vec<ComparePath> = match paths {
            Some(p) => p
                .iter()
                .map(|s| ComparePath::from_arg(s.trim()))
                .collect::<Result<_, _>>()?,
            None => COMPARE_PATHS
                .iter()
                .map(|s| ComparePath::from_arg(s))
                .collect::<Result<_, _>>()?,
        };
        if seeds == 0 {
            return Err(SimError::invalid("seeds", "must be at least 1"));
        }
        // The runs are counted before any row is built: rows x seeds, at most MAX_COMPARE_RUNS.
        let runs = (controllers.len() as u64)
            .saturating_mul(paths.len() as u64)
            .saturating_mul(cases.len() as u64)
            .saturating_mul(seeds);
        if runs > MAX_COMPARE_RUNS {
            return Err(SimError::invalid(
                "seeds",
                format!(
                    "{runs} runs ({} controllers x {} paths x {} cases x {seeds} seeds), more than {MAX_COMPARE_RUNS}",
                    controllers.len(),
                    paths.len(),
                    cases.len()
                ),
            ));
        }
        let spec = CompareSpec {
            controllers,
            cases,
            paths,
            seeds,
        };
        // Path names label rows and name figures: two paths of one name would overwrite each
        // other's figures.
        for (i, p) in spec.paths.iter().enumerate() {
            if spec.paths[..i].iter().any(|q| q.name == p.name) {
                return Err(SimError::invalid(
                    "paths",
                    format!("two paths are named `{}`: give each path once", p.name),
                ));
            }
        }
        // Every combination must build (unknown kinds, bad waypoints) and every path must plan
        // before anything runs.
        let rows = spec.rows();
        for row in &rows {
            row.scenario(FIRST_SEED)?;
        }
        for path in &spec.paths {
            if let Some(row) = rows.iter().find(|r| r.path.name == path.name) {
                crate::plan::Plan::for_scenario(&row.scenario(FIRST_SEED)?).map_err(|e| {
                    SimError::invalid("paths", format!("`{}` does not plan: {e}", path.name))
                })?;
            }
        }
        Ok(spec)
    }

    /// The rows, controller-major, then path, then case.
    pub fn rows(&self) -> Vec<RowSpec<'_>> {
        let mut rows = Vec::new();
        for c in &self.controllers {
            for p in &self.paths {
                for &case in &self.cases {
                    rows.push(RowSpec {
                        controller: c,
                        path: p,
                        case,
                    });
                }
            }
        }
        rows
    }
}

/// One row to run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RowSpec<'a> {
    /// Controller kind.
    pub controller: &'a str,
    /// Path.
    pub path: &'a ComparePath,
    /// Case.
    pub case: Case,
}

impl RowSpec<'_> {
    /// The row's scenario at `seed`.
    pub fn scenario(&self, seed: u64) -> Result<Scenario, SimError> {
        scenario(self.controller, self.path, self.case, seed)
    }
}

/// One row of the comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompareRow {
    /// Controller kind.
    pub controller: String,
    /// Path name.
    pub path: String,
    /// "A", "B" or "C".
    pub case: String,
    /// Means over the seeds; `None` where the metric does not apply.
    pub metrics: Metrics,
}

/// The metrics of one run of `sc` at `seed` (the log keeps one sample; the metrics use every
/// step). A non-finite metric is `None`.
pub fn run_metrics(sc: &Scenario, seed: u64) -> Result<Metrics, SimError> {
    let sc = metrics_run(sc, seed);
    Ok(finite_metrics(crate::runner::run(&sc)?.metrics))
}

/// As [`run_metrics`], with a car law of the caller's in place of `sc`'s `[controller]` (see
/// [`crate::runner::run_with_law`]): a comparison row of one's own law is
/// `run_metrics_with_law(&scenario("tracking-smc", path, case, seed)?, seed, law)`, the kind only
/// filling the scenario's `[controller]`, which `law` replaces.
pub fn run_metrics_with_law(
    sc: &Scenario,
    seed: u64,
    law: Box<dyn crate::laws::CarLaw + '_>,
) -> Result<Metrics, SimError> {
    let sc = metrics_run(sc, seed);
    Ok(finite_metrics(
        crate::runner::run_with_law(&sc, law)?.metrics,
    ))
}

/// `sc` at `seed`, logging as little as the ranges allow.
fn metrics_run(sc: &Scenario, seed: u64) -> Scenario {
    let mut sc = sc.clone();
    sc.seed = seed;
    // The largest decimation the ranges allow: metrics use every step, the log keeps almost nothing.
    sc.log_decimation = crate::range_of!(Scenario, log_decimation).hi as usize;
    sc
}

/// The metrics with a non-finite value as `None`.
fn finite_metrics(mut m: Metrics) -> Metrics {
    for v in m.values_mut() {
        if v.is_some_and(|x| !x.is_finite()) {
            *v = None;
        }
    }
    m
}

/// The mean of the finite values: sorted ascending, summed left to right, divided by their count
/// (`cybercar sweep`'s mean); `None` without any.
pub fn mean(values: &[f64]) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v.iter().sum::<f64>() / v.len() as f64)
}

/// Each metric's [`mean`] over the runs (keys of every run; `None` where no run has a value).
pub fn mean_metrics(runs: &[Metrics]) -> Metrics {
    let mut columns: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for m in runs {
        for (k, v) in m {
            let col = columns.entry(k.clone()).or_default();
            if let Some(v) = v {
                col.push(*v);
            }
        }
    }
    columns.into_iter().map(|(k, v)| (k, mean(&v))).collect()
}

/// Runs the comparison on `threads` worker threads (0: every core), each (row, seed) a job taken
/// in order; the results do not depend on the thread count.
pub fn compare(spec: &CompareSpec, threads: usize) -> Result<Vec<CompareRow>, SimError> {
    let rows = spec.rows();
    let jobs: Vec<(usize, u64)> = (0..rows.len())
        .flat_map(|r| (0..spec.seeds).map(move |k| (r, FIRST_SEED + k)))
        .collect();
    let threads = if threads == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        threads
    }
    .clamp(1, jobs.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<std::sync::Mutex<Option<Result<Metrics, SimError>>>> =
        jobs.iter().map(|_| std::sync::Mutex::new(None)).collect();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&(r, seed)) = jobs.get(i) else {
                    break;
                };
                let out = rows[r].scenario(seed).and_then(|sc| run_metrics(&sc, seed));
                if let Ok(mut slot) = results[i].lock() {
                    *slot = Some(out);
                }
            });
        }
    });
    let mut per_row: Vec<Vec<Metrics>> = rows.iter().map(|_| Vec::new()).collect();
    for (&(r, seed), slot) in jobs.iter().zip(results) {
        let out =
            slot.into_inner().ok().flatten().ok_or_else(|| {
                SimError::Worker(format!("compare job (row {r}, seed {seed}) lost"))
            })?;
        per_row[r].push(out?);
    }
    Ok(rows
        .iter()
        .zip(per_row)
        .map(|(row, runs)| CompareRow {
            controller: row.controller.to_string(),
            path: row.path.name.clone(),
            case: row.case.name().to_string(),
            metrics: mean_metrics(&runs),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_b_is_table_4_b_on_the_papers_path_and_rotates_with_the_start() {
        let solea = ComparePath::from_arg("solea").unwrap();
        let p = initial_pose(solea.waypoints[0], Case::B).unwrap();
        // Exact: 3 - 2 cos 0 - 2 sin 0 = 1, 7 - 2 sin 0 + 2 cos 0 = 9, and pi/8 (solea-b.toml's
        // numbers: its 0.39269908169872414 is FRAC_PI_8).
        let b = Scenario::builtin("solea-b").unwrap().initial_pose.unwrap();
        assert_eq!((p.x, p.y, p.theta), (b.x, b.y, b.theta));
        assert_eq!(p.theta, core::f64::consts::FRAC_PI_8);
        // Heading north from the origin: 2 m behind is -y, 2 m left is -x.
        let q = initial_pose(Pose::new(0.0, 0.0, core::f64::consts::FRAC_PI_2), Case::B).unwrap();
        assert!(
            (q.x + 2.0).abs() < 1e-12 && (q.y + 2.0).abs() < 1e-12,
            "{q:?}"
        );
        assert!(initial_pose(solea.waypoints[0], Case::A).is_none());
    }

    #[test]
    fn runs_beyond_the_bound_are_refused_before_any_row_is_built() {
        let kinds: Vec<String> = COMPARE_CONTROLLERS.iter().map(|s| s.to_string()).collect();
        // 7 controllers x 4 paths x 3 cases x 1e6 seeds = 8.4e7 runs.
        let e = CompareSpec::new(Some(&kinds), None, None, 1_000_000).unwrap_err();
        assert!(e.to_string().contains("more than 10000000"), "{e}");
        assert!(CompareSpec::new(Some(&kinds[..1]), Some(&["A".to_string()]), None, 2).is_ok());
    }

    #[test]
    fn bad_names_are_typed_errors_naming_the_input() {
        let e = CompareSpec::new(Some(&["pid".into()]), None, Some(&["solea".into()]), 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("controllers") && e.contains("pid"), "{e}");
        let e = CompareSpec::new(None, Some(&["D".into()]), Some(&["solea".into()]), 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("cases") && e.contains("`D`"), "{e}");
        let e = CompareSpec::new(None, None, Some(&["nowhere.json".into()]), 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("paths") && e.contains("nowhere.json"), "{e}");
        let e = CompareSpec::new(Some(&["cmsmc".into()]), None, None, 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a car law"), "{e}");
        assert!(CompareSpec::new(None, None, None, 0).is_err());
    }

    #[test]
    fn mean_ignores_missing_and_non_finite_values() {
        assert_eq!(mean(&[3.0, f64::NAN, 1.0]), Some(2.0));
        assert_eq!(mean(&[]), None);
        let a: Metrics = [("x".to_string(), Some(1.0)), ("y".to_string(), None)].into();
        let b: Metrics = [("x".to_string(), Some(2.0)), ("y".to_string(), None)].into();
        let m = mean_metrics(&[a, b]);
        assert_eq!(m["x"], Some(1.5));
        assert_eq!(m["y"], None);
    }
}
