//! cybercar-sim: plants with actuator dynamics, noise and disturbances, the papers' scenarios, and
//! the metrics of Table 4.
//!
//! - [`plants::bicycle`]: Solea & Nunes Eq. 12 through the actuators of Eq. 36 ([`actuators`]:
//!   exact zero-order-hold discretisation, computed once; RK4 for the kinematics).
//! - [`plants::agv`]: Soysal's differential drive, Eqs. 1-11, with the state space (v, phi', phi)
//!   rebuilt (f(x), B, GB), Coulomb stiction, 500-line encoders (x4) and speed from counts.
//! - [`noise`]: the paper's Gaussian input disturbance (variance 0.05), seeded ChaCha, held 10 ms
//!   on the steering command by default (the table in its docs gives the reasons).
//! - [`scenario`]: TOML scenarios and the built-ins (`[controller]` tagged by `kind`, its keys the
//!   law's config, [`controller`], generated from the registry of the built-in laws); [`plan`]
//!   adapts them to the core planner; [`laws`] holds the per-vehicle law traits
//!   ([`laws::CarLaw`], [`laws::AgvLaw`]) and the adapters of the core laws; [`runner`] runs the
//!   loop into a [`RunLog`]; [`metrics`] and [`table4`] compute and compare Table 4; [`iso2631`]
//!   weights the accelerations (Wd) and classes the comfort (Annex C).
//!
//! Quick start:
//! ```
//! let sc = cybercar_sim::Scenario::builtin("soysal-fig5").unwrap();
//! let log = cybercar_sim::runner::run(&sc).unwrap();
//! assert!(log.metrics["rms_velocity_error_m_s"].unwrap() < 0.05);
//! assert_eq!(log.metrics["max_lateral_error_m"], None); // a Table 4 row that does not apply
//! ```
//!
//! Choices the papers leave open, with their reasons where they are made: the wheelbase 2 m
//! ([`plants::bicycle::DEFAULT_WHEELBASE_M`]), the steering limit 1 rad ([`actuators`]), the noise
//! entry and hold ([`noise`]), the AGV's constants ([`plants::agv::AgvConfig`]), its 10 ms control
//! period and 5 N m disturbance pulse (the `soysal-*` scenario files), path following with the
//! path's own turn rate (`solea-d`..`f`), the polar baseline's pole (`solea-g`).
pub mod actuators;
pub mod channels;
pub mod compare;
pub mod controller;
pub mod error;
pub mod finite;
pub mod geo;
pub mod input_file;
pub mod integrate;
pub mod iso2631;
pub mod laws;
pub mod leg_tracker;
pub mod log;
pub mod metrics;
pub mod noise;
pub mod paths;
pub mod plan;
pub mod plants;
pub mod ranges;
pub mod runner;
pub mod scenario;
pub mod signals;
pub mod table4;

pub use error::SimError;
pub use log::{Channel, LegResult, Metrics, RunLog, VehicleKind};
pub use scenario::Scenario;
