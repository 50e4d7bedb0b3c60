//! The example path of Solea & Nunes 2006 (Fig. 2), with its two label corrections.

use crate::reference::Pose;
use core::f64::consts::{FRAC_PI_2, PI};

/// Waypoints a..p of Fig. 2 (x, y in m, heading in rad), corrected so that Table 3 holds:
/// d is (22, 18, pi/2), not (24, 18, pi/2) (c -> d is then the 9.00 m straight and d -> e the
/// 3.19 m quarter turn Table 3 lists), and l heads 5 pi / 4, not 3 pi / 4 (travel from k to m is
/// south-west; k -> l and l -> m are then 9.82 m and 3.59 m against Table 3's 9.87 and 3.56).
pub const SOLEA_NUNES_2006: [Pose<f64>; 16] = [
    Pose {
        x: 3.0,
        y: 7.0,
        theta: 0.0,
    },
    Pose {
        x: 20.0,
        y: 7.0,
        theta: 0.0,
    },
    Pose {
        x: 22.0,
        y: 9.0,
        theta: FRAC_PI_2,
    },
    Pose {
        x: 22.0,
        y: 18.0,
        theta: FRAC_PI_2,
    },
    Pose {
        x: 24.0,
        y: 20.0,
        theta: 0.0,
    },
    Pose {
        x: 38.0,
        y: 20.0,
        theta: 0.0,
    },
    Pose {
        x: 40.0,
        y: 22.0,
        theta: FRAC_PI_2,
    },
    Pose {
        x: 40.0,
        y: 31.2,
        theta: FRAC_PI_2,
    },
    Pose {
        x: 42.0,
        y: 34.0,
        theta: PI / 8.0,
    },
    Pose {
        x: 47.0,
        y: 42.0,
        theta: FRAC_PI_2,
    },
    Pose {
        x: 38.0,
        y: 51.0,
        theta: PI,
    },
    Pose {
        x: 30.0,
        y: 46.0,
        theta: 1.25 * PI,
    },
    Pose {
        x: 27.2,
        y: 44.0,
        theta: PI,
    },
    Pose {
        x: 4.0,
        y: 44.0,
        theta: PI,
    },
    Pose {
        x: 2.0,
        y: 42.0,
        theta: -FRAC_PI_2,
    },
    Pose {
        x: 2.0,
        y: 20.0,
        theta: -FRAC_PI_2,
    },
];

/// Names of the waypoints of [`SOLEA_NUNES_2006`], as Fig. 2 labels them.
pub const SOLEA_NUNES_2006_NAMES: [&str; 16] = [
    "a", "b", "c", "d", "e", "f", "g", "h", "i", "j", "k", "l", "m", "n", "o", "p",
];
