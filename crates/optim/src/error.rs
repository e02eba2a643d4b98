//! Error types: [`OptimError`] for bad input, bad settings and broken backends, and
//! [`EvalError`] for a problem whose evaluation failed.
//!
//! A solve that merely fails to converge is *not* an error: it returns `Ok(Report)` with a
//! non-converged [`Status`](crate::Status).

/// Why a call into the optimizer layer was rejected or could not run.
///
/// Returned by [`create`](crate::create), backend constructors, settings validation and
/// [`Optimizer::solve`](crate::Optimizer::solve). Non-convergence is reported through
/// [`Report::status`](crate::Report::status), never through this type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OptimError {
    /// A vector has the wrong length.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// Which vector (e.g. `"start point"`, `"upper bounds"`).
        what: &'static str,
        /// Length the problem declares.
        expected: usize,
        /// Length that was supplied.
        got: usize,
    },
    /// `lower[index] > upper[index]`, or a bound is NaN.
    #[error("invalid bounds for variable {index}: lower {lower} > upper {upper} (or NaN)")]
    InvalidBounds {
        /// Variable index.
        index: usize,
        /// Lower bound supplied.
        lower: f64,
        /// Upper bound supplied.
        upper: f64,
    },
    /// The start point lies outside the box bounds.
    #[error("start point component {index} = {value} lies outside its bounds [{lower}, {upper}]")]
    StartOutsideBounds {
        /// Variable index.
        index: usize,
        /// Start value supplied.
        value: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A start-point component (or warm-start multiplier / Hessian entry) is NaN or infinite.
    #[error("non-finite value {value} in {what} at index {index}")]
    NonFinite {
        /// Which vector.
        what: &'static str,
        /// Index of the offending entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// No backend is registered under this name.
    #[error("unknown optimizer backend `{name}`; known backends: {}", known.join(", "))]
    UnknownBackend {
        /// The name asked for.
        name: String,
        /// Every registered name.
        known: Vec<String>,
    },
    /// The backend is registered but was not compiled into this build.
    #[error("optimizer backend `{name}` is not built in; rebuild with cargo feature `{feature}`")]
    BackendNotBuilt {
        /// Backend name.
        name: String,
        /// The cargo feature that enables it.
        feature: String,
    },
    /// A settings field has an invalid value.
    #[error("invalid setting `{field}` for backend `{backend}`: {reason}")]
    InvalidSetting {
        /// Backend whose settings were rejected.
        backend: &'static str,
        /// Field name as in the settings struct.
        field: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The settings ask for a capability the problem does not provide
    /// (e.g. an exact Hessian from a problem without one).
    #[error(
        "backend `{backend}` needs capability `{capability}`, which the problem does not provide"
    )]
    MissingCapability {
        /// Backend name.
        backend: &'static str,
        /// Capability name (e.g. `"LagrangianHessian"`).
        capability: &'static str,
    },
    /// The backend cannot take this kind of problem (e.g. equality constraints given to an
    /// inequality-only algorithm); see [`BackendInfo`](crate::BackendInfo) for what each takes.
    #[error("backend `{backend}` cannot solve this problem: {reason}")]
    UnsupportedProblem {
        /// Backend name.
        backend: &'static str,
        /// Why.
        reason: String,
    },
    /// The backend itself broke (an internal invariant failed, or the underlying library
    /// rejected arguments that passed our validation).
    #[error("optimizer backend `{backend}` failed: {message}")]
    Backend {
        /// Backend name.
        backend: &'static str,
        /// What went wrong.
        message: String,
    },
}

/// A failed evaluation of a problem function (cost, constraints or a derivative).
///
/// Problems return this from their methods when the model cannot be evaluated at `x`
/// (e.g. a singular configuration). The solve then stops with
/// [`Status::EvaluationFailed`](crate::Status::EvaluationFailed), the message is kept in
/// [`Report::message`](crate::Report::message), and the report carries the best feasible point
/// seen so far.
///
/// An error of the problem's own layer (a robot model's, say) travels as the typed
/// [`source`](std::error::Error::source) of [`EvalError::from_source`]: a caller that gets the
/// `EvalError` back can downcast it instead of parsing the message.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct EvalError {
    /// Human-readable reason (for [`EvalError::from_source`], the source's own text).
    pub message: String,
    /// The typed error behind it, when there is one.
    #[source]
    source: Option<Box<dyn std::error::Error + Send + Sync>>,
}

impl EvalError {
    /// An evaluation error with the given message.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
            source: None,
        }
    }

    /// An evaluation error caused by `source`: its text is the message, and the error itself is
    /// kept as the [`source`](std::error::Error::source).
    pub fn from_source(source: impl std::error::Error + Send + Sync + 'static) -> Self {
        Self {
            message: source.to_string(),
            source: Some(Box::new(source)),
        }
    }

    /// The error returned by default implementations of optional capabilities.
    pub fn not_provided(capability: &'static str) -> Self {
        Self::new(format!("the problem does not provide `{capability}`"))
    }
}

#[cfg(test)]
mod tests {
    use super::EvalError;
    use std::error::Error;

    #[derive(Debug, thiserror::Error)]
    #[error("joint 3 is not finite")]
    struct ModelFault;

    #[test]
    fn a_typed_source_travels_with_its_text() {
        let e = EvalError::from_source(ModelFault);
        assert_eq!(e.to_string(), "joint 3 is not finite");
        assert!(e.source().is_some_and(|s| s.is::<ModelFault>()));
        let plain = EvalError::new("blew up");
        assert_eq!(plain.message, "blew up");
        assert!(plain.source().is_none());
    }
}
