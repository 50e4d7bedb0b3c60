//! A planned trajectory: the path, the velocity profile of every segment, and its comfort
//! figures; sampled in time into the reference signals the controllers track.
//!
//! Sampling never allocates: a bucket table (or a binary search) over the segment start times, a
//! product for the piece, the arc-length table for u(s)
//! ([`QuinticSegment::u_at_arc_length_approx`], good to about 2e-7 in u, i.e. a few micrometres of
//! position) and one evaluation of the quintic.
//!
//! There is one sampling code path, [`TrajectoryRef`]: a view of borrowed slices that a firmware
//! keeps in flash (its [`TrajectoryRef::from_parts`] is a `const fn`, so generated source
//! builds one in a `static`). The owned `Trajectory` (feature `alloc`) hands one out
//! (`Trajectory::view`) and its queries delegate to it; so does the fixed-capacity
//! [`crate::export::TrajectoryBuf`] that a binary blob decodes into without an allocator.

use crate::angle::wrap_angle;
use crate::comfort::Comfort;
use crate::path::{ClosestPointTracker, CurvePoint, PathSegment, QuinticSegment};
use crate::profile::{Motion, SpeedProfile};
use crate::reference::{ControlSample, Gear, Pose, RefSample};
use crate::scalar::Real;

mod cursor;
mod incremental;
#[cfg(feature = "alloc")]
mod table;
pub use cursor::TrajectoryCursor;
pub use incremental::IncrementalReference;
#[cfg(feature = "alloc")]
pub use table::{SampledReference, TableEntry, MAX_TABLE_BYTES};

/// One segment's line of Table 3.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SegmentSummary<S> {
    /// Length s_k, m (or s_fin for the total).
    pub s: S,
    /// Time t_k, s (or t_fin for the total).
    pub t: S,
    /// r.m.s. longitudinal acceleration, m/s^2.
    pub awx: S,
    /// r.m.s. lateral acceleration, m/s^2.
    pub awy: S,
    /// Overall r.m.s. acceleration (Eq. 3), m/s^2.
    pub aw: S,
}

/// Everything the planner decided for one segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentPlan<S> {
    /// Time at which the segment starts, s.
    pub t_start: S,
    /// Length s_k, m.
    pub length: S,
    /// The time Eq. 5 gives, sqrt(2 s_k / awx), s.
    pub nominal_time: S,
    /// How many times the loop lengthened t_k by the growth factor.
    pub lengthened: u32,
    /// The five-piece velocity profile (its duration is t_k).
    pub profile: SpeedProfile<S>,
    /// Comfort figures over the segment.
    pub comfort: Comfort<S>,
    /// The direction the segment is driven in. The curve's tangent is always the direction of
    /// travel; in [`Gear::Reverse`] the body heading is that tangent + pi and the speed is
    /// negative (see [`TrajectoryRef::sample`]).
    pub gear: Gear,
}

impl<S: Real> SegmentPlan<S> {
    /// t_k, s.
    pub fn duration(&self) -> S {
        self.profile.duration()
    }

    /// The segment's Table 3 line.
    pub fn summary(&self) -> SegmentSummary<S> {
        SegmentSummary {
            s: self.length,
            t: self.duration(),
            awx: self.comfort.awx,
            awy: self.comfort.awy,
            aw: self.comfort.aw,
        }
    }

    #[cfg(feature = "alloc")]
    pub(crate) fn cast<T: Real>(&self) -> SegmentPlan<T> {
        let c = |v: S| T::from_f64(v.to_f64());
        SegmentPlan {
            t_start: c(self.t_start),
            length: c(self.length),
            nominal_time: c(self.nominal_time),
            lengthened: self.lengthened,
            profile: self.profile.cast(),
            comfort: Comfort {
                awx: c(self.comfort.awx),
                awy: c(self.comfort.awy),
                aw: c(self.comfort.aw),
                peak_long: c(self.comfort.peak_long),
                peak_lat: c(self.comfort.peak_lat),
            },
            gear: self.gear,
        }
    }
}

/// A planned trajectory over borrowed data: what sampling needs, and nothing it must allocate.
///
/// Every query of `Trajectory` (feature `alloc`) that evaluates the plan runs here (the owned
/// form delegates), so a view of the same numbers samples bit for bit like the trajectory it came
/// from, whatever holds the numbers: a `Trajectory` (`Trajectory::view`), a
/// [`TrajectoryBuf`](crate::export::TrajectoryBuf) decoded from a blob, or `static` arrays in
/// flash written by `cybercar plan --export FILE --format rust`.
///
/// No query panics or allocates. Inconsistent parts (slices of different lengths, bucket
/// entries past the last segment) are cut to their common length and clamped, not trusted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryRef<'a, S> {
    segments: &'a [PathSegment<S>],
    plans: &'a [SegmentPlan<S>],
    t_starts: &'a [S],
    buckets: &'a [u16],
    bucket_rate: S,
    duration: S,
    wheelbase: S,
}

/// `a` cut to at most `n` elements (`const`: slices in a `static` initialiser).
const fn cut<T>(a: &[T], n: usize) -> &[T] {
    if a.len() > n {
        a.split_at(n).0
    } else {
        a
    }
}

const fn min_len(a: usize, b: usize) -> usize {
    if a < b {
        a
    } else {
        b
    }
}

/// What a [`TrajectoryRef`] is built from, by name ([`TrajectoryRef::from_parts`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectoryParts<'a, S> {
    /// `segments[k]`: the curve of segment k placed on the path (its `s_start`, m).
    pub segments: &'a [PathSegment<S>],
    /// `plans[k]`: the segment's plan (its `t_start`, s, and its velocity profile).
    pub plans: &'a [SegmentPlan<S>],
    /// `t_starts[k]` = `plans[k].t_start`, s (kept apart: the time search touches one array).
    pub t_starts: &'a [S],
    /// `buckets[i]`: the segment running at time i / `bucket_rate` (empty: binary search).
    pub buckets: &'a [u16],
    /// Buckets per second, 1/s.
    pub bucket_rate: S,
    /// t_fin, s.
    pub duration: S,
    /// The wheelbase l for the steering angle, m.
    pub wheelbase: S,
}

impl<'a, S: Copy> TrajectoryRef<'a, S> {
    /// A view of its parts (a `const fn`, usable in a `static`). The three per-segment slices
    /// are cut to the shortest of them.
    pub const fn from_parts(parts: TrajectoryParts<'a, S>) -> Self {
        let TrajectoryParts {
            segments,
            plans,
            t_starts,
            buckets,
            bucket_rate,
            duration,
            wheelbase,
        } = parts;
        let n = min_len(min_len(segments.len(), plans.len()), t_starts.len());
        TrajectoryRef {
            segments: cut(segments, n),
            plans: cut(plans, n),
            t_starts: cut(t_starts, n),
            buckets,
            bucket_rate,
            duration,
            wheelbase,
        }
    }
}

impl<'a, S> TrajectoryRef<'a, S> {
    /// The placed path segments.
    pub const fn path_segments(&self) -> &'a [PathSegment<S>] {
        self.segments
    }

    /// The planned segments (profile, times, comfort).
    pub const fn segments(&self) -> &'a [SegmentPlan<S>] {
        self.plans
    }

    /// The segment start times, s.
    pub const fn t_starts(&self) -> &'a [S] {
        self.t_starts
    }

    /// The time-bucket table: the segment running at the start of each bucket.
    pub const fn buckets(&self) -> &'a [u16] {
        self.buckets
    }
}

impl<'a, S: Real> TrajectoryRef<'a, S> {
    /// Buckets per second of [`buckets`](Self::buckets), 1/s.
    pub fn bucket_rate(&self) -> S {
        self.bucket_rate
    }

    /// t_fin, s.
    pub fn duration(&self) -> S {
        self.duration
    }

    /// The wheelbase l used for the steering angle, m.
    pub fn wheelbase(&self) -> S {
        self.wheelbase
    }

    /// s_fin, m: where the last segment ends (0 without segments).
    pub fn length(&self) -> S {
        match self.segments.last() {
            Some(p) => p.s_start + p.curve.length(),
            None => S::zero(),
        }
    }

    /// A closest-point tracker on this trajectory's path (what the path-following laws use),
    /// starting at the path start.
    pub fn tracker(&self) -> ClosestPointTracker<'a, S> {
        ClosestPointTracker::from_segments(self.segments)
    }

    /// The segment running at time `t`, s (clamped into the trajectory).
    pub fn segment_at(&self, t: S) -> usize {
        // The bucket holding t names the segment running at its start; a bucket is at most
        // half a segment long, so the segment at t is that one or the next.
        let ts = self.t_starts;
        let n = ts.len();
        if n == 0 {
            return 0;
        }
        let start = if self.buckets.is_empty() {
            // No bucket table (more segments than u16 counts): binary search.
            ts.partition_point(|&s| s <= t).saturating_sub(1)
        } else {
            let b = (t * self.bucket_rate).floor_index(self.buckets.len() - 1);
            self.buckets.get(b).map_or(0, |&k| usize::from(k))
        };
        let mut k = start.min(n - 1);
        while k + 1 < n && ts[k + 1] <= t {
            k += 1;
        }
        k
    }

    /// Segment k's profile motion at time `t` (segment-local arc length clamped to the curve,
    /// at rest outside the trajectory), with its curve and start arc length.
    #[inline]
    fn local(&self, k: usize, t: S) -> Option<(Motion<S>, &'a QuinticSegment<S>, S)> {
        self.local_with_gear(k, t).map(|(m, c, s0, _)| (m, c, s0))
    }

    /// [`local`](Self::local) and the segment's gear.
    #[inline]
    fn local_with_gear(
        &self,
        k: usize,
        t: S,
    ) -> Option<(Motion<S>, &'a QuinticSegment<S>, S, Gear)> {
        let (plan, placed) = (self.plans.get(k)?, self.segments.get(k)?);
        // SpeedProfile::at, with the piece read by `get`: no bounds check (no panic path).
        let (j, tau) = plan.profile.piece_at(t - plan.t_start);
        let mut m = plan
            .profile
            .pieces
            .get(j)
            .map_or_else(Motion::default, |p| p.at(tau));
        let curve = &placed.curve;
        m.s = m.s.clamp(S::zero(), curve.length());
        let inside = t > S::zero() && t < self.duration;
        let at_rest = if inside {
            // Inside, at rest only while waiting: before the first segment starts (a dwell at
            // the first waypoint) or past a segment's end while the next, which starts at
            // rest, has not begun (a dwell at a stop).
            let rel = t - plan.t_start;
            rel < S::zero()
                || (rel >= plan.profile.duration()
                    && self
                        .plans
                        .get(k + 1)
                        .is_some_and(|p| p.profile.knot_speed[0] == S::zero()))
        } else {
            // Before the start at rest unless the plan starts moving (then its state at 0);
            // at the end and after it (or at a NaN time) at rest.
            !(t <= S::zero() && self.plans.first().is_some_and(starts_moving))
        };
        if at_rest {
            m.v = S::zero();
            m.a = S::zero();
            m.jerk = S::zero();
        }
        Some((m, curve, placed.s_start, plan.gear))
    }

    /// Arc length, speed, acceleration and jerk at time `t`, s (clamped: at rest before the
    /// start and after the end). The arc length is global.
    pub fn motion(&self, t: S) -> Motion<S> {
        self.motion_segment(self.segment_at(t), t)
    }

    /// [`motion`](Self::motion) at `t` s on segment `k` (the one running at `t`).
    #[inline]
    fn motion_segment(&self, k: usize, t: S) -> Motion<S> {
        match self.local(k, t) {
            Some((m, _, s0)) => Motion { s: s0 + m.s, ..m },
            None => Motion::default(),
        }
    }

    /// The reference signals at time `t`, s. Before the start and after the end the reference
    /// stands at the first or last pose, at rest. Never allocates, never panics.
    pub fn sample(&self, t: S) -> RefSample<S> {
        self.sample_segment(self.segment_at(t), t)
    }

    /// A cursor at the start of this trajectory, for times that mostly increase (a control
    /// loop): the same samples, without the segment search.
    pub const fn cursor(&self) -> TrajectoryCursor<'a, S> {
        TrajectoryCursor::new(*self)
    }

    /// An incremental reference at the steps k `dt` (s) of a fixed period: the samples of this
    /// trajectory to roundings, stepped forward ([`IncrementalReference`]).
    pub fn incremental(&self, dt: S) -> IncrementalReference<'a, S> {
        IncrementalReference::new(*self, dt)
    }

    /// [`sample`](Self::sample) at `t` s on segment `k` (the one running at `t`).
    #[inline]
    fn sample_segment(&self, k: usize, t: S) -> RefSample<S> {
        self.sample_segment_with_heading(k, t).0
    }

    /// [`sample_segment`](Self::sample_segment) and (sin, cos) of the sample's heading, read off
    /// the unit tangent of the curve (no sin_cos call; equal to `pose.theta.sin_cos()` to an ulp
    /// or two). (0, 1) for an empty trajectory.
    #[inline]
    pub(crate) fn sample_segment_with_heading(&self, k: usize, t: S) -> (RefSample<S>, (S, S)) {
        self.full_sample_segment(k, t)
    }

    /// [`sample_segment_with_heading`](Self::sample_segment_with_heading) without the steering
    /// angle: what a control law reads.
    #[inline(always)]
    pub(crate) fn control_sample_segment(&self, k: usize, t: S) -> (ControlSample<S>, (S, S)) {
        let Some((m, curve, s0, gear)) = self.local_with_gear(k, t) else {
            return (ControlSample::default(), (S::zero(), S::one()));
        };
        incremental::control_sample_and_tangent_at(t, m, curve, s0, gear, |_| None).0
    }

    /// [`control_sample_segment`](Self::control_sample_segment) and the path tangent there in
    /// the direction of travel (angle, rad, and (sin, cos)): an incremental block's anchor.
    #[inline(always)]
    pub(crate) fn control_sample_and_tangent_segment(
        &self,
        k: usize,
        t: S,
    ) -> incremental::SampleAndTangent<S> {
        let Some((m, curve, s0, gear)) = self.local_with_gear(k, t) else {
            return (
                (ControlSample::default(), (S::zero(), S::one())),
                (S::zero(), (S::zero(), S::one())),
            );
        };
        incremental::control_sample_and_tangent_at(t, m, curve, s0, gear, |_| None)
    }

    /// The reference steering angle phi_d = atan(l kappa) at curvature `curvature` (1/m) for
    /// the trajectory's wheelbase l, rad: the one field of a [`RefSample`] a
    /// [`ControlSample`] leaves out.
    #[inline]
    pub fn steering_at(&self, curvature: S) -> S {
        (self.wheelbase * curvature).atan()
    }

    /// The whole sample of segment `k` at `t` and its heading's (sin, cos).
    #[inline(always)]
    fn full_sample_segment(&self, k: usize, t: S) -> (RefSample<S>, (S, S)) {
        // An empty trajectory's default sample has curvature 0 and so steering 0.
        let (c, heading) = self.control_sample_segment(k, t);
        (c.with_steering(self.steering_at(c.curvature)), heading)
    }

    /// Fills `out[i]` with the sample at `t0 + i * dt` (s) and returns how many it wrote (all
    /// of `out`). Never allocates.
    pub fn sample_into(&self, t0: S, dt: S, out: &mut [RefSample<S>]) -> usize {
        let mut c = self.cursor();
        for (i, o) in out.iter_mut().enumerate() {
            *o = c.sample(t0 + S::from_index(i) * dt);
        }
        out.len()
    }
}

/// Whether a segment starts moving (a nonzero first knot speed or acceleration).
fn starts_moving<S: Real>(p: &SegmentPlan<S>) -> bool {
    p.profile.knot_speed[0] != S::zero() || p.profile.knot_accel[0] != S::zero()
}

/// One leg of a route: the stretch between two rests (the ends and the stops), planned rest to
/// rest (the first may start moving).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Leg {
    /// The waypoint it starts at.
    pub from: usize,
    /// The waypoint it ends at.
    pub to: usize,
    /// When it starts, s.
    pub t_start_s: f64,
    /// When it ends (at rest), s.
    pub t_end_s: f64,
    /// Driven backwards (every segment of the leg in [`Gear::Reverse`]).
    #[cfg_attr(feature = "serde", serde(default))]
    pub reverse: bool,
}

/// A stop of a route: where the vehicle waits at rest.
#[cfg(feature = "alloc")]
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Stop {
    /// The waypoint.
    pub waypoint: usize,
    /// Its name, if it has one.
    pub name: Option<alloc::string::String>,
    /// When the vehicle comes to rest there, s.
    pub arrive_s: f64,
    /// When it leaves, s (`arrive_s` + the dwell).
    pub depart_s: f64,
}

/// The sample of a reverse segment at time `t` (s), arc length `s` (m, increasing along the
/// travel), from the profile's motion `m` (its speed |v| >= 0) and the curve's point `p` (whose
/// tangent heading and curvature are in the direction of travel).
///
/// The body points against the travel: theta = tangent + pi, v = -|v|. The heading turns at the
/// rate the tangent does, w = d theta / dt = kappa_path |v| (the forward formula), so the body's
/// signed curvature is kappa = w / v = -kappa_path. A bicycle whose reference point is its rear
/// axle has theta_dot = v tan(phi) / l in either gear, so the steering angle that turns it at w
/// while moving at v is phi = atan(l w / v) = atan(l kappa): the sample's curvature gives the
/// reverse steering with the forward formula (phi = -atan(l kappa_path): to follow a left bend
/// of the travel path backwards, the front wheels turn right). The lateral acceleration is
/// v w = kappa v^2 and the longitudinal one is dv/dt = -d|v|/dt.
#[inline]
pub(super) fn reverse_sample<S: Real>(
    t: S,
    s: S,
    m: &Motion<S>,
    p: &CurvePoint<S>,
) -> ControlSample<S> {
    let w = m.v * p.curvature;
    let v = -m.v;
    let curvature = -p.curvature;
    ControlSample {
        t,
        s,
        pose: Pose::new(p.x, p.y, wrap_angle(p.theta + S::pi())),
        v,
        w,
        curvature,
        accel_long: -m.a,
        accel_lat: curvature * v * v,
        // d/dt (|v| kappa_path(s)) = a kappa_path + v^2 dkappa_path/ds, as forward.
        w_dot: m.a * p.curvature + m.v * m.v * p.dcurvature_ds,
        gear: Gear::Reverse,
    }
}

#[cfg(feature = "alloc")]
pub use owned::{Samples, Trajectory};

#[cfg(feature = "alloc")]
mod owned {
    use super::*;
    use crate::path::Path;
    use alloc::vec::Vec;

    /// A planned trajectory (build one with [`crate::planner::plan`]).
    #[derive(Clone, Debug, PartialEq)]
    pub struct Trajectory<S> {
        path: Path<S>,
        segments: Vec<SegmentPlan<S>>,
        /// segments[k].t_start, kept apart so the time search touches one small array.
        t_starts: Vec<S>,
        /// Segment running at the start of each time bucket (bucket i starts at i / bucket_rate).
        buckets: Vec<u16>,
        /// Buckets per second (buckets are at most half the shortest segment long).
        bucket_rate: S,
        waypoint_speeds: Vec<S>,
        duration: S,
        wheelbase: S,
        total: Comfort<S>,
        /// The legs between rests (one for a route without stops).
        legs: Vec<Leg>,
        /// The stops, in order.
        stops: Vec<Stop>,
    }

    impl<S: Real> Trajectory<S> {
        /// Assembles a trajectory; `segments[k]` drives `path.segments()[k]`, in order, with
        /// consistent start times. Used by the planner.
        pub(crate) fn from_parts(
            path: Path<S>,
            segments: Vec<SegmentPlan<S>>,
            waypoint_speeds: Vec<S>,
            wheelbase: S,
            total: Comfort<S>,
        ) -> Self {
            let duration = segments
                .last()
                .map(|s| s.t_start + s.duration())
                .unwrap_or_default();
            let t_starts: Vec<S> = segments.iter().map(|s| s.t_start).collect();
            let (buckets, bucket_rate) = time_buckets(&t_starts, duration);
            let legs = alloc::vec![Leg {
                from: 0,
                to: segments.len(),
                t_start_s: segments.first().map_or(0.0, |s| s.t_start.to_f64()),
                t_end_s: duration.to_f64(),
                reverse: segments.first().is_some_and(|s| s.gear.is_reverse()),
            }];
            Trajectory {
                path,
                segments,
                t_starts,
                buckets,
                bucket_rate,
                waypoint_speeds,
                duration,
                wheelbase,
                total,
                legs,
                stops: Vec::new(),
            }
        }

        /// The same trajectory with its legs and stops replaced (the route planner's join).
        pub(crate) fn with_route(mut self, legs: Vec<Leg>, stops: Vec<Stop>) -> Self {
            self.legs = legs;
            self.stops = stops;
            self
        }

        /// The legs between rests, in order: one from the first to the last waypoint for a
        /// route without stops ([`crate::planner::route`]).
        pub fn legs(&self) -> &[Leg] {
            &self.legs
        }

        /// The stops, in order (empty for a route without stops).
        pub fn stops(&self) -> &[Stop] {
            &self.stops
        }

        /// The time spent moving, s: t_fin less every dwell (what the trip's aw is over).
        pub fn moving_time(&self) -> f64 {
            self.legs.iter().map(|l| l.t_end_s - l.t_start_s).sum()
        }

        /// The path.
        pub fn path(&self) -> &Path<S> {
            &self.path
        }

        /// The planned segments (profile, times, comfort).
        pub fn segments(&self) -> &[SegmentPlan<S>] {
            &self.segments
        }

        /// The speed planned at each waypoint, m/s (0 at the first and the last).
        pub fn waypoint_speeds(&self) -> &[S] {
            &self.waypoint_speeds
        }

        /// t_fin, s.
        pub fn duration(&self) -> S {
            self.duration
        }

        /// s_fin, m.
        pub fn length(&self) -> S {
            self.path.length()
        }

        /// The wheelbase l used for the steering angle, m.
        pub fn wheelbase(&self) -> S {
            self.wheelbase
        }

        /// The same trajectory with another wheelbase, m.
        pub fn with_wheelbase(mut self, wheelbase: S) -> Self {
            self.wheelbase = wheelbase;
            self
        }

        /// The same trajectory driven in `gear`, every segment: the path (whose tangent is the
        /// direction of travel), the speed profile and the comfort figures are unchanged; in
        /// [`Gear::Reverse`] the samples carry the body heading tangent + pi and v <= 0.
        pub fn with_gear(mut self, gear: Gear) -> Self {
            for s in &mut self.segments {
                s.gear = gear;
            }
            for l in &mut self.legs {
                l.reverse = gear.is_reverse();
            }
            self
        }

        /// Comfort over the whole trajectory (Table 3's total line, plus the peaks).
        pub fn total_comfort(&self) -> Comfort<S> {
            self.total
        }

        /// Table 3's lines, one per segment.
        pub fn segment_summaries(&self) -> impl Iterator<Item = SegmentSummary<S>> + '_ {
            self.segments.iter().map(|s| s.summary())
        }

        /// Table 3's total line: s_fin, t_fin and the r.m.s. accelerations over t_fin.
        pub fn total_summary(&self) -> SegmentSummary<S> {
            SegmentSummary {
                s: self.length(),
                t: self.duration,
                awx: self.total.awx,
                awy: self.total.awy,
                aw: self.total.aw,
            }
        }

        /// The borrowed view every sampling query runs on (one code path for the owned, the
        /// fixed-capacity and the flash forms).
        #[inline]
        pub fn view(&self) -> TrajectoryRef<'_, S> {
            TrajectoryRef::from_parts(TrajectoryParts {
                segments: self.path.segments(),
                plans: &self.segments,
                t_starts: &self.t_starts,
                buckets: &self.buckets,
                bucket_rate: self.bucket_rate,
                duration: self.duration,
                wheelbase: self.wheelbase,
            })
        }

        /// Buckets per second of the time-bucket table, 1/s.
        pub fn bucket_rate(&self) -> S {
            self.bucket_rate
        }

        /// The segment running at time `t` (clamped into the trajectory).
        pub fn segment_at(&self, t: S) -> usize {
            self.view().segment_at(t)
        }

        /// Arc length, speed, acceleration and jerk at time `t`, s (clamped: at rest before
        /// the start and after the end). The arc length is global.
        pub fn motion(&self, t: S) -> Motion<S> {
            self.view().motion(t)
        }

        /// The reference signals at time `t`, s. Before the start and after the end the
        /// reference stands at the first or last pose, at rest. Never allocates.
        pub fn sample(&self, t: S) -> RefSample<S> {
            self.view().sample(t)
        }

        /// A sampling cursor at the start, for times that mostly increase (a control loop):
        /// the same samples as [`sample`](Self::sample), bit for bit, without the segment
        /// search ([`TrajectoryCursor`]).
        pub fn cursor(&self) -> TrajectoryCursor<'_, S> {
            self.view().cursor()
        }

        /// Fills `out[i]` with the sample at `t0 + i * dt` (s) and returns how many it wrote
        /// (all of `out`). Never allocates.
        pub fn sample_into(&self, t0: S, dt: S, out: &mut [RefSample<S>]) -> usize {
            self.view().sample_into(t0, dt, out)
        }

        /// A closest-point tracker on the path, starting at its start.
        pub fn tracker(&self) -> ClosestPointTracker<'_, S> {
            self.view().tracker()
        }

        /// Samples at 0, dt, 2 dt, ... up to and including t_fin (the last one at t_fin
        /// exactly). `dt` must be positive; otherwise only the start is yielded.
        pub fn samples(&self, dt: S) -> Samples<'_, S> {
            let d = self.duration.to_f64();
            let step = dt.to_f64();
            let n = if step > 0.0 && d > 0.0 {
                libm::ceil(d / step - 1e-9) as usize
            } else {
                0
            };
            Samples {
                cursor: self.cursor(),
                dt,
                next: 0,
                last: n,
            }
        }

        /// The same trajectory in another scalar: every coefficient converted from this one,
        /// nothing re-planned, so both evaluate the same plan.
        pub fn cast<T: Real>(&self) -> Trajectory<T> {
            let c = |v: S| T::from_f64(v.to_f64());
            Trajectory {
                path: self.path.cast(),
                segments: self.segments.iter().map(|s| s.cast()).collect(),
                t_starts: self.t_starts.iter().map(|&v| c(v)).collect(),
                buckets: self.buckets.clone(),
                bucket_rate: c(self.bucket_rate),
                waypoint_speeds: self.waypoint_speeds.iter().map(|&v| c(v)).collect(),
                duration: c(self.duration),
                wheelbase: c(self.wheelbase),
                total: Comfort {
                    awx: c(self.total.awx),
                    awy: c(self.total.awy),
                    aw: c(self.total.aw),
                    peak_long: c(self.total.peak_long),
                    peak_lat: c(self.total.peak_lat),
                },
                legs: self.legs.clone(),
                stops: self.stops.clone(),
            }
        }
    }

    /// The time-bucket table of [`Trajectory::segment_at`]: buckets at most half the shortest
    /// segment long, but no more than 4096 of them; where that cap makes buckets longer, the
    /// short forward walk in `segment_at` covers the difference.
    fn time_buckets<S: Real>(t_starts: &[S], duration: S) -> (Vec<u16>, S) {
        let n = t_starts.len();
        let d = duration.to_f64();
        if n == 0 || d <= 0.0 || n > usize::from(u16::MAX) {
            return (Vec::new(), S::zero());
        }
        let mut shortest = f64::INFINITY;
        for k in 0..n {
            let end = if k + 1 < n {
                t_starts[k + 1].to_f64()
            } else {
                d
            };
            shortest = shortest.min(end - t_starts[k].to_f64());
        }
        let count = if shortest > 0.0 {
            libm::ceil(2.0 * d / shortest).clamp(1.0, 4096.0) as usize
        } else {
            4096
        };
        let rate = count as f64 / d;
        let mut buckets = Vec::with_capacity(count);
        let mut k = 0usize;
        for b in 0..count {
            let t = b as f64 / rate;
            while k + 1 < n && t_starts[k + 1].to_f64() <= t {
                k += 1;
            }
            buckets.push(k as u16);
        }
        (buckets, S::from_f64(rate))
    }

    /// Iterator over a trajectory sampled at a fixed period ([`Trajectory::samples`]), through
    /// a [`TrajectoryCursor`] (the times increase).
    #[derive(Clone, Debug)]
    pub struct Samples<'a, S> {
        cursor: TrajectoryCursor<'a, S>,
        dt: S,
        next: usize,
        last: usize,
    }

    impl<S: Real> Iterator for Samples<'_, S> {
        type Item = RefSample<S>;

        fn next(&mut self) -> Option<RefSample<S>> {
            if self.next > self.last {
                return None;
            }
            let t = if self.next == self.last {
                self.cursor.trajectory().duration()
            } else {
                S::from_index(self.next) * self.dt
            };
            self.next += 1;
            Some(self.cursor.sample(t))
        }

        fn size_hint(&self) -> (usize, Option<usize>) {
            let n = (self.last + 1).saturating_sub(self.next);
            (n, Some(n))
        }
    }

    impl<S: Real> ExactSizeIterator for Samples<'_, S> {}
}

#[cfg(all(test, feature = "alloc"))]
mod tests {
    use super::*;
    use crate::planner::{plan, PlannerConfig};

    /// A view built in a `static` (what generated firmware source does), here without segments.
    static EMPTY: TrajectoryRef<'static, f32> = TrajectoryRef::from_parts(TrajectoryParts {
        segments: &[],
        plans: &[],
        t_starts: &[],
        buckets: &[3, 7],
        bucket_rate: 1.0,
        duration: 5.0,
        wheelbase: 2.0,
    });

    #[test]
    fn an_empty_view_samples_the_default_at_rest() {
        assert_eq!(EMPTY.sample(1.0), RefSample::default());
        assert_eq!(EMPTY.motion(1.0), Motion::default());
        assert_eq!((EMPTY.segment_at(2.0), EMPTY.length()), (0, 0.0));
    }

    #[test]
    fn inconsistent_parts_are_cut_and_clamped_not_trusted() {
        let t = plan(&crate::example::SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        let v = t.view();
        // Plans for three segments only: every slice is cut to three.
        let parts = TrajectoryParts {
            segments: v.path_segments(),
            plans: v.segments(),
            t_starts: v.t_starts(),
            buckets: v.buckets(),
            bucket_rate: v.bucket_rate(),
            duration: v.duration(),
            wheelbase: v.wheelbase(),
        };
        let short = TrajectoryRef::from_parts(TrajectoryParts {
            plans: &v.segments()[..3],
            ..parts
        });
        assert_eq!(short.path_segments().len(), 3);
        assert_eq!(short.t_starts().len(), 3);
        // Late in the plan: the last of the three segments, at its end, not a panic.
        let late = short.sample(120.0);
        assert_eq!(short.segment_at(120.0), 2);
        assert_eq!(late.s, v.path_segments()[3].s_start);
        // Buckets naming segments past the end are clamped to the last segment.
        let wild = [u16::MAX; 8];
        let clamped = TrajectoryRef::from_parts(TrajectoryParts {
            buckets: &wild,
            ..parts
        });
        assert_eq!(clamped.segment_at(1.0), v.t_starts().len() - 1);
        assert!(clamped.sample(1.0).pose.x.is_finite());
    }

    #[test]
    fn a_reverse_trajectory_samples_the_body_heading_and_a_signed_speed() {
        let fwd = plan(&crate::example::SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        let rev = fwd.clone().with_gear(Gear::Reverse);
        let pi = core::f64::consts::PI;
        let mut cursor = rev.cursor();
        for i in 0..1400 {
            let t = 0.1 * f64::from(i);
            let (f, r) = (fwd.sample(t), rev.sample(t));
            assert_eq!(
                r,
                cursor.sample(t),
                "the cursor samples like the random access"
            );
            assert_eq!(r.gear, Gear::Reverse);
            assert_eq!((r.pose.x, r.pose.y, r.s), (f.pose.x, f.pose.y, f.s));
            assert_eq!(r.pose.theta, wrap_angle(f.pose.theta + pi));
            assert_eq!((r.v, r.w, r.w_dot), (-f.v, f.w, f.w_dot));
            assert_eq!((r.curvature, r.accel_long), (-f.curvature, -f.accel_long));
            assert_eq!((r.steering, r.accel_lat), (-f.steering, -f.accel_lat));
            assert!(r.v <= 0.0);
        }
        // The reverse sample is the kinematics of a car driving backwards: the position moves
        // at v along the body heading (v < 0: against it), the heading turns at w. Central
        // differences over 2 ms; 1e-5 bounds their truncation error at these accelerations
        // (|d3x/dt3| <~ 0.05 m/s^3 gives h^2/6 * 0.05 ~ 1e-8) plus the arc-length table's
        // position error (a few um over 2 ms: ~1e-3 m/s worst case, so the speed is compared
        // to 2e-3).
        let h = 1e-3;
        for i in 1..138 {
            let t = f64::from(i) + 0.37;
            let (a, r, b) = (rev.sample(t - h), rev.sample(t), rev.sample(t + h));
            let (vx, vy) = (
                (b.pose.x - a.pose.x) / (2.0 * h),
                (b.pose.y - a.pose.y) / (2.0 * h),
            );
            let (s, c) = r.pose.theta.sin_cos();
            assert!(
                (vx - r.v * c).abs() < 2e-3 && (vy - r.v * s).abs() < 2e-3,
                "t {t}"
            );
            let dtheta = wrap_angle(b.pose.theta - a.pose.theta) / (2.0 * h);
            assert!((dtheta - r.w).abs() < 2e-3, "t {t}: {dtheta} vs {}", r.w);
            // The rear-axle bicycle: tan(phi) = l w / v.
            if r.v.abs() > 0.1 {
                let phi = (rev.wheelbase() * r.w / r.v).atan();
                assert!((phi - r.steering).abs() < 1e-12, "t {t}");
            }
        }
        // The heading's (sin, cos) read off the tangent is the body heading's.
        let (r, (s, c)) = rev.view().sample_segment_with_heading(3, 40.0);
        assert!((s - r.pose.theta.sin()).abs() < 1e-15 && (c - r.pose.theta.cos()).abs() < 1e-15);
    }

    #[test]
    fn the_owned_trajectory_delegates_to_its_view() {
        let t = plan(&crate::example::SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        let v = t.view();
        assert_eq!(v.length(), t.length());
        for i in 0..2000 {
            let time = -1.0 + 0.07 * f64::from(i);
            assert_eq!(v.sample(time), t.sample(time));
            assert_eq!(v.segment_at(time), t.segment_at(time));
        }
        let mut a = [RefSample::default(); 16];
        let mut b = [RefSample::default(); 16];
        assert_eq!(v.sample_into(3.0, 0.25, &mut a), 16);
        t.sample_into(3.0, 0.25, &mut b);
        assert_eq!(a, b);
        assert_eq!(a[4], t.sample(4.0));
    }
}
