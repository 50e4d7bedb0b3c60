//! `--figures DIR`: the papers' kinds of figures as PNG files.
//!
//! From a run ([`run_figures`]): for the car, `path.png` (x-y path with waypoints, Figs. 2, 12),
//! `velocity.png` (linear and angular velocity, Fig. 3), `accelerations.png` (lateral and
//! longitudinal, Figs. 4, 11, 15), `errors.png` (Figs. 10, 14, 17) and `steering.png` (Figs. 9,
//! 13), and `route.png` on a geographic route ([`route`]); for the AGV, `velocity.png`,
//! `direction.png`, `motors.png` and `errors.png` (Soysal Figs. 5-8), plus `path.png` when it
//! drove a planned path. From a plan ([`plan_figures`]): `path.png`, `velocity.png`,
//! `accelerations.png` (and `route.png` of a geographic route). Every axis names its unit; the
//! legend tells desired (dashed) from real (solid). Files are [`FIGURE_SIZE`] pixels, written to
//! a temporary name and renamed.

mod render;
pub mod route;
pub mod signals;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use cybercar_core::reference::RefSample;
use cybercar_sim::{RunLog, VehicleKind};

use crate::output::{check, Interrupted, OutputError};
use signals::{derivative, envelope, Lookup};

/// Width and height of every figure, px.
pub const FIGURE_SIZE: (u32, u32) = (1200, 800);

/// At most this many points per drawn series (min-max envelope, so chattering stays visible).
const MAX_POINTS: usize = 4000;

/// Role of a series in the legend.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SeriesKind {
    /// The reference (planned, desired) signal: dashed blue.
    Desired,
    /// The simulated (real) signal: solid red.
    Real,
    /// Any other signal (commands, error components), palette colour `n`.
    Other(usize),
}

/// One line in a panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points in the panel's units.
    pub points: Vec<(f64, f64)>,
    /// Role (colour and dash).
    pub kind: SeriesKind,
}

/// One chart of a figure.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Chart title.
    pub title: String,
    /// x-axis title with unit.
    pub x_desc: String,
    /// y-axis title with unit.
    pub y_desc: String,
    /// The lines.
    pub series: Vec<Series>,
    /// Labelled points (waypoints): x, y, name.
    pub markers: Vec<(f64, f64, String)>,
    /// One metre the same length on both axes (x-y paths).
    pub equal_axes: bool,
}

/// One image file: panels stacked vertically under a title.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// File stem (`path` -> `path.png`).
    pub name: String,
    /// Title over the panels.
    pub title: String,
    /// The charts.
    pub panels: Vec<Panel>,
}

/// Failure producing figures; no file is left half-written after one.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The output directory could not be made.
    #[error("cannot create figure directory {dir}: {source}")]
    Dir {
        /// The directory.
        dir: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// The embedded font did not load.
    #[error("the embedded font could not be registered")]
    Font,
    /// plotters failed.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    /// Temporary file or rename.
    #[error(transparent)]
    Output(#[from] OutputError),
    /// The log is malformed.
    #[error(transparent)]
    Log(#[from] crate::mcap_log::LogError),
    /// SIGINT arrived.
    #[error(transparent)]
    Interrupted(#[from] Interrupted),
}

fn time_desc() -> String {
    "time [s]".to_string()
}

/// A time series, its non-finite samples (signals that do not apply) left out.
fn series(label: &str, t: &[f64], y: &[f64], scale: f64, kind: SeriesKind) -> Series {
    let (tf, yf): (Vec<f64>, Vec<f64>) = t
        .iter()
        .zip(y)
        .filter(|(_, v)| v.is_finite())
        .map(|(t, v)| (*t, v * scale))
        .unzip();
    Series {
        label: label.to_string(),
        points: envelope(&tf, &yf, MAX_POINTS),
        kind,
    }
}

fn panel(title: &str, y_desc: &str, series: Vec<Series>) -> Panel {
    Panel {
        title: title.to_string(),
        x_desc: time_desc(),
        y_desc: y_desc.to_string(),
        series,
        markers: Vec::new(),
        equal_axes: false,
    }
}

/// Waypoint labels a, b, c, ... as in Fig. 2.
fn waypoint_markers(waypoints: &[[f64; 3]]) -> Vec<(f64, f64, String)> {
    waypoints
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let name = if i < 26 {
                char::from(b'a' + i as u8).to_string()
            } else {
                format!("w{i}")
            };
            (w[0], w[1], name)
        })
        .collect()
}

fn xy(xs: &[f64], ys: &[f64]) -> Vec<(f64, f64)> {
    let pts: Vec<(f64, f64)> = xs.iter().copied().zip(ys.iter().copied()).collect();
    signals::thin(&pts, MAX_POINTS)
}

fn path_figure(log: &RunLog, l: &Lookup) -> Option<Figure> {
    let (sx, sy) = (l.state("x")?, l.state("y")?);
    let mut s = Vec::new();
    if !log.planned_path.is_empty() {
        let pts: Vec<(f64, f64)> = log.planned_path.iter().map(|p| (p[0], p[1])).collect();
        s.push(Series {
            label: "desired (planned path)".into(),
            points: signals::thin(&pts, MAX_POINTS),
            kind: SeriesKind::Desired,
        });
    } else if let (Some(rx), Some(ry)) = (l.reference("x"), l.reference("y")) {
        s.push(Series {
            label: "desired".into(),
            points: xy(rx, ry),
            kind: SeriesKind::Desired,
        });
    }
    s.push(Series {
        label: "real".into(),
        points: xy(sx, sy),
        kind: SeriesKind::Real,
    });
    Some(Figure {
        name: "path".into(),
        title: format!("{}: path in the plane", log.scenario),
        panels: vec![Panel {
            title: "x-y path".into(),
            x_desc: "x [m]".into(),
            y_desc: "y [m]".into(),
            series: s,
            markers: waypoint_markers(&log.waypoints),
            equal_axes: true,
        }],
    })
}

/// Desired and real of one signal, where each exists; `derive` computes a missing one.
fn pair(t: &[f64], desired: Option<&[f64]>, real: Option<&[f64]>, scale: f64) -> Vec<Series> {
    let mut v = Vec::new();
    if let Some(d) = desired {
        v.push(series("desired", t, d, scale, SeriesKind::Desired));
    }
    if let Some(r) = real {
        v.push(series("real", t, r, scale, SeriesKind::Real));
    }
    v.retain(|s| !s.points.is_empty());
    v
}

fn velocity_figure(log: &RunLog, l: &Lookup) -> Option<Figure> {
    let t = &log.time;
    let v = pair(t, l.reference_v(), l.state_v(), 1.0);
    if v.is_empty() {
        return None;
    }
    let mut panels = vec![panel("linear velocity", "v [m/s]", v)];
    if log.vehicle == VehicleKind::Car || l.state_w().is_some() {
        let derived_w = l.heading().map(|h| derivative(t, &signals::unwrap(h)));
        let real_w = l.state_w().map(|w| w.to_vec()).or(derived_w);
        let w = pair(t, l.reference_w(), real_w.as_deref(), 1.0);
        if !w.is_empty() {
            panels.push(panel("angular velocity", "w [rad/s]", w));
        }
    }
    // A run with a reverse leg: the gear under the speeds (+1 forward, -1 reverse).
    if let Some(g) = l.reference("gear").filter(|g| g.iter().any(|&x| x < 0.0)) {
        let gear = vec![series("gear", t, g, 1.0, SeriesKind::Desired)];
        panels.push(panel("gear (+1 forward, -1 reverse)", "gear [1]", gear));
    }
    Some(Figure {
        name: "velocity".into(),
        title: format!("{}: velocities", log.scenario),
        panels,
    })
}

fn accelerations_figure(log: &RunLog, l: &Lookup) -> Option<Figure> {
    let t = &log.time;
    let product = |a: Option<&[f64]>, b: Option<Vec<f64>>| -> Option<Vec<f64>> {
        Some(a?.iter().zip(b?).map(|(x, y)| x * y).collect())
    };
    let ref_w = l.reference_w().map(|w| w.to_vec());
    let real_w = l
        .state_w()
        .map(|w| w.to_vec())
        .or_else(|| l.heading().map(|h| derivative(t, &signals::unwrap(h))));
    let lat_d = l
        .reference_any(&["accel_lat", "a_lat", "ay"])
        .map(|a| a.to_vec())
        .or_else(|| product(l.reference_v(), ref_w));
    let lat_r = l
        .state_any(&["accel_lat", "a_lat", "ay"])
        .map(|a| a.to_vec())
        .or_else(|| product(l.state_v(), real_w));
    let lon_d = l
        .reference_any(&["accel_long", "a_long", "ax"])
        .map(|a| a.to_vec())
        .or_else(|| l.reference_v().map(|v| derivative(t, v)));
    let lon_r = l
        .state_any(&["accel_long", "a_long", "ax"])
        .map(|a| a.to_vec())
        .or_else(|| l.state_v().map(|v| derivative(t, v)));
    let lat = pair(t, lat_d.as_deref(), lat_r.as_deref(), 1.0);
    let lon = pair(t, lon_d.as_deref(), lon_r.as_deref(), 1.0);
    if lat.is_empty() && lon.is_empty() {
        return None;
    }
    Some(Figure {
        name: "accelerations".into(),
        title: format!("{}: accelerations", log.scenario),
        panels: vec![
            panel("lateral acceleration", "a_lat [m/s^2]", lat),
            panel("longitudinal acceleration", "a_long [m/s^2]", lon),
        ],
    })
}

fn errors_figure(log: &RunLog) -> Option<Figure> {
    let ch = log.channel("/errors")?;
    let t = &log.time;
    let mut by_unit: Vec<(String, Vec<Series>)> = Vec::new();
    for (i, (f, col)) in ch.fields.iter().zip(&ch.data).enumerate() {
        let unit = signals::unit_of(f);
        let s = series(f, t, col, 1.0, SeriesKind::Other(i));
        if s.points.is_empty() {
            continue;
        }
        match by_unit.iter_mut().find(|(u, _)| *u == unit) {
            Some((_, v)) => v.push(s),
            None => by_unit.push((unit.to_string(), vec![s])),
        }
    }
    if by_unit.is_empty() {
        return None;
    }
    let panels = by_unit
        .into_iter()
        .map(|(unit, s)| {
            let what = signals::quantity_of_unit(&unit);
            panel(&format!("{what} errors"), &format!("error [{unit}]"), s)
        })
        .collect();
    Some(Figure {
        name: "errors".into(),
        title: format!("{}: tracking errors", log.scenario),
        panels,
    })
}

fn steering_figure(log: &RunLog, l: &Lookup) -> Option<Figure> {
    let names = signals::STEERING_FIELDS;
    let t = &log.time;
    let deg = 180.0 / std::f64::consts::PI;
    let mut s = pair(t, l.reference_any(names), l.state_any(names), deg);
    if let Some(c) = l.command_any(names) {
        s.push(series("command", t, c, deg, SeriesKind::Other(0)));
    }
    s.retain(|s| !s.points.is_empty());
    if s.is_empty() {
        return None;
    }
    Some(Figure {
        name: "steering".into(),
        title: format!("{}: steering", log.scenario),
        panels: vec![panel("front-wheel steering angle", "steering [deg]", s)],
    })
}

fn direction_figure(log: &RunLog, l: &Lookup) -> Option<Figure> {
    let s = pair(&log.time, l.reference_heading(), l.heading(), 1.0);
    if s.is_empty() {
        return None;
    }
    Some(Figure {
        name: "direction".into(),
        title: format!("{}: direction angle", log.scenario),
        panels: vec![panel("direction angle", "phi [rad]", s)],
    })
}

/// Role and legend text of a motor torque field: the command (dashed, as the desired torque),
/// what the motor received after its limit (solid, the real torque), anything else as named.
fn motor_series_role(name: &str, i: usize) -> (String, SeriesKind) {
    if name.contains("applied") {
        ("applied".into(), SeriesKind::Real)
    } else if name.starts_with("torque") || name.starts_with("tau") {
        ("command".into(), SeriesKind::Desired)
    } else {
        (
            name.replace("_right", "").replace("_left", ""),
            SeriesKind::Other(i),
        )
    }
}

/// Soysal's motor commands: one panel per wheel (right, left) with the torque command, the
/// applied torque and any disturbance torque; signals that stay exactly zero are left out.
fn motors_figure(log: &RunLog) -> Option<Figure> {
    let ch = log.channel("/command")?;
    let t = &log.time;
    let torques: Vec<(usize, &String, &Vec<f64>)> = ch
        .fields
        .iter()
        .zip(&ch.data)
        .enumerate()
        .filter(|(_, (f, col))| {
            // Motor commands are torques; the outer loop's v and w commands are in velocity.png.
            signals::unit_of(f) == "N m" && col.iter().any(|v| v.is_finite() && *v != 0.0)
        })
        .map(|(i, (f, col))| (i, f, col))
        .collect();
    let mut panels = Vec::new();
    for side in ["right", "left"] {
        let s: Vec<Series> = torques
            .iter()
            .filter(|(_, f, _)| f.contains(side))
            .map(|(i, f, col)| {
                let (label, kind) = motor_series_role(f, *i);
                series(&label, t, col, 1.0, kind)
            })
            .collect();
        if !s.is_empty() {
            panels.push(panel(&format!("{side} motor"), "torque [N m]", s));
        }
    }
    let unsided: Vec<Series> = torques
        .iter()
        .filter(|(_, f, _)| !f.contains("right") && !f.contains("left"))
        .map(|(i, f, col)| series(f, t, col, 1.0, SeriesKind::Other(*i)))
        .collect();
    if !unsided.is_empty() {
        panels.push(panel("motor commands", "torque [N m]", unsided));
    }
    if panels.is_empty() {
        return None;
    }
    Some(Figure {
        name: "motors".into(),
        title: format!("{}: motor commands", log.scenario),
        panels,
    })
}

/// The figures of a run, by vehicle kind (see the module docs). A figure whose signals the log
/// lacks is left out.
pub fn run_figures(log: &RunLog) -> Result<Vec<Figure>, FigureError> {
    crate::mcap_log::validate(log)?;
    let l = Lookup::new(log);
    let figs = match log.vehicle {
        VehicleKind::Car => vec![
            path_figure(log, &l),
            velocity_figure(log, &l),
            accelerations_figure(log, &l),
            errors_figure(log),
            steering_figure(log, &l),
            route::run_route_figure(log, &l),
        ],
        VehicleKind::Agv => vec![
            if log.planned_path.is_empty() {
                None
            } else {
                path_figure(log, &l)
            },
            velocity_figure(log, &l),
            direction_figure(log, &l),
            motors_figure(log),
            errors_figure(log),
        ],
    };
    Ok(figs.into_iter().flatten().collect())
}

/// The planner's figures from trajectory samples (ascending `t`): path with waypoints,
/// velocities, accelerations.
pub fn plan_figures(samples: &[RefSample<f64>], waypoints: &[[f64; 3]]) -> Vec<Figure> {
    let t: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let col = |f: fn(&RefSample<f64>) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    let (x, y) = (col(|s| s.pose.x), col(|s| s.pose.y));
    let one = |label: &str, v: Vec<f64>, i: usize| series(label, &t, &v, 1.0, SeriesKind::Other(i));
    vec![
        Figure {
            name: "path".into(),
            title: "planned path".into(),
            panels: vec![Panel {
                title: "x-y path through the waypoints".into(),
                x_desc: "x [m]".into(),
                y_desc: "y [m]".into(),
                series: vec![Series {
                    label: "planned path".into(),
                    points: xy(&x, &y),
                    kind: SeriesKind::Desired,
                }],
                markers: waypoint_markers(waypoints),
                equal_axes: true,
            }],
        },
        Figure {
            name: "velocity".into(),
            title: "planned velocities".into(),
            panels: vec![
                panel(
                    "linear velocity",
                    "v [m/s]",
                    vec![one("v_d", col(|s| s.v), 0)],
                ),
                panel(
                    "angular velocity",
                    "w [rad/s]",
                    vec![one("w_d", col(|s| s.w), 1)],
                ),
            ]
            .into_iter()
            .chain(samples.iter().any(|s| s.gear.is_reverse()).then(|| {
                panel(
                    "gear (+1 forward, -1 reverse)",
                    "gear [1]",
                    vec![one("gear", col(|s| f64::from(s.gear.sign())), 2)],
                )
            }))
            .collect(),
        },
        Figure {
            name: "accelerations".into(),
            title: "planned accelerations".into(),
            panels: vec![
                panel(
                    "lateral acceleration",
                    "a_lat [m/s^2]",
                    vec![one("a_lat = curvature v^2", col(|s| s.accel_lat), 2)],
                ),
                panel(
                    "longitudinal acceleration",
                    "a_long [m/s^2]",
                    vec![one("a_long = dv/dt", col(|s| s.accel_long), 3)],
                ),
            ],
        },
    ]
}

/// Sampling period of the trajectory for the plan figures, s (20 Hz: smooth at figure scale).
const PLAN_SAMPLE_S: f64 = 0.05;

/// `speed_profiles.png`: v(s) of each labelled trajectory (the planner objectives compared).
pub fn speed_profiles_figure(
    runs: &[(String, cybercar_core::trajectory::Trajectory<f64>)],
) -> Figure {
    let series = runs
        .iter()
        .enumerate()
        .map(|(i, (label, traj))| {
            let points: Vec<(f64, f64)> = traj.samples(PLAN_SAMPLE_S).map(|s| (s.s, s.v)).collect();
            // The first (the paper loop) as the dashed reference, the rest in palette colours.
            let kind = if i == 0 {
                SeriesKind::Desired
            } else {
                SeriesKind::Other(i)
            };
            Series {
                label: label.clone(),
                points: thin(points),
                kind,
            }
        })
        .collect();
    Figure {
        name: "speed_profiles".into(),
        title: "speed along the path by objective".into(),
        panels: vec![Panel {
            title: "v(s)".into(),
            x_desc: "arc length s [m]".into(),
            y_desc: "v [m/s]".into(),
            series,
            markers: Vec::new(),
            equal_axes: false,
        }],
    }
}

/// At most [`MAX_POINTS`] points, evenly picked.
fn thin(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    if points.len() <= MAX_POINTS {
        return points;
    }
    let step = points.len().div_ceil(MAX_POINTS);
    points.into_iter().step_by(step).collect()
}

/// Samples `traj` and writes [`plan_figures`] into `dir`, plus [`speed_profiles_figure`] of
/// `comparison` when it is not empty and [`route::route_figure`] of a geographic `route`.
pub fn write_plan_figures(
    traj: &cybercar_core::trajectory::Trajectory<f64>,
    waypoints: &[cybercar_core::Pose<f64>],
    comparison: &[(String, cybercar_core::trajectory::Trajectory<f64>)],
    route: Option<&cybercar_sim::geo::GeoRoute>,
    dir: &Path,
) -> Result<Vec<PathBuf>, FigureError> {
    let samples: Vec<RefSample<f64>> = traj.samples(PLAN_SAMPLE_S).collect();
    let wps: Vec<[f64; 3]> = waypoints.iter().map(|p| [p.x, p.y, p.theta]).collect();
    let mut figures = plan_figures(&samples, &wps);
    if !comparison.is_empty() {
        figures.push(speed_profiles_figure(comparison));
    }
    if let Some(route) = route {
        figures.push(route::route_figure(&samples, &wps, route));
    }
    write_figures(&figures, dir, crate::output::interrupt_flag())
}

/// Writes every figure as `DIR/NAME.png` (creating `DIR`): all or none. Returns the paths written.
/// Stops at the first error or when `cancel` is raised, leaving no figure behind.
pub fn write_figures(
    figures: &[Figure],
    dir: &Path,
    cancel: &AtomicBool,
) -> Result<Vec<PathBuf>, FigureError> {
    render_figures(figures, dir, cancel)?.commit()
}

/// Figures rendered into temporary files, not yet renamed onto their targets; dropping this
/// removes them.
pub struct PendingFigures(Vec<crate::output::AtomicFile>);

impl PendingFigures {
    /// Renames every figure onto its target. Should one rename fail, the figures already
    /// renamed are removed again, so the directory gets all figures or none of them.
    pub fn commit(self) -> Result<Vec<PathBuf>, FigureError> {
        let mut written = Vec::with_capacity(self.0.len());
        for file in self.0 {
            match file.commit() {
                Ok(path) => written.push(path),
                Err(e) => {
                    for p in &written {
                        // Best effort: the commit error is the one worth reporting.
                        let _ = std::fs::remove_file(p);
                    }
                    return Err(e.into());
                }
            }
        }
        Ok(written)
    }
}

/// Renders every figure into a temporary file in `dir` (creating `DIR`), committing none.
/// Stops at the first error or when `cancel` is raised; the files rendered so far are removed.
pub fn render_figures(
    figures: &[Figure],
    dir: &Path,
    cancel: &AtomicBool,
) -> Result<PendingFigures, FigureError> {
    std::fs::create_dir_all(dir).map_err(|source| FigureError::Dir {
        dir: dir.to_path_buf(),
        source,
    })?;
    let mut pending = Vec::with_capacity(figures.len());
    for f in figures {
        check(cancel)?;
        let path = dir.join(format!("{}.png", f.name));
        pending.push(render::render_png_file(f, &path, FIGURE_SIZE)?);
    }
    check(cancel)?;
    Ok(PendingFigures(pending))
}

#[cfg(test)]
mod tests;
