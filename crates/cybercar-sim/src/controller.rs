//! The `[controller]` table of a scenario: [`ControllerSpec`], generated from the one list of the
//! built-in laws ([`cybercar_core::for_each_law`]).
//!
//! The table is tagged by `kind`; its other keys are exactly the configuration of that law (the
//! core's config struct for the car laws and the cascade's outer loop, the same names as the
//! Python keyword arguments; [`AgvSmcConfig`] for Soysal's laws, [`CascadeConfig`] for the
//! cascade), every key defaulting to the law's documented default: `[controller]` with only
//! `kind` runs the law with its defaults. Unknown keys are errors.
//!
//! A car law's `wheelbase` is the controller's model of the car and must equal
//! `car.wheelbase_m`; its `limits` are its own (the built-ins set `limits.steering_max` to the
//! car's 1 rad actuator limit). A law whose gains are designed for a period
//! ([`Law::design_period`]) must have the scenario's
//! `period_s`.

// The registry's configuration types, by the names its lines give them.

#[allow(unused_imports)]
use cybercar_core::control::*;

/// The vehicle a law drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Vehicle {
    /// The cybercar (kinematic bicycle).
    Car,
    /// The differential-drive AGV.
    Agv,
}

#[doc(hidden)]
#[macro_export]
macro_rules! __cybercar_vehicle {
    (car) => {
        $crate::controller::Vehicle::Car
    };
    (agv) => {
        $crate::controller::Vehicle::Agv
    };
}

/// The car law of a registry entry, built through the adapter of what it reads.
#[doc(hidden)]
#[macro_export]
macro_rules! __cybercar_build_car {
    (car reference $law:ident $reverses:literal, $c:ident, $ctx:ident) => {
        $crate::laws::ViaReference::<$law<f64>>::build($c, $ctx, $reverses)
    };
    (car foot_point $law:ident $reverses:literal, $c:ident, $ctx:ident) => {
        $crate::laws::ViaFootPoint::<$law<f64>>::build($c, $ctx)
    };
    (car goal $law:ident $reverses:literal, $c:ident, $ctx:ident) => {
        $crate::laws::ViaGoal::<$law<f64>>::build($c, $ctx)
    };
    (car control_point $law:ident $reverses:literal, $c:ident, $ctx:ident) => {
        $crate::laws::ViaControlPoint::<$law<f64>>::build($c, $ctx)
    };
    (agv $via:ident $law:ident $reverses:literal, $c:ident, $ctx:ident) => {{
        let _ = ($c, $ctx);
        Err($crate::error::SimError::invalid(
            "controller.kind",
            "an AGV law does not drive the car",
        ))
    }};
}

/// The AGV law of a registry entry.
#[doc(hidden)]
#[macro_export]
macro_rules! __cybercar_build_agv {
    (agv agv_reference, $c:ident, $ctx:ident) => {
        $crate::laws::CmsmcLaw::build($c, $ctx)
    };
    (agv agv_model, $c:ident, $ctx:ident) => {
        $crate::laws::SwitchingLaw::build($c, $ctx)
    };
    (agv agv_trajectory, $c:ident, $ctx:ident) => {
        $crate::laws::CascadeLaw::build($c, $ctx)
    };
    (car $via:ident, $c:ident, $ctx:ident) => {{
        let _ = ($c, $ctx);
        Err($crate::error::SimError::invalid(
            "controller.kind",
            "a car law does not drive the AGV",
        ))
    }};
}

/// A car law's wheelbase and its checks (the core config's own), `None` for an AGV law.
#[doc(hidden)]
#[macro_export]
macro_rules! __cybercar_car_config {
    (car $c:ident) => {
        Some((
            $c.wheelbase,
            $c.validate()
                .map_err(|e| $crate::laws::controller_error("controller.", e)),
        ))
    };
    (agv $c:ident) => {{
        let _ = $c;
        None
    }};
}

#[doc(hidden)]
#[macro_export]
macro_rules! __cybercar_validate {
    (car $c:ident) => {
        $c.validate()
            .map_err(|e| $crate::laws::controller_error("controller.", e))
    };
    (agv $c:ident) => {
        $crate::controller::AgvControllerConfig::validate_controller($c)
    };
}

/// Where the law reads a planned path (every car law and the cascade) or Soysal's references.
#[doc(hidden)]
#[macro_export]
macro_rules! __cybercar_reads_path {
    (agv_reference) => {
        false
    };
    (agv_model) => {
        false
    };
    ($via:ident) => {
        true
    };
}

/// Generates a scenario's controller enum `ControllerSpec` (serde-tagged by `kind`), the lists
/// `CONTROLLER_KINDS` and `CAR_LAW_KINDS`, and the builders of each law through the adapter of
/// what it reads, from a list of laws in the form of [`cybercar_core::for_each_law`]. The
/// simulator expands it on the built-in registry; a crate of one's own (or a test) can expand it on
/// a list with laws of its own.
#[macro_export]
macro_rules! define_controllers {
    ($($(#[$doc:meta])* $vehicle:ident $kind:literal $variant:ident($law:ident, $config:ident) via $via:ident, reverses $reverses:literal;)*) => {
        /// The controller: a table tagged by `kind` whose other keys are the law's configuration
        /// (see the [module docs](self)).
        #[derive(Clone, Copy, Debug, PartialEq, ::serde::Serialize, ::serde::Deserialize)]
        #[serde(tag = "kind")]
        pub enum ControllerSpec {
            $($(#[$doc])* #[serde(rename = $kind)] $variant($config),)*
        }

        /// Every `kind` a `[controller]` table takes, in [`ControllerSpec`] order.
        pub const CONTROLLER_KINDS: &[&str] = &[$($kind),*];

        /// Whether each law of [`CONTROLLER_KINDS`] tracks a reverse reference, in its order.
        pub const CONTROLLER_REVERSES: &[bool] = &[$($reverses),*];

        /// The kinds of the car laws, in [`ControllerSpec`] order (the papers' SMCs, then the
        /// baselines).
        pub const CAR_LAW_KINDS: &[&str] = {
            const ALL: &[(&str, $crate::controller::Vehicle)] = &[$(($kind, $crate::__cybercar_vehicle!($vehicle))),*];
            const N: usize = {
                let mut n = 0;
                let mut i = 0;
                while i < ALL.len() {
                    if matches!(ALL[i].1, $crate::controller::Vehicle::Car) {
                        n += 1;
                    }
                    i += 1;
                }
                n
            };
            const KINDS: [&str; N] = {
                let mut out = [""; N];
                let (mut i, mut k) = (0, 0);
                while i < ALL.len() {
                    if matches!(ALL[i].1, $crate::controller::Vehicle::Car) {
                        out[k] = ALL[i].0;
                        k += 1;
                    }
                    i += 1;
                }
                out
            };
            &KINDS
        };

        impl ControllerSpec {
            /// The `kind` tag of this law.
            pub fn kind(&self) -> &'static str {
                match self {
                    $(ControllerSpec::$variant(_) => $kind,)*
                }
            }

            /// The vehicle this law drives.
            pub fn vehicle(&self) -> $crate::controller::Vehicle {
                match self {
                    $(ControllerSpec::$variant(_) => $crate::__cybercar_vehicle!($vehicle),)*
                }
            }

            /// Whether the law follows a planned trajectory (the car laws and the cascade), else
            /// Soysal's velocity and direction references.
            pub fn reads_path(&self) -> bool {
                match self {
                    $(ControllerSpec::$variant(_) => $crate::__cybercar_reads_path!($via),)*
                }
            }

            /// Whether the law tracks a reverse reference (the registry's `reverses`).
            pub fn reverses(&self) -> bool {
                match self {
                    $(ControllerSpec::$variant(_) => $reverses,)*
                }
            }

            /// A car law's wheelbase (m) and the result of its configuration's checks.
            fn car_config(&self) -> Option<(f64, Result<(), $crate::error::SimError>)> {
                match self {
                    $(ControllerSpec::$variant(c) => $crate::__cybercar_car_config!($vehicle c),)*
                }
            }

            /// The law of `kind` with its documented defaults (what `[controller]` with only
            /// `kind` gives); `None` for an unknown kind.
            pub fn default_for(kind: &str) -> Option<Self> {
                let table = ::toml::Table::from_iter([(
                    "kind".to_string(),
                    ::toml::Value::from(kind),
                )]);
                ::toml::Value::Table(table).try_into().ok()
            }

            /// Whether this law drives the AGV (else the car).
            pub fn is_agv_law(&self) -> bool {
                self.vehicle() == $crate::controller::Vehicle::Agv
            }

            /// The car law's wheelbase, m (`None` for an AGV law).
            pub fn wheelbase(&self) -> Option<f64> {
                self.car_config().map(|(w, _)| w)
            }

            /// Checks the law's own configuration; errors name the key as `controller.<key>`.
            pub fn validate(&self) -> Result<(), $crate::error::SimError> {
                match self {
                    $(ControllerSpec::$variant(c) => $crate::__cybercar_validate!($vehicle c),)*
                }
            }

            /// Builds the car law (allocates once; the steps do not).
            pub fn car_law<'p>(&self, ctx: &$crate::laws::CarContext<'p>) -> Result<Box<dyn $crate::laws::CarLaw + 'p>, $crate::error::SimError> {
                match self {
                    $(ControllerSpec::$variant(c) => $crate::__cybercar_build_car!($vehicle $via $law $reverses, c, ctx),)*
                }
            }

            /// Builds the AGV law.
            pub fn agv_law(&self, ctx: &$crate::laws::AgvContext<'_>) -> Result<Box<dyn $crate::laws::AgvLaw>, $crate::error::SimError> {
                match self {
                    $(ControllerSpec::$variant(c) => $crate::__cybercar_build_agv!($vehicle $via, c, ctx),)*
                }
            }
        }

        #[cfg(test)]
        const REGISTRY_DEFAULTS: &[fn() -> ControllerSpec] = &[
            $(|| ControllerSpec::$variant($config::default()),)*
        ];
    };
}

cybercar_core::for_each_law!(define_controllers);

pub use crate::laws::{AgvControllerConfig, AgvSmcConfig, CascadeConfig};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_parses_from_only_its_kind_as_its_default_configuration() {
        assert_eq!(REGISTRY_DEFAULTS.len(), CONTROLLER_KINDS.len());
        for (kind, default) in CONTROLLER_KINDS.iter().zip(REGISTRY_DEFAULTS) {
            let want = default();
            assert_eq!(want.kind(), *kind);
            assert_eq!(ControllerSpec::default_for(kind), Some(want), "{kind}");
            assert!(want.validate().is_ok(), "{kind}");
            assert_eq!(want.wheelbase().is_some(), !want.is_agv_law(), "{kind}");
        }
        assert_eq!(ControllerSpec::default_for("pid"), None);
        assert!(CAR_LAW_KINDS
            .iter()
            .all(|k| !ControllerSpec::default_for(k).expect("a kind").is_agv_law()));
        assert_eq!(CAR_LAW_KINDS.len() + 3, CONTROLLER_KINDS.len());
    }
}
