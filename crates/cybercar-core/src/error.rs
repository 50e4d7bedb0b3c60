//! The planner's error type, apart from the planner: [`crate::path`] (waypoint checks) and
//! [`crate::planner`] (the comfort loop, the configuration) both report it, and neither module
//! depends on the other for it.

use core::fmt;

/// Why a waypoint set cannot be planned, or a configuration is invalid. Every waypoint variant
/// names the waypoint or segment (0-based; segment k joins waypoints k and k + 1).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum PlanError {
    /// Fewer than two waypoints were given.
    TooFewWaypoints {
        /// How many were given.
        count: usize,
    },
    /// A waypoint has a NaN or infinite coordinate or heading.
    NonFinite {
        /// The waypoint.
        waypoint: usize,
    },
    /// A waypoint sits at the same position as the one before it.
    CoincidentWaypoints {
        /// The second of the two waypoints.
        waypoint: usize,
    },
    /// The end headings of a segment reverse direction in a way the quintic can only join with
    /// a cusp.
    HeadingReversal {
        /// The segment.
        segment: usize,
    },
    /// The loop did not make a segment comfortable within the bounded number of iterations.
    Uncomfortable {
        /// The segment.
        segment: usize,
    },
    /// A [`PlannerConfig`](crate::planner::PlannerConfig) field is out of its range (see the field's docs).
    InvalidConfig {
        /// The field's name.
        field: &'static str,
    },
    /// A segment's curvature somewhere exceeds what the vehicle can steer:
    /// tan(`steering_max`) / `wheelbase` of the [`PlannerConfig`](crate::planner::PlannerConfig).
    SteeringLimit {
        /// The segment.
        segment: usize,
        /// The largest |curvature| found on it, 1/m.
        curvature: f64,
        /// The largest the vehicle can steer, 1/m.
        limit: f64,
    },
    /// The path is longer than the planner's bound ([`MAX_PATH_LENGTH_M`](crate::planner::MAX_PATH_LENGTH_M)).
    PathTooLong {
        /// The path's length, m.
        length_m: f64,
        /// The bound, m.
        max_m: f64,
    },
    /// A waypoint without a heading where the path doubles back (the chords before and after it
    /// point opposite ways): there is no tangent to choose; it needs a heading of its own.
    NoHeading {
        /// The waypoint.
        waypoint: usize,
    },
    /// More waypoints than the objective plans within its work bound (see the
    /// [`planner`](crate::planner) module docs).
    TooManyWaypoints {
        /// How many were given.
        count: usize,
        /// The objective's bound.
        max: usize,
    },
    /// A waypoint's route field is out of its range: `dwell_s` (finite, >= 0 s), `speed_max`
    /// (at least 1e-3 m/s, or none), or `stop` (a stop on the first waypoint of a moving start).
    InvalidWaypoint {
        /// The waypoint.
        waypoint: usize,
        /// The field: `"dwell_s"`, `"speed_max"` or `"stop"`.
        field: &'static str,
    },
    /// Legs to join ([`crate::planner::route::join`]) that do not fit: a leg after the first
    /// that does not start at rest, or a dwell list whose length is not one less than the
    /// legs' count, or a dwell that is negative or not finite.
    InvalidJoin {
        /// The leg (0-based) or the dwell's index.
        leg: usize,
    },
    /// The last waypoint says `reverse`, but no leg follows it.
    ReverseAtEnd {
        /// The waypoint (the last).
        waypoint: usize,
    },
}

impl PlanError {
    /// The error of a part of a route whose first waypoint is the route's `first`, with its
    /// waypoint or segment index counted from the route's start.
    #[cfg(feature = "alloc")]
    pub(crate) fn counted_from(self, first: usize) -> PlanError {
        match self {
            PlanError::NonFinite { waypoint } => PlanError::NonFinite {
                waypoint: waypoint + first,
            },
            PlanError::CoincidentWaypoints { waypoint } => PlanError::CoincidentWaypoints {
                waypoint: waypoint + first,
            },
            PlanError::NoHeading { waypoint } => PlanError::NoHeading {
                waypoint: waypoint + first,
            },
            PlanError::HeadingReversal { segment } => PlanError::HeadingReversal {
                segment: segment + first,
            },
            PlanError::Uncomfortable { segment } => PlanError::Uncomfortable {
                segment: segment + first,
            },
            PlanError::SteeringLimit {
                segment,
                curvature,
                limit,
            } => PlanError::SteeringLimit {
                segment: segment + first,
                curvature,
                limit,
            },
            other => other,
        }
    }
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            PlanError::TooFewWaypoints { count } => {
                write!(f, "need at least two waypoints, got {count}")
            }
            PlanError::NonFinite { waypoint } => {
                write!(f, "waypoint {waypoint} has a non-finite x, y or theta")
            }
            PlanError::CoincidentWaypoints { waypoint } => write!(
                f,
                "waypoints {} and {waypoint} are at the same position",
                waypoint.saturating_sub(1)
            ),
            PlanError::HeadingReversal { segment } => write!(
                f,
                "segment {segment} (waypoints {segment} -> {}): the headings reverse and the quintic would need a cusp",
                segment + 1
            ),
            PlanError::Uncomfortable { segment } => write!(
                f,
                "segment {segment} (waypoints {segment} -> {}) could not be made comfortable within the iteration limit",
                segment + 1
            ),
            PlanError::InvalidConfig { field } => {
                write!(f, "planner configuration: {field} is out of range")
            }
            PlanError::SteeringLimit {
                segment,
                curvature,
                limit,
            } => write!(
                f,
                "segment {segment} (waypoints {segment} -> {}): curvature {curvature:.4} 1/m, more than the steering limit tan(steering_max) / wheelbase = {limit:.4} 1/m",
                segment + 1
            ),
            PlanError::PathTooLong { length_m, max_m } => {
                write!(f, "the path is {length_m:.6e} m long, more than {max_m:e} m")
            }
            PlanError::NoHeading { waypoint } => write!(
                f,
                "waypoint {waypoint}: the path doubles back there, so no heading can be chosen; give its theta"
            ),
            PlanError::TooManyWaypoints { count, max } => {
                write!(f, "{count} waypoints, more than this objective's {max}")
            }
            PlanError::InvalidWaypoint { waypoint, field } => match field {
                "dwell_s" => write!(
                    f,
                    "waypoint {waypoint}: dwell_s must be a finite number of seconds >= 0"
                ),
                "speed_max" => write!(
                    f,
                    "waypoint {waypoint}: speed_max must be at least 1e-3 m/s (leave it out for none)"
                ),
                "stop" => write!(
                    f,
                    "waypoint {waypoint}: a stop on the first waypoint contradicts a moving start (start_speed or start_accel nonzero)"
                ),
                other => write!(f, "waypoint {waypoint}: {other} is out of range"),
            },
            PlanError::InvalidJoin { leg } => write!(
                f,
                "joining legs: leg {leg} does not start at rest, or dwell {leg} is missing, negative or not finite"
            ),
            PlanError::ReverseAtEnd { waypoint } => write!(
                f,
                "waypoint {waypoint} is the last and says reverse, but no leg follows it"
            ),
        }
    }
}

impl core::error::Error for PlanError {}
