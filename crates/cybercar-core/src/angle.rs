//! Angle wrapping: the one place angles are brought into (-pi, pi].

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
        // Round to the nearest multiple of 2 pi, then fix the boundary.
        let turns = (a / two_pi).to_f64();
        let k = libm::round(turns);
        let mut w = a - S::from_f64(k) * two_pi;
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
