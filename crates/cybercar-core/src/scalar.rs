//! The scalar every law and the planner are written over.
//!
//! [`Real`] is a small trait of the project's own: the arithmetic operators, conversion from and to
//! `f64`, and the handful of functions the papers' equations use. It is implemented for `f64`, `f32`
//! (trigonometry through `libm`, so it works on `no_std` targets) and [`Fix`], a saturating
//! fixed-point wrapper around `fixed::types::I32F32` whose trigonometry is CORDIC (`cordic`).
//!
//! Design habit (after quartiq/idsp): gains are designed and validated in `f64`, then converted once
//! with [`Real::from_f64`] into the scalar that runs in the loop.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real scalar: `f64`, `f32` or the fixed-point [`Fix`].
pub trait Real:
    Copy
    + Debug
    + PartialOrd
    + Default
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + 'static
{
    /// Converts from `f64` (rounding; fixed point saturates at its range).
    fn from_f64(v: f64) -> Self;
    /// Converts to `f64`.
    fn to_f64(self) -> f64;
    /// 0.
    #[inline]
    fn zero() -> Self {
        Self::from_f64(0.0)
    }
    /// 1.
    #[inline]
    fn one() -> Self {
        Self::from_f64(1.0)
    }
    /// pi.
    #[inline]
    fn pi() -> Self {
        Self::from_f64(core::f64::consts::PI)
    }
    /// A small non-negative integer (an index or a count, exact below 2^24) as this scalar.
    ///
    /// The default goes through `f64`; the loop scalars override it with their own conversion
    /// (an `f64` on a single-precision FPU is a software routine).
    #[inline]
    fn from_index(n: usize) -> Self {
        Self::from_f64(n as f64)
    }
    /// floor(self) as an index clamped into `[0, max]` (NaN and negatives give 0): how a
    /// sampler turns a scaled time or arc length into a table index without leaving the scalar.
    #[inline]
    fn floor_index(self, max: usize) -> usize {
        let x = self.to_f64();
        if x >= max as f64 {
            max
        } else if x > 0.0 {
            x as usize
        } else {
            0
        }
    }
    /// Sine of an angle in rad.
    fn sin(self) -> Self;
    /// Cosine of an angle in rad.
    fn cos(self) -> Self;
    /// Sine and cosine together (one CORDIC run for fixed point).
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        (self.sin(), self.cos())
    }
    /// Tangent of an angle in rad.
    fn tan(self) -> Self;
    /// Arc tangent, in (-pi/2, pi/2).
    fn atan(self) -> Self;
    /// Four-quadrant arc tangent of `self / x`, in (-pi, pi].
    fn atan2(self, x: Self) -> Self;
    /// Square root (of a non-negative number; 0 for a negative one).
    fn sqrt(self) -> Self;
    /// `self` raised to a real power (used by the power-rate reaching law, |s|^alpha).
    fn powf(self, e: Self) -> Self;
    /// Absolute value.
    #[inline]
    fn abs(self) -> Self {
        if self < Self::zero() {
            -self
        } else {
            self
        }
    }
    /// False for NaN and the infinities; fixed point is always finite.
    fn is_finite(self) -> bool;
    /// The smaller of two numbers.
    #[inline]
    fn min(self, other: Self) -> Self {
        if other < self {
            other
        } else {
            self
        }
    }
    /// The larger of two numbers.
    #[inline]
    fn max(self, other: Self) -> Self {
        if other > self {
            other
        } else {
            self
        }
    }
    /// `self` limited to `[lo, hi]` (a NaN becomes `lo`, so a limit never lets a NaN through).
    #[inline]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        if self > hi {
            hi
        } else if self >= lo {
            self
        } else {
            lo
        }
    }
    /// -1, 0 or 1 (the mathematical sgn, with sgn(0) = 0).
    #[inline]
    fn sgn(self) -> Self {
        if self > Self::zero() {
            Self::one()
        } else if self < Self::zero() {
            -Self::one()
        } else {
            Self::zero()
        }
    }
}

macro_rules! float_real {
    ($t:ty, $sin:path, $cos:path, $sincos:path, $tan:path, $atan:path, $atan2:path, $sqrt:path, $pow:path) => {
        impl Real for $t {
            #[inline]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn sin(self) -> Self {
                $sin(self)
            }
            #[inline]
            fn cos(self) -> Self {
                $cos(self)
            }
            #[inline]
            fn sin_cos(self) -> (Self, Self) {
                // One range reduction for both (the control laws rotate by every angle they read).
                $sincos(self)
            }
            #[inline]
            fn tan(self) -> Self {
                $tan(self)
            }
            #[inline]
            fn atan(self) -> Self {
                $atan(self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                $atan2(self, x)
            }
            #[inline]
            fn sqrt(self) -> Self {
                if self > 0.0 {
                    $sqrt(self)
                } else {
                    0.0
                }
            }
            #[inline]
            fn powf(self, e: Self) -> Self {
                $pow(self, e)
            }
            #[inline]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
        }
    };
}

float_real!(
    f64,
    libm::sin,
    libm::cos,
    libm::sincos,
    libm::tan,
    libm::atan,
    libm::atan2,
    libm::sqrt,
    libm::pow
);
float_real!(
    f32,
    libm::sinf,
    libm::cosf,
    libm::sincosf,
    libm::tanf,
    libm::atanf,
    libm::atan2f,
    libm::sqrtf,
    libm::powf
);

/// The fixed-point scalar: Q31.32 (`fixed::types::I32F32`, range +-2^31, resolution 2.3e-10) with
/// saturating arithmetic, so an overflow clips instead of wrapping or panicking.
///
/// sin, cos, atan and sqrt run CORDIC on the fixed-point bits; `tan` and `powf` (off the main
/// control path) go through `f64`.
#[derive(Clone, Copy, Default, PartialEq, PartialOrd)]
#[repr(transparent)]
pub struct Fix(pub fixed::types::I32F32);

impl Debug for Fix {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl Add for Fix {
    type Output = Fix;
    #[inline]
    fn add(self, o: Fix) -> Fix {
        Fix(self.0.saturating_add(o.0))
    }
}
impl Sub for Fix {
    type Output = Fix;
    #[inline]
    fn sub(self, o: Fix) -> Fix {
        Fix(self.0.saturating_sub(o.0))
    }
}
impl Mul for Fix {
    type Output = Fix;
    #[inline]
    fn mul(self, o: Fix) -> Fix {
        Fix(self.0.saturating_mul(o.0))
    }
}
impl Div for Fix {
    type Output = Fix;
    /// Saturating division; x / 0 gives the largest value of x's sign (0 / 0 gives 0).
    #[inline]
    fn div(self, o: Fix) -> Fix {
        if o.0 == fixed::types::I32F32::ZERO {
            return if self.0 > 0 {
                Fix(fixed::types::I32F32::MAX)
            } else if self.0 < 0 {
                Fix(fixed::types::I32F32::MIN)
            } else {
                self
            };
        }
        Fix(self.0.saturating_div(o.0))
    }
}
impl Neg for Fix {
    type Output = Fix;
    #[inline]
    fn neg(self) -> Fix {
        Fix(self.0.saturating_neg())
    }
}
impl AddAssign for Fix {
    #[inline]
    fn add_assign(&mut self, o: Fix) {
        *self = *self + o;
    }
}
impl SubAssign for Fix {
    #[inline]
    fn sub_assign(&mut self, o: Fix) {
        *self = *self - o;
    }
}
impl MulAssign for Fix {
    #[inline]
    fn mul_assign(&mut self, o: Fix) {
        *self = *self * o;
    }
}
impl DivAssign for Fix {
    #[inline]
    fn div_assign(&mut self, o: Fix) {
        *self = *self / o;
    }
}

impl Fix {
    /// CORDIC arc tangent for |v| <= 1, where the iteration is accurate and cannot overflow.
    #[inline]
    fn atan_unit(v: Fix) -> Fix {
        Fix(cordic::atan(v.0))
    }
}

impl Real for Fix {
    #[inline]
    fn from_f64(v: f64) -> Self {
        // NaN maps to 0: fixed point has no NaN, and 0 is the neutral command.
        Fix(fixed::types::I32F32::saturating_from_num(if v.is_nan() {
            0.0
        } else {
            v
        }))
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self.0.to_num::<f64>()
    }
    #[inline]
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    #[inline]
    fn cos(self) -> Self {
        self.sin_cos().1
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        // Reduce to (-pi, pi] first so CORDIC's own reduction loop runs at most once.
        let (s, c) = cordic::sin_cos(crate::angle::wrap_angle(self).0);
        (Fix(s), Fix(c))
    }
    #[inline]
    fn tan(self) -> Self {
        Fix::from_f64(libm::tan(self.to_f64()))
    }
    #[inline]
    fn atan(self) -> Self {
        let one = Fix::one();
        if self.abs() <= one {
            Fix::atan_unit(self)
        } else {
            // atan(v) = sgn(v) pi/2 - atan(1/v), keeping the CORDIC argument within [-1, 1].
            let half_pi = Fix::from_f64(core::f64::consts::FRAC_PI_2);
            self.sgn() * half_pi - Fix::atan_unit(one / self)
        }
    }
    #[inline]
    fn atan2(self, x: Self) -> Self {
        let y = self;
        let zero = Fix::zero();
        let half_pi = Fix::from_f64(core::f64::consts::FRAC_PI_2);
        if x == zero && y == zero {
            return zero;
        }
        if y.abs() <= x.abs() {
            let a = Fix::atan_unit(y / x);
            if x > zero {
                a
            } else if y >= zero {
                a + Fix::pi()
            } else {
                a - Fix::pi()
            }
        } else {
            let a = Fix::atan_unit(x / y);
            if y > zero {
                half_pi - a
            } else {
                -half_pi - a
            }
        }
    }
    #[inline]
    fn sqrt(self) -> Self {
        if self <= Fix::zero() {
            return Fix::zero();
        }
        // cordic::sqrt squares candidates up to twice the argument's magnitude: keep it below
        // 2^28 so that never overflows Q31.32; beyond that f64 is exact enough.
        if self.0 < fixed::types::I32F32::from_bits(1 << 60) {
            Fix(cordic::sqrt(self.0))
        } else {
            Fix::from_f64(libm::sqrt(self.to_f64()))
        }
    }
    #[inline]
    fn powf(self, e: Self) -> Self {
        Fix::from_f64(libm::pow(self.to_f64(), e.to_f64()))
    }
    #[inline]
    fn is_finite(self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // CORDIC on Q31.32 runs 32 iterations: each halves the angle step, so the result is good to
    // about 2^-30 plus the table rounding; 1e-8 leaves two orders of margin.
    const FIX_TRIG_TOL: f64 = 1e-8;

    #[test]
    fn fixed_trig_matches_f64() {
        let mut a = -3.1;
        while a < 3.1 {
            let f = Fix::from_f64(a);
            assert!((f.sin().to_f64() - a.sin()).abs() < FIX_TRIG_TOL, "sin {a}");
            assert!((f.cos().to_f64() - a.cos()).abs() < FIX_TRIG_TOL, "cos {a}");
            a += 0.013;
        }
        for &(y, x) in &[
            (1.0, 2.0),
            (-3.0, 0.5),
            (0.2, -4.0),
            (-1.0, -1.0),
            (5.0, 0.0),
            (0.0, -2.0),
        ] {
            let got = Fix::from_f64(y).atan2(Fix::from_f64(x)).to_f64();
            assert!(
                (got - f64::atan2(y, x)).abs() < FIX_TRIG_TOL,
                "atan2({y}, {x}) = {got}"
            );
        }
        for &v in &[-50.0, -1.5, -0.3, 0.0, 0.7, 2.0, 1e4] {
            let got = Fix::from_f64(v).atan().to_f64();
            assert!(
                (got - f64::atan(v)).abs() < FIX_TRIG_TOL,
                "atan({v}) = {got}"
            );
        }
        for &v in &[1e-6, 0.25, 2.0, 1234.5, 1e9] {
            let got = Fix::from_f64(v).sqrt().to_f64();
            // v itself is rounded to half an LSB (2^-33) and the square of the result is truncated
            // to one LSB (2^-32), so the root is good to 1.5 * 2^-32 / (2 sqrt v), plus one LSB of
            // its own, plus f64's relative 1e-12 for v >= 2^28.
            let lsb = 2f64.powi(-32);
            let tol = 1.5 * lsb / (2.0 * v.sqrt()) + lsb + 1e-12 * v.sqrt();
            assert!((got - v.sqrt()).abs() <= tol, "sqrt({v}) = {got}");
        }
    }

    #[test]
    fn fixed_saturates_instead_of_panicking() {
        let big = Fix::from_f64(2.0e9);
        assert_eq!(
            (big * big).to_f64(),
            fixed::types::I32F32::MAX.to_num::<f64>()
        );
        assert_eq!(
            (Fix::one() / Fix::zero()).to_f64(),
            fixed::types::I32F32::MAX.to_num::<f64>()
        );
        assert_eq!(Fix::from_f64(f64::NAN).to_f64(), 0.0);
    }

    #[test]
    fn clamp_maps_nan_to_low_bound() {
        assert_eq!(f64::NAN.clamp_real(-1.0, 1.0), -1.0);
    }

    trait ClampReal {
        fn clamp_real(self, lo: Self, hi: Self) -> Self;
    }
    impl ClampReal for f64 {
        fn clamp_real(self, lo: f64, hi: f64) -> f64 {
            Real::clamp(self, lo, hi)
        }
    }
}
