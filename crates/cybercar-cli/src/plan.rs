//! `cybercar plan`: plan a comfortable trajectory and print Table 3 (or JSON).

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;
use cybercar_core::example::SOLEA_NUNES_2006;
use cybercar_core::export::{self, BlobScalar};
use cybercar_core::planner::route::plan_route;
use cybercar_core::planner::{body_poses, Objective, PlanError, PlannerConfig, Waypoint};
use cybercar_core::trajectory::{Leg, SegmentSummary, Stop, Trajectory};
use cybercar_core::Pose;
use cybercar_sim::geo::{GeoOrigin, GeoRoute};
use serde::Serialize;

use crate::output::AtomicFile;
use crate::waypoints;
use crate::InputError;

/// A built-in waypoint set.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Example {
    /// Fig. 2 of Solea & Nunes 2006 with its two label corrections (16 waypoints).
    Solea,
}

/// The file format of `--export`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    /// Rust source: a `static TRAJECTORY: TrajectoryRef<'static, S>` for a firmware's flash.
    Rust,
    /// The versioned little-endian blob with a CRC-32 (cybercar_core::export).
    Bin,
}

/// The scalar of `--export`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportScalar {
    /// Single precision (a Cortex-M4F's FPU).
    F32,
    /// Double precision.
    F64,
}

/// The planner objective.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ObjectiveArg {
    /// The paper's Table 2 loop (Table 3).
    #[default]
    Paper,
    /// The least trip time under every comfort bound.
    MinTime,
    /// The least trip time under the peak accelerations only (comparison; not comfortable).
    PeaksOnly,
}

impl From<ObjectiveArg> for Objective {
    fn from(o: ObjectiveArg) -> Objective {
        match o {
            ObjectiveArg::Paper => Objective::Paper,
            ObjectiveArg::MinTime => Objective::MinTime,
            ObjectiveArg::PeaksOnly => Objective::PeaksOnly,
        }
    }
}

/// Arguments of `cybercar plan`.
#[derive(clap::Args, Debug)]
pub struct PlanArgs {
    /// Waypoint file: JSON (or TOML if it ends in .toml) with a top-level `waypoints` array of
    /// objects with x (m), y (m), theta (rad; optional), and optionally stop (bool), dwell_s
    /// (s), name and speed_max (m/s, to the next waypoint); other keys are ignored. Or a GeoJSON
    /// route (a name ending in .geojson, or a Feature / FeatureCollection): one LineString of
    /// [longitude, latitude] and stop Points (docs/routes.md).
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "example",
        conflicts_with = "example"
    )]
    pub waypoints: Option<PathBuf>,
    /// Origin of a GeoJSON route's local east-north-up frame, latitude and longitude in degrees
    /// (WGS84); default: the route's first position.
    #[arg(long, value_name = "LAT,LON", allow_hyphen_values = true, value_parser = parse_origin)]
    pub origin: Option<GeoOrigin>,
    /// Plan a built-in example instead of a file.
    #[arg(long, value_enum)]
    pub example: Option<Example>,
    /// Print one JSON object {"segments": [...], "total": {...}} instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Wheelbase l for the steering angle atan(l * curvature), m.
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub wheelbase: Option<f64>,
    /// Write the planner's figures (path, velocities, accelerations, and v(s) of the paper
    /// loop, min-time at aw 0.28 and 0.315 and peaks-only) as PNG files into DIR.
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// Write the planned trajectory for a firmware into FILE (written under a temporary name,
    /// renamed when complete); `-` writes it to stdout instead of the table.
    #[arg(long, value_name = "FILE")]
    pub export: Option<PathBuf>,
    /// Format of --export: Rust source or the binary blob.
    #[arg(long, value_enum, default_value = "bin", requires = "export")]
    pub format: ExportFormat,
    /// Scalar of --export (the trajectory is planned in f64 and converted).
    #[arg(long, value_enum, default_value = "f32", requires = "export")]
    pub scalar: ExportScalar,
    /// What the planner optimises.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Paper)]
    pub objective: ObjectiveArg,
    /// Whole-trip aw: the paper loop's target, min-time's bound, m/s^2 (default 0.28).
    #[arg(long, value_name = "X", allow_negative_numbers = true)]
    pub aw_total: Option<f64>,
    /// Top speed, m/s (default none).
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub speed_max: Option<f64>,
    /// Largest |jerk|, m/s^3 (default none).
    #[arg(long, value_name = "J", allow_negative_numbers = true)]
    pub jerk_max: Option<f64>,
    /// Largest steering angle, rad (default 1.0): a path whose curvature exceeds
    /// tan(this) / wheelbase anywhere is refused.
    #[arg(long, value_name = "RAD", allow_negative_numbers = true)]
    pub steering_max: Option<f64>,
    /// Speed at the first waypoint, m/s (default 0: at rest; 0 to 50).
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub start_speed: Option<f64>,
    /// dv/dt at the first waypoint, m/s^2 (default 0; -10 to 10, not negative at rest).
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub start_accel: Option<f64>,
}

/// What `cybercar plan` planned: the route as given, its posed waypoints, the trajectory and
/// the geographic route it came from.
pub struct PlannedRoute {
    /// The waypoints as read (stops and zones included).
    pub route: Vec<Waypoint>,
    /// The posed waypoints, the chosen headings included.
    pub points: Vec<Pose<f64>>,
    /// The planned trajectory.
    pub traj: Trajectory<f64>,
    /// The GeoJSON route (origin, stops), `None` for metric waypoints.
    pub geo: Option<GeoRoute>,
}

/// `--origin LAT,LON`, checked (one line naming what is wrong).
fn parse_origin(text: &str) -> Result<GeoOrigin, String> {
    GeoOrigin::parse(text).map_err(|e| e.to_string())
}

/// The command-line option behind a planner configuration field.
fn option_of(field: &str) -> &str {
    match field {
        "aw_total_target" => "--aw-total",
        "speed_max" => "--speed-max",
        "jerk_max" => "--jerk-max",
        "steering_max" => "--steering-max",
        "wheelbase" => "--wheelbase",
        "start_speed" => "--start-speed",
        "start_accel" => "--start-accel",
        other => other,
    }
}

/// `; range lo to hi unit` for a field of the planner's documented ranges, else nothing.
fn documented_range(field: &str) -> String {
    PlannerConfig::range_of(field).map_or(String::new(), |r| {
        format!("; range {:e} to {:e} {}", r.lo, r.hi, r.unit)
            .trim_end()
            .to_string()
    })
}

impl PlanArgs {
    /// The waypoints the arguments name (a file's, or a built-in example's), and the
    /// geographic route they came from (a GeoJSON file's).
    pub fn load_waypoints(&self) -> anyhow::Result<(String, waypoints::Route)> {
        match (&self.waypoints, self.example) {
            (Some(path), _) => {
                let w =
                    waypoints::read_route(path, self.origin).map_err(InputError::from_display)?;
                Ok((path.display().to_string(), w))
            }
            (None, Some(Example::Solea)) if self.origin.is_some() => Err(InputError::from_display(
                "--origin applies to GeoJSON routes only, not --example",
            )),
            (None, Some(Example::Solea)) => Ok((
                "example solea".to_string(),
                waypoints::Route {
                    waypoints: SOLEA_NUNES_2006
                        .iter()
                        .map(|&p| Waypoint::from(p))
                        .collect(),
                    geo: None,
                },
            )),
            (None, None) => Err(InputError::from_display(
                "give --waypoints FILE or --example solea",
            )),
        }
    }

    /// The planner configuration the arguments ask for.
    pub fn config(&self) -> PlannerConfig {
        let mut c = PlannerConfig::default();
        if let Some(l) = self.wheelbase {
            c.wheelbase = l;
        }
        c.objective = self.objective.into();
        if let Some(x) = self.aw_total {
            c.aw_total_target = x;
        }
        if let Some(v) = self.speed_max {
            c.speed_max = v;
        }
        if let Some(j) = self.jerk_max {
            c.jerk_max = j;
        }
        if let Some(a) = self.steering_max {
            c.steering_max = a;
        }
        if let Some(v) = self.start_speed {
            c.start_speed = v;
        }
        if let Some(a) = self.start_accel {
            c.start_accel = a;
        }
        c
    }

    /// Loads the waypoints once and plans; returns the route as given, its posed waypoints
    /// (the figures draw them), the trajectory and the geographic route (`None` for metric
    /// waypoints). Bad input becomes an [`InputError`] naming its source.
    pub fn waypoints_and_trajectory(&self) -> anyhow::Result<PlannedRoute> {
        let (
            source,
            waypoints::Route {
                waypoints: route,
                geo,
            },
        ) = self.load_waypoints()?;
        let points =
            body_poses(&route).map_err(|e| InputError::from_display(format!("{source}: {e}")))?;
        crate::waypoints::check_ranges(&points, &route, self.wheelbase)
            .map_err(|e| InputError::from_display(format!("{source}: {e}")))?;
        let traj = plan_route(&route, &self.config()).map_err(|e| match e {
            PlanError::InvalidConfig { field } => InputError::from_display(format!(
                "{}: out of range for the {} objective ({e}{})",
                option_of(field),
                Objective::from(self.objective).name(),
                documented_range(field)
            )),
            e => InputError::from_display(format!("{source}: {e}")),
        })?;
        cybercar_sim::ranges::check_plan(traj.length(), traj.duration())
            .map_err(|e| InputError::from_display(format!("{source}: {e}")))?;
        Ok(PlannedRoute {
            route,
            points,
            traj,
            geo,
        })
    }

    /// The command line that regenerates the export (the Rust source's header): the
    /// waypoint source and the options that change the numbers, never the output name.
    fn export_command(&self) -> String {
        let mut c = String::from("cybercar plan");
        match (&self.waypoints, self.example) {
            (Some(p), _) => c.push_str(&format!(" --waypoints {}", p.display())),
            (None, _) => c.push_str(" --example solea"),
        }
        if let Some(o) = self.origin {
            c.push_str(&format!(" --origin {:?},{:?}", o.lat_deg, o.lon_deg));
        }
        if let Some(l) = self.wheelbase {
            c.push_str(&format!(" --wheelbase {l:?}"));
        }
        if self.objective != ObjectiveArg::Paper {
            c.push_str(&format!(
                " --objective {}",
                Objective::from(self.objective).name()
            ));
        }
        for (flag, value) in [
            ("--aw-total", self.aw_total),
            ("--speed-max", self.speed_max),
            ("--jerk-max", self.jerk_max),
            ("--steering-max", self.steering_max),
            ("--start-speed", self.start_speed),
            ("--start-accel", self.start_accel),
        ] {
            if let Some(v) = value {
                c.push_str(&format!(" {flag} {v:?}"));
            }
        }
        let scalar = match self.scalar {
            ExportScalar::F32 => "f32",
            ExportScalar::F64 => "f64",
        };
        c.push_str(&format!(" --export FILE --format rust --scalar {scalar}"));
        c
    }
}

/// The bytes `--export` writes for `traj` (planned in f64) in the asked format and scalar.
pub fn export_bytes(args: &PlanArgs, traj: &Trajectory<f64>) -> Vec<u8> {
    fn one<S: BlobScalar>(args: &PlanArgs, traj: &Trajectory<S>) -> Vec<u8> {
        match args.format {
            ExportFormat::Bin => export::encode(&traj.view()),
            ExportFormat::Rust => {
                let header = format!(
                    "The trajectory `cybercar plan` planned, for a firmware ({} segments, {}).\n\
                     Regenerate: {}",
                    traj.segments().len(),
                    S::NAME,
                    args.export_command()
                );
                export::to_rust_source(&traj.view(), &header).into_bytes()
            }
        }
    }
    match args.scalar {
        ExportScalar::F32 => one(args, &traj.cast::<f32>()),
        ExportScalar::F64 => one(args, traj),
    }
}

/// Writes `bytes` to `path` under a temporary name, renamed when complete.
fn write_export(path: &std::path::Path, bytes: &[u8]) -> anyhow::Result<()> {
    let file = AtomicFile::create(path)?;
    let mut w = file.file();
    w.write_all(bytes).context("writing")?;
    file.commit()?;
    Ok(())
}

impl PlanArgs {
    /// The v(s) comparison of the figures: the paper loop, min-time at aw 0.28 and 0.315, and
    /// peaks-only, each with these arguments' other options.
    pub fn comparison(&self, route: &[Waypoint]) -> Vec<(String, Trajectory<f64>)> {
        let base = self.config();
        let runs = [
            (
                "paper loop (Table 2 here)",
                Objective::Paper,
                base.aw_total_target,
            ),
            ("min-time, aw <= 0.28", Objective::MinTime, 0.28),
            ("min-time, aw <= 0.315", Objective::MinTime, 0.315),
            ("peaks only", Objective::PeaksOnly, base.aw_total_target),
        ];
        runs.into_iter()
            .filter_map(|(label, objective, target)| {
                let cfg = PlannerConfig {
                    objective,
                    aw_total_target: target,
                    ..base
                };
                let t = plan_route(route, &cfg).ok()?;
                Some((format!("{label}: {:.1} s", t.duration()), t))
            })
            .collect()
    }
}

/// The JSON document of `cybercar plan --json` (SI units).
#[derive(Serialize)]
struct PlanJson {
    segments: Vec<SegmentSummary<f64>>,
    total: SegmentSummary<f64>,
    /// The posed waypoints the path goes through, the headings the planner chose included.
    waypoints: Vec<cybercar_core::Pose<f64>>,
    /// The origin of a GeoJSON route's east-north-up frame (`{"lat", "lon"}`, deg): x is east
    /// and y north of it, in m. `null` for metric waypoints.
    origin: Option<GeoOrigin>,
    /// The legs between rests (one without stops): from, to (waypoint indices), t_start_s,
    /// t_end_s.
    legs: Vec<Leg>,
    /// The stops: waypoint, name, arrive_s, depart_s.
    stops: Vec<Stop>,
}

/// Runs `cybercar plan`.
pub fn run(args: &PlanArgs) -> anyhow::Result<()> {
    let PlannedRoute {
        route,
        points,
        traj,
        geo,
    } = args.waypoints_and_trajectory()?;
    // Render completely first, then write once: no half-written output.
    let text = if args.json {
        let doc = PlanJson {
            segments: traj.segment_summaries().collect(),
            total: traj.total_summary(),
            waypoints: points.clone(),
            origin: geo.as_ref().map(|g| g.origin),
            legs: traj.legs().to_vec(),
            stops: traj.stops().to_vec(),
        };
        let mut s = serde_json::to_string(&doc).context("encoding the plan as JSON")?;
        s.push('\n');
        s
    } else {
        table(&traj)
    };
    let to_stdout = args.export.as_deref() == Some(std::path::Path::new("-"));
    if let Some(path) = args.export.as_ref().filter(|_| !to_stdout) {
        write_export(path, &export_bytes(args, &traj))
            .with_context(|| format!("--export {}", path.display()))?;
    }
    if let Some(dir) = &args.figures {
        let comparison = args.comparison(&route);
        crate::figures::write_plan_figures(&traj, &points, &comparison, geo.as_ref(), dir)
            .with_context(|| format!("--figures {}", dir.display()))?;
    }
    let bytes = if to_stdout {
        export_bytes(args, &traj)
    } else {
        text.into_bytes()
    };
    let mut out = std::io::stdout().lock();
    out.write_all(&bytes)
        .and_then(|()| out.flush())
        .context("writing to stdout")?;
    Ok(())
}

/// Table 3's layout: one line per segment, then the total r.m.s. line and s_fin, t_fin.
pub fn table(traj: &Trajectory<f64>) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:>3}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}",
        "no", "s_k", "t_k", "awx_k", "awy_k", "aw_k"
    );
    let _ = writeln!(
        s,
        "{:>3}  {:>9}  {:>9}  {:>9}  {:>9}  {:>9}",
        "", "[m]", "[s]", "[m/s2]", "[m/s2]", "[m/s2]"
    );
    for (k, row) in traj.segment_summaries().enumerate() {
        let _ = writeln!(
            s,
            "{:>3}  {:>9.2}  {:>9.2}  {:>9.4}  {:>9.4}  {:>9.4}",
            k + 1,
            row.s,
            row.t,
            row.awx,
            row.awy,
            row.aw
        );
    }
    let total = traj.total_summary();
    let _ = writeln!(
        s,
        "{:<25}  {:>9.4}  {:>9.4}  {:>9.4}",
        "Total r.m.s. acceler.", total.awx, total.awy, total.aw
    );
    let _ = writeln!(s, "s_fin = {:.4} m.  t_fin = {:.4} s.", total.s, total.t);
    if !traj.stops().is_empty() {
        // A route with stops: the r.m.s. line is over the moving time, t_fin counts the dwells.
        let _ = writeln!(
            s,
            "{} legs, moving {:.4} s (the r.m.s. line is over the moving time).",
            traj.legs().len(),
            traj.moving_time()
        );
        for stop in traj.stops() {
            let _ = writeln!(
                s,
                "stop at waypoint {}{}: {:.2} s -> {:.2} s",
                stop.waypoint,
                stop.name
                    .as_deref()
                    .map_or(String::new(), |n| format!(" ({n})")),
                stop.arrive_s,
                stop.depart_s
            );
        }
    }
    s
}
