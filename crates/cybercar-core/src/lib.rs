//! cybercar-core: comfortable trajectory planning and sliding-mode tracking control, `no_std`.
//!
//! - [`path`]: quintic G2 segments between posed waypoints (Solea & Nunes 2006, Eq. 7-9).
//! - [`profile`], [`comfort`], [`planner`]: the five-piece velocity profile of Eq. 10 and the
//!   Table 2 loop that keeps the ISO 2631-1 r.m.s. acceleration comfortable (Eq. 3-6).
//! - [`trajectory`]: the time-sampled reference (pose, v, w, curvature, steering, accelerations).
//! - [`control`]: the sliding-mode laws of both papers.
//! - [`export`]: a trajectory for a firmware (a checked binary blob, Rust source for flash).
//!
//! Everything is generic over [`Real`] (`f64`, `f32`, fixed-point [`Fix`]). Planning needs the
//! `alloc` feature; evaluating a trajectory and every control step allocate nothing.
#![cfg_attr(not(any(test, feature = "std")), no_std)]

#[cfg(feature = "alloc")]
extern crate alloc;

pub mod angle;
pub mod comfort;
pub mod control;
pub mod error;
pub mod example;
pub mod export;
pub mod math;
pub mod path;
pub mod planner;
pub mod profile;
pub mod reference;
pub mod scalar;
pub mod trajectory;

pub use angle::wrap_angle;
pub use reference::{ControlSample, Gear, PathPoint, Pose, RefSample};
pub use scalar::{Fix, Real};
