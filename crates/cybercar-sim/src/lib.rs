//! cybercar-sim: plants with actuator dynamics, noise and disturbances, the papers' scenarios, and
//! the metrics of Table 4.
pub mod log;

pub use log::{Channel, RunLog, VehicleKind};
