//! The adapter between a scenario's controller section and the core's control laws.

use cybercar_core::{Pose, RefSample};

use crate::error::SimError;
use crate::plan::Plan;
use crate::plants::agv::{AgvConfig, AgvMeasurement, AgvModel};
use crate::scenario::{AgvReferenceSpec, CarSpec, ControllerKind, Scenario};

/// Number of logged controller terms.
pub const TERMS: usize = 8;

/// `/controller` fields of the AGV laws.
pub const CONTROLLER_FIELDS_AGV: &[&str] = &[
    "eps_v",
    "eps_phi",
    "u_eq_right",
    "u_eq_left",
    "u_sw_right",
    "u_sw_left",
    "outer_s1",
    "outer_s2",
];

/// What a car law reads each step.
#[derive(Clone, Copy, Debug)]
pub struct CarLawInput {
    /// Time, s.
    pub t: f64,
    /// The reference at `t`.
    pub reference: RefSample<f64>,
    /// Measured pose.
    pub pose: Pose<f64>,
    /// Measured speed, m/s.
    pub speed: f64,
    /// Measured wheel angle, rad.
    pub steering: f64,
    /// Control period, s.
    pub dt: f64,
}

/// What a car law commands.
#[derive(Clone, Copy, Debug, Default)]
pub struct CarLawOutput {
    /// Steering command, rad.
    pub steering: f64,
    /// Speed command, m/s.
    pub speed: f64,
    /// The law's terms, named by [`CarLaw::fields`].
    pub terms: [f64; TERMS],
}

/// A car law.
#[derive(Debug)]
pub enum CarLaw<'p> {
    /// Placeholder until the core controllers land.
    Pending(std::marker::PhantomData<&'p ()>),
}

impl<'p> CarLaw<'p> {
    /// Builds the law of `sc.controller` for the car.
    pub fn new(sc: &Scenario, _car: &CarSpec, _plan: &'p Plan) -> Result<Self, SimError> {
        let _ = sc.controller.kind == ControllerKind::TrackingSmc;
        Err(SimError::Controller(
            "the core controllers have not landed yet".into(),
        ))
    }

    /// Names of the logged terms.
    pub fn fields(&self) -> &'static [&'static str] {
        &["a", "b", "c", "d", "e", "f", "g", "h"]
    }

    /// One step.
    pub fn step(&mut self, _input: &CarLawInput) -> CarLawOutput {
        CarLawOutput::default()
    }
}

/// What an AGV law reads each step.
#[derive(Clone, Copy, Debug)]
pub struct AgvLawInput<'m> {
    /// Time, s.
    pub t: f64,
    /// The trajectory reference (cascade only).
    pub trajectory: Option<RefSample<f64>>,
    /// Measured pose (cascade's outer loop).
    pub pose: Pose<f64>,
    /// Encoder-based measurement.
    pub measurement: AgvMeasurement,
    /// The plant's true model (used only by the switching law's equivalent control).
    pub model: &'m AgvModel,
    /// Control period, s.
    pub dt: f64,
}

/// What an AGV law commands.
#[derive(Clone, Copy, Debug, Default)]
pub struct AgvLawOutput {
    /// Motor torques (right, left), N m.
    pub torque: (f64, f64),
    /// Velocity reference the inner loop tracked, m/s.
    pub ref_v: f64,
    /// Yaw-rate reference, rad/s.
    pub ref_phi_dot: f64,
    /// Direction-angle reference, rad.
    pub ref_phi: f64,
    /// Terms named by [`CONTROLLER_FIELDS_AGV`].
    pub terms: [f64; TERMS],
}

/// An AGV law.
#[derive(Debug)]
pub enum AgvLaw {
    /// Placeholder.
    Pending(Option<AgvReferenceSpec>),
}

impl AgvLaw {
    /// Builds the law of `sc.controller` for the AGV.
    pub fn new(_sc: &Scenario, _cfg: &AgvConfig, _plan: Option<&Plan>) -> Result<Self, SimError> {
        Err(SimError::Controller(
            "the core controllers have not landed yet".into(),
        ))
    }

    /// One step.
    pub fn step(&mut self, _input: &AgvLawInput<'_>) -> AgvLawOutput {
        AgvLawOutput::default()
    }
}
