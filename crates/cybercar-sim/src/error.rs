//! The simulator's typed error: which input is wrong and how.

/// Everything that can go wrong building or loading a simulation (never during a step).
///
/// The sources stay typed: a planner or controller rejection carries the core's error, a file
/// that cannot be read its `std::io::Error`, a TOML syntax or shape error the parser's error.
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A physical or numerical parameter is out of its valid range.
    #[error("invalid parameter `{name}`: {reason}")]
    InvalidParameter {
        /// Dotted name of the parameter as in the scenario file, e.g. `vehicle.wheelbase_m`.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A scenario could not be parsed; the message names the field and line.
    #[error("scenario {origin}: {message}")]
    Parse {
        /// File path or built-in name the text came from (`dict` for a Python dict).
        origin: String,
        /// The parser's message (with line and column for TOML).
        message: String,
        /// The TOML parser's error (none for other sources).
        #[source]
        source: Option<Box<toml::de::Error>>,
    },
    /// A scenario name that is neither a built-in nor a readable file.
    #[error(
        "unknown scenario `{0}` (not a built-in; `cybercar list` shows them) and no such file"
    )]
    UnknownScenario(String),
    /// A scenario file that exists but cannot be read.
    #[error("cannot read scenario file {path}: {source}")]
    Io {
        /// The path.
        path: String,
        /// The OS error (shared, so the error stays `Clone`).
        #[source]
        source: std::sync::Arc<std::io::Error>,
    },
    /// The trajectory planner rejected the scenario's path.
    #[error("path: {0}")]
    Planner(#[from] cybercar_core::planner::PlanError),
    /// A controller configuration was rejected by the core.
    #[error("controller: {0}")]
    Controller(#[from] cybercar_core::control::ConfigError),
    /// A worker thread of a batch of runs panicked (a bug, not an input error).
    #[error("{0}")]
    Worker(String),
    /// The run's state, log or a metric became non-finite (NaN or infinite): the scenario's
    /// numbers overflow the simulation. Reported after the run, instead of its results.
    #[error("the run became non-finite: {what}{}; the scenario's values overflow the simulation",
        time_s.map_or(String::new(), |t| format!(" at t = {t} s")))]
    NonFinite {
        /// What was found non-finite first (a metric or a logged channel field).
        what: String,
        /// Simulated time of the first non-finite logged sample, s (none for a metric).
        time_s: Option<f64>,
    },
}

impl SimError {
    /// Shorthand for [`SimError::InvalidParameter`].
    pub fn invalid(name: impl Into<String>, reason: impl Into<String>) -> Self {
        SimError::InvalidParameter {
            name: name.into(),
            reason: reason.into(),
        }
    }
}

/// Checks that a parameter is finite and strictly positive.
pub(crate) fn positive(name: &str, v: f64) -> Result<f64, SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(SimError::invalid(
            name,
            format!("must be finite and > 0, got {v}"),
        ))
    }
}

/// Checks that a parameter is finite and non-negative.
pub(crate) fn non_negative(name: &str, v: f64) -> Result<f64, SimError> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(SimError::invalid(
            name,
            format!("must be finite and >= 0, got {v}"),
        ))
    }
}

/// Checks that a parameter is finite.
pub(crate) fn finite(name: &str, v: f64) -> Result<f64, SimError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(SimError::invalid(name, format!("must be finite, got {v}")))
    }
}
