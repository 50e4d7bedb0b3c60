//! A planned trajectory: the path, the velocity profile of every segment, and its comfort
//! figures; sampled in time into the reference signals the controllers track.
//!
//! Sampling never allocates: a binary search over the segment start times, a division for the
//! piece, the arc-length table for u(s) ([`QuinticSegment::u_at_arc_length_approx`], good to
//! about 2e-7 in u, i.e. a few micrometres of position) and one evaluation of the quintic.

use crate::comfort::Comfort;
#[cfg(feature = "alloc")]
use crate::path::QuinticSegment;
#[cfg(feature = "alloc")]
use crate::profile::Motion;
use crate::profile::SpeedProfile;
#[cfg(feature = "alloc")]
use crate::reference::{Pose, RefSample};
use crate::scalar::Real;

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
    fn cast<T: Real>(&self) -> SegmentPlan<T> {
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
        }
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
            }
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

        /// The segment running at time `t` (clamped into the trajectory), by binary search.
        pub fn segment_at(&self, t: S) -> usize {
            // The bucket holding t names the segment running at its start; a bucket is at
            // most half a segment long, so the segment at t is that one or the next.
            let ts = &self.t_starts;
            if ts.is_empty() {
                return 0;
            }
            if self.buckets.is_empty() {
                // No bucket table (more segments than u16 counts): binary search.
                return ts.partition_point(|&s| s <= t).saturating_sub(1);
            }
            let x = (t * self.bucket_rate).to_f64();
            let b = if x > 0.0 {
                (x as usize).min(self.buckets.len() - 1)
            } else {
                0
            };
            let mut k = usize::from(self.buckets[b]);
            while k + 1 < ts.len() && ts[k + 1] <= t {
                k += 1;
            }
            k
        }

        /// Arc length, speed, acceleration and jerk at time `t`, s (clamped: at rest before
        /// the start and after the end). The arc length is global.
        pub fn motion(&self, t: S) -> Motion<S> {
            let k = self.segment_at(t);
            let (m, _) = self.local(k, t);
            Motion {
                s: self.path.segments()[k].s_start + m.s,
                ..m
            }
        }

        fn local(&self, k: usize, t: S) -> (Motion<S>, &QuinticSegment<S>) {
            let seg = &self.segments[k];
            let mut m = seg.profile.at(t - seg.t_start);
            let curve = &self.path.segments()[k].curve;
            m.s = m.s.clamp(S::zero(), curve.length());
            let inside = t > S::zero() && t < self.duration;
            if !inside {
                // Outside the trajectory (or exactly at its ends) the vehicle is at rest.
                m.v = S::zero();
                m.a = S::zero();
                m.jerk = S::zero();
            }
            (m, curve)
        }

        /// The reference signals at time `t`, s. Before the start and after the end the
        /// reference stands at the first or last pose, at rest. Never allocates.
        pub fn sample(&self, t: S) -> RefSample<S> {
            if self.segments.is_empty() {
                return RefSample::default();
            }
            let k = self.segment_at(t);
            let (m, curve) = self.local(k, t);
            let u = curve.u_at_arc_length_approx(m.s);
            let p = curve.eval(u);
            let k_ds = p.dcurvature_ds;
            RefSample {
                t,
                s: self.path.segments()[k].s_start + m.s,
                pose: Pose::new(p.x, p.y, p.theta),
                v: m.v,
                w: m.v * p.curvature,
                curvature: p.curvature,
                accel_long: m.a,
                accel_lat: p.curvature * m.v * m.v,
                // d/dt (v k(s)) = a k + v^2 dk/ds.
                w_dot: m.a * p.curvature + m.v * m.v * k_ds,
                steering: (self.wheelbase * p.curvature).atan(),
            }
        }

        /// Fills `out[i]` with the sample at `t0 + i * dt` (s) and returns how many it wrote
        /// (all of `out`). Never allocates.
        pub fn sample_into(&self, t0: S, dt: S, out: &mut [RefSample<S>]) -> usize {
            for (i, o) in out.iter_mut().enumerate() {
                *o = self.sample(t0 + S::from_f64(i as f64) * dt);
            }
            out.len()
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
                traj: self,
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

    /// Iterator over a trajectory sampled at a fixed period ([`Trajectory::samples`]).
    #[derive(Clone, Debug)]
    pub struct Samples<'a, S> {
        traj: &'a Trajectory<S>,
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
                self.traj.duration
            } else {
                S::from_f64(self.next as f64) * self.dt
            };
            self.next += 1;
            Some(self.traj.sample(t))
        }

        fn size_hint(&self) -> (usize, Option<usize>) {
            let n = (self.last + 1).saturating_sub(self.next);
            (n, Some(n))
        }
    }

    impl<S: Real> ExactSizeIterator for Samples<'_, S> {}
}
