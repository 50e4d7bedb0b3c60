//! A closest-point tracker confined to the leg of the route the reference is on.
//!
//! A route with cusps doubles back on itself: the reverse leg runs over (or beside) the forward
//! one, so a search of the whole path can find a point of the wrong leg. [`LegTracker`] searches
//! only the segments of the current leg ([`cybercar_core::trajectory::Leg`]: the stretch between
//! two rests) and moves to the next leg when the reference time reaches its start, with a search
//! of that leg from the point it tracks. A trajectory of one leg is tracked over the whole path,
//! exactly as [`ClosestPointTracker`] alone tracks it.

use cybercar_core::path::{ClosestPointTracker, PathSegment, Projection};
use cybercar_core::trajectory::{Leg, Trajectory};
use cybercar_core::PathPoint;

/// A closest-point tracker on the current leg of a trajectory. Allocation-free.
#[derive(Clone, Debug)]
pub struct LegTracker<'p> {
    segments: &'p [PathSegment<f64>],
    legs: &'p [Leg],
    leg: usize,
    tracker: ClosestPointTracker<'p, f64>,
}

impl<'p> LegTracker<'p> {
    /// A tracker on the first leg of `trajectory`, started by a search of that leg from (x, y) m.
    pub fn new(trajectory: &'p Trajectory<f64>, x: f64, y: f64) -> Self {
        let segments = trajectory.path().segments();
        let legs = trajectory.legs();
        let mut tracker = ClosestPointTracker::from_segments(leg_segments(segments, legs, 0));
        tracker.relocate(x, y);
        LegTracker {
            segments,
            legs,
            leg: 0,
            tracker,
        }
    }

    /// The closest point to (x, y) m on the leg running at `t` s (searched near the last match;
    /// on entering a new leg, searched over that leg).
    #[inline]
    pub fn update(&mut self, t: f64, x: f64, y: f64) -> PathPoint<f64> {
        if self
            .legs
            .get(self.leg + 1)
            .is_some_and(|next| t >= next.t_start_s)
        {
            self.enter(t, x, y);
        }
        self.tracker.update(x, y)
    }

    /// Moves to the last leg started by `t` s and searches it from (x, y) m.
    #[cold]
    fn enter(&mut self, t: f64, x: f64, y: f64) {
        while self
            .legs
            .get(self.leg + 1)
            .is_some_and(|next| t >= next.t_start_s)
        {
            self.leg += 1;
        }
        self.tracker =
            ClosestPointTracker::from_segments(leg_segments(self.segments, self.legs, self.leg));
        self.tracker.relocate(x, y);
    }

    /// The last projection (signed offset, heading, segment of the leg and u there).
    pub fn last(&self) -> &Projection<f64> {
        self.tracker.last()
    }

    /// The arc length where the current leg ends, m (the path's end for a trajectory of one leg).
    pub fn leg_end_s(&self) -> f64 {
        leg_segments(self.segments, self.legs, self.leg)
            .last()
            .map_or(0.0, |p| p.s_start + p.curve.length())
    }
}

/// The segments of leg `leg` (all of them when the legs do not name a valid range).
fn leg_segments<'p>(
    segments: &'p [PathSegment<f64>],
    legs: &[Leg],
    leg: usize,
) -> &'p [PathSegment<f64>] {
    legs.get(leg)
        .and_then(|l| segments.get(l.from..l.to))
        .filter(|s| !s.is_empty())
        .unwrap_or(segments)
}
