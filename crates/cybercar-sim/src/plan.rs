//! The planned trajectory of a scenario (car and cascade): the adapter to the core planner.

use cybercar_core::path::ClosestPointTracker;
use cybercar_core::RefSample;

use crate::error::SimError;
use crate::scenario::Scenario;

/// The corrected waypoints of Solea & Nunes Fig. 2 (x m, y m, theta rad), as in
/// `reference/solea-nunes-2006.json`: d is (22, 18, pi/2) and l has heading 5 pi / 4.
pub const SOLEA_WAYPOINTS: [[f64; 3]; 16] = {
    const H: f64 = core::f64::consts::FRAC_PI_2;
    const P: f64 = core::f64::consts::PI;
    [
        [3.0, 7.0, 0.0],
        [20.0, 7.0, 0.0],
        [22.0, 9.0, H],
        [22.0, 18.0, H],
        [24.0, 20.0, 0.0],
        [38.0, 20.0, 0.0],
        [40.0, 22.0, H],
        [40.0, 31.2, H],
        [42.0, 34.0, P / 8.0],
        [47.0, 42.0, H],
        [38.0, 51.0, P],
        [30.0, 46.0, 5.0 * P / 4.0],
        [27.2, 44.0, P],
        [4.0, 44.0, P],
        [2.0, 42.0, -H],
        [2.0, 20.0, -H],
    ]
};

/// A planned trajectory with what the log needs.
#[derive(Debug)]
pub struct Plan {
    polyline: Vec<[f64; 2]>,
    waypoints: Vec<[f64; 3]>,
    duration: f64,
}

impl Plan {
    /// Plans the scenario's path (`None` for AGV scenarios driven by Soysal's references).
    pub fn for_scenario(sc: &Scenario) -> Result<Option<Plan>, SimError> {
        let Some(spec) = &sc.path else {
            return Ok(None);
        };
        let waypoints = match (&spec.builtin, &spec.waypoints) {
            (_, Some(w)) => w.clone(),
            _ => SOLEA_WAYPOINTS.to_vec(),
        };
        let _ = waypoints;
        Err(SimError::Planner(
            "the trajectory planner has not landed yet".into(),
        ))
    }

    /// The reference at time `t` s (held at the ends).
    pub fn sample(&self, _t: f64) -> RefSample<f64> {
        RefSample::default()
    }

    /// Duration of the trajectory, s.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// A closest-point tracker on the path.
    pub fn tracker(&self) -> ClosestPointTracker<'_, f64> {
        ClosestPointTracker::from_segments(&[])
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
