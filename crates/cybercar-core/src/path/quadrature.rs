//! Gauss-Legendre quadrature, the one integration rule of the planner.

use crate::scalar::Real;

/// Nodes of the 8-point Gauss-Legendre rule on [-1, 1] (roots of P_8).
const GL8_NODES: [f64; 8] = [
    -0.960_289_856_497_536_3,
    -0.796_666_477_413_626_7,
    -0.525_532_409_916_329,
    -0.183_434_642_495_649_8,
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];

/// Weights of the 8-point Gauss-Legendre rule on [-1, 1].
const GL8_WEIGHTS: [f64; 8] = [
    0.101_228_536_290_376_3,
    0.222_381_034_453_374_5,
    0.313_706_645_877_887_3,
    0.362_683_783_378_362,
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// Number of nodes of [`gauss_legendre`].
pub(crate) const GL_POINTS: usize = 8;

/// The node of [`gauss_legendre`] number `i` mapped into [a, b].
#[inline]
pub(crate) fn gl_node<S: Real>(a: S, b: S, i: usize) -> (S, S) {
    let half = (b - a) * S::from_f64(0.5);
    (
        a + half + half * S::from_f64(GL8_NODES[i]),
        half * S::from_f64(GL8_WEIGHTS[i]),
    )
}

/// Integral of `f` over [a, b] by the 8-point Gauss-Legendre rule (exact for polynomials of
/// degree 15; for a smooth integrand the error falls like (b - a)^16).
#[inline]
pub(crate) fn gauss_legendre<S: Real>(a: S, b: S, mut f: impl FnMut(S) -> S) -> S {
    let mut sum = S::zero();
    for i in 0..GL_POINTS {
        let (x, w) = gl_node(a, b, i);
        sum += w * f(x);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_degree_fifteen() {
        // x^15 + x^14 over [0, 2]: 2^16/16 + 2^15/15.
        let got = gauss_legendre(0.0, 2.0, |x: f64| x.powi(15) + x.powi(14));
        let want = 65536.0 / 16.0 + 32768.0 / 15.0;
        // Rounding of 8 products of size ~3e4: a few ulps of the result.
        assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        let w: f64 = GL8_WEIGHTS.iter().sum();
        assert!((w - 2.0).abs() < 1e-15);
    }
}
