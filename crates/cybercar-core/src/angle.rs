//! Angle wrapping: the one place angles are brought into (-pi, pi].
//!
//! Built on [`Real`] alone (its `round` and `two_pi_parts`): the scalar module does not call back
//! here, so the two form no cycle.

use crate::scalar::Real;

/// Wraps an angle in rad into (-pi, pi].
///
/// Uses at most a few subtractions for angles within a few turns and a division beyond, so it is
/// cheap in the loop and exact for the common case of a difference of two wrapped angles.
#[inline]
pub fn wrap_angle<S: Real>(a: S) -> S {
    let pi = S::pi();
    let two_pi = pi + pi;
    // Written as a negated in-range test so that NaN takes this branch too.
    if !(a <= pi && a > -pi) {
        if !a.is_finite() {
            return S::zero();
        }
        // Round to the nearest multiple of 2 pi, subtract it in two parts (exact leading
        // product for the scalars that split 2 pi; for f64 the low part is 0 and this is the
        // plain a - k 2 pi), then fix the boundary.
        let k = (a / two_pi).round();
        let (hi, lo) = S::two_pi_parts();
        let mut w = (a - k * hi) - k * lo;
        if w > pi {
            w -= two_pi;
        } else if w <= -pi {
            w += two_pi;
        }
        w
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_half_open_interval() {
        use core::f64::consts::PI;
        for &(a, w) in &[
            (0.0, 0.0),
            (PI, PI),
            (-PI, PI),
            (3.0 * PI, PI),
            (2.5 * PI, 0.5 * PI),
            (-7.0, -7.0 + 2.0 * PI),
        ] {
            assert!(
                (wrap_angle(a) - w).abs() < 1e-12,
                "wrap({a}) = {} not {w}",
                wrap_angle(a)
            );
        }
        assert_eq!(wrap_angle(f64::NAN), 0.0);
    }
}
