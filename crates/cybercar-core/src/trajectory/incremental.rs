//! An incremental reference: a trajectory sampled at a fixed period, stepping the profile piece
//! forward by finite differences and carrying the path heading from an exact anchor, with the
//! random-access sample ([`TrajectoryRef::sample`]) as the reference it is checked against.

use super::TrajectoryRef;
use crate::angle::Headings;
use crate::path::QuinticSegment;
use crate::profile::Motion;
use crate::reference::{ControlSample, Gear, Pose};
use crate::scalar::Real;

/// Longest stretch of the trajectory one block of forward differences covers, s: the path
/// heading turns by |w| times this within a block (below [`CARRY_TURN`] rad for |w| up to
/// 0.97 rad/s; a sharper turn takes atan2).
const BLOCK_S: f64 = 0.064;
/// Most steps in one block: the forward-differenced arc length gathers at most one rounding of
/// its increment a step (~1e-17 m for a 1 kHz step of a few mm), and the anchor's exact value
/// adds one more rounding.
const MAX_BLOCK_STEPS: u64 = 64;
/// Largest turn between a block's anchor and a step, as its sine, that the heading is carried
/// across (the arcsine series below is then exact to below 1e-19 rad).
const CARRY_TURN: f64 = 1.0 / 16.0;
/// Within this of +-pi (rad) the heading comes from atan2: both sides of the cut are the same
/// direction, and atan2's choice is the one the random-access sample makes.
const BRANCH_CUT_MARGIN: f64 = 1e-6;

/// Samples a [`TrajectoryRef`] at the steps t_k = k dt of a fixed period dt (a control loop),
/// stepping forward instead of evaluating from scratch.
///
/// The steps fall into blocks: a block starts at every multiple of the block length (64 steps,
/// fewer for periods above 1 ms, so that a block spans at most 64 ms) and at the first step of
/// every profile piece and segment. At a block's first step (its anchor) the sample is the
/// random-access one, bit for bit, and so is every step at rest (before the start, after the
/// end) or past its segment's profile (a pause before the next segment starts). Inside a block:
///
/// - the profile piece (a cubic in time) is stepped by its forward differences: the arc length,
///   speed and acceleration move on by increments accumulated from the anchor (so the rounding
///   that gathers is that of the small increments, not of the whole arc length);
/// - the path heading is the anchor's (from atan2) plus the turn from the anchor's unit tangent
///   to the step's, by the arcsine series of their cross product: one rounding, no atan2.
///   A turn above 1/16 rad, a heading within 1e-6 rad of +-pi or a scalar coarser than f64 takes
///   atan2 as the random-access sample does;
/// - the arc-length inverse u(s), the quintic and its derivatives are evaluated as in the
///   random-access sample, at the stepped arc length.
///
/// The sample at step k is a function of k alone (the trajectory and dt fixed), whatever steps
/// were asked for before: a jump forward steps through the block, a jump backward starts from
/// the block's anchor. It differs from the random-access sample by roundings only, measured
/// below 1e-13 m and 1e-14 rad over the longest built-in scenario (the tests check 1e-12). It
/// never allocates and never panics.
///
/// ```
/// # #[cfg(feature = "alloc")] {
/// use cybercar_core::{example::SOLEA_NUNES_2006, planner::{plan, PlannerConfig}};
///
/// let traj = plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
/// let mut inc = traj.view().incremental(1e-3);
/// for k in 0..5000 {
///     let (c, _) = inc.control_sample(k);
///     let r = traj.sample(k as f64 * 1e-3);
///     assert!((c.pose.x - r.pose.x).abs() < 1e-12 && (c.pose.theta - r.pose.theta).abs() < 1e-12);
/// }
/// # }
/// ```
#[derive(Clone, Copy, Debug)]
pub struct IncrementalReference<'a, S> {
    traj: TrajectoryRef<'a, S>,
    /// The period, s.
    dt: S,
    /// Steps per block (at least 1).
    block_steps: u64,
    /// The step the state below describes (`None`: none yet).
    k: Option<u64>,
    /// The last step of the current block.
    block_end: u64,
    /// The current block's anchor.
    anchor: Anchor<S>,
    /// The motion's increments since the anchor: arc length, speed and acceleration.
    delta: (S, S, S),
    /// The forward differences: of the arc length (first and second), of the speed (first).
    diffs: (S, S, S),
    /// The constant ones: the arc length's third, the speed's second and the acceleration's
    /// first difference.
    steady: (S, S, S),
    /// The anchor's path tangent in the direction of travel (angle, rad, and its (sin, cos)),
    /// once the block needed it: what the block's headings are carried from.
    anchor_heading: Option<(S, (S, S))>,
    /// Whether some segment is driven in reverse (otherwise every step is forward, with no
    /// need to find its segment).
    reverses: bool,
}

/// The exact state at a block's first step.
#[derive(Clone, Copy, Debug, Default)]
struct Anchor<S> {
    /// The anchor step.
    k: u64,
    /// Its segment.
    seg: usize,
    /// Whether the block is stepped (inside the trajectory): otherwise every step of it is the
    /// random-access sample (at rest at the ends).
    moving: bool,
    /// The profile's motion at the anchor, before the arc length is clamped to the curve.
    motion: Motion<S>,
}

/// What identifies the stretch of the trajectory a step is on: segment, profile piece and
/// whether it is stepped (inside the trajectory and inside its segment's profile; at rest or
/// held otherwise). It only grows with the time.
type Stretch = (usize, usize, bool);

impl<'a, S: Real> IncrementalReference<'a, S> {
    /// Steps of period `dt` (s) along `traj`; a `dt` that is not positive and finite samples
    /// every step at random access (the same numbers as [`TrajectoryRef::sample`]).
    pub fn new(traj: TrajectoryRef<'a, S>, dt: S) -> Self {
        let d = dt.to_f64();
        let block_steps = if d > 0.0 && d.is_finite() {
            ((BLOCK_S / d) as u64).clamp(1, MAX_BLOCK_STEPS)
        } else {
            1
        };
        IncrementalReference {
            traj,
            dt,
            block_steps,
            k: None,
            block_end: 0,
            anchor: Anchor::default(),
            delta: (S::zero(), S::zero(), S::zero()),
            diffs: (S::zero(), S::zero(), S::zero()),
            steady: (S::zero(), S::zero(), S::zero()),
            anchor_heading: None,
            reverses: traj.plans.iter().any(|p| p.gear.is_reverse()),
        }
    }

    /// The trajectory this samples.
    pub const fn trajectory(&self) -> &TrajectoryRef<'a, S> {
        &self.traj
    }

    /// The period, s.
    pub fn period(&self) -> S {
        self.dt
    }

    /// Steps per block (between exact anchors).
    pub const fn block_steps(&self) -> u64 {
        self.block_steps
    }

    /// The time of step `k`, s: k dt.
    #[inline]
    pub fn time(&self, k: u64) -> S {
        S::from_f64(k as f64) * self.dt
    }

    /// Arc length (global), speed, acceleration and jerk at step `k` (signed: negative speed in
    /// reverse): the same bits as the `s`, `v` and `accel_long` of
    /// [`control_sample`](Self::control_sample)`(k)`.
    #[inline]
    pub fn motion(&mut self, k: u64) -> Motion<S> {
        self.seek(k);
        match self.local() {
            Some((m, _, s0)) if self.gear().is_reverse() => Motion {
                s: s0 + m.s,
                v: -m.v,
                a: -m.a,
                jerk: -m.jerk,
            },
            Some((m, _, s0)) => Motion { s: s0 + m.s, ..m },
            None => Motion::default(),
        }
    }

    /// The sample at step `k` without the steering angle, and (sin, cos) of its heading from the
    /// unit tangent: what [`TrajectoryCursor::sample_for_control`](super::TrajectoryCursor::sample_for_control)
    /// returns at t = k dt, to roundings.
    // Forced: out of line the sample is returned through memory and copied again by the caller
    // (measured with callgrind on solea-c).
    #[inline(always)]
    pub fn control_sample(&mut self, k: u64) -> (ControlSample<S>, (S, S)) {
        self.seek(k);
        let t = self.time(k);
        if !self.anchor.moving || k == self.anchor.k {
            let (sample, tangent) = self
                .traj
                .control_sample_and_tangent_segment(self.anchor.seg, t);
            if self.anchor.moving {
                self.anchor_heading = Some(tangent);
            }
            return sample;
        }
        let Some((m, curve, s0)) = self.local() else {
            return (ControlSample::default(), (S::zero(), S::one()));
        };
        let from = match self.anchor_heading {
            Some(a) => a,
            None => {
                let a = self.anchor_heading_now();
                self.anchor_heading = Some(a);
                a
            }
        };
        // Carried in a scalar that resolves 1 + 1e-12 (f64): f32 and fixed point would round
        // the turn by more than their atan2's own error.
        let carry = S::from_f64(1.0 + 1e-12) > S::one();
        control_sample_and_tangent_at(t, m, curve, s0, self.gear(), |to| {
            if carry {
                turned_heading(from.0, from.1, to)
            } else {
                None
            }
        })
        .0
    }

    /// The gear at step `k`.
    #[inline]
    pub fn gear_at(&mut self, k: u64) -> Gear {
        if !self.reverses {
            return Gear::Forward;
        }
        self.seek(k);
        self.gear()
    }

    /// The gear of the current block's segment.
    #[inline]
    fn gear(&self) -> Gear {
        self.traj
            .plans
            .get(self.anchor.seg)
            .map_or(Gear::Forward, |p| p.gear)
    }

    /// The anchor's path tangent (angle from atan2, rad, and its (sin, cos)), as the
    /// random-access sample has it.
    #[inline(never)]
    fn anchor_heading_now(&self) -> (S, (S, S)) {
        self.traj
            .control_sample_and_tangent_segment(self.anchor.seg, self.time(self.anchor.k))
            .1
    }

    /// The segment-local motion at the current step (arc length clamped to the curve, at rest
    /// outside the trajectory), its curve and its start arc length, as `TrajectoryRef::local`
    /// gives them.
    #[inline(always)]
    fn local(&self) -> Option<(Motion<S>, &'a QuinticSegment<S>, S)> {
        if !self.anchor.moving {
            let k = self.k.unwrap_or(0);
            return self.traj.local(self.anchor.seg, self.time(k));
        }
        let placed = self.traj.segments.get(self.anchor.seg)?;
        let a = &self.anchor.motion;
        let (ds, dv, da) = self.delta;
        let curve = &placed.curve;
        let m = Motion {
            s: (a.s + ds).clamp(S::zero(), curve.length()),
            v: a.v + dv,
            a: a.a + da,
            jerk: a.jerk,
        };
        Some((m, curve, placed.s_start))
    }

    /// Moves the state to step `k`: one forward difference for the next step of the block,
    /// several for a jump inside it, the block's anchor and then forward otherwise.
    #[inline(always)]
    fn seek(&mut self, k: u64) {
        match self.k {
            Some(j) if j == k => return,
            Some(j) if j < k && k <= self.block_end => {
                for _ in j..k {
                    self.advance();
                }
                self.k = Some(k);
                return;
            }
            _ => {}
        }
        self.start_block(k);
    }

    /// One forward difference of the profile's cubic.
    #[inline]
    fn advance(&mut self) {
        let (ds, dv, da) = &mut self.delta;
        let (d1, d2, dv1) = &mut self.diffs;
        let (d3, dv2, da1) = self.steady;
        *ds += *d1;
        *d1 += *d2;
        *d2 += d3;
        *dv += *dv1;
        *dv1 += dv2;
        *da += da1;
    }

    /// Starts the block holding step `k` at its anchor and steps forward to `k`.
    #[inline(never)]
    fn start_block(&mut self, k: u64) {
        let stretch = self.stretch(k);
        let grid = k - k % self.block_steps;
        // The anchor: the grid step, or the first step of k's stretch after it (the stretches
        // only grow with the time, so a binary search finds it).
        let first = if self.stretch(grid) == stretch {
            grid
        } else {
            let (mut lo, mut hi) = (grid, k); // stretch(lo) differs, stretch(hi) equals
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if self.stretch(mid) == stretch {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            hi
        };
        // The block's last step: the grid's end, or the last step of the stretch before it.
        let grid_end = grid.saturating_add(self.block_steps - 1);
        let last = if self.stretch(grid_end) == stretch {
            grid_end
        } else {
            let (mut lo, mut hi) = (k, grid_end); // stretch(lo) equals, stretch(hi) differs
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if self.stretch(mid) == stretch {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
        let (seg, piece, moving) = stretch;
        let motion = self.piece_motion(seg, piece, self.time(first));
        self.anchor = Anchor {
            k: first,
            seg,
            moving,
            motion,
        };
        self.block_end = last;
        self.anchor_heading = None;
        let zero = S::zero();
        self.delta = (zero, zero, zero);
        let h = self.dt;
        let (a, j) = (motion.a, motion.jerk);
        let (h2, half) = (h * h, S::from_f64(0.5));
        let h3 = h2 * h;
        let sixth = S::one() / S::from_f64(6.0);
        self.diffs = (
            motion.v * h + a * h2 * half + j * h3 * sixth,
            a * h2 + j * h3,
            a * h + j * h2 * half,
        );
        self.steady = (j * h3, j * h2, j * h);
        self.k = Some(first);
        for _ in first..k {
            self.advance();
        }
        self.k = Some(k);
    }

    /// The stretch of step `k`.
    fn stretch(&self, k: u64) -> Stretch {
        let t = self.time(k);
        let seg = self.traj.segment_at(t);
        // A time past its segment's profile (a pause before the next segment starts) is held
        // at the profile's end by the random-access sample: not stepped.
        let (piece, within) = match self.traj.plans.get(seg) {
            Some(plan) => {
                let local = t - plan.t_start;
                (plan.profile.piece_at(local).0, local <= plan.duration())
            }
            None => (0, false),
        };
        let d = self.dt.to_f64();
        let moving = within && t > S::zero() && t < self.traj.duration && d > 0.0 && d.is_finite();
        (seg, piece, moving)
    }

    /// The profile's motion of segment `seg` at time `t` on piece `piece` (before the clamp of
    /// the arc length to the curve): what `TrajectoryRef::local` evaluates.
    fn piece_motion(&self, seg: usize, piece: usize, t: S) -> Motion<S> {
        let Some(plan) = self.traj.plans.get(seg) else {
            return Motion::default();
        };
        let (j, tau) = plan.profile.piece_at(t - plan.t_start);
        // The anchor's piece is `piece` (the stretch was found the same way).
        let j = if j == piece { j } else { piece };
        plan.profile
            .pieces
            .get(j)
            .map_or_else(Motion::default, |p| p.at(tau))
    }
}

/// A path tangent: its angle, rad, and (sin, cos).
pub(super) type Tangent<S> = (S, (S, S));

/// A control sample, (sin, cos) of its heading, and the path tangent there.
pub(super) type SampleAndTangent<S> = ((ControlSample<S>, (S, S)), Tangent<S>);

/// The control sample at `t` s from the segment-local motion `m` on `curve` (starting at arc
/// length `s0`, m) in `gear`, the heading angle from `carried` (`None`: atan2 of the tangent),
/// with the path tangent there: its angle (rad) and (sin, cos), in the direction of travel. The
/// one assembly of [`TrajectoryRef`]'s samples and the incremental ones. Forward the tangent is
/// the sample's heading; in reverse the body's heading is the tangent's plus pi, and the tangent
/// is what a nearby step's heading is carried from.
#[inline(always)]
pub(super) fn control_sample_and_tangent_at<S: Real>(
    t: S,
    m: Motion<S>,
    curve: &QuinticSegment<S>,
    s0: S,
    gear: Gear,
    carried: impl FnOnce((S, S)) -> Option<S>,
) -> SampleAndTangent<S> {
    let u = curve.u_at_arc_length_approx(m.s);
    let (p, heading) = curve.eval_with_heading_from(u, carried);
    let tangent = (p.theta, heading);
    if gear.is_reverse() {
        // The body faces against the travel: its heading's (sin, cos) is the tangent's negated.
        return (
            (
                super::reverse_sample(t, s0 + m.s, &m, &p),
                (-heading.0, -heading.1),
            ),
            tangent,
        );
    }
    let k_ds = p.dcurvature_ds;
    let sample = ControlSample {
        t,
        s: s0 + m.s,
        pose: Pose::new(p.x, p.y, p.theta),
        v: m.v,
        w: m.v * p.curvature,
        curvature: p.curvature,
        accel_long: m.a,
        accel_lat: p.curvature * m.v * m.v,
        // d/dt (v k(s)) = a k + v^2 dk/ds.
        w_dot: m.a * p.curvature + m.v * m.v * k_ds,
        gear: Gear::Forward,
    };
    ((sample, heading), tangent)
}

/// The heading angle (rad, in (-pi, pi)) of the unit tangent `to` = (sin, cos) from the angle
/// `from` of the unit tangent `from_trig`: `from` plus the turn between them, whose sine is
/// their cross product, by the arcsine series to x^13 (its remainder, 0.014 x^15, is below
/// 5e-20 rad at [`CARRY_TURN`]). `None` past that turn, for a turn of more than a right angle,
/// or near the +-pi cut.
#[inline]
fn turned_heading<S: Real>(from: S, from_trig: (S, S), to: (S, S)) -> Option<S> {
    let (x, cos_turn) = Headings {
        desired: from_trig,
        actual: to,
    }
    .difference();
    // False for a NaN as well.
    if !(cos_turn > S::zero() && x.abs() <= S::from_f64(CARRY_TURN)) {
        return None;
    }
    let f = S::from_f64;
    let x2 = x * x;
    // asin x = x (1 + x^2/6 + 3 x^4/40 + 5 x^6/112 + 35 x^8/1152 + 63 x^10/2816 + 231 x^12/13312).
    let series = f(231.0 / 13312.0);
    let series = series * x2 + f(63.0 / 2816.0);
    let series = series * x2 + f(35.0 / 1152.0);
    let series = series * x2 + f(5.0 / 112.0);
    let series = series * x2 + f(3.0 / 40.0);
    let series = series * x2 + f(1.0 / 6.0);
    let turn = x + x * (x2 * series);
    let theta = from + turn;
    (theta.abs() < S::pi() - f(BRANCH_CUT_MARGIN)).then_some(theta)
}

#[cfg(all(test, feature = "alloc"))]
mod tests {
    use super::*;
    use crate::example::SOLEA_NUNES_2006;
    use crate::planner::{plan, PlannerConfig};

    /// Largest |incremental - random access| over every step of `traj` at `dt`, plus 100 steps
    /// at rest past the end: (position and arc length, m; heading, rad; speed, m/s).
    fn drift(traj: &crate::trajectory::Trajectory<f64>, dt: f64) -> (f64, f64, f64) {
        // The heading's (sin, cos) against sin_cos of its angle: the ulp or two of a unit tangent.
        drift_within(traj, dt, 1e-15)
    }

    /// [`drift`], with `trig_tol` the bound of the heading's (sin, cos) against sin_cos of its
    /// angle.
    fn drift_within(
        traj: &crate::trajectory::Trajectory<f64>,
        dt: f64,
        trig_tol: f64,
    ) -> (f64, f64, f64) {
        let view = traj.view();
        let mut inc = view.incremental(dt);
        let n = (traj.duration() / dt) as u64 + 100;
        let (mut dm, mut dr, mut dv) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..n {
            let (c, (sn, cs)) = inc.control_sample(k);
            let r = traj.sample(k as f64 * dt);
            assert_eq!(c.t, r.t);
            dm = dm
                .max((c.pose.x - r.pose.x).abs())
                .max((c.pose.y - r.pose.y).abs())
                .max((c.s - r.s).abs());
            dr = dr.max((c.pose.theta - r.pose.theta).abs());
            dv = dv
                .max((c.v - r.v).abs())
                .max((c.accel_long - r.accel_long).abs());
            let (rs, rc) = c.pose.theta.sin_cos();
            assert!(
                (sn - rs).abs() < trig_tol && (cs - rc).abs() < trig_tol,
                "step {k}: {sn:e} {rs:e} {cs:e} {rc:e}"
            );
            let m = inc.motion(k);
            assert_eq!((m.s, m.v, m.a), (c.s, c.v, c.accel_long));
        }
        (dm, dr, dv)
    }

    #[test]
    fn drift_from_the_random_access_sample_stays_below_1e_12() {
        let traj = plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        for dt in [1e-3, 1e-2, 0.0137] {
            let (m, r, v) = drift(&traj, dt);
            std::println!("dt {dt} s: drift {m:e} m, {r:e} rad, {v:e} m/s");
            // The bound of the incremental reference's contract (1e-12 m and rad); the speed and
            // acceleration drift alike (m/s, m/s^2).
            assert!(
                m < 1e-12 && r < 1e-12 && v < 1e-12,
                "dt {dt}: {m:e} m {r:e} rad {v:e}"
            );
        }
    }

    #[test]
    fn a_step_is_a_function_of_its_index_alone() {
        let traj = plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        let view = traj.view();
        let mut seq = view.incremental(1e-3);
        let all: alloc::vec::Vec<_> = (0..20_000).map(|k| seq.control_sample(k)).collect();
        // Every seventh step, then backwards, then at random: the same bits.
        let mut jumpy = view.incremental(1e-3);
        for k in (0..20_000).step_by(7) {
            assert_eq!(jumpy.control_sample(k), all[k as usize]);
        }
        for k in (0..20_000).rev().step_by(13) {
            assert_eq!(jumpy.control_sample(k), all[k as usize]);
        }
        let mut x = 12345u64;
        for _ in 0..2000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let k = (x >> 33) % 20_000;
            assert_eq!(jumpy.motion(k).v, all[k as usize].0.v);
            assert_eq!(jumpy.control_sample(k), all[k as usize]);
        }
    }

    #[test]
    fn anchors_are_the_random_access_sample_bit_for_bit() {
        let traj = plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        let view = traj.view();
        let mut inc = view.incremental(1e-3);
        let mut cursor = view.cursor();
        assert_eq!(inc.block_steps(), 64);
        for k in (0..200_000u64).step_by(64) {
            let t = k as f64 * 1e-3;
            assert_eq!(inc.control_sample(k), cursor.sample_for_control(t));
        }
        // A period that is not positive: every step at random access.
        let mut bad = view.incremental(-1.0);
        assert_eq!(
            bad.control_sample(3),
            view.cursor().sample_for_control(-3.0)
        );
        let mut nan = view.incremental(f64::NAN);
        assert!(nan.control_sample(5).0.pose.x.is_finite());
    }

    #[test]
    fn a_pause_between_segments_is_held_not_stepped() {
        use crate::trajectory::{SegmentPlan, TrajectoryParts};
        let traj = plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        let v = traj.view();
        // Every segment after the first starts 1.5 s later than planned: the vehicle stands at
        // each waypoint for 1.5 s (no bucket table: the binary search).
        let pause = 1.5;
        let plans: alloc::vec::Vec<SegmentPlan<f64>> = v
            .segments()
            .iter()
            .enumerate()
            .map(|(i, p)| SegmentPlan {
                t_start: p.t_start + pause * i as f64,
                ..*p
            })
            .collect();
        let t_starts: alloc::vec::Vec<f64> = plans.iter().map(|p| p.t_start).collect();
        let n = plans.len() as f64;
        let paused = TrajectoryRef::from_parts(TrajectoryParts {
            segments: v.path_segments(),
            plans: &plans,
            t_starts: &t_starts,
            buckets: &[],
            bucket_rate: 0.0,
            duration: v.duration() + pause * (n - 1.0),
            wheelbase: v.wheelbase(),
        });
        let mut inc = paused.incremental(1e-3);
        let steps = (paused.duration() / 1e-3) as u64 + 10;
        let mut held = 0;
        for k in 0..steps {
            let (c, _) = inc.control_sample(k);
            let r = paused.sample(k as f64 * 1e-3);
            // The contract's 1e-12 m, rad and m/s.
            assert!((c.pose.x - r.pose.x).abs() < 1e-12, "step {k}");
            assert!((c.pose.theta - r.pose.theta).abs() < 1e-12, "step {k}");
            assert!(
                (c.v - r.v).abs() < 1e-12 && (c.s - r.s).abs() < 1e-12,
                "step {k}"
            );
            let t = k as f64 * 1e-3;
            let seg = paused.segment_at(t);
            if t - plans[seg].t_start > plans[seg].duration() && t < paused.duration() {
                // In a pause: the random-access sample (the profile's end), bit for bit.
                assert_eq!(c, r.control(), "step {k}");
                held += 1;
            }
        }
        // 1.5 s (1500 steps, one either way at the ends) at each of the 14 inner waypoints.
        assert!((14 * 1499..=14 * 1501).contains(&held), "{held} steps held");
    }

    #[test]
    fn a_reverse_block_carries_its_headings_from_the_anchor_tangent() {
        let fwd = plan(&SOLEA_NUNES_2006, &PlannerConfig::default()).unwrap();
        let rev = fwd.with_gear(Gear::Reverse);
        // The body faces against the travel, yet the drift contract holds. The body's angle,
        // the tangent's plus pi, rounds at a magnitude up to 2 pi (ulp 8.9e-16) before its wrap,
        // on top of the carried tangent angle's few ulps: its sin_cos then meets the negated unit
        // tangent within two ulps of 2 pi.
        let (dm, dr, dv) = drift_within(&rev, 1e-3, 1.8e-15);
        assert!(
            dm < 1e-12 && dr < 1e-12 && dv < 1e-12,
            "{dm:e} {dr:e} {dv:e}"
        );
        let view = rev.view();
        let mut inc = view.incremental(1e-3);
        let pi = core::f64::consts::PI;
        let mut checked = 0;
        for k in 1..20_000u64 {
            inc.control_sample(k);
            if k == inc.anchor.k {
                continue;
            }
            // Inside a block: the anchor holds the travel tangent (the body heading minus pi),
            // which the step's tangent is a small turn away from (so no atan2 is needed).
            let (angle, (sn, cs)) = inc.anchor_heading.expect("a moving block's anchor");
            let body = rev.sample(inc.anchor.k as f64 * 1e-3).pose.theta;
            let (bs, bc) = body.sin_cos();
            // Unit-vector roundings of the tangent against sin_cos, a few ulps.
            assert!(
                (sn + bs).abs() < 1e-15 && (cs + bc).abs() < 1e-15,
                "step {k}"
            );
            let turned = crate::angle::wrap_angle(body - pi - angle);
            assert!(turned.abs() < 1e-14, "step {k}: {turned:e}");
            checked += 1;
        }
        assert!(checked > 19_000, "{checked} steps inside blocks");
    }

    #[test]
    fn the_carried_turn_matches_atan2() {
        for i in 0..2000 {
            let a = -3.0 + 0.003 * f64::from(i);
            let b = a + 0.06 * (f64::from(i) * 0.37).sin();
            let got = turned_heading(a, a.sin_cos(), b.sin_cos());
            match got {
                // A couple of ulps of the angle (the inputs are rounded unit vectors).
                Some(t) => assert!((t - b).abs() < 4e-16 * (1.0 + b.abs()), "{a} {b}"),
                None => assert!((b - a).abs() > 0.0625 || b.abs() > core::f64::consts::PI - 1e-6),
            }
        }
        assert_eq!(turned_heading(0.0, (0.0, 1.0), (f64::NAN, 1.0)), None);
    }
}
