//! A sampling cursor for monotone time: what every closed loop does.

use super::TrajectoryRef;
use crate::profile::Motion;
use crate::reference::{ControlSample, Gear, RefSample};
use crate::scalar::Real;

/// Samples a [`TrajectoryRef`] at times that mostly increase (a control loop), remembering the
/// segment of the last call.
///
/// [`TrajectoryRef::sample`] finds the segment running at `t` from the bucket table and a short
/// forward walk. The cursor keeps the segment of its last call and only steps forward from it
/// (one comparison per call inside a segment, one more at a segment change); a time before that
/// segment (a backward jump) falls back to the random-access search. The profile piece and the
/// arc-length parameter u(s) come from the same O(1) products as in the random-access path
/// (a uniform piece duration and a uniform arc-length grid: there is nothing to search), so the
/// cursor returns the same samples **bit for bit** as [`TrajectoryRef::sample`], for any
/// sequence of times. It never allocates and never panics.
///
/// ```
/// # #[cfg(feature = "alloc")] {
/// use cybercar_core::{example::SOLEA_NUNES_2006, planner::{plan, PlannerConfig}};
///
/// let traj = plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
/// let mut cursor = traj.cursor();
/// for k in 0..1000 {
///     let t = k as f64 * 1e-3; // s, a 1 kHz loop
///     assert_eq!(cursor.sample(t), traj.sample(t));
/// }
/// # }
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryCursor<'a, S> {
    traj: TrajectoryRef<'a, S>,
    /// The segment of the last call (0 before the first).
    seg: usize,
}

impl<'a, S: Real> TrajectoryCursor<'a, S> {
    /// A cursor at the start of `traj`.
    pub const fn new(traj: TrajectoryRef<'a, S>) -> Self {
        TrajectoryCursor { traj, seg: 0 }
    }

    /// The trajectory this cursor samples.
    pub const fn trajectory(&self) -> &TrajectoryRef<'a, S> {
        &self.traj
    }

    /// The segment of the last call.
    pub const fn segment(&self) -> usize {
        self.seg
    }

    /// Back to the start (the next call searches from segment 0).
    pub fn reset(&mut self) {
        self.seg = 0;
    }

    /// The segment running at `t`, s: [`TrajectoryRef::segment_at`]'s answer, found from the
    /// last call's segment when `t` is not before it.
    #[inline]
    pub fn segment_at(&mut self, t: S) -> usize {
        let ts = self.traj.t_starts;
        let n = ts.len();
        if n == 0 {
            return 0;
        }
        let mut k = self.seg.min(n - 1);
        // Segment 0 runs from before the start; any other k needs t_starts[k] <= t (false for
        // NaN, which then takes the random-access path as TrajectoryRef::sample does).
        let not_before = k == 0 || ts.get(k).is_some_and(|&s| s <= t);
        if not_before {
            while k + 1 < n && ts.get(k + 1).is_some_and(|&s| s <= t) {
                k += 1;
            }
        } else {
            k = self.traj.segment_at(t);
        }
        self.seg = k;
        k
    }

    /// The reference signals at time `t`, s: equal to [`TrajectoryRef::sample`]`(t)`.
    #[inline]
    pub fn sample(&mut self, t: S) -> RefSample<S> {
        let k = self.segment_at(t);
        self.traj.sample_segment(k, t)
    }

    /// [`sample`](Self::sample) and (sin, cos) of the sample's heading `pose.theta`, from the
    /// curve's unit tangent (equal to `pose.theta.sin_cos()` to an ulp or two): what a tracking
    /// law rotates its error by, without a sin_cos call.
    #[inline]
    pub fn sample_with_heading(&mut self, t: S) -> (RefSample<S>, (S, S)) {
        let k = self.segment_at(t);
        self.traj.sample_segment_with_heading(k, t)
    }

    /// What a control law reads each step: [`sample_with_heading`](Self::sample_with_heading)
    /// without the steering angle phi_d = atan(l kappa), the one arc tangent of a sample, which the
    /// laws do not read (each computes its own feed-forward from the curvature). Every field is
    /// bit for bit [`sample`](Self::sample)'s; [`ControlSample::with_steering`] with
    /// [`TrajectoryRef::steering_at`] of its curvature gives the whole sample.
    #[inline]
    pub fn sample_for_control(&mut self, t: S) -> (ControlSample<S>, (S, S)) {
        let k = self.segment_at(t);
        self.traj.control_sample_segment(k, t)
    }

    /// The gear of the segment running at `t`, s ([`Gear::Forward`] without segments).
    #[inline]
    pub fn gear(&mut self, t: S) -> Gear {
        let k = self.segment_at(t);
        self.traj.plans.get(k).map_or(Gear::Forward, |p| p.gear)
    }

    /// Arc length, speed, acceleration and jerk at `t`, s: equal to [`TrajectoryRef::motion`].
    #[inline]
    pub fn motion(&mut self, t: S) -> Motion<S> {
        let k = self.segment_at(t);
        self.traj.motion_segment(k, t)
    }
}
