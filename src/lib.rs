//! cybercar: comfortable trajectory planning and sliding-mode tracking control for cybercars and
//! AGVs. This facade re-exports the workspace crates.
pub use cybercar_core as core;
pub use cybercar_core::*;
pub use cybercar_sim as sim;
