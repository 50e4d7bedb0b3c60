//! The planned trajectory of a scenario (car and cascade): the adapter to the core planner.

use cybercar_core::path::ClosestPointTracker;
use cybercar_core::planner::route::plan_route;
use cybercar_core::planner::{PlannerConfig, Waypoint};
use cybercar_core::trajectory::Trajectory;
use cybercar_core::{Pose, RefSample};

use crate::error::SimError;
use crate::plants::bicycle::DEFAULT_WHEELBASE_M;
use crate::scenario::Scenario;

/// Spacing of the logged planned-path polyline, m.
pub const POLYLINE_STEP_M: f64 = 0.25;

/// A planned trajectory with what the log needs.
#[derive(Debug)]
pub struct Plan {
    trajectory: Trajectory<f64>,
    polyline: Vec<[f64; 2]>,
    waypoints: Vec<[f64; 3]>,
    geo: Option<crate::geo::GeoRoute>,
}

impl Plan {
    /// Plans the scenario's path with the core planner's route planner (stops and speed zones
    /// of inline-table waypoints; default comfort settings unless the `[path]` table sets the
    /// objective, aw_total_target, speed_max, jerk_max, start_speed or start_accel; the car's
    /// wheelbase for the reference steering angle; the cascade uses the default wheelbase as its
    /// virtual one). `None` for AGV scenarios driven by Soysal's references.
    pub fn for_scenario(sc: &Scenario) -> Result<Option<Plan>, SimError> {
        let Some(spec) = &sc.path else {
            return Ok(None);
        };
        let geo = spec.geo_route()?;
        let route: Vec<Waypoint> = match (&geo, &spec.waypoints) {
            (Some(g), _) => g.waypoints.clone(),
            (None, Some(w)) => w.iter().map(Waypoint::from).collect(),
            (None, None) => {
                crate::paths::builtin_waypoints(spec.builtin.as_deref().unwrap_or("solea"))?
            }
        };
        let poses: Vec<Pose<f64>> = cybercar_core::planner::body_poses(&route)?;
        let wheelbase = sc.car.map_or(DEFAULT_WHEELBASE_M, |c| c.wheelbase_m);
        let cfg = spec.planner_config(PlannerConfig {
            wheelbase,
            ..PlannerConfig::default()
        })?;
        // A route without stops or zones is planned by `plan` itself, bit for bit.
        let trajectory = plan_route(&route, &cfg)?;
        crate::ranges::check_plan(trajectory.length(), trajectory.duration())?;
        let polyline = trajectory
            .path()
            .points(POLYLINE_STEP_M)
            .map(|p| [p.pose.x, p.pose.y])
            .collect();
        let waypoints = poses.iter().map(|p| [p.x, p.y, p.theta]).collect();
        Ok(Some(Plan {
            trajectory,
            polyline,
            waypoints,
            geo,
        }))
    }

    /// The reference at time `t` s (at rest at the ends).
    #[inline]
    pub fn sample(&self, t: f64) -> RefSample<f64> {
        self.trajectory.sample(t)
    }

    /// Duration of the trajectory, s.
    pub fn duration(&self) -> f64 {
        self.trajectory.duration()
    }

    /// The planned trajectory.
    pub fn trajectory(&self) -> &Trajectory<f64> {
        &self.trajectory
    }

    /// A closest-point tracker on the path, at its start.
    pub fn tracker(&self) -> ClosestPointTracker<'_, f64> {
        ClosestPointTracker::new(self.trajectory.path())
    }

    /// The planned path as an x-y polyline, m.
    pub fn polyline(&self) -> &[[f64; 2]] {
        &self.polyline
    }

    /// The waypoints, x m, y m, theta rad.
    pub fn waypoints(&self) -> &[[f64; 3]] {
        &self.waypoints
    }

    /// The geographic route the waypoints came from (its origin and stops); `None` for metric
    /// waypoints.
    pub fn geo(&self) -> Option<&crate::geo::GeoRoute> {
        self.geo.as_ref()
    }
}
