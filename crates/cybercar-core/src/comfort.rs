//! Ride comfort after ISO 2631-1 (Solea & Nunes 2006, Eq. 1-3 and 6).
//!
//! For one segment of duration T the r.m.s. longitudinal acceleration is
//! awx = sqrt(1/T integral (dv/dt)^2 dt) and the lateral one awy = sqrt(1/T integral (k v^2)^2 dt),
//! with k the curvature at the arc length s(t) reached at time t. The overall value is
//! aw = 1.4 sqrt(awx^2 + awy^2) (Eq. 3 with kx = ky = 1.4, awz = 0); the whole trajectory's
//! totals use the same formulas over its whole duration.

use crate::path::quadrature::{gl_node, GL_POINTS};
use crate::path::QuinticSegment;
use crate::profile::SpeedProfile;
use crate::scalar::Real;

/// ISO 2631-1 multiplying factor for the horizontal axes of a seated person (Eq. 3).
pub const K_XY: f64 = 1.4;

/// The comfort figures of one segment (or of a whole trajectory).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Comfort<S> {
    /// r.m.s. longitudinal acceleration awx, m/s^2.
    pub awx: S,
    /// r.m.s. lateral acceleration awy, m/s^2.
    pub awy: S,
    /// Overall r.m.s. acceleration aw = 1.4 sqrt(awx^2 + awy^2), m/s^2 (Eq. 3).
    pub aw: S,
    /// Largest |dv/dt|, m/s^2.
    pub peak_long: S,
    /// Largest |k v^2| found (at the quadrature nodes and piece ends), m/s^2.
    pub peak_lat: S,
}

/// The square integrals behind [`Comfort`], which add up over segments.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ComfortIntegrals<S> {
    /// Duration, s.
    pub duration: S,
    /// Integral of (dv/dt)^2 dt, m^2/s^3.
    pub long_sq: S,
    /// Integral of (k v^2)^2 dt, m^2/s^3.
    pub lat_sq: S,
    /// Largest |dv/dt|, m/s^2.
    pub peak_long: S,
    /// Largest |k v^2| found, m/s^2.
    pub peak_lat: S,
}

impl<S: Real> ComfortIntegrals<S> {
    /// Sums two (consecutive) stretches.
    pub fn then(self, o: Self) -> Self {
        ComfortIntegrals {
            duration: self.duration + o.duration,
            long_sq: self.long_sq + o.long_sq,
            lat_sq: self.lat_sq + o.lat_sq,
            peak_long: self.peak_long.max(o.peak_long),
            peak_lat: self.peak_lat.max(o.peak_lat),
        }
    }

    /// The r.m.s. figures over the stretch's duration.
    pub fn comfort(&self) -> Comfort<S> {
        let zero = S::zero();
        let (awx, awy) = if self.duration > zero {
            (
                (self.long_sq / self.duration).sqrt(),
                (self.lat_sq / self.duration).sqrt(),
            )
        } else {
            (zero, zero)
        };
        Comfort {
            awx,
            awy,
            aw: overall(awx, awy),
            peak_long: self.peak_long,
            peak_lat: self.peak_lat,
        }
    }
}

/// aw = 1.4 sqrt(awx^2 + awy^2), m/s^2 (Eq. 3).
#[inline]
pub fn overall<S: Real>(awx: S, awy: S) -> S {
    S::from_f64(K_XY) * (awx * awx + awy * awy).sqrt()
}

/// The comfort integrals of a segment driven with `profile`.
///
/// The longitudinal integral is exact (piecewise-linear acceleration); the lateral one is an
/// 8-node Gauss-Legendre rule on each piece, with u(s) from the arc-length table
/// ([`QuinticSegment::u_at_arc_length_approx`]; its ~1e-7 error in u is far below what the r.m.s.
/// figures are reported to).
pub fn segment_integrals<S: Real>(
    curve: &QuinticSegment<S>,
    profile: &SpeedProfile<S>,
) -> ComfortIntegrals<S> {
    let h = profile.piece_duration;
    let mut lat_sq = S::zero();
    let mut peak_lat = S::zero();
    let lat_at = |tau: S, j: usize| {
        let m = profile.pieces[j].at(tau);
        let u = curve.u_at_arc_length_approx(m.s);
        curve.curvature(u) * m.v * m.v
    };
    for j in 0..profile.piece_count {
        for i in 0..GL_POINTS {
            let (tau, w) = gl_node(S::zero(), h, i);
            let lat = lat_at(tau, j);
            lat_sq += w * lat * lat;
            peak_lat = peak_lat.max(lat.abs());
        }
        peak_lat = peak_lat.max(lat_at(h, j).abs());
    }
    ComfortIntegrals {
        duration: profile.duration(),
        long_sq: profile.accel_square_integral(),
        lat_sq,
        peak_long: profile.peak_accel(),
        peak_lat,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::Pose;

    #[test]
    fn table3_rows_satisfy_eq3() {
        // Table 3 prints aw_k = 1.4 sqrt(awx^2 + awy^2) to 4 decimals: rounding of the printed
        // inputs moves it by at most 1.4 * 1e-4.
        for (awx, awy, aw) in [(0.2071, 0.0, 0.2899), (0.1636, 0.2326, 0.3982)] {
            assert!((overall(awx, awy) - aw).abs() < 1.5e-4);
        }
    }

    #[test]
    fn straight_segment_has_no_lateral_acceleration() {
        let c = QuinticSegment::between(Pose::new(0.0, 0.0, 0.0), Pose::new(9.0, 0.0, 0.0));
        let p = SpeedProfile::new(0.5, 0.7, 8.0, c.length());
        let i = segment_integrals(&c, &p);
        assert_eq!(i.lat_sq, 0.0);
        let comfort = i.comfort();
        // awx from the exact integral: compare with a dense midpoint rule (error ~ h^2 a'').
        let n = 100_000;
        let dt = 8.0 / n as f64;
        let mut sq = 0.0;
        for k in 0..n {
            let a = p.at((k as f64 + 0.5) * dt).a;
            sq += a * a * dt;
        }
        assert!((comfort.awx - (sq / 8.0).sqrt()).abs() < 1e-9);
    }

    #[test]
    fn lateral_integral_matches_a_dense_rule_on_a_turn() {
        let c = QuinticSegment::between(
            Pose::new(20.0, 7.0, 0.0),
            Pose::new(22.0, 9.0, core::f64::consts::FRAC_PI_2),
        );
        let p = SpeedProfile::new(0.6, 0.6, 5.16, c.length());
        let i = segment_integrals(&c, &p);
        let n = 200_000;
        let dt = 5.16 / n as f64;
        let mut sq = 0.0;
        for k in 0..n {
            let m = p.at((k as f64 + 0.5) * dt);
            let lat = c.curvature(c.u_at_arc_length(m.s)) * m.v * m.v;
            sq += lat * lat * dt;
        }
        // The midpoint rule's own error ~ dt^2 T max|f''| / 24 ~ 1e-11; the table's 1e-7 in u
        // moves the integrand by ~1e-7 relative: 1e-6 relative covers both.
        assert!((i.lat_sq - sq).abs() < 1e-6 * sq, "{} vs {sq}", i.lat_sq);
    }
}
