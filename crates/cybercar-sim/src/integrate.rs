//! Integration helpers: exact zero-order-hold discretisation of small linear systems (computed once
//! with a matrix exponential) and a classical RK4 step for the nonlinear kinematics.

use nalgebra::{Matrix2, Matrix3, Vector2};

/// A two-state linear system `x' = A x + B u` discretised exactly for an input held over `h`:
/// `x(t + h) = phi x(t) + gamma u`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zoh2 {
    /// State transition matrix `exp(A h)` (row major).
    pub phi: [[f64; 2]; 2],
    /// Input matrix `integral_0^h exp(A s) ds B`.
    pub gamma: [f64; 2],
}

impl Zoh2 {
    /// Discretises `x' = A x + B u` for a held input over `h` seconds, from the exponential of the
    /// augmented matrix `[[A, B], [0, 0]] h`, whose upper blocks are `phi` and `gamma`.
    pub fn new(a: Matrix2<f64>, b: Vector2<f64>, h: f64) -> Self {
        let mut m = Matrix3::<f64>::zeros();
        m.fixed_view_mut::<2, 2>(0, 0).copy_from(&a);
        m.fixed_view_mut::<2, 1>(0, 2).copy_from(&b);
        let e = (m * h).exp();
        Zoh2 {
            phi: [[e[(0, 0)], e[(0, 1)]], [e[(1, 0)], e[(1, 1)]]],
            gamma: [e[(0, 2)], e[(1, 2)]],
        }
    }

    /// One step: the state after `h` with the input `u` held.
    #[inline]
    pub fn step(&self, x: [f64; 2], u: f64) -> [f64; 2] {
        [
            self.phi[0][0] * x[0] + self.phi[0][1] * x[1] + self.gamma[0] * u,
            self.phi[1][0] * x[0] + self.phi[1][1] * x[1] + self.gamma[1] * u,
        ]
    }
}

/// A first-order lag `tau x' = u - x` discretised exactly for an input held over `h`:
/// `x(t + h) = a x(t) + (1 - a) u` with `a = exp(-h / tau)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Zoh1 {
    /// `exp(-h / tau)`.
    pub a: f64,
}

impl Zoh1 {
    /// Discretises a lag of time constant `tau` s over `h` s.
    pub fn new(tau: f64, h: f64) -> Self {
        Zoh1 {
            a: (-h / tau).exp(),
        }
    }

    /// One step with the input `u` held.
    #[inline]
    pub fn step(&self, x: f64, u: f64) -> f64 {
        self.a * x + (1.0 - self.a) * u
    }
}

/// `x` limited to `[lo, hi]`; unlike `f64::clamp`, a NaN becomes `lo`, so no limit lets a NaN through.
#[inline]
pub fn limit(x: f64, lo: f64, hi: f64) -> f64 {
    // maxsd then minsd (see cybercar_core's Real::clamp): the NaN becomes lo at the first.
    let at_least_lo = if x > lo { x } else { lo };
    if at_least_lo < hi {
        at_least_lo
    } else {
        hi
    }
}

/// Largest angle step the series below are used for, rad; beyond it the caller recomputes.
pub const SMALL_ANGLE: f64 = 0.05;

/// sin and cos of `a + d` from those of `a`, for a small step `d` (|d| <= [`SMALL_ANGLE`]):
/// angle addition with Taylor series of sin d, cos d to d^7 / d^8 (remainder below 4e-17 at 0.05).
/// Two multiplications instead of a sincos call: the RK4 stages of the kinematics turn the heading
/// by omega h / 2 at most, a few milliradians.
#[inline]
pub fn rotate(sin_a: f64, cos_a: f64, d: f64) -> (f64, f64) {
    let d2 = d * d;
    // Products with the reciprocals (folded at compile time), not divisions: six divisions per call
    // were most of a plant step. The terms they scale are below 4e-4 of the result, so the changed
    // rounding (half an ulp of a term) is far below an ulp of sin or cos.
    let sd = d * (1.0 - d2 * (1.0 / 6.0) * (1.0 - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0))));
    let cd = 1.0
        - d2 * 0.5
            * (1.0 - d2 * (1.0 / 12.0) * (1.0 - d2 * (1.0 / 30.0) * (1.0 - d2 * (1.0 / 56.0))));
    (sin_a * cd + cos_a * sd, cos_a * cd - sin_a * sd)
}

/// tan(a + d) from t = tan(a), for a small step `d` (|d| <= [`SMALL_ANGLE`]): the addition formula
/// with tan d to d^9 (remainder below 1e-14 relative at 0.05).
#[inline]
pub fn tan_shift(t: f64, d: f64) -> f64 {
    let d2 = d * d;
    let td =
        d * (1.0 + d2 * (1.0 / 3.0 + d2 * (2.0 / 15.0 + d2 * (17.0 / 315.0 + d2 * 62.0 / 2835.0))));
    (t + td) / (1.0 - t * td)
}

/// One classical fourth-order Runge-Kutta step of `x' = f(stage, x)` over `h`, where `stage` is 0
/// at the start, 1 at the midpoint (used twice) and 2 at the end of the step: the caller supplies the
/// exogenous inputs (e.g. actuator outputs) at those three instants.
#[inline]
pub fn rk4<const N: usize>(
    x: [f64; N],
    h: f64,
    mut f: impl FnMut(usize, &[f64; N]) -> [f64; N],
) -> [f64; N] {
    let add = |a: &[f64; N], b: &[f64; N], s: f64| {
        let mut r = *a;
        for i in 0..N {
            r[i] += s * b[i];
        }
        r
    };
    let k1 = f(0, &x);
    let k2 = f(1, &add(&x, &k1, 0.5 * h));
    let k3 = f(1, &add(&x, &k2, 0.5 * h));
    let k4 = f(2, &add(&x, &k3, h));
    let mut r = x;
    for i in 0..N {
        r[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zoh2_matches_closed_form_second_order_step() {
        // Underdamped second-order lag wn^2 / (s^2 + 2 D wn s + wn^2), unit step from rest; the
        // analytic response is 1 - e^{-D wn t} (cos(wd t) + D / sqrt(1 - D^2) sin(wd t)).
        let (d, wn) = (0.7, 2.0 * std::f64::consts::PI * 5.0);
        let a = Matrix2::new(0.0, 1.0, -wn * wn, -2.0 * d * wn);
        let b = Vector2::new(0.0, wn * wn);
        let h = 1e-3;
        let z = Zoh2::new(a, b, h);
        let mut x = [0.0, 0.0];
        let wd = wn * (1.0f64 - d * d).sqrt();
        for k in 1..=300 {
            x = z.step(x, 1.0);
            let t = k as f64 * h;
            let exact = 1.0
                - (-d * wn * t).exp()
                    * ((wd * t).cos() + d / (1.0 - d * d).sqrt() * (wd * t).sin());
            // Exact discretisation: only rounding separates the two (300 steps of ~1e-16).
            assert!((x[0] - exact).abs() < 1e-12, "t = {t}: {} vs {exact}", x[0]);
        }
    }

    #[test]
    fn zoh1_is_exact() {
        let z = Zoh1::new(0.25, 1e-3);
        let mut x = 0.0;
        for _ in 0..1000 {
            x = z.step(x, 2.0);
        }
        // 1 s of a 0.25 s lag: 2 (1 - e^-4); exact up to rounding of 1000 steps.
        assert!((x - 2.0 * (1.0 - (-4.0f64).exp())).abs() < 1e-12);
    }

    #[test]
    fn small_angle_series_match_libm() {
        for &a in &[-3.0, -1.0, -0.3, 0.0, 0.4, 1.2, 2.9] {
            for &d in &[-SMALL_ANGLE, -1e-3, 0.0, 2e-4, 1e-2, SMALL_ANGLE] {
                let (s, c) = rotate(f64::sin(a), f64::cos(a), d);
                // A few ulp: the series remainder is below 4e-17 at |d| = 0.05.
                assert!((s - (a + d).sin()).abs() < 1e-15 && (c - (a + d).cos()).abs() < 1e-15);
                if a.abs() < 1.3 {
                    let t = tan_shift(a.tan(), d);
                    let exact = (a + d).tan();
                    // Relative: the series remainder (1e-14 at 0.05) plus the division's rounding.
                    assert!(
                        (t - exact).abs() < 2e-14 * (1.0 + exact.abs()),
                        "{a} {d}: {t} {exact}"
                    );
                }
            }
        }
    }

    #[test]
    fn rk4_integrates_a_rotation_to_fourth_order() {
        // x' = (-y, x): the circle; error after one turn at h = 0.01 is O(h^4) ~ 1e-8 relative.
        let mut x = [1.0, 0.0];
        let h = 0.01;
        let n = (2.0 * std::f64::consts::PI / h).round() as usize;
        for _ in 0..n {
            x = rk4(x, h, |_, s| [-s[1], s[0]]);
        }
        let t = n as f64 * h;
        assert!(
            (x[0] - t.cos()).abs() < 1e-8 && (x[1] - t.sin()).abs() < 1e-8,
            "{x:?}"
        );
    }
}
