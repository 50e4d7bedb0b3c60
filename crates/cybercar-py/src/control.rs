//! Every built-in law as a Python class, generated from the one list of the laws
//! ([`cybercar_core::for_each_law`]): the class is named as the registry's variant
//! (`TrackingSmc`, `Cmsmc`, ...), built from keyword arguments named as the fields of
//! its Rust config (the same defaults), with a `config` getter, `KIND` (the scenario's
//! `[controller]` kind), `VEHICLE`, `READS` (what `step` reads, the registry's column), `Output`
//! (its output class, see [`crate::outputs`]) and a `step` whose arguments follow what the law
//! reads:
//!
//! | reads | `step(...)` |
//! |---|---|
//! | `reference` | `reference, x, y, theta, speed, steering, dt` |
//! | `foot_point` | `reference, point, x, y, theta, speed, steering, dt` (`point`: the closest path point of `tracked_point(x, y, theta)`) |
//! | `goal` | `reference, foot, goal, x, y, theta, speed, steering, dt` (`goal`: the path point `goal_distance(speed)` m beyond the rear axle's foot point) |
//! | `control_point` | `point, x, y, theta, speed, steering, accel, dt` (`point`: the closest path point of the control point `look_ahead` m ahead) |
//! | `agv_reference` | `reference, state` (3 values each; the period is the config's `period`) |
//! | `agv_model` | `reference, state, reference_rate, drift` |
//!
//! The cascade (`agv_trajectory`) reads the planned trajectory inside the simulator and has no
//! class. Soysal's laws take the core `CmsmcConfig` of the AGV's 2 channels and 3 states.
//!
//! A law with memory has `reset(...)`; every class pickles with its configuration and memory. A
//! step holds the GIL: releasing it would cost more than the law itself (about 100 ns in Rust).

use cybercar_core::control::{
    flag, CarInput, CmsmcConfig, CmsmcInput, Law, Measured, ReadsControlPoint, ReadsFootPoint,
    ReadsGoal, SwitchingSmcInput,
};
use cybercar_core::{ControlSample, Pose};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple, PyType};

use crate::convert::{config_from_kwargs, json_to_py};
use crate::errors::{guarded, Failure};
use crate::outputs;
use crate::plan::{PathPoint, RefSample};

/// Soysal's AGV: 2 channels (wheel torques T_R, T_L), 3 states (v, phi', phi).
const N: usize = 2;
/// States of Soysal's AGV model.
const NX: usize = 3;

/// Checks a step's measured inputs: finite, and dt > 0.
fn check_inputs(py: Python<'_>, values: &[(&str, f64)], dt: f64) -> PyResult<()> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(
            Failure::Config(format!("step: dt must be finite and > 0, got {dt}")).into_pyerr(py),
        );
    }
    for &(name, v) in values {
        if !v.is_finite() {
            return Err(
                Failure::Config(format!("step: {name} must be finite, got {v}")).into_pyerr(py),
            );
        }
    }
    Ok(())
}

fn check_vector(py: Python<'_>, name: &str, v: &[f64]) -> PyResult<()> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(x) => {
            Err(Failure::Config(format!("step: {name} must be finite, got {x}")).into_pyerr(py))
        }
        None => Ok(()),
    }
}

/// The measured rear-axle pose, speed and steering angle, checked finite (and `dt` > 0).
fn measured(
    py: Python<'_>,
    x: f64,
    y: f64,
    theta: f64,
    speed: f64,
    steering: f64,
    dt: f64,
) -> PyResult<Measured<f64>> {
    check_inputs(
        py,
        &[
            ("x", x),
            ("y", y),
            ("theta", theta),
            ("speed", speed),
            ("steering", steering),
        ],
        dt,
    )?;
    Ok(Measured {
        pose: Pose::new(x, y, theta),
        speed,
        steering,
        trig: None,
    })
}

/// The shared car input from the reference and the measured rear-axle pose, speed and steering
/// angle, checked finite.
#[allow(clippy::too_many_arguments)]
fn car_input(
    py: Python<'_>,
    reference: ControlSample<f64>,
    x: f64,
    y: f64,
    theta: f64,
    speed: f64,
    steering: f64,
    dt: f64,
) -> PyResult<CarInput<f64>> {
    let m = measured(py, x, y, theta, speed, steering, dt)?;
    Ok(CarInput {
        reference,
        pose: m.pose,
        speed: m.speed,
        steering: m.steering,
        trig: m.trig,
    })
}

/// The laws whose core step tracks a reverse reference itself (in the travel frame); the others
/// reverse only in the simulator, which builds their travel-frame inputs (docs/reversing.md).
const STEPS_REVERSE: &[&str] = &["TrackingSmc", "Kanayama"];

/// Refuses a reverse reference (gear -1) to a law whose step does not track one.
fn forward_only(py: Python<'_>, law: &str, reference: &crate::plan::RefSample) -> PyResult<()> {
    if reference.gear < 0 && !STEPS_REVERSE.contains(&law) {
        return Err(Failure::Config(format!(
            "{law}.step drives forwards: a reverse reference (gear -1) is tracked by the simulator's run, or by TrackingSmc and Kanayama"
        ))
        .into_pyerr(py));
    }
    Ok(())
}

fn config_dict<'py, T: serde::Serialize>(py: Python<'py>, c: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(c).map_err(|e| Failure::Internal(e.to_string()).into_pyerr(py))?;
    json_to_py(py, &v)
}

fn build<T: serde::de::DeserializeOwned>(
    py: Python<'_>,
    what: &str,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<T> {
    config_from_kwargs(kwargs).map_err(|e| Failure::Config(format!("{what}: {e}")).into_pyerr(py))
}

/// The `CmsmcConfig` from keyword arguments: `g` (2 x 3), `b` (3 x 2), `d`, `rho`, `u_max` (2
/// each), `period` (s) are required; `switching` defaults to "sign" and `max_condition` to 1e6,
/// as the Rust docs state.
fn cmsmc_config(
    py: Python<'_>,
    what: &str,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<CmsmcConfig<N, NX>> {
    let filled = PyDict::new(py);
    filled.set_item("switching", "sign")?;
    filled.set_item("max_condition", 1e6)?;
    if let Some(k) = kwargs {
        filled.update(k.as_mapping())?;
    }
    build(py, what, Some(&filled))
}

/// A core law from its validated configuration.
fn new_law<L: Law<f64>>(py: Python<'_>, config: &L::Config) -> PyResult<L> {
    guarded(py, || {
        L::from_config(config).map_err(|e| Failure::Config(e.to_string()))
    })
}

/// One step of a core law, as its Python output; a law designed for one period refuses another.
fn step_law<'py, L: Law<f64>>(
    py: Python<'py>,
    law: &mut L,
    config: &L::Config,
    input: &L::Input,
    dt: f64,
) -> PyResult<Bound<'py, PyAny>> {
    if let Some(period) = L::design_period(config) {
        if dt != period {
            return Err(Failure::Config(format!(
                "step: dt must be the period the law's gains are designed for (`period`), {period} s, got {dt}"
            ))
            .into_pyerr(py));
        }
    }
    let out = guarded(py, || Ok(law.step(input, dt)))?;
    outputs::to_py(&outputs::class_of::<L::Output>(py)?, &out)
}

/// The values of a pickled memory, `K` of them.
fn memory<const K: usize>(py: Python<'_>, what: &str, state: &[f64]) -> PyResult<[f64; K]> {
    state.try_into().map_err(|_| {
        Failure::Config(format!(
            "{what}.__setstate__: expected {K} values, got {}",
            state.len()
        ))
        .into_pyerr(py)
    })
}

/// The `#[pymethods]` block of a class: the methods every law has (`common`) and what its memory
/// adds, by core law: the laws with a state have an arm each (`reset` and what the pickle
/// carries); every other law is stateless.
macro_rules! with_memory {
    (TrackingSmc $v:ident { $($common:tt)* }) => {
        #[pymethods]
        impl $v {
            $($common)*

            /// Starts the speed integrator at `speed` (m/s); otherwise the first step starts it at
            /// the measured speed.
            fn reset(&mut self, speed: f64) {
                self.inner.reset(speed);
            }

            /// The integrated speed command v_c, m/s.
            #[getter]
            fn speed_command(&self) -> f64 {
                self.inner.state.speed
            }

            /// The memory: (v_c m/s, started 0/1).
            fn __getstate__(&self) -> Vec<f64> {
                let s = self.inner.state;
                vec![s.speed, flag(s.initialized)]
            }

            fn __setstate__(&mut self, py: Python<'_>, state: Vec<f64>) -> PyResult<()> {
                let [speed, started] = memory(py, stringify!($v), &state)?;
                self.inner.state = cybercar_core::control::TrackingState {
                    speed,
                    initialized: started != 0.0,
                };
                Ok(())
            }
        }
    };
    (PathFollowingSmc $v:ident { $($common:tt)* }) => {
        #[pymethods]
        impl $v {
            $($common)*

            /// Starts the steering integrator at `steering` (rad).
            fn reset(&mut self, steering: f64) {
                self.inner.reset(steering);
            }

            /// The memory: (phi_c rad, started 0/1).
            fn __getstate__(&self) -> Vec<f64> {
                let s = self.inner.state;
                vec![s.steering, flag(s.initialized)]
            }

            fn __setstate__(&mut self, py: Python<'_>, state: Vec<f64>) -> PyResult<()> {
                let [steering, started] = memory(py, stringify!($v), &state)?;
                self.inner.state = cybercar_core::control::PathFollowingState {
                    steering,
                    initialized: started != 0.0,
                };
                Ok(())
            }
        }
    };
    (PolarSmc $v:ident { $($common:tt)* }) => {
        #[pymethods]
        impl $v {
            $($common)*

            /// Starts the integrators at `speed` (m/s) and `turn_rate` (rad/s).
            fn reset(&mut self, speed: f64, turn_rate: f64) {
                self.inner.reset(speed, turn_rate);
            }

            /// The memory: (v_c m/s, w_c rad/s, started 0/1).
            fn __getstate__(&self) -> Vec<f64> {
                let s = self.inner.state;
                vec![s.speed, s.turn_rate, flag(s.initialized)]
            }

            fn __setstate__(&mut self, py: Python<'_>, state: Vec<f64>) -> PyResult<()> {
                let [speed, turn_rate, started] = memory(py, stringify!($v), &state)?;
                self.inner.state = cybercar_core::control::PolarState {
                    speed,
                    turn_rate,
                    initialized: started != 0.0,
                };
                Ok(())
            }
        }
    };
    (Cmsmc $v:ident { $($common:tt)* }) => {
        #[pymethods]
        impl $v {
            $($common)*

            /// Starts from the command `u` (2 values, limited), with no previous eps.
            fn reset(&mut self, u: [f64; N]) {
                self.inner.reset(u);
            }

            /// The memory: (u(k-1) x 2, eps(k-1) x 2, started 0/1).
            fn __getstate__(&self) -> Vec<f64> {
                let s = self.inner.state;
                vec![s.u[0], s.u[1], s.eps[0], s.eps[1], flag(s.initialized)]
            }

            fn __setstate__(&mut self, py: Python<'_>, state: Vec<f64>) -> PyResult<()> {
                let [u0, u1, e0, e1, started] = memory(py, stringify!($v), &state)?;
                self.inner.state = cybercar_core::control::CmsmcState {
                    u: [u0, u1],
                    eps: [e0, e1],
                    initialized: started != 0.0,
                };
                Ok(())
            }
        }
    };
    (@stateless $v:ident { $($common:tt)* }) => {
        #[pymethods]
        impl $v {
            $($common)*

            /// The memory: none (the law is stateless).
            fn __getstate__(&self) -> Vec<f64> {
                Vec::new()
            }

            fn __setstate__(&mut self, py: Python<'_>, state: Vec<f64>) -> PyResult<()> {
                let [] = memory(py, stringify!($v), &state)?;
                Ok(())
            }
        }
    };
    // Every other law is stateless (its pickle is its configuration); a law with a state of its
    // own adds an arm above, with its `reset` and what its pickle carries.
    ($law:ident $($rest:tt)*) => { with_memory!(@stateless $($rest)*); };
}

/// The class of one law: its struct, its inherent helpers and (through [`with_memory`]) its
/// Python methods, with the `step` of what it reads.
macro_rules! law_class {
    // The cascade's outer loop reads the planned trajectory inside the simulator: no class.
    ($(#[$doc:meta])* agv $kind:literal $variant:ident($law:ident, $cfg:ident) via agv_trajectory) => {};

    ($(#[$doc:meta])* car $kind:literal $variant:ident($law:ident, $cfg:ident) via $via:ident) => {
        law_class!(@class $(#[$doc])* car $kind $variant($law)
            core: cybercar_core::control::$law<f64>,
            config: cybercar_core::control::$cfg,
            build: |py, kwargs| build(py, stringify!($variant), kwargs),
            via $via);
    };
    ($(#[$doc:meta])* agv $kind:literal $variant:ident($law:ident, $cfg:ident) via $via:ident) => {
        law_class!(@class $(#[$doc])* agv $kind $variant($law)
            core: cybercar_core::control::$law<f64, N, NX>,
            config: CmsmcConfig<N, NX>,
            build: |py, kwargs| cmsmc_config(py, stringify!($variant), kwargs),
            via $via);
    };

    (@class $(#[$doc:meta])* $vehicle:ident $kind:literal $variant:ident($law:ident)
        core: $core:ty, config: $config:ty, build: |$py:ident, $kw:ident| $build:expr, via $via:ident) => {
        $(#[$doc])*
        ///
        /// Keyword arguments: the fields of the Rust configuration, with its defaults.
        #[pyclass(module = "cybercar._cybercar")]
        pub struct $variant {
            config: $config,
            inner: $core,
        }

        impl $variant {
            fn build($py: Python<'_>, $kw: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                let config: $config = $build?;
                let inner = new_law::<$core>($py, &config)?;
                Ok($variant { config, inner })
            }

            fn finish<'py>(
                &mut self,
                py: Python<'py>,
                input: &<$core as Law<f64>>::Input,
                dt: f64,
            ) -> PyResult<Bound<'py, PyAny>> {
                step_law(py, &mut self.inner, &self.config, input, dt)
            }

            /// Adds the output class, then the class, to `m`, and the class to `laws` by kind.
            fn register(m: &Bound<'_, PyModule>, laws: &Bound<'_, PyDict>) -> PyResult<()> {
                outputs::register::<<$core as Law<f64>>::Output>(m, stringify!($variant))?;
                m.add_class::<$variant>()?;
                laws.set_item($kind, m.py().get_type::<$variant>())
            }
        }

        law_class!(@step $via $law $variant ($core) {
            #[new]
            #[pyo3(signature = (**config))]
            fn new(py: Python<'_>, config: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Self::build(py, config)
            }

            /// The full configuration (every field, defaults filled in).
            #[getter]
            fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                config_dict(py, &self.config)
            }

            /// The law's `kind` (the `[controller]` tag of a scenario).
            #[classattr]
            const KIND: &'static str = $kind;

            /// The vehicle the law drives: "car" or "agv".
            #[classattr]
            const VEHICLE: &'static str = stringify!($vehicle);

            /// What `step` reads besides the law's memory (see the module docs).
            #[classattr]
            const READS: &'static str = stringify!($via);

            /// The class of what `step` returns.
            #[classattr]
            #[pyo3(name = "Output")]
            fn output_class(py: Python<'_>) -> PyResult<Py<PyType>> {
                Ok(outputs::class_of::<<$core as Law<f64>>::Output>(py)?.unbind())
            }

            /// The configuration, for pickling (with `__getstate__`'s memory).
            fn __getnewargs_ex__<'py>(
                &self,
                py: Python<'py>,
            ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyAny>)> {
                Ok((PyTuple::empty(py), config_dict(py, &self.config)?))
            }
        });
    };

    (@step reference $law:ident $v:ident ($core:ty) { $($common:tt)* }) => {
        with_memory!($law $v {
            $($common)*

            /// One control period: the reference, the measured rear-axle pose x, y (m), theta
            /// (rad), speed (m/s) and steering angle (rad), and the period dt (s).
            #[allow(clippy::too_many_arguments)]
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                reference: &RefSample,
                x: f64,
                y: f64,
                theta: f64,
                speed: f64,
                steering: f64,
                dt: f64,
            ) -> PyResult<Bound<'py, PyAny>> {
                forward_only(py, stringify!($law), reference)?;
                let car = car_input(py, reference.to_core().control(), x, y, theta, speed, steering, dt)?;
                self.finish(py, &car, dt)
            }
        });
    };
    (@step foot_point $law:ident $v:ident ($core:ty) { $($common:tt)* }) => {
        with_memory!($law $v {
            $($common)*

            /// The point of the car whose closest path point `step` reads, (x, y) m, at the
            /// rear-axle pose x, y (m), theta (rad).
            fn tracked_point(&self, x: f64, y: f64, theta: f64) -> (f64, f64) {
                ReadsFootPoint::tracked_point(&self.inner, &Pose::new(x, y, theta))
            }

            /// One control period: the reference, the closest path point of
            /// `tracked_point(x, y, theta)` (see `Trajectory.closest_point`), the measured
            /// rear-axle pose x, y (m), theta (rad), speed (m/s) and steering angle (rad), and the
            /// period dt (s).
            #[allow(clippy::too_many_arguments)]
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                reference: &RefSample,
                point: &PathPoint,
                x: f64,
                y: f64,
                theta: f64,
                speed: f64,
                steering: f64,
                dt: f64,
            ) -> PyResult<Bound<'py, PyAny>> {
                forward_only(py, stringify!($law), reference)?;
                let car = car_input(py, reference.to_core().control(), x, y, theta, speed, steering, dt)?;
                let input = <$core as ReadsFootPoint<f64>>::input(&car, point.to_core());
                self.finish(py, &input, dt)
            }
        });
    };
    (@step goal $law:ident $v:ident ($core:ty) { $($common:tt)* }) => {
        with_memory!($law $v {
            $($common)*

            /// How far along the path beyond the rear axle's foot point the goal lies at `speed`
            /// (m/s), m.
            fn goal_distance(&self, speed: f64) -> f64 {
                ReadsGoal::goal_distance(&self.inner, speed)
            }

            /// One control period: the reference, the rear axle's closest path point `foot`, the
            /// path point `goal` `goal_distance(speed)` m beyond it, the measured rear-axle pose
            /// x, y (m), theta (rad), speed (m/s) and steering angle (rad), and the period dt (s).
            #[allow(clippy::too_many_arguments)]
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                reference: &RefSample,
                foot: &PathPoint,
                goal: &PathPoint,
                x: f64,
                y: f64,
                theta: f64,
                speed: f64,
                steering: f64,
                dt: f64,
            ) -> PyResult<Bound<'py, PyAny>> {
                forward_only(py, stringify!($law), reference)?;
                let car = car_input(py, reference.to_core().control(), x, y, theta, speed, steering, dt)?;
                let input = <$core as ReadsGoal<f64>>::input(&car, foot.to_core(), goal.to_core());
                self.finish(py, &input, dt)
            }
        });
    };
    (@step control_point $law:ident $v:ident ($core:ty) { $($common:tt)* }) => {
        with_memory!($law $v {
            $($common)*

            /// Distance of the control point ahead of the rear axle, m.
            #[getter]
            fn look_ahead(&self) -> f64 {
                ReadsControlPoint::look_ahead(&self.inner)
            }

            /// One control period: the path point closest to the control point (see
            /// `Trajectory.closest_point`), the measured pose x, y (m), theta (rad), speed (m/s),
            /// steering angle (rad) and the planned longitudinal acceleration (m/s^2), and the
            /// period dt (s).
            #[allow(clippy::too_many_arguments)]
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                point: &PathPoint,
                x: f64,
                y: f64,
                theta: f64,
                speed: f64,
                steering: f64,
                accel: f64,
                dt: f64,
            ) -> PyResult<Bound<'py, PyAny>> {
                check_inputs(py, &[("accel", accel)], dt)?;
                let car = measured(py, x, y, theta, speed, steering, dt)?;
                let input = <$core as ReadsControlPoint<f64>>::input(point.to_core(), accel, &car);
                self.finish(py, &input, dt)
            }
        });
    };
    (@step agv_reference $law:ident $v:ident ($core:ty) { $($common:tt)* }) => {
        with_memory!($law $v {
            $($common)*

            /// One period (the config's `period`): the reference state x_r and the measured
            /// state x, 3 values each.
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                reference: [f64; NX],
                state: [f64; NX],
            ) -> PyResult<Bound<'py, PyAny>> {
                check_vector(py, "reference", &reference)?;
                check_vector(py, "state", &state)?;
                let period = self.config.period;
                self.finish(py, &CmsmcInput { reference, state }, period)
            }
        });
    };
    (@step agv_model $law:ident $v:ident ($core:ty) { $($common:tt)* }) => {
        with_memory!($law $v {
            $($common)*

            /// One period: x_r and x (3 values each), d(G x_r)/dt and the model's G f(x) (2
            /// each).
            fn step<'py>(
                &mut self,
                py: Python<'py>,
                reference: [f64; NX],
                state: [f64; NX],
                reference_rate: [f64; N],
                drift: [f64; N],
            ) -> PyResult<Bound<'py, PyAny>> {
                check_vector(py, "reference", &reference)?;
                check_vector(py, "state", &state)?;
                check_vector(py, "reference_rate", &reference_rate)?;
                check_vector(py, "drift", &drift)?;
                let input = SwitchingSmcInput {
                    reference,
                    state,
                    reference_rate,
                    drift,
                };
                let period = self.config.period;
                self.finish(py, &input, period)
            }
        });
    };
}

/// Every law of the registry as a class, and [`register`] adding them to the module.
macro_rules! law_classes {
    ($($(#[$doc:meta])* $vehicle:ident $kind:literal $variant:ident($law:ident, $cfg:ident) via $via:ident, reverses $reverses:literal;)*) => {
        $(law_class!($(#[$doc])* $vehicle $kind $variant($law, $cfg) via $via);)*

        /// Adds every law's class and output class to `m`, and `LAWS`: the classes by kind.
        pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
            let laws = PyDict::new(m.py());
            $(law_register!($via $variant, m, laws);)*
            m.add("LAWS", laws)?;
            // Whether each kind tracks a reverse leg in a run (the registry's `reverses`).
            let reverses = PyDict::new(m.py());
            $(reverses.set_item($kind, $reverses)?;)*
            m.add("REVERSES", reverses)
        }
    };
}

macro_rules! law_register {
    (agv_trajectory $variant:ident, $m:ident, $laws:ident) => {};
    ($via:ident $variant:ident, $m:ident, $laws:ident) => {
        $variant::register($m, &$laws)?;
    };
}

cybercar_core::for_each_law!(law_classes);
