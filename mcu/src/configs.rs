//! The configurations the measured steps run with: the core's defaults (the paper's gains), the
//! paper's look-ahead for Eq. 35, and the benchmarks' AGV design for Soysal's laws. They are built
//! and validated on the host (`<name>_init`), never on the target.

use cybercar_core::control::{
    CmsmcConfig, KanayamaConfig, LqrConfig, PathFollowingConfig, PolarConfig, PurePursuitConfig,
    StanleyConfig, Switching, TrackingConfig, PAPER_LOOK_AHEAD,
};

/// The paper's trajectory-tracking law ([`TrackingConfig::default`]).
pub fn tracking() -> TrackingConfig {
    TrackingConfig::default()
}

/// Path following without look-ahead, Eq. 34 ([`PathFollowingConfig::default`]).
pub fn path_eq34() -> PathFollowingConfig {
    PathFollowingConfig::default()
}

/// Path following with the paper's look-ahead, Eq. 35 (case F, 1.5 m).
pub fn path_eq35() -> PathFollowingConfig {
    PathFollowingConfig {
        look_ahead: PAPER_LOOK_AHEAD,
        ..PathFollowingConfig::default()
    }
}

/// The polar baseline ([`PolarConfig::default`]).
pub fn polar() -> PolarConfig {
    PolarConfig::default()
}

/// Pure pursuit's documented default tuning ([`PurePursuitConfig::default`]).
pub fn pure_pursuit() -> PurePursuitConfig {
    PurePursuitConfig::default()
}

/// Stanley's documented default tuning ([`StanleyConfig::default`]: the path is the rear
/// axle's, no yaw-rate damping).
pub fn stanley() -> StanleyConfig {
    StanleyConfig::default()
}

/// Kanayama's documented default tuning ([`KanayamaConfig::default`]).
pub fn kanayama() -> KanayamaConfig {
    KanayamaConfig::default()
}

/// The LQR's documented default tuning ([`LqrConfig::default`]).
pub fn lqr() -> LqrConfig {
    LqrConfig::default()
}

/// Soysal's AGV design, two torque channels, states (v, phi', phi): the one of
/// `benches/control.rs` (G with lambda = 5, B of the nominal model, D = 2, rho = 0.02, T = 2 ms,
/// 2 N m limits).
pub fn agv() -> CmsmcConfig<2, 3> {
    CmsmcConfig {
        g: [[1.0, 0.0, 0.0], [0.0, 1.0, 5.0]],
        b: [[3.75, 3.75], [18.75, -18.75], [0.0, 0.0]],
        d: [2.0, 2.0],
        rho: [0.02, 0.02],
        period: 0.002,
        u_max: [2.0, 2.0],
        switching: Switching::Sign,
        max_condition: 1e6,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn configs_are_valid() {
        assert_eq!(tracking().validate(), Ok(()));
        assert_eq!(path_eq34().validate(), Ok(()));
        assert_eq!(path_eq35().validate(), Ok(()));
        assert_eq!(path_eq35().look_ahead, 1.5);
        assert_eq!(polar().validate(), Ok(()));
        assert_eq!(pure_pursuit().validate(), Ok(()));
        assert_eq!(stanley().validate(), Ok(()));
        assert!(
            stanley().rear_axle_path,
            "the harness feeds Stanley the rear axle's foot point"
        );
        assert_eq!(kanayama().validate(), Ok(()));
        assert_eq!(lqr().validate(), Ok(()));
        // (GB)^-1 of the AGV: GB = [[3.75, 3.75], [18.75, -18.75]], det = -140.625, so
        // (GB)^-1[0][0] = 18.75 / 140.625 (to f64 rounding of the inversion).
        let inv = agv().validate().expect("the AGV design inverts");
        assert!((inv[0][0] - 18.75 / 140.625).abs() < 1e-15);
    }
}
