//! Controller configurations round-trip through serde (the `serde` feature), and a config file
//! that names an unknown field or misses a matrix row is rejected.
use cybercar::control::{
    CarLimits, CmsmcConfig, PathFollowingConfig, PolarConfig, ReachingLaw, Switching,
    TrackingConfig,
};

/// Limits with short decimals: serde_json's default float parser is not correctly rounded in the
/// last ulp (pi/3 comes back 1 ulp off without its `float_roundtrip` feature), which is not what
/// this test is about.
fn short_limits() -> CarLimits {
    CarLimits {
        steering_max: 1.0,
        cos_min: 0.2,
        ..CarLimits::default()
    }
}

#[test]
fn configs_round_trip_through_json() {
    let tracking = TrackingConfig {
        limits: short_limits(),
        reaching: ReachingLaw::PowerRate { alpha: 0.5 },
        surface_switch: Switching::Saturation { threshold: 0.5 },
        ..TrackingConfig::default()
    };
    let json = serde_json::to_string(&tracking).unwrap();
    assert_eq!(
        serde_json::from_str::<TrackingConfig>(&json).unwrap(),
        tracking
    );

    let path = PathFollowingConfig {
        look_ahead: 1.5,
        limits: short_limits(),
        ..PathFollowingConfig::default()
    };
    let json = serde_json::to_string(&path).unwrap();
    assert_eq!(
        serde_json::from_str::<PathFollowingConfig>(&json).unwrap(),
        path
    );

    let polar = PolarConfig {
        pole: [-10.0, 2.5],
        limits: short_limits(),
        ..PolarConfig::default()
    };
    let json = serde_json::to_string(&polar).unwrap();
    assert_eq!(serde_json::from_str::<PolarConfig>(&json).unwrap(), polar);

    let agv = CmsmcConfig::<2, 3> {
        g: [[1.0, 0.0, 0.0], [0.0, 1.0, 5.0]],
        b: [[3.75, 3.75], [18.75, -18.75], [0.0, 0.0]],
        d: [2.0, 2.0],
        rho: [0.02, 0.02],
        period: 0.002,
        u_max: [2.0, 2.0],
        switching: Switching::Sign,
        max_condition: 1e6,
    };
    let json = serde_json::to_string(&agv).unwrap();
    assert!(
        json.contains("\"g\":[[1.0,0.0,0.0],[0.0,1.0,5.0]]"),
        "{json}"
    );
    assert_eq!(
        serde_json::from_str::<CmsmcConfig<2, 3>>(&json).unwrap(),
        agv
    );
}

#[test]
fn a_partial_config_takes_the_paper_defaults() {
    let cfg: TrackingConfig = serde_json::from_str(r#"{"wheelbase": 1.2}"#).unwrap();
    assert_eq!(cfg.wheelbase, 1.2);
    assert_eq!((cfg.k0, cfg.k1, cfg.k2), (0.05, 0.25, 0.5));
}

#[test]
fn bad_config_files_are_rejected() {
    let err = serde_json::from_str::<TrackingConfig>(r#"{"wheel_base": 2.0}"#).unwrap_err();
    assert!(err.to_string().contains("unknown field"), "{err}");
    let short = r#"{"g": [[1, 0, 0]], "b": [[1, 1], [1, -1], [0, 0]], "d": [1, 1], "rho": [1, 1],
        "period": 0.01, "u_max": [1, 1], "switching": "sign", "max_condition": 1e6}"#;
    let err = serde_json::from_str::<CmsmcConfig<2, 3>>(short).unwrap_err();
    assert!(err.to_string().contains("invalid length"), "{err}");
}
