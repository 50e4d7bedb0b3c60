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
//! | function | range | budget (measured) |
//! |---|---|---|
//! | [`sin_cos`] | every Q31.32 angle | 2 LSB = 4.7e-10 absolute (0.62 LSB) |
//! | [`atan2`] (and atan = atan2(v, 1)) | every pair of Q31.32 numbers | 2 LSB absolute (0.99 LSB) |
//! | [`sqrt`] | every non-negative Q31.32 number | 0.5 LSB: rounded to nearest (exact) |
//! | [`mul`], [`div`] | every pair | bit-identical to `fixed`'s saturating ops |
//! | [`round`], [`floor`] | every Q31.32 number | exact (saturating at the top) |
//!
//! `tan` is sin / cos (one CORDIC run and one [`div`]): 2 LSB (1/\|cos\| + \|sin\|/cos^2) + 1 LSB.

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

/// The rotation gain's inverse over n steps, prod_{i<n} 1/sqrt(1 + 2^-2i), in Q60.
const fn gain_q60(n: usize) -> i64 {
    // P = prod (1 + 2^-2i) in Q124 (P < 2.7, so it fits).
    let mut p = Q124_ONE;
    let mut i = 0;
    while i < n {
        p += p >> (2 * i);
        i += 1;
    }
    // sqrt(P) in Q62, then 2^122 / sqrt(P) in Q60, rounded.
    let root = isqrt_u128(p);
    (((1u128 << 122) + root / 2) / root) as i64
}

/// atan(2^-i) in Q60, i < N (compile time).
pub const ATAN_TABLE: [i64; N] = atan_table();
/// Rotation steps of [`sin_cos`] before its first-order finish: the residual angle is then below
/// atan(2^-17), whose dropped second-order terms (z^2 / 2) are below 2^-35 (0.13 LSB).
const N_ROT: usize = 18;
/// CORDIC's inverse gain over the N_ROT rotation steps, in Q60 (compile time), 0.607252935...
pub const GAIN: i64 = gain_q60(N_ROT);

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
    let mut z = if (-PI..=PI).contains(&angle) {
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
    while i < N_ROT {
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
    // The rest of the rotation, |z| < 2^-17, to first order: (x, y) += z (-y, x), with
    // 64 x 64-bit products (no division, no loop).
    let xz = ((x as i128 * z as i128) >> W) as i64;
    let yz = ((y as i128 * z as i128) >> W) as i64;
    let (x, y) = (x - yz, y + xz);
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

/// Q31.32 product a b (bits in, bits out), rounded toward minus infinity and saturating on
/// overflow (as `fixed`'s `saturating_mul`, bit for bit).
///
/// Four 32 x 32 -> 64-bit products of the magnitudes (`umull` on a Cortex-M4) instead of the
/// sign-extended 128 x 128-bit multiplication a generic `i128` product lowers to (~70
/// instructions there, ~25 here).
#[inline]
pub fn mul(a: i64, b: i64) -> i64 {
    let neg = (a < 0) != (b < 0);
    let (x, y) = (a.unsigned_abs(), b.unsigned_abs());
    let (x0, x1) = (x & 0xffff_ffff, x >> 32);
    let (y0, y1) = (y & 0xffff_ffff, y >> 32);
    let p00 = x0 * y0;
    let p01 = x0 * y1;
    let p10 = x1 * y0;
    let p11 = x1 * y1;
    // |a b| >> 32 = p11 2^32 + p01 + p10 + (p00 >> 32); p11 >= 2^32 already overflows.
    let saturated = if neg { i64::MIN } else { i64::MAX };
    if p11 >> 32 != 0 {
        return saturated;
    }
    let (m, c1) = (p11 << 32).overflowing_add(p01);
    let (m, c2) = m.overflowing_add(p10);
    let (m, c3) = m.overflowing_add(p00 >> 32);
    if c1 || c2 || c3 {
        return saturated;
    }
    if neg {
        // floor(-|p| / 2^32) = -ceil(|p| / 2^32): one more when the dropped bits are not 0.
        let m = m as u128 + u128::from(p00 & 0xffff_ffff != 0);
        if m > 1 << 63 {
            i64::MIN
        } else {
            (m as i64).wrapping_neg()
        }
    } else if m > i64::MAX as u64 {
        i64::MAX
    } else {
        m as i64
    }
}

/// Q31.32 quotient a / b (bits in, bits out), truncated toward zero and saturating on overflow
/// (as `fixed`'s `saturating_div`, bit for bit); b = 0 gives the largest value of a's sign and
/// 0 / 0 gives 0.
///
/// A 96-by-64-bit division without `u128`: the integer part from one 64-bit division, then the
/// 32 fraction bits in chunks of as many bits as the divisor leaves free (one chunk of 31 and one
/// of 1 for a divisor near 1), each a 64-bit division. The generic `u128` division it replaces
/// was a bit-serial loop of ~1,900 instructions on a Cortex-M4.
#[inline]
pub fn div(a: i64, b: i64) -> i64 {
    let neg = (a < 0) != (b < 0);
    let saturated = if neg { i64::MIN } else { i64::MAX };
    if b == 0 {
        return if a == 0 { 0 } else { saturated };
    }
    let n = a.unsigned_abs();
    let d = b.unsigned_abs();
    let int = n / d;
    if int >= 1 << 31 {
        return saturated;
    }
    let mut r = n % d;
    let mut q = int << FRAC;
    let free = d.leading_zeros();
    if free == 0 {
        // |b| = 2^63 (b = i64::MIN): a / b is |a| / 2^31 exactly, no remainder chunks needed.
        q = n >> 31;
    } else {
        let mut left = FRAC;
        while left > 0 {
            let k = if free < left { free } else { left };
            // r < d < 2^(64 - free), so r << k fits.
            let t = r << k;
            left -= k;
            q += (t / d) << left;
            r = t % d;
        }
    }
    if neg {
        if q > 1 << 63 {
            i64::MIN
        } else {
            (q as i64).wrapping_neg()
        }
    } else if q > i64::MAX as u64 {
        i64::MAX
    } else {
        q as i64
    }
}

/// The largest integer not above v (Q31.32 bits in, bits out).
#[inline]
pub const fn floor(v: i64) -> i64 {
    v & !(ONE - 1)
}

/// The nearest integer, halves away from zero, saturating at the top of the range (where the
/// nearest integer, 2^31, is not representable).
#[inline]
pub const fn round(v: i64) -> i64 {
    let f = floor(v);
    let d = v - f; // in [0, 1), exact
    if d > ONE / 2 || (d == ONE / 2 && v >= 0) {
        f.saturating_add(ONE)
    } else {
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LSB: f64 = 1.0 / 4_294_967_296.0;

    fn val(bits: i64) -> f64 {
        bits as f64 * LSB
    }

    fn bits(v: f64) -> i64 {
        (v / LSB).round() as i64
    }

    fn sweep(lo: f64, hi: f64, n: usize) -> impl Iterator<Item = i64> {
        (0..=n).map(move |i| bits(lo + (hi - lo) * i as f64 / n as f64))
    }

    // Budget of sin_cos and atan2: the residual angle (atan2: after N = 34 steps, 2^-33 = 0.5
    // LSB; sin_cos: the first-order finish's dropped z^2 / 2 < 2^-35), the output's rounding
    // (0.5 LSB) and the Q60 shifts' truncation (34 * 2^-60, nil): 1 LSB, and 2 LSB leaves room
    // for the table's rounding and the gain's. Measured: 0.62 LSB (sin_cos), 0.99 LSB (atan2).
    const CORDIC_ABS: f64 = 2.0 * LSB;

    #[test]
    fn compile_time_tables_match_f64() {
        for (i, &t) in ATAN_TABLE.iter().enumerate() {
            let exact = (2f64.powi(-(i as i32))).atan();
            // f64's own atan is good to 1 ulp (2^-53 relative); the table is rounded to 2^-61.
            assert!(
                (t as f64 / 2f64.powi(60) - exact).abs() <= exact * 3e-16 + 2f64.powi(-61),
                "atan(2^-{i})"
            );
        }
        let g: f64 = (0..N_ROT)
            .map(|i| 1.0 / (1.0 + 4f64.powi(-(i as i32))).sqrt())
            .product();
        assert!((GAIN as f64 / 2f64.powi(60) - g).abs() <= 1e-15, "{g}");
        assert_eq!(PI, bits(core::f64::consts::PI));
        assert_eq!(FRAC_PI_2, bits(core::f64::consts::FRAC_PI_2));
    }

    #[test]
    fn sin_cos_within_two_lsb() {
        let mut worst = 0.0f64;
        let far = [-2147483600.0, -1e6, -12345.678, 1000.0, 7e5, 2147483600.0]
            .into_iter()
            .map(bits);
        for a in sweep(-7.0, 7.0, 400_000)
            .chain(sweep(-1000.0, 1000.0, 100_000))
            .chain(far)
            .chain([
                0,
                1,
                -1,
                PI,
                -PI,
                PI + 1,
                FRAC_PI_2,
                -FRAC_PI_2,
                i64::MAX,
                i64::MIN,
            ])
        {
            let (s, c) = sin_cos(a);
            // The reference from the exact argument: f64 sin is accurate for these magnitudes
            // to far below an LSB (its reduction is exact).
            let x = a as f64 * LSB;
            let (s64, c64) = (x.sin(), x.cos());
            // The f64 argument itself is rounded to 53 bits for |x| > 2^21: that moves sin by
            // up to ulp(x) / 2.
            let arg_err = if x.abs() > 2f64.powi(20) {
                x.abs() * 2f64.powi(-53)
            } else {
                0.0
            };
            let es = (val(s) - s64).abs().max((val(c) - c64).abs());
            worst = worst.max(es - arg_err);
            assert!(es <= CORDIC_ABS + arg_err, "sin_cos({x}): {es:e}");
        }
        println!("Fix sin_cos max error {:.2} LSB", worst / LSB);
    }

    #[test]
    fn atan2_within_two_lsb() {
        let mut worst = 0.0f64;
        for r in [1e-6, 1e-3, 0.7, 1.0, 40.0, 1e4, 2e9] {
            for th in (0..=20_000)
                .map(|i| (i as f64 / 10_000.0 - 1.0) * 0.999_999 * core::f64::consts::PI)
            {
                let (y, x) = (bits(r * th.sin()), bits(r * th.cos()));
                let a = atan2(y, x);
                let e = (val(a) - (val(y)).atan2(val(x))).abs();
                worst = worst.max(e);
                assert!(e <= CORDIC_ABS, "atan2({}, {}): {e:e}", val(y), val(x));
            }
        }
        println!("Fix atan2 max error {:.2} LSB", worst / LSB);
        assert_eq!(atan2(0, 0), 0);
        assert!((val(atan2(0, -ONE)) - core::f64::consts::PI).abs() <= CORDIC_ABS);
        assert!((val(atan2(-1, -ONE)) + core::f64::consts::PI).abs() <= CORDIC_ABS);
        for (y, x) in [
            (i64::MAX, i64::MAX),
            (i64::MIN, 1),
            (1, i64::MIN),
            (i64::MIN, i64::MIN),
        ] {
            let e = (val(atan2(y, x)) - val(y).atan2(val(x))).abs();
            assert!(e <= CORDIC_ABS, "atan2 bits ({y}, {x}): {e:e}");
        }
        // atan(v) = atan2(v, 1) over the arguments the laws see (l w / v up to the range's end).
        for v in sweep(-50.0, 50.0, 200_000).chain([i64::MAX, i64::MIN, 1, -1]) {
            let e = (val(atan2(v, ONE)) - val(v).atan()).abs();
            assert!(e <= CORDIC_ABS, "atan({}): {e:e}", val(v));
        }
    }

    /// floor(sqrt(n)) for a u128 by a method other than the kernel's (binary search).
    fn isqrt_ref(n: u128) -> u128 {
        let (mut lo, mut hi) = (0u128, 1u128 << 64);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if mid * mid <= n {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    #[test]
    fn sqrt_is_rounded_to_nearest_everywhere() {
        let mut cases: Vec<i64> = (0..63).flat_map(|e| [1i64 << e, (1i64 << e) + 1]).collect();
        cases.extend((1..200_000i64).map(|i| i * 46_116_860_184_273));
        cases.extend([i64::MAX, i64::MAX - 1, ONE, 4 * ONE, 2 * ONE, 3]);
        for v in cases {
            let n = (v as u128) << 32;
            let r = isqrt_ref(n);
            // Nearest: round up when n >= (r + 1/2)^2 = r^2 + r + 1/4, i.e. n - r^2 > r.
            let want = if n - r * r > r { r + 1 } else { r } as i64;
            assert_eq!(sqrt(v), want, "sqrt bits {v}");
        }
        assert_eq!(sqrt(0), 0);
        assert_eq!(sqrt(-5), 0);
        assert_eq!(sqrt(4 * ONE), 2 * ONE);
    }

    #[test]
    fn mul_is_fixeds_saturating_mul_bit_for_bit() {
        use fixed::types::I32F32;
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut cases: Vec<(i64, i64)> = Vec::new();
        for _ in 0..200_000 {
            let (x, y) = (next(), next());
            let (sa, sb) = ((x % 64) as u32, (y % 64) as u32);
            cases.push(((next() >> sa) as i64, (next() >> sb) as i64));
        }
        let edges = [
            0,
            1,
            -1,
            ONE,
            -ONE,
            ONE / 2,
            i64::MAX,
            i64::MIN,
            i64::MIN + 1,
            3,
            -7,
        ];
        for &a in &edges {
            for &b in &edges {
                cases.push((a, b));
            }
        }
        for (a, b) in cases {
            let want = I32F32::from_bits(a)
                .saturating_mul(I32F32::from_bits(b))
                .to_bits();
            assert_eq!(mul(a, b), want, "mul({a}, {b})");
        }
    }

    #[test]
    fn div_is_fixeds_saturating_div_bit_for_bit() {
        use fixed::types::I32F32;
        // A small deterministic generator (xorshift) over every magnitude of both operands.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut cases: Vec<(i64, i64)> = Vec::new();
        for _ in 0..200_000 {
            let (x, y) = (next(), next());
            let (sa, sb) = ((x % 64) as u32, (y % 64) as u32);
            cases.push(((next() >> sa) as i64, (next() >> sb) as i64));
        }
        let edges = [
            0,
            1,
            -1,
            ONE,
            -ONE,
            ONE / 2,
            i64::MAX,
            i64::MIN,
            i64::MIN + 1,
            3,
            -7,
        ];
        for &a in &edges {
            for &b in &edges {
                cases.push((a, b));
            }
        }
        for (a, b) in cases {
            let got = div(a, b);
            let want = if b == 0 {
                match a.signum() {
                    1 => i64::MAX,
                    -1 => i64::MIN,
                    _ => 0,
                }
            } else {
                I32F32::from_bits(a)
                    .saturating_div(I32F32::from_bits(b))
                    .to_bits()
            };
            assert_eq!(got, want, "div({a}, {b})");
        }
    }

    #[test]
    fn round_and_floor_are_exact() {
        for v in sweep(-1000.0, 1000.0, 100_000).chain([
            ONE / 2,
            -ONE / 2,
            5 * ONE / 2,
            -5 * ONE / 2,
            1,
            -1,
        ]) {
            assert_eq!(val(floor(v)), val(v).floor(), "floor {}", val(v));
            assert_eq!(val(round(v)), val(v).round(), "round {}", val(v));
        }
        // Saturation at the ends instead of overflow.
        assert_eq!(round(i64::MAX), i64::MAX);
        assert_eq!(round(i64::MIN), i64::MIN);
        assert_eq!(floor(i64::MIN), i64::MIN);
    }
}
