//! The adapter between a scenario's controller section and the core's control laws.

use cybercar_core::control::{
    control_point, CarLimits, Cmsmc, CmsmcConfig, CmsmcInput, CmsmcOutput, PathFollowingConfig,
    PathFollowingInput, PathFollowingSmc, PolarConfig, PolarInput, PolarSmc, ReachingGains,
    ReachingLaw, Switching, SwitchingSmc, SwitchingSmcInput, TrackingConfig, TrackingInput,
    TrackingSmc,
};
use cybercar_core::path::ClosestPointTracker;
use cybercar_core::{Pose, RefSample};

use crate::error::SimError;
use crate::plan::Plan;
use crate::plants::agv::{AgvConfig, AgvMeasurement, AgvModel};
use crate::plants::bicycle::DEFAULT_WHEELBASE_M;
use crate::scenario::{
    AgvReferenceSpec, CarSpec, ControllerKind, ControllerSpec, Scenario, SwitchingSpec,
};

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

/// `/controller` fields of the tracking SMC.
pub const TRACKING_FIELDS: &[&str] = &[
    "s1",
    "s2",
    "accel_equivalent",
    "accel_switching",
    "turn_rate_equivalent",
    "turn_rate_switching",
    "steering_feedforward",
    "law_weight",
];

/// `/controller` fields of the polar SMC.
pub const POLAR_FIELDS: &[&str] = &[
    "s1",
    "s2",
    "rho_e",
    "phi_e",
    "accel_equivalent",
    "accel_switching",
    "turn_accel_equivalent",
    "turn_accel_switching",
];

/// `/controller` fields of the path-following SMC.
pub const PATH_FOLLOWING_FIELDS: &[&str] = &[
    "s",
    "law_equivalent",
    "law_switching",
    "steering_rate",
    "steering_feedforward",
    "law_weight",
    "ye_control_point",
    "theta_e",
];

// Every law logs exactly TERMS controller terms under these names (ChannelBuf::push zips them).
const _: () = assert!(
    CONTROLLER_FIELDS_AGV.len() == TERMS
        && TRACKING_FIELDS.len() == TERMS
        && POLAR_FIELDS.len() == TERMS
        && PATH_FOLLOWING_FIELDS.len() == TERMS
);

/// The core's switching function for a scenario's choice.
pub fn switching(spec: &ControllerSpec) -> Switching {
    match spec.switching {
        SwitchingSpec::Sign => Switching::Sign,
        SwitchingSpec::Saturation => Switching::Saturation {
            threshold: spec.threshold,
        },
        SwitchingSpec::BoundaryLayer => Switching::BoundaryLayer {
            width: spec.threshold,
        },
    }
}

/// The core's car limits for the scenario's car: the steering limit is the actuator's.
fn car_limits(car: &CarSpec) -> CarLimits {
    CarLimits {
        steering_max: car.steering_limit_rad,
        speed_max: car.speed_limit_m_s,
        ..CarLimits::default()
    }
}

/// The core tracking SMC configured from a scenario's controller section (also the cascade's outer
/// loop, with a virtual wheelbase).
pub fn tracking_config(spec: &ControllerSpec, wheelbase: f64, limits: CarLimits) -> TrackingConfig {
    let sw = switching(spec);
    TrackingConfig {
        wheelbase,
        k0: spec.k0,
        k1: spec.k1,
        k2: spec.k2,
        reaching: ReachingLaw::ConstantPlusProportional,
        gains1: ReachingGains {
            q: spec.q1,
            p: spec.p1,
        },
        gains2: ReachingGains {
            q: spec.q2,
            p: spec.p2,
        },
        reaching_switch: sw,
        surface_switch: sw,
        limits,
    }
}

/// A car law.
#[derive(Debug)]
pub enum CarLaw<'p> {
    /// Solea & Nunes trajectory tracking.
    Tracking(TrackingSmc<f64>),
    /// Solea & Nunes path following, with its own closest-point tracker of the control point.
    PathFollowing {
        /// The law.
        smc: PathFollowingSmc<f64>,
        /// Closest point of the control point.
        tracker: ClosestPointTracker<'p, f64>,
        /// Look-ahead L_h, m.
        look_ahead: f64,
    },
    /// The polar-coordinate baseline of Table 4 G.
    Polar(PolarSmc<f64>),
}

impl<'p> CarLaw<'p> {
    /// Builds the law of `sc.controller` for the car.
    pub fn new(sc: &Scenario, car: &CarSpec, plan: &'p Plan) -> Result<Self, SimError> {
        let spec = &sc.controller;
        let err = |e: cybercar_core::control::ConfigError| SimError::Controller(e.to_string());
        match spec.kind {
            ControllerKind::TrackingSmc => {
                let cfg = tracking_config(spec, car.wheelbase_m, car_limits(car));
                Ok(CarLaw::Tracking(TrackingSmc::new(&cfg).map_err(err)?))
            }
            ControllerKind::PathFollowingSmc => {
                let sw = switching(spec);
                let cfg = PathFollowingConfig {
                    wheelbase: car.wheelbase_m,
                    look_ahead: spec.look_ahead_m,
                    k0: spec.k0,
                    k: spec.k2,
                    gains: ReachingGains {
                        q: spec.q2,
                        p: spec.p2,
                    },
                    reaching_switch: sw,
                    surface_switch: sw,
                    limits: car_limits(car),
                    path_rotation: spec.path_rotation,
                    ..PathFollowingConfig::default()
                };
                let smc = PathFollowingSmc::new(&cfg).map_err(err)?;
                let mut tracker = plan.tracker();
                let start = sc
                    .initial_pose
                    .map(|p| Pose::new(p.x, p.y, p.theta))
                    .unwrap_or_else(|| plan.sample(0.0).pose);
                let cp = control_point(&start, spec.look_ahead_m);
                tracker.relocate(cp.x, cp.y);
                Ok(CarLaw::PathFollowing {
                    smc,
                    tracker,
                    look_ahead: spec.look_ahead_m,
                })
            }
            ControllerKind::PolarSmc => {
                let sw = switching(spec);
                let cfg = PolarConfig {
                    wheelbase: car.wheelbase_m,
                    pole: spec.pole,
                    g1: spec.g1,
                    g2: spec.g2,
                    gains1: ReachingGains {
                        q: spec.q1,
                        p: spec.p1,
                    },
                    gains2: ReachingGains {
                        q: spec.q2,
                        p: spec.p2,
                    },
                    reaching_switch: sw,
                    surface_switch: sw,
                    limits: car_limits(car),
                    ..PolarConfig::default()
                };
                Ok(CarLaw::Polar(PolarSmc::new(&cfg).map_err(err)?))
            }
            k => Err(SimError::invalid(
                "controller.kind",
                format!("{k:?} is not a car law"),
            )),
        }
    }

    /// Names of the logged terms.
    pub fn fields(&self) -> &'static [&'static str] {
        match self {
            CarLaw::Tracking(_) => TRACKING_FIELDS,
            CarLaw::PathFollowing { .. } => PATH_FOLLOWING_FIELDS,
            CarLaw::Polar(_) => POLAR_FIELDS,
        }
    }

    /// One step. Allocation-free.
    #[inline]
    pub fn step(&mut self, i: &CarLawInput) -> CarLawOutput {
        match self {
            CarLaw::Tracking(smc) => {
                let o = smc.step(
                    &TrackingInput {
                        reference: i.reference,
                        pose: i.pose,
                        speed: i.speed,
                        steering: i.steering,
                    },
                    i.dt,
                );
                CarLawOutput {
                    steering: o.steering,
                    speed: o.speed,
                    terms: [
                        o.s1,
                        o.s2,
                        o.accel_equivalent,
                        o.accel_switching,
                        o.turn_rate_equivalent,
                        o.turn_rate_switching,
                        o.steering_feedforward,
                        o.law_weight,
                    ],
                }
            }
            CarLaw::Polar(smc) => {
                let o = smc.step(
                    &PolarInput {
                        reference: i.reference,
                        pose: i.pose,
                        speed: i.speed,
                        steering: i.steering,
                    },
                    i.dt,
                );
                CarLawOutput {
                    steering: o.steering,
                    speed: o.speed,
                    terms: [
                        o.s1,
                        o.s2,
                        o.rho_e,
                        o.phi_e,
                        o.accel_equivalent,
                        o.accel_switching,
                        o.turn_accel_equivalent,
                        o.turn_accel_switching,
                    ],
                }
            }
            CarLaw::PathFollowing {
                smc,
                tracker,
                look_ahead,
            } => {
                let cp = control_point(&i.pose, *look_ahead);
                let point = tracker.update(cp.x, cp.y);
                let o = smc.step(
                    &PathFollowingInput {
                        point,
                        pose: i.pose,
                        speed: i.speed,
                        steering: i.steering,
                        accel: i.reference.accel_long,
                    },
                    i.dt,
                );
                CarLawOutput {
                    steering: o.steering,
                    // Path following steers only: the speed command is the planned speed.
                    speed: i.reference.v,
                    terms: [
                        o.s,
                        o.law_equivalent,
                        o.law_switching,
                        o.steering_rate,
                        o.steering_feedforward,
                        o.law_weight,
                        o.error.y,
                        o.error.theta,
                    ],
                }
            }
        }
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

/// The AGV laws' sliding-variable slope G = [1 0 0; 0 1 lambda] (states v, phi', phi).
pub fn agv_g(lambda: f64) -> [[f64; 3]; 2] {
    [[1.0, 0.0, 0.0], [0.0, 1.0, lambda]]
}

/// The core configuration of Soysal's laws for the AGV: G, the model's B at the controller's
/// nominal mass, D, rho, the period and the drive's torque limit.
pub fn agv_config(sc: &Scenario, cfg: &AgvConfig, switching: Switching) -> CmsmcConfig<2, 3> {
    let spec = &sc.controller;
    let model = AgvModel::new(cfg, spec.nominal_mass_kg);
    CmsmcConfig {
        g: agv_g(spec.lambda),
        b: model.input_matrix(),
        d: spec.d,
        rho: spec.rho,
        period: sc.period_s,
        u_max: [cfg.torque_limit_nm; 2],
        switching,
        max_condition: 1e6,
    }
}

/// An AGV law.
#[derive(Debug)]
pub enum AgvLaw {
    /// Soysal's continuous-mode SMC on the velocity and direction references.
    Cmsmc {
        /// The law.
        smc: Cmsmc<f64, 2, 3>,
        /// v_r(t), phi_r(t).
        reference: AgvReferenceSpec,
    },
    /// The discontinuous law of Eqs. 21-22 with the nominal model's equivalent control.
    Switching {
        /// The law.
        smc: SwitchingSmc<f64, 2, 3>,
        /// v_r(t), phi_r(t).
        reference: AgvReferenceSpec,
        /// The controller's model (nominal mass).
        model: AgvModel,
        /// lambda of G.
        lambda: f64,
    },
    /// Tracking SMC (outer: v_c, w_c) over the continuous-mode SMC (inner: torques).
    Cascade {
        /// Outer loop.
        outer: TrackingSmc<f64>,
        /// Inner loop.
        inner: Cmsmc<f64, 2, 3>,
        /// Virtual wheelbase of the outer law, m: w_c = v_c tan(phi_c) / l.
        wheelbase: f64,
        /// Direction reference of the inner loop: the integral of w_c, rad.
        phi_ref: f64,
        /// The last virtual steering command, rad.
        last_steering: f64,
        /// False until the first step.
        started: bool,
    },
}

impl AgvLaw {
    /// Builds the law of `sc.controller` for the AGV.
    pub fn new(sc: &Scenario, cfg: &AgvConfig, plan: Option<&Plan>) -> Result<Self, SimError> {
        let spec = &sc.controller;
        let err = |e: cybercar_core::control::ConfigError| SimError::Controller(e.to_string());
        let reference = || {
            sc.reference
                .ok_or_else(|| SimError::invalid("reference", "this AGV law needs [reference]"))
        };
        match spec.kind {
            ControllerKind::Cmsmc => Ok(AgvLaw::Cmsmc {
                smc: Cmsmc::new(&agv_config(sc, cfg, Switching::Sign)).map_err(err)?,
                reference: reference()?,
            }),
            ControllerKind::SwitchingSmc => Ok(AgvLaw::Switching {
                smc: SwitchingSmc::new(&agv_config(sc, cfg, Switching::Sign)).map_err(err)?,
                reference: reference()?,
                model: AgvModel::new(cfg, spec.nominal_mass_kg),
                lambda: spec.lambda,
            }),
            ControllerKind::Cascade => {
                if plan.is_none() {
                    return Err(SimError::invalid("path", "the cascade needs a [path]"));
                }
                let wheelbase = DEFAULT_WHEELBASE_M;
                let outer =
                    TrackingSmc::new(&tracking_config(spec, wheelbase, CarLimits::default()))
                        .map_err(err)?;
                Ok(AgvLaw::Cascade {
                    outer,
                    inner: Cmsmc::new(&agv_config(sc, cfg, Switching::Sign)).map_err(err)?,
                    wheelbase,
                    phi_ref: 0.0,
                    last_steering: 0.0,
                    started: false,
                })
            }
            k => Err(SimError::invalid(
                "controller.kind",
                format!("{k:?} is not an AGV law"),
            )),
        }
    }

    /// One step. Allocation-free.
    #[inline]
    pub fn step(&mut self, i: &AgvLawInput<'_>) -> AgvLawOutput {
        let m = i.measurement;
        let x = [m.v, m.phi_dot, m.phi];
        match self {
            AgvLaw::Cmsmc { smc, reference } => {
                let (v, _, _) = reference.velocity.eval(i.t);
                let (phi, phi_dot, _) = reference.direction.eval(i.t);
                let o = smc.step(&CmsmcInput {
                    reference: [v, phi_dot, phi],
                    state: x,
                });
                agv_output(&o, v, phi_dot, phi, [0.0, 0.0])
            }
            AgvLaw::Switching {
                smc,
                reference,
                model,
                lambda,
            } => {
                let (v, v_dot, _) = reference.velocity.eval(i.t);
                let (phi, phi_dot, phi_ddot) = reference.direction.eval(i.t);
                let f = model.drift(x);
                let o = smc.step(&SwitchingSmcInput {
                    reference: [v, phi_dot, phi],
                    state: x,
                    reference_rate: [v_dot, phi_ddot + *lambda * phi_dot],
                    drift: [f[0], f[1] + *lambda * f[2]],
                });
                agv_output(&o, v, phi_dot, phi, [0.0, 0.0])
            }
            AgvLaw::Cascade {
                outer,
                inner,
                wheelbase,
                phi_ref,
                last_steering,
                started,
            } => {
                let Some(r) = i.trajectory else {
                    return AgvLawOutput::default();
                };
                if !*started {
                    *phi_ref = m.phi;
                    *started = true;
                }
                // The outer law's "measured steering" is the virtual wheel angle that gives the
                // measured yaw rate: atan(l phi' / v), held at the last command near standstill.
                let steering = if m.v > 0.05 {
                    (*wheelbase * m.phi_dot / m.v).atan()
                } else {
                    *last_steering
                };
                let o = outer.step(
                    &TrackingInput {
                        reference: r,
                        pose: i.pose,
                        speed: m.v,
                        steering,
                    },
                    i.dt,
                );
                *last_steering = o.steering;
                let w_c = o.speed * o.steering.tan() / *wheelbase;
                *phi_ref += w_c * i.dt;
                let inner_out = inner.step(&CmsmcInput {
                    reference: [o.speed, w_c, *phi_ref],
                    state: x,
                });
                agv_output(&inner_out, o.speed, w_c, *phi_ref, [o.s1, o.s2])
            }
        }
    }
}

fn agv_output(
    o: &CmsmcOutput<f64, 2>,
    v: f64,
    phi_dot: f64,
    phi: f64,
    outer: [f64; 2],
) -> AgvLawOutput {
    AgvLawOutput {
        torque: (o.u[0], o.u[1]),
        ref_v: v,
        ref_phi_dot: phi_dot,
        ref_phi: phi,
        terms: [
            o.eps[0],
            o.eps[1],
            o.u_equivalent[0],
            o.u_equivalent[1],
            o.u_switching[0],
            o.u_switching[1],
            outer[0],
            outer[1],
        ],
    }
}
