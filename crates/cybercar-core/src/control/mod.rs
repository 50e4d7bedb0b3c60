//! The sliding-mode laws of both papers, `no_std`, allocation-free, generic over [`Real`].
//!
//! - [`tracking`]: trajectory tracking for the car (Solea & Nunes Sec. 3.1, Eq. 19-28).
//! - [`path_following`]: path following with and without look-ahead (Sec. 3.2, Eq. 29-35).
//! - [`cmsmc`]: Soysal's continuous-mode SMC (Eq. 29), N channels, and the switching law of Eq. 21-22.
//! - [`cascade`]: the outer loop of a tracking cascade for a differential drive (tracking SMC on a
//!   virtual car, its commands as speed, turn-rate and direction references of an inner loop).
//! - [`polar`]: the polar-coordinate SMC after Yang & Kim (1999), the Table 4 G baseline.
//!
//! The baselines the sliding-mode laws are compared with: [`pure_pursuit`], [`stanley`],
//! [`kanayama`] (Kanayama et al. 1990) and [`lqr`] (speed-scheduled discrete LQR); the lateral-only
//! ones carry the [`longitudinal`] law that keeps the trajectory's timing.
//!
//! Shared pieces: [`errors`] (Eq. 13-14, 29-31), [`switching`] (sign, saturation, boundary layer),
//! [`reaching`] (Eq. 22-24), [`config`] (typed validation error, actuator limits and guards).
//!
//! Each controller is a `Config` in f64 (validated once, converted to the loop's scalar), a small
//! `State`, and a `step(&mut self, &input, dt) -> Output` that never fails, never allocates and
//! returns every term of the law.
//!
//! [`Real`]: crate::Real

pub mod cascade;
pub mod cmsmc;
pub mod config;
pub mod errors;
pub mod input;
pub mod kanayama;
pub mod law;
pub mod longitudinal;
pub mod lqr;
pub mod path_following;
pub mod polar;
pub mod pure_pursuit;
pub mod reaching;
pub mod registry;
pub mod reverse;
pub mod stanley;
pub mod switching;
pub mod tracking;

pub use cascade::{
    CascadeOuter, CascadeOuterConfig, CascadeOuterInput, CascadeOuterOutput, CascadeOuterState,
    ScalarTrig, SteeringTrig,
};
pub use cmsmc::{
    Cmsmc, CmsmcConfig, CmsmcInput, CmsmcOutput, CmsmcState, SwitchingSmc, SwitchingSmcInput,
};
pub use config::{CarLimits, ConfigError};
pub use errors::{
    control_point, control_point_rotated, relative_pose, relative_pose_rotated, Headings,
    PathDeviation, StepTrig, TrackingDeviation,
};
pub use input::{CarCommands, CarInput, Measured, ReadsControlPoint, ReadsFootPoint, ReadsGoal};
pub use kanayama::{Kanayama, KanayamaConfig, KanayamaInput, KanayamaOutput};
pub use law::{flag, Law, LawOutput, Term};
pub use longitudinal::{
    LongitudinalConfig, LongitudinalInput, LongitudinalLaw, LongitudinalOutput,
};
pub use lqr::{lqr_gains, Lqr, LqrConfig, LqrInput, LqrOutput, LQR_TABLE_SPEEDS};
pub use path_following::{
    PathFollowingConfig, PathFollowingInput, PathFollowingOutput, PathFollowingSmc,
    PathFollowingState, PAPER_LOOK_AHEAD,
};
pub use polar::{Polar, PolarConfig, PolarInput, PolarOutput, PolarSmc, PolarState};
pub use pure_pursuit::{PurePursuit, PurePursuitConfig, PurePursuitInput, PurePursuitOutput};
pub use reaching::{Reaching, ReachingGains, ReachingLaw};
pub use reverse::{travel_input, travel_measured, travel_pose, travel_sample, travel_trig};
pub use stanley::{Stanley, StanleyConfig, StanleyInput, StanleyOutput};
pub use switching::{Switch, Switching};
pub use tracking::{TrackingConfig, TrackingInput, TrackingOutput, TrackingSmc, TrackingState};
