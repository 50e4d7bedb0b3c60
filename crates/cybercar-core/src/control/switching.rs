//! Switching functions: what stands in for sgn(s) in the laws.
//!
//! Solea & Nunes "replaced [the signum functions] by saturation functions with +-0.5 thresholds".
//! The breakpoints are then at s = +-0.5; what the paper leaves open is the level beyond them. We
//! read it as the boundary layer of Slotine & Li, `sat(s / 0.5) = clamp(s / 0.5, -1, 1)`: it equals
//! sgn(s) outside the layer, so the reaching gains p_i keep their meaning (|ds/dt| = p_i there,
//! Eq. 22). The other reading, a Simulink Saturation block `clamp(s, -0.5, 0.5)` (unit slope,
//! level +-0.5, so it halves p_i), is available as [`Switching::Saturation`]. The paper's setting is
//! therefore [`Switching::PAPER`] = `BoundaryLayer { width: 0.5 }`.

use super::config::{positive, ConfigError};
use crate::scalar::Real;

/// A switching function, chosen per controller (and per use within one: the reaching law and the
/// sgn(y_e) of the coupled surface have their own).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(rename_all = "kebab-case", deny_unknown_fields)
)]
pub enum Switching {
    /// The mathematical sgn(s), with sgn(0) = 0: ideal sliding mode, chatters when sampled.
    Sign,
    /// `clamp(s, -threshold, threshold)`: unit slope, saturating at +-threshold (a Simulink
    /// Saturation block).
    Saturation {
        /// Breakpoint and output level, in the unit of s.
        threshold: f64,
    },
    /// `sat(s / width) = clamp(s / width, -1, 1)`: sgn outside the boundary layer |s| < width,
    /// linear inside.
    BoundaryLayer {
        /// Half-width of the layer, in the unit of s.
        width: f64,
    },
}

impl Switching {
    /// The paper's "saturation with +-0.5 thresholds", read as a boundary layer of half-width 0.5.
    pub const PAPER: Switching = Switching::BoundaryLayer { width: 0.5 };

    /// Checks the parameter (`name` is the config field, for the error).
    pub fn validate(&self, name: &'static str) -> Result<(), ConfigError> {
        match *self {
            Switching::Sign => Ok(()),
            Switching::Saturation { threshold } => positive(name, threshold).map(|_| ()),
            Switching::BoundaryLayer { width } => positive(name, width).map(|_| ()),
        }
    }

    /// The function in the loop's scalar (validate first).
    pub fn to_scalar<S: Real>(&self) -> Switch<S> {
        match *self {
            Switching::Sign => Switch::Sign,
            Switching::Saturation { threshold } => Switch::Clip {
                limit: S::from_f64(threshold),
            },
            Switching::BoundaryLayer { width } => Switch::Layer {
                inv_width: S::from_f64(1.0 / width),
            },
        }
    }
}

/// A validated [`Switching`] with its coefficient in the loop's scalar.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Switch<S> {
    /// sgn(s).
    Sign,
    /// clamp(s, -limit, limit).
    Clip {
        /// The threshold.
        limit: S,
    },
    /// clamp(s / width, -1, 1).
    Layer {
        /// 1 / width.
        inv_width: S,
    },
}

impl<S: Real> Switch<S> {
    /// The function's value at `s`.
    #[inline]
    pub fn apply(&self, s: S) -> S {
        match *self {
            Switch::Sign => s.sgn(),
            Switch::Clip { limit } => s.clamp(-limit, limit),
            Switch::Layer { inv_width } => (s * inv_width).clamp(-S::one(), S::one()),
        }
    }

    /// Its derivative at `s` (0 for sgn away from 0, whose impulse at 0 the laws ignore, as the paper
    /// does). The coupled surfaces use it so the reaching law holds exactly where the function is
    /// linear.
    #[inline]
    pub fn slope(&self, s: S) -> S {
        match *self {
            Switch::Sign => S::zero(),
            Switch::Clip { limit } => {
                if s.abs() < limit {
                    S::one()
                } else {
                    S::zero()
                }
            }
            Switch::Layer { inv_width } => {
                if (s * inv_width).abs() < S::one() {
                    inv_width
                } else {
                    S::zero()
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_three_functions_differ_as_documented() {
        let sign = Switching::Sign.to_scalar::<f64>();
        let clip = Switching::Saturation { threshold: 0.5 }.to_scalar::<f64>();
        let layer = Switching::PAPER.to_scalar::<f64>();
        assert_eq!(sign.apply(0.2), 1.0);
        assert_eq!(sign.apply(0.0), 0.0);
        assert_eq!(clip.apply(0.2), 0.2);
        assert_eq!(clip.apply(-3.0), -0.5);
        assert_eq!(layer.apply(0.2), 0.4);
        assert_eq!(layer.apply(-3.0), -1.0);
        assert_eq!(layer.slope(0.2), 2.0);
        assert_eq!(layer.slope(0.7), 0.0);
        assert_eq!(clip.slope(0.2), 1.0);
    }

    #[test]
    fn rejects_a_zero_width() {
        assert_eq!(
            Switching::BoundaryLayer { width: 0.0 }.validate("reaching_switch"),
            Err(ConfigError::NotPositive {
                parameter: "reaching_switch"
            })
        );
    }
}
