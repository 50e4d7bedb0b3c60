//! Fixed-point kernels on the raw bits of a Q31.32 number (`i64`, value = bits / 2^32): CORDIC
//! sine/cosine and arc tangent, a digit-by-digit square root and rounding, in integer arithmetic
//! only (no `f64`, no floating point at all, no per-call set-up).
//!
//! The CORDIC iterations run in Q3.60 (`i64`, value = bits / 2^60) so that the rounding of the
//! shifts stays far below the Q31.32 result's resolution. The angle table atan(2^-i) and the gain
//! prod 1/sqrt(1 + 2^-2i) are computed at compile time (`const fn`, `u128` series in Q124).
//!
//! Errors against `f64` on the exact value of the argument (asserted in the tests of
//! `crate::scalar`), with 1 LSB = 2^-32 = 2.3e-10:
//!
//! | function | range | max error |
//! |---|---|---|
//! | [`sin_cos`] | every Q31.32 angle, \|x\| <= pi: | 2 LSB (4.7e-10) absolute, plus 2^-61 (k 2 pi) beyond |
//! | [`atan2`] | every pair of Q31.32 numbers | 2 LSB absolute |
//! | [`sqrt`] | every non-negative Q31.32 number | 0.5 LSB (rounded to nearest) |
//! | [`round`], [`floor`] | every Q31.32 number | exact (saturating at the range's ends) |

/// Fraction bits of the Q31.32 format.
pub const FRAC: u32 = 32;
/// 1 in Q31.32.
pub const ONE: i64 = 1 << FRAC;
/// pi in Q31.32 (rounded to nearest).
pub const PI: i64 = 13_493_037_705;
/// pi/2 in Q31.32 (rounded to nearest).
pub const FRAC_PI_2: i64 = 6_746_518_852;

/// Fraction bits of the internal CORDIC format Q3.60.
const W: u32 = 60;
/// CORDIC iterations: the residual angle after N steps is below atan(2^-(N-1)) = 2^-33.
const N: usize = 34;

/// 1 in Q124, the working format of the compile-time series.
const Q124_ONE: u128 = 1 << 124;

/// atan(1/n) in Q124 by its alternating series (n >= 2).
const fn atan_inv_q124(n: u128) -> u128 {
    let n2 = n * n;
    let mut p = Q124_ONE / n; // n^-(2k+1)
    let mut sum = 0u128;
    let mut k = 0u128;
    while p > 0 {
        let term = p / (2 * k + 1);
        if k % 2 == 0 {
            sum += term;
        } else {
            sum -= term;
        }
        p /= n2;
        k += 1;
    }
    sum
}

/// atan(2^-i) in Q124: Machin's formula for i = 0, the series in powers of 2^-2i otherwise.
const fn atan_pow2_q124(i: u32) -> u128 {
    if i == 0 {
        return 4 * atan_inv_q124(5) - atan_inv_q124(239);
    }
    let mut sum = 0u128;
    let mut k = 0u32;
    while i * (2 * k + 1) <= 124 {
        let term = (1u128 << (124 - i * (2 * k + 1))) / (2 * k as u128 + 1);
        if k % 2 == 0 {
            sum += term;
        } else {
            sum -= term;
        }
        k += 1;
    }
    sum
}

/// Rounds a Q124 number to Q60.
const fn q124_to_q60(v: u128) -> i64 {
    ((v + (1 << 63)) >> 64) as i64
}

const fn atan_table() -> [i64; N] {
    let mut t = [0i64; N];
    let mut i = 0;
    while i < N {
        t[i] = q124_to_q60(atan_pow2_q124(i as u32));
        i += 1;
    }
    t
}

/// Integer square root (floor) of a u128, by Newton's iteration from above.
const fn isqrt_u128(v: u128) -> u128 {
    if v < 2 {
        return v;
    }
    let mut x = v;
    let mut y = x / 2 + 1;
    while y < x {
        x = y;
        y = (x + v / x) / 2;
    }
    x
}

/// The rotation gain's inverse, prod_{i<N} 1/sqrt(1 + 2^-2i), in Q60.
const fn gain_q60() -> i64 {
    // P = prod (1 + 2^-2i) in Q124 (P < 2.7, so it fits).
    let mut p = Q124_ONE;
    let mut i = 0;
    while i < N {
        p += p >> (2 * i);
        i += 1;
    }
    // sqrt(P) in Q62, then 2^122 / sqrt(P) in Q60, rounded.
    let root = isqrt_u128(p);
    (((1u128 << 122) + root / 2) / root) as i64
}

/// atan(2^-i) in Q60, i < N (compile time).
pub const ATAN_TABLE: [i64; N] = atan_table();
/// CORDIC's inverse gain in Q60 (compile time), 0.607252935...
pub const GAIN: i64 = gain_q60();

/// pi, pi/2 and 2 pi in Q60 (from the table: atan(1) = pi/4).
const PI_Q60: i64 = ATAN_TABLE[0] * 4;
const FRAC_PI_2_Q60: i64 = ATAN_TABLE[0] * 2;
const TWO_PI_Q60: i128 = (ATAN_TABLE[0] as i128) * 8;

/// Q60 to Q31.32, rounded to nearest.
#[inline]
const fn q60_to_q32(v: i64) -> i64 {
    (v + (1 << (W - FRAC - 1))) >> (W - FRAC)
}

/// Sine and cosine of a Q31.32 angle (rad), as Q31.32: one CORDIC rotation.
#[inline]
pub fn sin_cos(angle: i64) -> (i64, i64) {
    // Reduce to [-pi, pi] in Q60. Inside it the shift is exact; beyond, the multiple of 2 pi is
    // taken in i128 with 2 pi to 2^-60 (k < 2^29, so the reduction adds below 2^-31 LSB).
    let mut z = if angle <= PI && angle >= -PI {
        angle << (W - FRAC)
    } else {
        let a = (angle as i128) << (W - FRAC);
        let k = (a + TWO_PI_Q60 / 2).div_euclid(TWO_PI_Q60);
        (a - k * TWO_PI_Q60) as i64
    };
    // Fold into [-pi/2, pi/2]: sin and cos change sign together.
    let mut negate = false;
    if z > FRAC_PI_2_Q60 {
        z -= PI_Q60;
        negate = true;
    } else if z < -FRAC_PI_2_Q60 {
        z += PI_Q60;
        negate = true;
    }
    let mut x = GAIN;
    let mut y = 0i64;
    let mut i = 0;
    while i < N {
        let dx = y >> i;
        let dy = x >> i;
        if z >= 0 {
            x -= dx;
            y += dy;
            z -= ATAN_TABLE[i];
        } else {
            x += dx;
            y -= dy;
            z += ATAN_TABLE[i];
        }
        i += 1;
    }
    let (s, c) = (q60_to_q32(y), q60_to_q32(x));
    if negate {
        (-s, -c)
    } else {
        (s, c)
    }
}

/// Four-quadrant arc tangent of y / x (Q31.32 each) in [-pi, pi] as Q31.32, by CORDIC vectoring
/// (no division); atan2(0, 0) = 0, y = 0 with x < 0 gives +pi.
#[inline]
pub fn atan2(y: i64, x: i64) -> i64 {
    if y == 0 && x == 0 {
        return 0;
    }
    let ax = x.unsigned_abs();
    let ay = y.unsigned_abs();
    // Normalise so the larger magnitude is in [2^58, 2^59): the vectoring grows the vector by
    // 1.65 at most, which keeps every intermediate below 2^61.
    let big = if ax > ay { ax } else { ay };
    let lz = big.leading_zeros() as i32;
    let shift = lz - 5;
    let (mut vx, mut vy) = if shift >= 0 {
        ((ax << shift) as i64, (ay << shift) as i64)
    } else {
        ((ax >> -shift) as i64, (ay >> -shift) as i64)
    };
    let mut z = 0i64;
    let mut i = 0;
    while i < N {
        let dx = vy >> i;
        let dy = vx >> i;
        if vy > 0 {
            vx += dx;
            vy -= dy;
            z += ATAN_TABLE[i];
        } else {
            vx -= dx;
            vy += dy;
            z -= ATAN_TABLE[i];
        }
        i += 1;
    }
    // z = atan(ay / ax) in [0, pi/2]; mirror into the quadrant of (x, y).
    let z = if x < 0 { PI_Q60 - z } else { z };
    let a = q60_to_q32(z);
    if y < 0 {
        -a
    } else {
        a
    }
}

/// Square root of a non-negative Q31.32 number as Q31.32, rounded to nearest (0 for v <= 0):
/// the digit-by-digit method on v 2^32 (a 96-bit radicand whose remainder fits 64 bits).
#[inline]
pub fn sqrt(v: i64) -> i64 {
    if v <= 0 {
        return 0;
    }
    let n = v as u64;
    // The radicand N = n 2^32 has its top set bit at 95 - lz; start at that bit pair.
    let top_bit = 95 - n.leading_zeros();
    let mut j = top_bit / 2 + 1;
    let mut rem = 0u64;
    let mut root = 0u64;
    while j > 0 {
        j -= 1;
        let pair = if 2 * j >= FRAC {
            (n >> (2 * j - FRAC)) & 3
        } else {
            0
        };
        rem = (rem << 2) | pair;
        let trial = (root << 2) | 1;
        if rem >= trial {
            rem -= trial;
            root = (root << 1) | 1;
        } else {
            root <<= 1;
        }
    }
    // N - root^2 = rem; N >= (root + 1/2)^2 exactly when rem > root.
    if rem > root {
        root += 1;
    }
    root as i64
}

/// The largest integer not above v (Q31.32 bits in, bits out).
#[inline]
pub const fn floor(v: i64) -> i64 {
    v & !(ONE - 1)
}

/// The nearest integer, halves away from zero, saturating at the range's ends.
#[inline]
pub const fn round(v: i64) -> i64 {
    if v >= 0 {
        floor(v.saturating_add(ONE / 2))
    } else {
        floor(v.saturating_neg().saturating_add(ONE / 2)).saturating_neg()
    }
}
