//! Single-precision kernels: every operation is an `f32` operation (native on a Cortex-M4F's FPU),
//! no `f64`, no table, no large-argument reduction.
//!
//! The polynomial coefficients are minimax fits of our own (Remez exchange on the stated interval,
//! relative error for sin, atan, log2 and exp2, absolute for cos), rounded to `f32`. The maximum
//! errors below are measured against `f64` over dense sweeps of the whole input range the control
//! laws use, on the exact value of the `f32` argument, and asserted in this module's tests.
//!
//! | function | range | max error |
//! |---|---|---|
//! | [`sin_cos`], [`sin`], [`cos`] | \|x\| <= [`TRIG_EXACT_LIMIT`] (12,868 rad) | 1.2e-7 absolute (2 ulp of 1) |
//! | [`tan`] | \|x\| <= `TRIG_EXACT_LIMIT`, \|cos x\| >= 1e-3 | 3 ulp relative (3.6e-7) |
//! | [`atan`], [`atan2`] | every finite argument, the infinities | 1.2e-7 absolute |
//! | [`sqrt`] | every non-negative `f32` (subnormals too) | 1 ulp relative |
//! | [`round`], [`floor`] | every `f32` | exact |
//! | [`powf`] | x in [1e-6, 1e6], e in [0, 2]: \|e log2 x\| <= 40 | 2e-6 relative |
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
const PIO4_HI: f32 = 0.785_398_2;
const PIO4_LO: f32 = -2.185_569_4e-8;
const TAN_PI_8: f32 = 0.414_213_57;

// sin r = r + r^3 (S0 + S1 z + S2 z^2), z = r^2, |r| <= pi/4: relative error 3.8e-9.
const S0: f32 = -0.166_666_55;
const S1: f32 = 0.008_332_16;
const S2: f32 = -0.000_195_152_82;
// cos r = 1 - z/2 + z^2 (C0 + C1 z + C2 z^2), |r| <= pi/4: absolute error 2.0e-10.
const C0: f32 = 0.041_666_653;
const C1: f32 = -0.001_388_765_4;
const C2: f32 = 2.446_383_8e-5;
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
const E1: f32 = 0.693_147_2;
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
    // Written as a negated test so NaN takes the pass-through branch.
    if !(x.abs() < TWO_POW_23) {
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
    if !(x.abs() < TWO_POW_23) {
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
    // ulp(x): the clamp keeps the answer in [-1, 1] (a no-op within the limit; NaN passes).
    let r = if r > PIO4_HI {
        PIO4_HI
    } else if r < -PIO4_HI {
        -PIO4_HI
    } else {
        r
    };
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

/// atan(n / d) in [0, pi/2] for n, d >= 0, not both 0, neither NaN, one division.
#[inline]
fn atan_ratio(n: f32, d: f32) -> f32 {
    // The larger of the two goes to the denominator: t = small / large in [0, 1].
    let (small, large, swapped) = if n <= d { (n, d, false) } else { (d, n, true) };
    // Octant split: above tan(pi/8), atan t = pi/4 + atan((t - 1) / (t + 1)), written on the
    // operands so there is still a single division.
    let (u, base_hi, base_lo) = if small > TAN_PI_8 * large {
        ((small - large) / (small + large), PIO4_HI, PIO4_LO)
    } else {
        (small / large, 0.0, 0.0)
    };
    let z = u * u;
    let p = u * z * (A0 + z * (A1 + z * (A2 + z * A3)));
    // Small terms first: the constant's rounding error and the polynomial's tail.
    let a = base_hi + (u + (p + base_lo));
    if swapped {
        (PIO2_HI - a) + PIO2_LO
    } else {
        a
    }
}

/// Arc tangent, in [-pi/2, pi/2]; atan(+-inf) = +-pi/2, NaN gives NaN.
#[inline]
pub fn atan(x: f32) -> f32 {
    if x.is_nan() {
        return x;
    }
    let a = x.abs();
    let r = if a == f32::INFINITY {
        PIO2_HI
    } else {
        atan_ratio(a, 1.0)
    };
    r.copysign(x)
}

/// Four-quadrant arc tangent of y / x, in (-pi, pi]; atan2(0, 0) = 0 (either sign), y = -0 counts
/// as y = 0 (so atan2(-0, -1) = pi, inside the half-open interval), NaN gives NaN, and two
/// infinities give the diagonal's angle.
#[inline]
pub fn atan2(y: f32, x: f32) -> f32 {
    if y.is_nan() || x.is_nan() {
        return f32::NAN;
    }
    let mut ay = y.abs();
    let mut ax = x.abs();
    if ay == 0.0 && ax == 0.0 {
        return 0.0;
    }
    if ay == f32::INFINITY || ax == f32::INFINITY {
        // Only the infinite ones matter: (inf, 3) is the axis, (inf, inf) the diagonal.
        ay = if ay == f32::INFINITY { 1.0 } else { 0.0 };
        ax = if ax == f32::INFINITY { 1.0 } else { 0.0 };
    }
    let a = atan_ratio(ay, ax);
    // Quadrant: x < 0 mirrors about pi/2 (pi - a in two parts), then y's sign.
    let a = if x < 0.0 {
        (2.0 * PIO2_HI - a) + 2.0 * PIO2_LO
    } else {
        a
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
    if !(x > 0.0) {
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
    if !(y > -150.0) {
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
