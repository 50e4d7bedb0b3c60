//! The planned trajectory of a scenario (car and cascade): the adapter to the core planner.

use cybercar_core::path::ClosestPointTracker;
use cybercar_core::planner::{plan, plan_route, PlannerConfig};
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
}

impl Plan {
    /// Plans the scenario's path with the core planner (default comfort settings unless the
    /// `[path]` table sets the objective, aw_total_target, speed_max or jerk_max; the car's
    /// wheelbase for the reference steering angle; the cascade uses the default wheelbase as its
    /// virtual one). `None` for AGV scenarios driven by Soysal's references.
    pub fn for_scenario(sc: &Scenario) -> Result<Option<Plan>, SimError> {
        let Some(spec) = &sc.path else {
            return Ok(None);
        };
        let wheelbase = sc.car.map_or(DEFAULT_WHEELBASE_M, |c| c.wheelbase_m);
        let cfg = spec.planner_config(PlannerConfig {
            wheelbase,
            ..PlannerConfig::default()
        })?;
        let (trajectory, poses): (Trajectory<f64>, Vec<Pose<f64>>) = match &spec.waypoints {
            Some(w) => {
                // A route in one direction (forward, or reverse to its last waypoint).
                let free: Vec<cybercar_core::planner::Waypoint> =
                    w.iter().map(|&p| p.into()).collect();
                plan_route(&free, &cfg)?
            }
            None => {
                let poses = crate::paths::builtin_path(spec.builtin.as_deref().unwrap_or("solea"))?;
                (plan(&poses, &cfg)?, poses)
            }
        };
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
}
