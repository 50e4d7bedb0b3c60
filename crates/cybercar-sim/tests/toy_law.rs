//! A law added the way a built-in is (docs/adding-a-law.md): one module holding its
//! configuration, its step and its declared terms, and one registry line. The registry here is
//! the built-in list's form with the toy beside the tracking SMC, expanded by the same macro the
//! simulator expands on the built-ins ([`cybercar_sim::define_controllers`]), so this test breaks
//! when the walk-through stops being true.

/// The toy law: the path's steering angle atan(l kappa) plus proportional steering on the lateral
/// and heading errors against the virtual car, the planned speed commanded as it is.
mod toy {
    use cybercar_core::control::config::{non_negative, positive};
    use cybercar_core::control::{CarCommands, CarInput, ConfigError, Law, TrackingDeviation};
    use cybercar_core::Real;
    use serde::{Deserialize, Serialize};

    /// Gains of [`Toy`], in f64.
    #[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
    #[serde(default, deny_unknown_fields)]
    pub struct ToyConfig {
        /// Wheelbase l, m (the car's).
        pub wheelbase: f64,
        /// Steering per metre of lateral error, rad/m (>= 0).
        pub k_lateral: f64,
        /// Steering per radian of heading error (>= 0).
        pub k_heading: f64,
        /// Steering limit, rad (> 0).
        pub steering_max: f64,
    }

    impl Default for ToyConfig {
        fn default() -> Self {
            ToyConfig {
                wheelbase: 2.0,
                k_lateral: 0.5,
                k_heading: 1.0,
                steering_max: 1.0,
            }
        }
    }

    impl ToyConfig {
        /// Checks every parameter.
        pub fn validate(&self) -> Result<(), ConfigError> {
            positive("wheelbase", self.wheelbase)?;
            non_negative("k_lateral", self.k_lateral)?;
            non_negative("k_heading", self.k_heading)?;
            positive("steering_max", self.steering_max)?;
            Ok(())
        }
    }

    /// One step's result.
    #[derive(Clone, Copy, Debug, Default, PartialEq)]
    pub struct ToyOutput<S> {
        /// Lateral error y_e, m.
        pub ye: S,
        /// Heading error theta_e, rad.
        pub theta_e: S,
        /// Steering command, rad.
        pub steering: S,
        /// Speed command, m/s.
        pub speed: S,
        /// The steering limit was active.
        pub limited: bool,
    }

    cybercar_core::law_terms!(ToyOutput<S>, |o| {
        ye "m" = o.ye,
        theta_e "rad" = o.theta_e,
        steering "rad" = o.steering,
        speed "m/s" = o.speed,
        limited "flag" = flag(o.limited),
    });

    impl<S: Copy> CarCommands<S> for ToyOutput<S> {
        fn steering_command(&self) -> S {
            self.steering
        }
        fn speed_command(&self) -> Option<S> {
            Some(self.speed)
        }
    }

    /// The toy law over scalar `S`.
    #[derive(Clone, Copy, Debug)]
    pub struct Toy<S> {
        wheelbase: S,
        k_lateral: S,
        k_heading: S,
        steering_max: S,
    }

    impl<S: Real> Law<S> for Toy<S> {
        type Config = ToyConfig;
        type Input = CarInput<S>;
        type Output = ToyOutput<S>;

        fn from_config(c: &ToyConfig) -> Result<Self, ConfigError> {
            c.validate()?;
            Ok(Toy {
                wheelbase: S::from_f64(c.wheelbase),
                k_lateral: S::from_f64(c.k_lateral),
                k_heading: S::from_f64(c.k_heading),
                steering_max: S::from_f64(c.steering_max),
            })
        }

        fn step(&mut self, i: &CarInput<S>, _dt: S) -> ToyOutput<S> {
            let r = &i.reference;
            let z = S::zero();
            let e = TrackingDeviation::new(&r.pose, &i.pose, r.v, r.w, i.speed, z);
            // The car left of the virtual car (y_e > 0) or turned left of it steers right.
            let feedforward = (self.wheelbase * r.curvature).atan();
            let raw = feedforward - (self.k_lateral * e.y + self.k_heading * e.theta);
            let steering = raw.clamp(-self.steering_max, self.steering_max);
            ToyOutput {
                ye: e.y,
                theta_e: e.theta,
                steering,
                speed: r.v,
                limited: steering != raw,
            }
        }
    }
}

use cybercar_core::control::{TrackingConfig, TrackingSmc};
use cybercar_sim::laws::{CarContext, CarLawInput, Reference};
use cybercar_sim::plan::Plan;
use cybercar_sim::plants::bicycle::Bicycle;
use cybercar_sim::Scenario;
use toy::{Toy, ToyConfig};

cybercar_sim::define_controllers! {
    /// Solea & Nunes trajectory-tracking SMC, car.
    car "tracking-smc" TrackingSmc(TrackingSmc, TrackingConfig) via reference, reverses true;
    /// The toy law of this file, car.
    car "toy" Toy(Toy, ToyConfig) via reference, reverses false;
}

#[test]
fn the_toy_is_a_kind_with_its_defaults_and_its_own_keys() {
    assert_eq!(CONTROLLER_KINDS, ["tracking-smc", "toy"]);
    assert_eq!(CAR_LAW_KINDS, ["tracking-smc", "toy"]);
    let only_kind: ControllerSpec = toml::from_str("kind = \"toy\"").expect("parses");
    assert_eq!(only_kind, ControllerSpec::Toy(ToyConfig::default()));
    assert_eq!(only_kind.kind(), "toy");
    assert_eq!(only_kind.wheelbase(), Some(2.0));
    let tuned: ControllerSpec = toml::from_str("kind = \"toy\"\nk_lateral = 0.8").expect("parses");
    assert_eq!(
        tuned,
        ControllerSpec::Toy(ToyConfig {
            k_lateral: 0.8,
            ..ToyConfig::default()
        })
    );
    // Another law's key is an error; so is a value outside the law's own checks.
    let e = toml::from_str::<ControllerSpec>("kind = \"toy\"\nk1 = 0.5").unwrap_err();
    assert!(e.to_string().contains("k1"), "{e}");
    let bad = ControllerSpec::Toy(ToyConfig {
        k_heading: -1.0,
        ..ToyConfig::default()
    });
    let e = bad.validate().unwrap_err().to_string();
    assert!(e.contains("controller.k_heading"), "{e}");
}

#[test]
fn the_toy_drives_the_simulated_car_through_its_adapter() {
    let sc = Scenario::builtin("solea-a").expect("built-in");
    let plan = Plan::for_scenario(&sc)
        .expect("plans")
        .expect("a car scenario plans");
    let start = plan.sample(0.0).pose;
    let ctx = CarContext {
        trajectory: plan.trajectory(),
        start,
        period_s: sc.period_s,
    };
    let spec: ControllerSpec = toml::from_str("kind = \"toy\"").expect("parses");
    let mut law = spec.car_law(&ctx).expect("builds");
    assert_eq!(
        law.term_names(),
        ["ye", "theta_e", "steering", "speed", "limited"]
    );
    let car = sc.car.expect("a car");
    let mut plant = Bicycle::new(car.wheelbase_m, car.actuators(), sc.period_s, 1).expect("plant");
    plant.reset(start, 0.0, 0.0);
    let mut cursor = plan.trajectory().cursor();
    let mut terms = [0.0; 5];
    let mut worst = 0.0f64;
    // The first 30 s of the Solea trajectory (its first straight and the first quarter turn).
    for k in 0..30_000 {
        let t = k as f64 * sc.period_s;
        let mut reference = Reference::new(&mut cursor, t);
        let cmd = law.step(
            &mut CarLawInput {
                t,
                reference: &mut reference,
                pose: plant.pose(),
                speed: plant.speed(),
                steering: plant.steering(),
                dt: sc.period_s,
                heading_trig: plant.heading_trig(),
                tan_steering: plant.tan_steering(),
            },
            Some(&mut terms),
        );
        assert!(cmd.steering.is_finite() && cmd.speed.is_finite(), "t = {t}");
        assert_eq!(cmd.steering, terms[2]);
        worst = worst.max(terms[0].abs());
        plant.step(cmd.steering, cmd.speed);
    }
    // Measured 0.113 m: nothing corrects the along-track lag the 0.25 s speed actuator leaves,
    // and the quarter turn turns it into lateral error against the virtual car. Twice that
    // bounds it; a wrong sign or a broken adapter gives metres (0.92 m without the feed-forward).
    assert!(worst < 0.25, "lateral error {worst} m");
}
