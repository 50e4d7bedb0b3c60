//! The velocity profile of one path segment: C1-joined pieces of equal duration, five of them in
//! the paper's profile (Solea & Nunes 2006, Eq. 10), up to [`MAX_PIECES`] in general.
//!
//! Piece j (j = 0..n-1, n pieces) runs for tau in [0, h], h = T / n, with
//! v_j(tau) = a1j + 2 a2j tau + 3 a3j tau^2 and s_j(tau) = a0j + a1j tau + a2j tau^2 + a3j tau^3.
//!
//! # Design (the paper's coefficient reference \[3\] is not reproduced)
//! The five pieces have equal duration h. The acceleration dv/dt is then continuous and piecewise
//! linear with knot values 0 = a_0, a_1, ..., a_4, a_5 = 0 (zero at both ends, so segments join
//! C1 whatever their end speeds, and the vehicle leaves and reaches rest smoothly). The end speeds
//! v0, v1, the duration T and the length s fix two linear constraints on (a_1..a_4):
//!
//! - speed: h (a_1 + a_2 + a_3 + a_4) = v1 - v0,
//! - distance: v0 T + h^2 (4 a_1 + 3 a_2 + 2 a_3 + a_4) = s.
//!
//! Of all such profiles the one chosen minimises the integral of (dv/dt)^2, i.e. the r.m.s.
//! longitudinal acceleration awx of the segment: a = K b with
//! b = ((v1 - v0) / h, (s - v0 T) / h^2) and the constant 4 x 2 matrix K below (the Lagrange
//! solution of the quadratic program; integral of a^2 = (h / 6) a^T M a with M tridiagonal
//! (4 on the diagonal, 1 beside it)). The profile is C1 inside the segment by construction; v >= 0
//! is checked ([`SpeedProfile::min_speed`]) and the planner lowers an end speed when it fails
//! (Table 2, step b1).
//!
//! # A given first knot ([`SpeedProfile::with_start_accel`])
//! A vehicle already accelerating at a_0 != 0 (a moving start) keeps the five pieces and the end
//! knot a_5 = 0, and the two constraints gain a_0's share: h (a_0 / 2 + a_1 + .. + a_4) = v1 - v0
//! and v0 T + h^2 (7/3 a_0 + 4 a_1 + 3 a_2 + 2 a_3 + a_4) = s. The integral of (dv/dt)^2 gains
//! (h / 6) (2 a_0^2 + 2 a_0 a_1); the Lagrange solution is a = K b + a_0 G with the same K and
//! b and the constant G = (-61/105, -2/105, -11/210, 16/105) (the sums check: sum G = -1/2,
//! 4 G_1 + 3 G_2 + 2 G_3 + G_4 = -7/3). With a_0 = 0 it is [`SpeedProfile::new`].
//!
//! # More pieces ([`SpeedProfile::from_knots`])
//! A richer profile keeps the same form: n <= [`MAX_PIECES`] pieces of equal duration h = T / n,
//! the acceleration continuous and piecewise linear in time, given by its n + 1 knot values
//! (which need not be zero at the segment ends: a neighbour that starts with the same
//! acceleration and speed joins C1). The storage is a fixed-capacity array (the type stays
//! `Copy` and never allocates); pieces past [`SpeedProfile::piece_count`] are zero and unused.
//! Equal durations keep the sampler's piece lookup one multiplication and one
//! [`Real::floor_index`].

use crate::scalar::Real;

/// Number of pieces per segment of the paper's profile (Eq. 10, [`SpeedProfile::new`]).
pub const PIECES: usize = 5;

/// Largest number of pieces a [`SpeedProfile`] holds (its fixed capacity; 30 so that the
/// knot arrays, 31 long, stay within serde's array support).
pub const MAX_PIECES: usize = 30;

/// Why [`SpeedProfile::from_knots`] refused its input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProfileError {
    /// The knot list must hold n + 1 values for 1 <= n <= [`MAX_PIECES`] pieces.
    PieceCount {
        /// How many knot values were given.
        knots: usize,
    },
    /// The duration must be finite and > 0, s.
    Duration,
}

impl core::fmt::Display for ProfileError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            ProfileError::PieceCount { knots } => write!(
                f,
                "speed profile: {knots} knot accelerations given, need 2 to {}",
                MAX_PIECES + 1
            ),
            ProfileError::Duration => {
                write!(f, "speed profile: the duration must be finite and positive")
            }
        }
    }
}

impl core::error::Error for ProfileError {}

/// K of the module docs: a_i = K[i][0] b_0 + K[i][1] b_1 (exact fractions).
const K: [[f64; 2]; 4] = [
    [-18.0 / 35.0, 8.0 / 25.0],
    [4.0 / 35.0, 1.0 / 25.0],
    [11.0 / 35.0, -1.0 / 25.0],
    [38.0 / 35.0, -8.0 / 25.0],
];

/// G of the module docs: the knots' response to a first knot a_0 (exact fractions).
const G: [f64; 4] = [-61.0 / 105.0, -2.0 / 105.0, -11.0 / 210.0, 16.0 / 105.0];

/// The integral of (dv/dt)^2 of [`SpeedProfile::new`] as a quadratic form in
/// b = ((v1 - v0) / h, (s - v0 T) / h^2): (h / 6) b^T P b with P = K^T M K (M of the module
/// docs). The planner's waypoint-speed solve uses it.
pub fn accel_square_form() -> [[f64; 2]; 2] {
    let m = |i: usize, j: usize| -> f64 {
        if i == j {
            4.0
        } else if i.abs_diff(j) == 1 {
            1.0
        } else {
            0.0
        }
    };
    let mut p = [[0.0; 2]; 2];
    for (r, row) in p.iter_mut().enumerate() {
        for (c, out) in row.iter_mut().enumerate() {
            let mut acc = 0.0;
            for (i, ki) in K.iter().enumerate() {
                for (j, kj) in K.iter().enumerate() {
                    acc += ki[r] * m(i, j) * kj[c];
                }
            }
            *out = acc;
        }
    }
    p
}

/// One piece of Eq. 10 in its own time tau in [0, h]: s = a0 + a1 tau + a2 tau^2 + a3 tau^3
/// (m, segment-local arc length), v = ds/dtau.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Piece<S> {
    /// Arc length at the piece start, m.
    pub a0: S,
    /// Speed at the piece start, m/s.
    pub a1: S,
    /// Half the acceleration at the piece start, m/s^2.
    pub a2: S,
    /// A sixth of the jerk, m/s^3.
    pub a3: S,
}

/// Arc length, speed, acceleration and jerk at one instant of a profile.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion<S> {
    /// Segment-local arc length, m.
    pub s: S,
    /// Speed, m/s.
    pub v: S,
    /// dv/dt, m/s^2.
    pub a: S,
    /// d2v/dt2, m/s^3.
    pub jerk: S,
}

impl<S: Real> Piece<S> {
    /// Motion at piece-local time `tau`, s.
    #[inline]
    pub fn at(&self, tau: S) -> Motion<S> {
        let two = S::from_f64(2.0);
        let three = S::from_f64(3.0);
        let six = S::from_f64(6.0);
        Motion {
            s: ((self.a3 * tau + self.a2) * tau + self.a1) * tau + self.a0,
            v: (three * self.a3 * tau + two * self.a2) * tau + self.a1,
            a: six * self.a3 * tau + two * self.a2,
            jerk: six * self.a3,
        }
    }
}

/// The velocity profile of one segment: `piece_count` pieces of equal duration (five for the
/// paper's profile).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SpeedProfile<S> {
    /// The pieces in order; the first `piece_count` are used, the rest are zero.
    pub pieces: [Piece<S>; MAX_PIECES],
    /// Number of pieces n in use, 1..=[`MAX_PIECES`].
    pub piece_count: usize,
    /// Duration of each piece, s (the segment time over `piece_count`).
    pub piece_duration: S,
    /// 1 / `piece_duration`, 1/s.
    pub inv_piece_duration: S,
    /// Acceleration at the n + 1 knots, m/s^2 (0 at both ends for [`SpeedProfile::new`]);
    /// entries past n are zero.
    pub knot_accel: [S; MAX_PIECES + 1],
    /// Speed at the n + 1 knots, m/s; entries past n are zero.
    pub knot_speed: [S; MAX_PIECES + 1],
}

impl<S: Real> SpeedProfile<S> {
    /// The least-r.m.s.-acceleration profile from speed `v0` to `v1` (m/s) covering `length` m
    /// in `duration` s (> 0), with zero acceleration at both ends (see the module docs).
    pub fn new(v0: S, v1: S, duration: S, length: S) -> Self {
        let h = duration / S::from_f64(PIECES as f64);
        let b0 = (v1 - v0) / h;
        let b1 = (length - v0 * duration) / (h * h);
        let mut acc = [S::zero(); MAX_PIECES + 1];
        for i in 0..4 {
            acc[i + 1] = S::from_f64(K[i][0]) * b0 + S::from_f64(K[i][1]) * b1;
        }
        let mut p = Self::integrate(v0, h, PIECES, acc);
        // The last knot is v1 by construction (up to rounding): make the join exact.
        p.knot_speed[PIECES] = v1;
        p
    }

    /// The least-r.m.s.-acceleration five-piece profile from speed `v0` (m/s) and acceleration
    /// `a0` (m/s^2) to speed `v1` (m/s) and zero acceleration, covering `length` m in `duration`
    /// s (> 0): the module docs' "given first knot". `a0 = 0` gives [`SpeedProfile::new`]'s
    /// knots.
    ///
    /// ```
    /// use cybercar_core::profile::SpeedProfile;
    /// let p = SpeedProfile::<f64>::with_start_accel(1.0, 0.2, 0.5, 10.0, 9.0);
    /// let (start, end) = (p.at(0.0), p.at(10.0));
    /// assert_eq!((start.v, start.a), (1.0, 0.2));
    /// // Rounding of ~20 operations on numbers of order 10.
    /// assert!((end.v - 0.5).abs() < 1e-12 && end.a.abs() < 1e-12 && (end.s - 9.0).abs() < 1e-12);
    /// ```
    pub fn with_start_accel(v0: S, a0: S, v1: S, duration: S, length: S) -> Self {
        let h = duration / S::from_f64(PIECES as f64);
        let b0 = (v1 - v0) / h;
        let b1 = (length - v0 * duration) / (h * h);
        let mut acc = [S::zero(); MAX_PIECES + 1];
        acc[0] = a0;
        for i in 0..4 {
            acc[i + 1] =
                S::from_f64(K[i][0]) * b0 + S::from_f64(K[i][1]) * b1 + S::from_f64(G[i]) * a0;
        }
        let mut p = Self::integrate(v0, h, PIECES, acc);
        p.knot_speed[PIECES] = v1;
        p
    }

    /// The profile of `knot_accel.len() - 1` pieces of equal duration covering `duration` s
    /// from speed `v0` (m/s), whose acceleration is linear in each piece with the given knot
    /// values (m/s^2). Its end speed and length follow from the knots
    /// ([`SpeedProfile::end_speed`], [`SpeedProfile::length`]).
    ///
    /// ```
    /// use cybercar_core::profile::{SpeedProfile, ProfileError};
    /// // Up from rest at 0.5 m/s^2 over the first second, then steady: 8 pieces of 0.5 s.
    /// let p = SpeedProfile::<f64>::from_knots(0.0, 4.0, &[0.0, 0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0])?;
    /// assert_eq!(p.piece_count, 8);
    /// assert!((p.end_speed() - 0.25).abs() < 1e-12);
    /// assert!(SpeedProfile::<f64>::from_knots(0.0, 4.0, &[0.0]).is_err());
    /// # Ok::<(), ProfileError>(())
    /// ```
    pub fn from_knots(v0: S, duration: S, knot_accel: &[S]) -> Result<Self, ProfileError> {
        let knots = knot_accel.len();
        if !(2..=MAX_PIECES + 1).contains(&knots) {
            return Err(ProfileError::PieceCount { knots });
        }
        if !(duration > S::zero() && duration.to_f64().is_finite()) {
            return Err(ProfileError::Duration);
        }
        let n = knots - 1;
        let mut acc = [S::zero(); MAX_PIECES + 1];
        acc[..knots].copy_from_slice(knot_accel);
        Ok(Self::integrate(v0, duration / S::from_index(n), n, acc))
    }

    /// Integrates the knot accelerations `acc[0..=n]` from speed `v0` with piece duration `h`.
    fn integrate(v0: S, h: S, n: usize, acc: [S; MAX_PIECES + 1]) -> Self {
        let half = S::from_f64(0.5);
        let sixth = S::one() / S::from_f64(6.0);
        let mut speed = [S::zero(); MAX_PIECES + 1];
        speed[0] = v0;
        let mut pieces = [Piece::default(); MAX_PIECES];
        let mut s = S::zero();
        for j in 0..n {
            pieces[j] = Piece {
                a0: s,
                a1: speed[j],
                a2: half * acc[j],
                a3: (acc[j + 1] - acc[j]) * sixth / h,
            };
            speed[j + 1] = speed[j] + h * half * (acc[j] + acc[j + 1]);
            s += h * speed[j] + h * h * sixth * (S::from_f64(2.0) * acc[j] + acc[j + 1]);
        }
        SpeedProfile {
            pieces,
            piece_count: n,
            piece_duration: h,
            inv_piece_duration: S::one() / h,
            knot_accel: acc,
            knot_speed: speed,
        }
    }

    /// `piece_count` clamped into 1..=MAX_PIECES (the fields are public: never index past
    /// the arrays whatever they hold).
    #[inline]
    fn n(&self) -> usize {
        self.piece_count.clamp(1, MAX_PIECES)
    }

    /// The pieces in use, in order.
    #[inline]
    pub fn active_pieces(&self) -> &[Piece<S>] {
        &self.pieces[..self.n()]
    }

    /// Duration of the segment, s.
    #[inline]
    pub fn duration(&self) -> S {
        self.piece_duration * S::from_index(self.n())
    }

    /// Speed at the end of the segment, m/s.
    #[inline]
    pub fn end_speed(&self) -> S {
        self.knot_speed[self.n()]
    }

    /// Acceleration at the end of the segment, m/s^2.
    #[inline]
    pub fn end_accel(&self) -> S {
        self.knot_accel[self.n()]
    }

    /// Distance covered over the segment, m.
    pub fn length(&self) -> S {
        self.pieces[self.n() - 1].at(self.piece_duration).s
    }

    /// The piece index and piece-local time for segment-local time `t` (clamped to the segment).
    #[inline]
    pub fn piece_at(&self, t: S) -> (usize, S) {
        let h = self.piece_duration;
        let t = t.clamp(S::zero(), self.duration());
        let j = (t * self.inv_piece_duration).floor_index(self.n() - 1);
        (j, t - S::from_index(j) * h)
    }

    /// Motion at segment-local time `t`, s (clamped to [0, duration]).
    #[inline]
    pub fn at(&self, t: S) -> Motion<S> {
        let (j, tau) = self.piece_at(t);
        self.pieces[j].at(tau)
    }

    /// Smallest speed over the segment, m/s (exact: each piece's speed is a quadratic whose
    /// minimum is at a piece end or where the acceleration changes sign).
    pub fn min_speed(&self) -> S {
        let h = self.piece_duration;
        let mut m = self.knot_speed[0];
        for j in 0..self.n() {
            m = m.min(self.knot_speed[j + 1]);
            let (a0, a1) = (self.knot_accel[j], self.knot_accel[j + 1]);
            if a0 < S::zero() && a1 > S::zero() {
                let tau = -a0 * h / (a1 - a0);
                m = m.min(self.pieces[j].at(tau).v);
            }
        }
        m
    }

    /// Largest speed over the segment, m/s (exact, as [`SpeedProfile::min_speed`]: at a knot
    /// or where the acceleration turns from positive to negative).
    pub fn max_speed(&self) -> S {
        let h = self.piece_duration;
        let mut m = self.knot_speed[0];
        for j in 0..self.n() {
            m = m.max(self.knot_speed[j + 1]);
            let (a0, a1) = (self.knot_accel[j], self.knot_accel[j + 1]);
            if a0 > S::zero() && a1 < S::zero() {
                let tau = a0 * h / (a0 - a1);
                m = m.max(self.pieces[j].at(tau).v);
            }
        }
        m
    }

    /// Largest |jerk| over the segment, m/s^3 (constant in each piece: the knot difference
    /// over the piece duration).
    pub fn peak_jerk(&self) -> S {
        let mut m = S::zero();
        for j in 0..self.n() {
            let d = self.knot_accel[j + 1] - self.knot_accel[j];
            m = m.max(d.abs() * self.inv_piece_duration);
        }
        m
    }

    /// Largest |dv/dt| over the segment, m/s^2 (at a knot: the acceleration is piecewise linear).
    pub fn peak_accel(&self) -> S {
        let mut m = S::zero();
        for a in &self.knot_accel[..=self.n()] {
            m = m.max(a.abs());
        }
        m
    }

    /// Integral of (dv/dt)^2 over the segment, m^2/s^3 (exact for the piecewise-linear
    /// acceleration).
    pub fn accel_square_integral(&self) -> S {
        let third = S::one() / S::from_f64(3.0);
        let mut sum = S::zero();
        for j in 0..self.n() {
            let (a, b) = (self.knot_accel[j], self.knot_accel[j + 1]);
            sum += a * a + a * b + b * b;
        }
        sum * self.piece_duration * third
    }

    /// The same profile in another scalar.
    pub fn cast<T: Real>(&self) -> SpeedProfile<T> {
        let c = |v: S| T::from_f64(v.to_f64());
        let mut pieces = [Piece::default(); MAX_PIECES];
        for (o, p) in pieces.iter_mut().zip(&self.pieces) {
            *o = Piece {
                a0: c(p.a0),
                a1: c(p.a1),
                a2: c(p.a2),
                a3: c(p.a3),
            };
        }
        SpeedProfile {
            pieces,
            piece_count: self.n(),
            piece_duration: c(self.piece_duration),
            inv_piece_duration: c(self.inv_piece_duration),
            knot_accel: self.knot_accel.map(c),
            knot_speed: self.knot_speed.map(c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meets_end_speeds_length_and_joins_c1() {
        let p = SpeedProfile::new(0.3, 1.1, 9.0, 8.0);
        let h = p.piece_duration;
        // Rounding of a handful of operations on numbers of order 10: 1e-12 is generous.
        let end = p.pieces[4].at(h);
        assert!((end.s - 8.0).abs() < 1e-12, "length {}", end.s);
        assert!((end.v - 1.1).abs() < 1e-12);
        assert!(end.a.abs() < 1e-12 && p.at(0.0).a.abs() < 1e-15);
        assert!((p.at(0.0).v - 0.3).abs() < 1e-15);
        for j in 0..4 {
            let a = p.pieces[j].at(h);
            let b = p.pieces[j + 1].at(0.0);
            assert!((a.s - b.s).abs() < 1e-12 && (a.v - b.v).abs() < 1e-12);
            assert!((a.a - b.a).abs() < 1e-12, "accel jump at knot {}", j + 1);
        }
    }

    #[test]
    fn quadratic_form_gives_the_square_integral() {
        let (v0, v1, tt, s) = (0.4, 1.3, 7.0, 6.5);
        let p = SpeedProfile::new(v0, v1, tt, s);
        let h = tt / 5.0;
        let b = [(v1 - v0) / h, (s - v0 * tt) / (h * h)];
        let q = accel_square_form();
        let mut form = 0.0;
        for i in 0..2 {
            for j in 0..2 {
                form += b[i] * q[i][j] * b[j];
            }
        }
        // Two routes through ~20 operations on numbers of order 1.
        assert!((form * h / 6.0 - p.accel_square_integral()).abs() < 1e-12);
    }

    #[test]
    fn constant_speed_is_reproduced_and_has_no_acceleration() {
        let p = SpeedProfile::new(1.5, 1.5, 4.0, 6.0);
        assert!(p.peak_accel() < 1e-12);
        assert!((p.min_speed() - 1.5).abs() < 1e-12);
    }

    #[test]
    fn is_the_least_square_acceleration_profile() {
        // Perturbing the optimum along the null space of the two constraints can only raise the
        // integral of a^2: n = (1, -2, 1, 0) satisfies sum n = 0 and 4 - 6 + 2 = 0.
        let p = SpeedProfile::new(0.0, 0.8, 11.9, 17.0);
        let base = p.accel_square_integral();
        for eps in [-0.05, -0.01, 0.01, 0.05] {
            let mut q = p;
            let n = [0.0, 1.0, -2.0, 1.0, 0.0, 0.0];
            for (a, d) in q.knot_accel.iter_mut().zip(n) {
                *a += eps * d;
            }
            assert!(q.accel_square_integral() > base, "eps {eps}");
        }
    }

    #[test]
    fn from_knots_matches_new_and_checks_its_input() {
        // The paper's profile rebuilt from its own knots: same pieces bit for bit (same
        // recurrence), except the last knot speed, which `new` pins to v1.
        let p = SpeedProfile::new(0.3, 1.1, 9.0, 8.0);
        let q = SpeedProfile::from_knots(0.3, 9.0, &p.knot_accel[..=PIECES]).unwrap();
        assert_eq!(p.pieces, q.pieces);
        assert_eq!(q.duration(), p.duration());
        // Rounding of ~20 operations on numbers of order 10.
        assert!((q.end_speed() - 1.1).abs() < 1e-12 && (q.length() - 8.0).abs() < 1e-12);
        assert_eq!(
            SpeedProfile::from_knots(0.0, 1.0, &[0.0; MAX_PIECES + 2]),
            Err(ProfileError::PieceCount {
                knots: MAX_PIECES + 2
            })
        );
        assert_eq!(
            SpeedProfile::from_knots(0.0, f64::NAN, &[0.0, 0.0]),
            Err(ProfileError::Duration)
        );
        assert_eq!(
            SpeedProfile::from_knots(0.0, 0.0, &[0.0, 0.0]),
            Err(ProfileError::Duration)
        );
    }

    #[test]
    fn many_pieces_sample_join_and_bound_exactly() {
        // 30 pieces of a sine-like acceleration: C1 at every knot, and the exact extrema agree
        // with a 1 ms scan.
        let knots: [f64; MAX_PIECES + 1] =
            core::array::from_fn(|j| 0.4 * libm::sin(j as f64 * 0.7) + 0.05);
        let p = SpeedProfile::from_knots(0.2, 12.0, &knots).unwrap();
        let h = p.piece_duration;
        assert_eq!(p.active_pieces().len(), MAX_PIECES);
        assert!((p.duration() - 12.0).abs() < 1e-12);
        for j in 0..MAX_PIECES - 1 {
            let (a, b) = (p.pieces[j].at(h), p.pieces[j + 1].at(0.0));
            // A few roundings on numbers of order 1.
            assert!((a.v - b.v).abs() < 1e-12 && (a.a - b.a).abs() < 1e-12);
            assert!((a.s - b.s).abs() < 1e-12);
        }
        let (mut lo, mut hi, mut jerk) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for i in 0..=12_000 {
            let m = p.at(i as f64 * 1e-3);
            lo = lo.min(m.v);
            hi = hi.max(m.v);
            jerk = jerk.max(m.jerk.abs());
        }
        // Exact extrema bound the samples; the samples are 1 ms apart (|a| < 0.5: 5e-4 m/s).
        assert!(p.min_speed() <= lo && p.min_speed() > lo - 5e-4);
        assert!(p.max_speed() >= hi && p.max_speed() < hi + 5e-4);
        assert!((p.peak_jerk() - jerk).abs() < 1e-12);
        assert_eq!(p.piece_at(12.0).0, MAX_PIECES - 1);
        assert_eq!(p.piece_at(-1.0), (0, 0.0));
    }

    #[test]
    fn a_given_first_knot_keeps_the_ends_and_is_least_square() {
        let (v0, a0, v1, tt, s) = (1.2, -0.15, 0.4, 8.0, 7.5);
        let p = SpeedProfile::with_start_accel(v0, a0, v1, tt, s);
        let h = p.piece_duration;
        // Rounding of a handful of operations on numbers of order 10.
        let end = p.pieces[4].at(h);
        assert!((end.s - s).abs() < 1e-12 && (end.v - v1).abs() < 1e-12 && end.a.abs() < 1e-12);
        assert_eq!((p.at(0.0).v, p.at(0.0).a), (v0, a0));
        // The null space of the constraints with a_0 fixed: n = (1, -2, 1, 0) on a_1..a_4.
        let base = p.accel_square_integral();
        for eps in [-0.05, -0.01, 0.01, 0.05] {
            let mut q = p;
            for (a, d) in q.knot_accel[1..].iter_mut().zip([1.0, -2.0, 1.0, 0.0]) {
                *a += eps * d;
            }
            assert!(q.accel_square_integral() > base, "eps {eps}");
        }
        // a_0 = 0 is the paper's profile, bit for bit.
        assert_eq!(
            SpeedProfile::with_start_accel(0.3, 0.0, 1.1, 9.0, 8.0),
            SpeedProfile::new(0.3, 1.1, 9.0, 8.0)
        );
    }

    #[test]
    fn min_speed_finds_a_dip_inside_a_piece() {
        // Fast ends, little distance: the speed must dip well below both ends.
        let p = SpeedProfile::new(1.0, 1.0, 10.0, 2.0);
        let mut dense = f64::INFINITY;
        for i in 0..=10_000 {
            dense = dense.min(p.at(i as f64 * 1e-3).v);
        }
        assert!(dense < 0.0);
        // The exact minimum is at or below every sample, and the samples are 1 ms apart.
        assert!(p.min_speed() <= dense && p.min_speed() > dense - 1e-5);
    }
}
