//! cybercar-sim: plants with actuator dynamics, noise and disturbances, the papers' scenarios, and
//! the metrics of Table 4.
pub mod actuators;
pub mod error;
pub mod integrate;
pub mod laws;
pub mod log;
pub mod metrics;
pub mod noise;
pub mod plan;
pub mod plants;
pub mod runner;
pub mod scenario;
pub mod table4;

pub use error::SimError;
pub use log::{Channel, RunLog, VehicleKind};
pub use scenario::Scenario;
