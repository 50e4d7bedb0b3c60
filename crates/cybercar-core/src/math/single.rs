//! Single-precision kernels: every operation is an `f32` operation (native on a Cortex-M4F's FPU),
//! no `f64`, no table, no large-argument reduction.
//!
//! The polynomial coefficients are minimax fits of our own (Remez exchange on the stated interval,
//! relative error for sin, atan, log2 and exp2, absolute for cos), rounded to `f32`. The maximum
//! errors below are measured against `f64` over dense sweeps of the whole input range the control
//! laws use, on the exact value of the `f32` argument, and asserted in this module's tests.
//!
//! | function | range | budget (measured) |
//! |---|---|---|
//! | [`sin_cos`], [`sin`], [`cos`] | \|x\| <= [`TRIG_EXACT_LIMIT`] (12,868 rad) | 1.2e-7 absolute (9.3e-8) |
//! | [`tan`] | \|x\| <= 1.5 (steering angles) | 3.6e-7 relative (2.1e-7) |
//! | [`tan`] | \|x\| <= 12,000, \|sin x\|, \|cos x\| >= 1e-3 | 1.2e-7 (1/\|sin\| + 1/\|cos\|) relative + 1 ulp |
//! | [`atan`] | every `f32` and +-inf | 1.2e-7 absolute and 2.4e-7 relative (1.1e-7 absolute) |
//! | [`atan2`] | every pair, subnormal to `f32::MAX` | 1.2e-7 + half an ulp of the result (2.4e-7) |
//! | [`sqrt`] | every positive `f32`, subnormals too | 1 ulp (0.84 ulp) |
//! | [`round`], [`floor`] | every `f32` | exact |
//! | [`powf`] | x in [1e-6, 1e6], e in [0, 2] (\|e log2 x\| <= 40) | 3e-6 relative (2.6e-6) |
//!
//! Beyond `TRIG_EXACT_LIMIT` the sine and cosine are those of an angle within 2 ulp(x) of x (there
//! the argument itself is only known to ulp(x) >= 1e-3 rad): always finite, in [-1, 1], with
//! sin^2 + cos^2 = 1 within 3 ulp; NaN and the infinities give NaN.

/// Largest |x| (rad) for which the Cody-Waite reduction of [`sin_cos`] is exact: k pi/2 with
/// |k| < 2^13, so that k times the 11-bit leading parts of pi/2 is an exact `f32` product.
pub const TRIG_EXACT_LIMIT: f32 = 12_868.0;

// pi/2 = P1 + P2 + P3: P1, P2 carry 11 significant bits each (k * P1, k * P2 exact for |k| < 2^13),
// P3 is the rest rounded to f32 (the sum is pi/2 to 1.8e-15).
const PIO2_P1: f32 = 1.570_312_5;
const PIO2_P2: f32 = 0.000_483_751_3;
const PIO2_P3: f32 = 7.549_79e-8;
const FRAC_2_PI: f32 = 0.636_619_75;
// pi/2 and pi/4 as f32 plus the rounding error of each (for the atan kernels' final additions).
const PIO2_HI: f32 = 1.570_796_4;
const PIO2_LO: f32 = -4.371_139e-8;
const PIO4_HI: f32 = core::f32::consts::FRAC_PI_4;
const PIO4_LO: f32 = -2.185_569_4e-8;
const PI_HI: f32 = core::f32::consts::PI;
const PI_LO: f32 = -8.742_278e-8;
const TAN_PI_8: f32 = 0.414_213_57;

// The kernels' interval: pi/4 plus the reduction's slack. k = round(x 2/pi) is computed from a
// rounded product, so near an octant boundary k can be the other neighbour and r exceed pi/4 by
// up to |x| 2^-24 (7.7e-4 rad at TRIG_EXACT_LIMIT): the fits cover [0, 0.7862].
const R_MAX: f32 = 0.786_2;
// sin r = r + r^3 (S0 + S1 z + S2 z^2), z = r^2, |r| <= R_MAX: relative error 3.8e-9.
const S0: f32 = -0.166_666_55;
const S1: f32 = 0.008_332_156;
const S2: f32 = -0.000_195_146_19;
// cos r = 1 - z/2 + z^2 (C0 + C1 z + C2 z^2), |r| <= R_MAX: absolute error 2.0e-10.
const C0: f32 = 0.041_666_653;
const C1: f32 = -0.001_388_764_9;
const C2: f32 = 2.446_315_2e-5;
// atan u = u + u^3 (A0 + A1 z + A2 z^2 + A3 z^3), |u| <= tan(pi/8): relative error 2.1e-8.
const A0: f32 = -0.333_329_5;
const A1: f32 = 0.199_777_1;
const A2: f32 = -0.138_776_8;
const A3: f32 = 0.080_537_23;
// log2 m = f (L0 + L1 z + L2 z^2 + L3 z^3), f = (m - 1) / (m + 1), m in [sqrt(1/2), sqrt 2):
// relative error 6.9e-10.
const L0: f32 = 2.885_39;
const L1: f32 = 0.961_798_85;
const L2: f32 = 0.576_714_4;
const L3: f32 = 0.431_735_87;
// 2^r = 1 + r (E1 + r (E2 + ...)), |r| <= 1/2: relative error 1.9e-9.
const E1: f32 = core::f32::consts::LN_2;
const E2: f32 = 0.240_226_46;
const E3: f32 = 0.055_503_286;
const E4: f32 = 0.009_618_489;
const E5: f32 = 0.001_339_993_1;
const E6: f32 = 0.000_153_458_12;

/// 2^23: every `f32` at least this large in magnitude is an integer.
const TWO_POW_23: f32 = 8_388_608.0;

/// Rounds to the nearest integer, halves away from zero (as C's `roundf`); exact for every `f32`,
/// NaN and the infinities pass through.
#[inline]
pub fn round(x: f32) -> f32 {
    // NaN and the infinities pass through, as do integers beyond 2^23.
    if x.is_nan() || x.abs() >= TWO_POW_23 {
        return x;
    }
    // |x| < 2^23 fits an i32; the cast truncates toward zero and the difference is exact.
    let t = x as i32 as f32;
    let d = x - t;
    if d >= 0.5 {
        t + 1.0
    } else if d <= -0.5 {
        t - 1.0
    } else {
        // Keeps the sign of a zero result (round(-0.3) = -0), like roundf.
        t.copysign(x)
    }
}

/// The largest integer not above `x`; exact for every `f32`, NaN and the infinities pass through.
#[inline]
pub fn floor(x: f32) -> f32 {
    if x.is_nan() || x.abs() >= TWO_POW_23 {
        return x;
    }
    let t = x as i32 as f32;
    if t > x {
        t - 1.0
    } else {
        t.copysign(x)
    }
}

/// Reduces x to r in [-pi/4, pi/4] and the quadrant q (x = r + q pi/2 + a multiple of 2 pi).
#[inline]
fn reduce_pio2(x: f32) -> (f32, i32) {
    let k = round(x * FRAC_2_PI);
    // Cody-Waite: the first two products are exact for |k| < 2^13 and each subtraction is exact
    // or loses at most half an ulp of the small remainder.
    let r = ((x - k * PIO2_P1) - k * PIO2_P2) - k * PIO2_P3;
    // Beyond TRIG_EXACT_LIMIT the products round and r can leave the kernels' interval by about
    // ulp(x): the clamp keeps the answer in [-1, 1] (a no-op within the limit).
    let r = r.clamp(-R_MAX, R_MAX);
    // A saturating cast: beyond 2^31 the quadrant is arbitrary but defined.
    (r, (k as i32) & 3)
}

#[inline]
fn sin_kernel(r: f32, z: f32) -> f32 {
    r + r * z * (S0 + z * (S1 + z * S2))
}

#[inline]
fn cos_kernel(z: f32) -> f32 {
    (1.0 - 0.5 * z) + z * z * (C0 + z * (C1 + z * C2))
}

/// Sine and cosine of x (rad) from one range reduction. See the module table for the error.
#[inline]
pub fn sin_cos(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    let (r, q) = reduce_pio2(x);
    let z = r * r;
    let s = sin_kernel(r, z);
    let c = cos_kernel(z);
    match q {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// Sine of x (rad).
#[inline]
pub fn sin(x: f32) -> f32 {
    sin_cos(x).0
}

/// Cosine of x (rad).
#[inline]
pub fn cos(x: f32) -> f32 {
    sin_cos(x).1
}

/// Tangent of x (rad): the kernels' sine over cosine, one division.
#[inline]
pub fn tan(x: f32) -> f32 {
    if !x.is_finite() {
        return f32::NAN;
    }
    let (r, q) = reduce_pio2(x);
    let z = r * r;
    let s = sin_kernel(r, z);
    let c = cos_kernel(z);
    // tan(r + pi/2) = -cot(r); the quadrant's parity is all that matters (period pi).
    if q & 1 == 0 {
        s / c
    } else {
        -c / s
    }
}

/// atan(n / d) in [0, pi/2] for n, d >= 0, not both 0, neither NaN, one division, as an exact
/// constant `hi` (0, pi/4 or pi/2 in f32) and the rest `lo`: the value is hi + lo, and the caller
/// rounds once when it adds them (or first folds hi into its own constant).
#[inline]
fn atan_ratio(n: f32, d: f32) -> (f32, f32) {
    // The larger of the two goes to the denominator: t = small / large in [0, 1].
    let (small, large, swapped) = if n <= d { (n, d, false) } else { (d, n, true) };
    // Keep both normal and their sum finite: scale by 2^-64 or 2^64 (exact) at the range's ends,
    // so the octant test and the division see full precision.
    let (small, large) = if large > 1.0e30 {
        (small * 5.421_011e-20, large * 5.421_011e-20)
    } else if large < 1.0e-30 {
        (small * 1.844_674_4e19, large * 1.844_674_4e19)
    } else {
        (small, large)
    };
    atan_normal(small, large, swapped)
}

/// [`atan_ratio`] once the operands are ordered (`small <= large`, `swapped` if they were not)
/// and `large` is in [1e-30, 1e30] (no scaling needed).
#[inline]
fn atan_normal(small: f32, large: f32, swapped: bool) -> (f32, f32) {
    // Octant split: above tan(pi/8), atan t = pi/4 + atan((t - 1) / (t + 1)), written on the
    // operands so there is still a single division.
    let (u, base_hi, base_lo) = if small > TAN_PI_8 * large {
        ((small - large) / (small + large), PIO4_HI, PIO4_LO)
    } else {
        (small / large, 0.0, 0.0)
    };
    let z = u * u;
    let t = u + u * z * (A0 + z * (A1 + z * (A2 + z * A3)));
    if swapped {
        // pi/2 - (base + t); PIO2_HI - base_hi is exact (f32 pi/2 is twice f32 pi/4).
        (PIO2_HI - base_hi, (PIO2_LO - base_lo) - t)
    } else {
        (base_hi, base_lo + t)
    }
}

/// Arc tangent, in [-pi/2, pi/2]; atan(+-inf) = +-pi/2, NaN gives NaN.
#[inline]
pub fn atan(x: f32) -> f32 {
    let a = x.abs();
    // One test on the common path: NaN and the infinities fail it.
    if !a.is_finite() {
        return if x.is_nan() { x } else { PIO2_HI.copysign(x) };
    }
    // atan_ratio(a, 1) without its range scaling where it would not scale (1 is one operand,
    // the other at most 1e30): the same operations, so the same result.
    let (hi, lo) = if a <= 1.0 {
        atan_normal(a, 1.0, false)
    } else if a <= 1.0e30 {
        atan_normal(1.0, a, true)
    } else {
        atan_ratio(a, 1.0)
    };
    (hi + lo).copysign(x)
}

/// Four-quadrant arc tangent of y / x, in (-pi, pi]; atan2(0, 0) = 0 (either sign), y = -0 counts
/// as y = 0 (so atan2(-0, -1) = pi, inside the half-open interval), NaN gives NaN, and two
/// infinities give the diagonal's angle.
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    let mut ay = y.abs();
    let mut ax = x.abs();
    // One test on the common path (finite operands); NaN and the infinities fail it.
    if !(ay.is_finite() && ax.is_finite()) {
        if y.is_nan() || x.is_nan() {
            return f32::NAN;
        }
        // Only the infinite ones matter: (inf, 3) is the axis, (inf, inf) the diagonal.
        ay = if ay == f32::INFINITY { 1.0 } else { 0.0 };
        ax = if ax == f32::INFINITY { 1.0 } else { 0.0 };
    } else if ay == 0.0 && ax == 0.0 {
        return 0.0;
    }
    let (hi, lo) = atan_ratio(ay, ax);
    // Quadrant: x < 0 mirrors about pi/2 (pi - a, constants first), then y's sign.
    let a = if x < 0.0 {
        (PI_HI - hi) + (PI_LO - lo)
    } else {
        hi + lo
    };
    if y < 0.0 {
        -a
    } else {
        a
    }
}

/// Square root of x >= 0 (NaN for x < 0 and NaN, +inf for +inf), to 1 ulp, in `f32` arithmetic.
///
/// The FPU's `vsqrt.f32` is not reachable from stable Rust 1.95 in `no_std` without `unsafe`
/// (`core::f32::math::sqrt` is unstable and libm's `sqrtf` is an integer routine on ARM), so
/// this is the reciprocal square root by the exponent-halving bit trick, two Newton steps
/// (relative error 3.4e-2 -> 1.8e-3 -> 4.7e-6) and one Heron correction of x r (which squares
/// the error to below the rounding): 13 multiplications and additions, no division.
#[inline]
pub fn sqrt(x: f32) -> f32 {
    if x.is_nan() || x <= 0.0 {
        return if x == 0.0 { x } else { f32::NAN };
    }
    if x == f32::INFINITY {
        return x;
    }
    // Subnormals and tiny numbers: scale by 2^64 (root by 2^32) so the bit trick sees a normal.
    let (x, scale) = if x < 1.0e-30 {
        (x * 1.844_674_4e19, 2.328_306_4e-10)
    } else {
        (x, 1.0)
    };
    let mut y = f32::from_bits(0x5f37_5a86 - (x.to_bits() >> 1));
    let h = 0.5 * x;
    y *= 1.5 - h * y * y;
    y *= 1.5 - h * y * y;
    let s = x * y;
    // Heron: s + (x - s^2) / (2 s), with 1 / s = y to 4.7e-6 (enough for a correction term).
    let s = s + 0.5 * y * (x - s * s);
    s * scale
}

/// 2^y for y in [-150, 128] (0 below, +inf above), by y = n + r, |r| <= 1/2, and the exponent bits.
#[inline]
fn exp2(y: f32) -> f32 {
    if y >= 128.0 {
        return f32::INFINITY;
    }
    if y.is_nan() || y <= -150.0 {
        return if y.is_nan() { y } else { 0.0 };
    }
    let n = round(y);
    let r = y - n;
    let p = 1.0 + r * (E1 + r * (E2 + r * (E3 + r * (E4 + r * (E5 + r * E6)))));
    // 2^n in two factors so that n down to -150 and up to 127 stays representable.
    let n = n as i32;
    let n1 = n / 2;
    let n2 = n - n1;
    let f1 = f32::from_bits(((n1 + 127) as u32) << 23);
    let f2 = f32::from_bits(((n2 + 127) as u32) << 23);
    p * f1 * f2
}

/// log2 x for a positive, finite x (subnormals too).
#[inline]
fn log2(x: f32) -> f32 {
    let (x, bias) = if x < 1.0e-30 {
        (x * 1.844_674_4e19, -64)
    } else {
        (x, 0)
    };
    let b = x.to_bits();
    // x = 2^e m0 with m0 in [1, 2) from the bits, then m in [sqrt(1/2), sqrt 2) (halving is exact).
    let mut e = ((b >> 23) & 0xff) as i32 - 127 + bias;
    let mut m = f32::from_bits((b & 0x007f_ffff) | 0x3f80_0000);
    if m > core::f32::consts::SQRT_2 {
        m *= 0.5;
        e += 1;
    }
    let f = (m - 1.0) / (m + 1.0);
    let z = f * f;
    e as f32 + f * (L0 + z * (L1 + z * (L2 + z * L3)))
}

/// x^e: for x > 0 through 2^(e log2 x) (see the module table for the error); 0^e is 0 for e > 0,
/// 1 for e = 0 and +inf for e < 0; a negative x gives +-|x|^e for an integer e and NaN otherwise;
/// NaN in, NaN out (except x^0 = 1).
#[inline]
pub fn powf(x: f32, e: f32) -> f32 {
    if e == 0.0 || x == 1.0 {
        return 1.0;
    }
    if x.is_nan() || e.is_nan() {
        return f32::NAN;
    }
    if x == 0.0 {
        return if e > 0.0 { 0.0 } else { f32::INFINITY };
    }
    let a = x.abs();
    let m = if a == f32::INFINITY {
        if e > 0.0 {
            f32::INFINITY
        } else {
            0.0
        }
    } else {
        exp2(e * log2(a))
    };
    if x > 0.0 {
        return m;
    }
    if round(e) != e {
        return f32::NAN;
    }
    // An odd integer exponent keeps the sign (beyond 2^24 every f32 is even).
    let odd = e.abs() < 16_777_216.0 && (e as i32) & 1 == 1;
    if odd {
        -m
    } else {
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ulp of an f32 value's magnitude, in f64.
    fn ulp(x: f32) -> f64 {
        let a = x.abs();
        if a < f32::MIN_POSITIVE {
            return f64::from(f32::from_bits(1));
        }
        f64::from(f32::from_bits(a.to_bits() + 1)) - f64::from(a)
    }

    /// n points evenly over [lo, hi], as f32.
    fn sweep(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = f32> {
        (0..=n).map(move |i| (lo + (hi - lo) * i as f64 / n as f64) as f32)
    }

    /// +-10^(lo..hi), 40 points per decade.
    fn log_sweep(lo: i32, hi: i32) -> impl Iterator<Item = f32> {
        (lo * 40..=hi * 40).flat_map(|i| {
            let v = 10f64.powf(f64::from(i) / 40.0) as f32;
            [v, -v]
        })
    }

    // The budgets: the kernels' fit errors (module table, 4e-9 and below) are far under an f32
    // ulp, so what remains is rounding: the reduced argument (half an ulp of r), a few roundings
    // in the polynomial and the quadrant's sign flips. 2 ulp of 1 (1.2e-7) covers them.
    const TRIG_ABS: f64 = 1.2e-7;

    #[test]
    fn sin_cos_within_two_ulp_of_one_over_the_exact_range() {
        let mut worst = 0.0f64;
        let near = sweep(-7.0, 7.0, 400_000);
        let far = sweep(
            -f64::from(TRIG_EXACT_LIMIT),
            f64::from(TRIG_EXACT_LIMIT),
            400_000,
        );
        for x in near.chain(far) {
            let (s, c) = sin_cos(x);
            let (s64, c64) = (f64::from(x).sin(), f64::from(x).cos());
            worst = worst
                .max((f64::from(s) - s64).abs())
                .max((f64::from(c) - c64).abs());
            assert_eq!((sin(x), cos(x)), (s, c));
        }
        println!("sin_cos max abs error {worst:e}");
        assert!(worst <= TRIG_ABS, "{worst:e}");
        // Edge cases: exact zero, the f32 neighbours of pi/2 and pi.
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        for x in [
            core::f32::consts::FRAC_PI_2,
            -core::f32::consts::FRAC_PI_2,
            core::f32::consts::PI,
            -core::f32::consts::PI,
            1e-30,
            -1e-30,
        ] {
            let (s, c) = sin_cos(x);
            assert!((f64::from(s) - f64::from(x).sin()).abs() <= TRIG_ABS, "{x}");
            assert!((f64::from(c) - f64::from(x).cos()).abs() <= TRIG_ABS, "{x}");
        }
    }

    #[test]
    fn sin_cos_beyond_the_limit_is_bounded_and_nearly_right() {
        // Up to 2^24 the rounded products shift the angle by about ulp(x): the answer is the sine
        // of an angle within 2 ulp(x) (derivatives <= 1), plus the kernel budget.
        for x in sweep(13_000.0, 1.6e7, 200_000) {
            for x in [x, -x] {
                let (s, c) = sin_cos(x);
                let tol = 2.0 * ulp(x) + TRIG_ABS;
                assert!((f64::from(s) - f64::from(x).sin()).abs() <= tol, "sin {x}");
                assert!((f64::from(c) - f64::from(x).cos()).abs() <= tol, "cos {x}");
            }
        }
        // Anything larger: finite, in [-1, 1], on the unit circle to 3 ulp of 1.
        for x in log_sweep(7, 38).chain([f32::MAX, -f32::MAX]) {
            let (s, c) = sin_cos(x);
            assert!(s.abs() <= 1.0 && c.abs() <= 1.0, "{x}");
            let r = f64::from(s) * f64::from(s) + f64::from(c) * f64::from(c);
            assert!((r - 1.0).abs() <= 3.6e-7, "{x}: {r}");
        }
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            assert!(sin(x).is_nan() && cos(x).is_nan() && tan(x).is_nan());
        }
    }

    #[test]
    fn tan_within_budget() {
        // tan = s / c: the relative errors of s and c (each <= 2 ulp of 1 over |s| or |c|) add,
        // plus the division's half ulp. Steering angles (|x| <= 1.5): 6 ulp relative suffices.
        let mut worst = 0.0f64;
        for x in sweep(-1.5, 1.5, 300_000) {
            let t64 = f64::from(x).tan();
            let err = (f64::from(tan(x)) - t64).abs();
            let (s64, c64) = (f64::from(x).sin().abs(), f64::from(x).cos().abs());
            let tol = t64.abs() * (TRIG_ABS / s64.max(1e-30) + TRIG_ABS / c64) + ulp(tan(x));
            worst = worst.max(err / t64.abs().max(1e-30));
            assert!(err <= tol.max(1e-45), "tan {x}: {err:e} > {tol:e}");
        }
        println!("tan max rel error on [-1.5, 1.5]: {worst:e}");
        assert!(worst <= 3.6e-7, "{worst:e}");
        // The whole exact range, away from the poles.
        for x in sweep(-12_000.0, 12_000.0, 300_000) {
            let t64 = f64::from(x).tan();
            let (s64, c64) = (f64::from(x).sin().abs(), f64::from(x).cos().abs());
            if c64 < 1e-3 || s64 < 1e-3 {
                continue;
            }
            let tol = t64.abs() * (TRIG_ABS / s64 + TRIG_ABS / c64) + ulp(tan(x));
            assert!((f64::from(tan(x)) - t64).abs() <= tol, "tan {x}");
        }
        assert_eq!(tan(0.0), 0.0);
    }

    const PI64: f64 = core::f64::consts::PI;

    #[test]
    fn atan_and_atan2_within_budget() {
        // The polynomial's 2.1e-8 relative, the reduction's division (half an ulp of u) and the
        // two-part constants: 2 ulp of 1 absolute, and 2 ulp relative for small arguments.
        let mut worst = 0.0f64;
        for x in sweep(-20.0, 20.0, 400_000).chain(log_sweep(-30, 30)) {
            let a64 = f64::from(x).atan();
            let err = (f64::from(atan(x)) - a64).abs();
            worst = worst.max(err);
            assert!(
                err <= TRIG_ABS && err <= 2.4e-7 * a64.abs(),
                "atan {x}: {err:e}"
            );
        }
        println!("atan max abs error {worst:e}");
        assert_eq!(atan(0.0), 0.0);
        assert_eq!(atan(f32::INFINITY), PIO2_HI);
        assert_eq!(atan(f32::NEG_INFINITY), -PIO2_HI);
        assert!(atan(f32::NAN).is_nan());

        // atan2 on circles of radius 1e-3 m to 1e4 m (the laws' dx, dy), every direction. Near
        // +-pi the result's own ulp is 2.4e-7: budget 2 ulp of 1 plus half an ulp of the result.
        let mut worst2 = 0.0f64;
        for r in [1e-3, 0.5, 1.0, 37.0, 1e4] {
            for th in sweep(-0.999_999_9 * PI64, 0.999_999_9 * PI64, 100_000) {
                let (y, x) = (
                    (r * f64::from(th).sin()) as f32,
                    (r * f64::from(th).cos()) as f32,
                );
                let a = atan2(y, x);
                let a64 = f64::from(y).atan2(f64::from(x));
                let err = (f64::from(a) - a64).abs();
                worst2 = worst2.max(err);
                assert!(err <= TRIG_ABS + 0.5 * ulp(a), "atan2({y}, {x}): {err:e}");
                assert!(a > -core::f32::consts::PI && a <= core::f32::consts::PI);
            }
        }
        println!("atan2 max abs error {worst2:e}");
        let pi = core::f32::consts::PI;
        assert_eq!(atan2(0.0, 0.0), 0.0);
        assert_eq!(atan2(-0.0, -0.0), 0.0);
        assert_eq!(atan2(0.0, -1.0), pi);
        assert_eq!(atan2(-0.0, -1.0), pi);
        assert_eq!(atan2(0.0, 3.0), 0.0);
        assert!((atan2(2.0, 0.0) - core::f32::consts::FRAC_PI_2).abs() <= 1.2e-7);
        assert!((atan2(-2.0, 0.0) + core::f32::consts::FRAC_PI_2).abs() <= 1.2e-7);
        let inf = f32::INFINITY;
        assert!((atan2(inf, inf) - core::f32::consts::FRAC_PI_4).abs() <= 1.2e-7);
        assert!((atan2(-inf, -inf) + 3.0 * core::f32::consts::FRAC_PI_4).abs() <= 2.4e-7);
        assert!((atan2(inf, 5.0) - core::f32::consts::FRAC_PI_2).abs() <= 1.2e-7);
        assert!(atan2(1.0, f32::NAN).is_nan() && atan2(f32::NAN, 1.0).is_nan());
        // Huge and tiny operands (no overflow in the octant split).
        for (y, x) in [
            (3e38f32, 1e38f32),
            (1e-45, 3e-45),
            (1e-40, -1e38),
            (-3e38, -3e38),
        ] {
            let err = (f64::from(atan2(y, x)) - f64::from(y).atan2(f64::from(x))).abs();
            assert!(err <= 2.4e-7, "atan2({y}, {x}): {err:e}");
        }
    }

    #[test]
    fn sqrt_within_one_ulp_everywhere() {
        // Every binade from the smallest subnormal to the largest finite number, 20,000 points
        // each over [1, 4) scaled: the Heron correction leaves the rounding of its own terms,
        // under 1 ulp of the result.
        let mut worst = 0.0f64;
        for e in (-150..128).step_by(2) {
            let scale = 2f64.powi(e);
            for m in sweep(1.0, 3.999_999, 20_000) {
                let x = (f64::from(m) * scale) as f32;
                if x == 0.0 || !x.is_finite() {
                    continue;
                }
                let s = sqrt(x);
                let s64 = f64::from(x).sqrt();
                let err = (f64::from(s) - s64).abs() / ulp(s64 as f32);
                worst = worst.max(err);
                assert!(err <= 1.0, "sqrt({x}) = {s}, {err} ulp");
            }
        }
        println!("sqrt max error {worst} ulp");
        assert_eq!(sqrt(0.0), 0.0);
        assert_eq!(sqrt(1.0), 1.0);
        assert_eq!(sqrt(4.0), 2.0);
        assert_eq!(sqrt(f32::INFINITY), f32::INFINITY);
        assert!(sqrt(-1.0).is_nan() && sqrt(f32::NAN).is_nan());
        let m = sqrt(f32::MAX);
        assert!((f64::from(m) - f64::from(f32::MAX).sqrt()).abs() <= ulp(m));
    }

    #[test]
    fn round_and_floor_are_exact() {
        let cases = [
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            0.499_999_97,
            -0.499_999_97,
            1.5,
            2.5,
            -2.5,
            3.7,
            -3.7,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            16_777_217.0,
            1e30,
            -1e30,
            1e-40,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        for x in cases.into_iter().chain(sweep(-1000.0, 1000.0, 100_000)) {
            assert_eq!(round(x), f64::from(x).round() as f32, "round {x}");
            assert_eq!(floor(x), f64::from(x).floor() as f32, "floor {x}");
        }
        assert!(round(f32::NAN).is_nan() && floor(f32::NAN).is_nan());
    }

    #[test]
    fn powf_within_budget() {
        // 2^(e log2 x): an absolute error d in y = e log2 x is a relative ln 2 d in the result.
        // d: log2 x rounded to half an ulp of |log2 x| <= 20 (9.5e-7) times e <= 2, plus the
        // product's half ulp of |y| <= 40 (1.9e-6), plus the fits (below 1e-8):
        // ln 2 (1.9e-6 + 1.9e-6) = 2.6e-6, so 3e-6.
        let mut worst = 0.0f64;
        for x in log_sweep(-6, 6).filter(|x| *x > 0.0) {
            for e in sweep(0.0, 2.0, 200) {
                let p = powf(x, e);
                let p64 = f64::from(x).powf(f64::from(e));
                let rel = (f64::from(p) - p64).abs() / p64;
                worst = worst.max(rel);
                assert!(rel <= 3e-6, "powf({x}, {e}) = {p}: {rel:e}");
            }
        }
        println!("powf max rel error {worst:e}");
        assert_eq!(powf(0.0, 0.5), 0.0);
        assert_eq!(powf(0.0, 0.0), 1.0);
        assert_eq!(powf(0.0, -1.0), f32::INFINITY);
        assert_eq!(powf(1.0, 123.4), 1.0);
        assert!((powf(-2.0, 3.0) + 8.0).abs() <= 8.0 * 2e-6);
        assert!((powf(-2.0, 2.0) - 4.0).abs() <= 4.0 * 2e-6);
        assert!(powf(-2.0, 0.5).is_nan() && powf(f32::NAN, 2.0).is_nan());
        assert_eq!(powf(f32::INFINITY, 0.5), f32::INFINITY);
        assert_eq!(powf(f32::INFINITY, -0.5), 0.0);
        assert_eq!(powf(1e30, 2.0), f32::INFINITY);
        assert_eq!(powf(1e-30, 2.0), 0.0);
        // Subnormal base.
        let x = 1e-40f32;
        let p64 = f64::from(x).sqrt();
        assert!((f64::from(powf(x, 0.5)) - p64).abs() <= p64 * 3e-6);
    }
}
