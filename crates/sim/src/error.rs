//! The crate's error type. `Err` is for bad input, bad settings, and a run that broke (a
//! non-finite or diverging state, a singular mass matrix); a run that merely tracks badly is a
//! successful result with large error statistics.

use std::path::PathBuf;

use softplan_model::ModelError;

/// Everything that can go wrong in `softplan-sim`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A setting is out of range; `field` is its dotted path (e.g. `controller.joint.kp[2]`).
    #[error("invalid setting `{field}` = {value}: {reason}")]
    InvalidSetting {
        /// Dotted path of the setting.
        field: String,
        /// The offending value, as text.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An input had the wrong size.
    #[error("{what} has length {got}, expected {expected}")]
    DimensionMismatch {
        /// Which input (e.g. `reference.q[3]`).
        what: String,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// A reference trajectory is malformed (non-finite values, times not increasing, ...).
    #[error("invalid reference: {reason}")]
    InvalidReference {
        /// What is wrong, naming the sample.
        reason: String,
    },
    /// The robot model cannot be simulated (for example, it has no pressure actuation).
    #[error("robot `{robot}`: {reason}")]
    UnsupportedModel {
        /// The robot's name.
        robot: String,
        /// Why.
        reason: String,
    },
    /// A preset name that does not exist.
    #[error("unknown {kind} preset `{name}` (known: {known})")]
    UnknownPreset {
        /// Which kind of preset (`plant`, `controller`, `valve`).
        kind: &'static str,
        /// The name given.
        name: String,
        /// The known names, comma separated.
        known: String,
    },
    /// The model failed while building the plant or preparing the reference.
    #[error("model error while {context}: {source}")]
    Model {
        /// What was being done.
        context: String,
        /// The model's error.
        source: ModelError,
    },
    /// The model failed during the run (e.g. a mass matrix that is not positive definite).
    #[error("model error at step {step} (t = {time:.6} s): {source}")]
    ModelAtStep {
        /// Index of the pressure-controller tick (plant step) that failed.
        step: usize,
        /// Simulated time at the start of that step \[s\].
        time: f64,
        /// The model's error.
        source: ModelError,
    },
    /// A state, command or output became NaN or infinite: the run stops here.
    #[error("non-finite {quantity}[{index}] = {value} at step {step} (t = {time:.6} s)")]
    NonFinite {
        /// Index of the pressure-controller tick (plant step) after which it was detected.
        step: usize,
        /// Simulated time at the end of that step \[s\].
        time: f64,
        /// Which quantity (`q`, `qd`, `p`, `p_ref`, `command`).
        quantity: &'static str,
        /// Index within it.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A state left its divergence bound (see `DivergenceSettings`): the run stops here.
    #[error(
        "diverged: |{quantity}[{index}]| = {value:e} exceeds {limit:e} at step {step} (t = {time:.6} s)"
    )]
    Diverged {
        /// Index of the pressure-controller tick (plant step) after which it was detected.
        step: usize,
        /// Simulated time at the end of that step \[s\].
        time: f64,
        /// Which quantity (`q`, `qd`, `p`).
        quantity: &'static str,
        /// Index within it.
        index: usize,
        /// The value.
        value: f64,
        /// The bound it exceeded.
        limit: f64,
    },
    /// A file could not be read or written.
    #[error("cannot {action} {path}: {source}", path = path.display())]
    Io {
        /// `read`, `write`, `rename`, ...
        action: &'static str,
        /// The path.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// An outer controller plugged in with [`crate::Simulation::run_with`] failed at a tick.
    #[error("controller `{controller}` failed at joint tick {tick} (t = {time:.6} s): {source}")]
    Controller {
        /// The controller's name.
        controller: String,
        /// The joint tick.
        tick: usize,
        /// Time since the reference's start \[s\].
        time: f64,
        /// The controller's own error.
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A file could not be parsed or serialized.
    #[error("{source_name}: {message}")]
    Parse {
        /// The file (or `<string>`).
        source_name: String,
        /// The parser's message.
        message: String,
    },
}

impl SimError {
    pub(crate) fn invalid(
        field: impl Into<String>,
        value: impl softplan_model::serde_util::ErrorValue,
        reason: impl Into<String>,
    ) -> Self {
        SimError::InvalidSetting {
            field: field.into(),
            value: value.error_text(),
            reason: reason.into(),
        }
    }
    pub(crate) fn model(context: impl Into<String>) -> impl FnOnce(ModelError) -> SimError {
        let context = context.into();
        move |source| SimError::Model { context, source }
    }
}

/// The pressure actuation of `model`, or the [`SimError::Model`] of a model without one
/// (`NotPressureActuated`), its context saying what was being done (`"building the plant"`).
pub(crate) fn actuation_of<'m>(
    model: &'m dyn softplan_model::RobotModel,
    context: &str,
) -> Result<&'m softplan_model::PressureActuation, SimError> {
    model.pressure_actuation().map_err(SimError::model(context))
}

/// Validation helpers for settings.
pub(crate) mod check {
    use super::SimError;

    pub(crate) fn positive(field: &str, x: f64) -> Result<f64, SimError> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(SimError::invalid(field, x, "must be finite and positive"))
        }
    }
    pub(crate) fn non_negative(field: &str, x: f64) -> Result<f64, SimError> {
        if x.is_finite() && x >= 0.0 {
            Ok(x)
        } else {
            Err(SimError::invalid(
                field,
                x,
                "must be finite and non-negative",
            ))
        }
    }
    pub(crate) fn in_range(field: &str, x: f64, lo: f64, hi: f64) -> Result<f64, SimError> {
        if x.is_finite() && x >= lo && x <= hi {
            Ok(x)
        } else {
            Err(SimError::invalid(
                field,
                x,
                format!("must lie in [{lo}, {hi}]"),
            ))
        }
    }
    pub(crate) fn all_non_negative(field: &str, v: &[f64]) -> Result<(), SimError> {
        for (i, &x) in v.iter().enumerate() {
            non_negative(&format!("{field}[{i}]"), x)?;
        }
        Ok(())
    }
}
