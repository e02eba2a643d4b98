//! The joint samples as a reader hands them on, before the model is applied, and the errors
//! every reader raises.

use crate::error::PlanError;
use crate::trajectory::Sampling;
use crate::trajectory::summary::Summary;

/// The joint samples as read, before the model is applied.
pub(super) struct Raw {
    pub(super) robot: Option<String>,
    pub(super) dof: Option<usize>,
    /// The coordinate and chamber names the file was recorded with (the planner's format).
    pub(super) names: Option<(Vec<String>, Vec<String>)>,
    pub(super) t: Vec<f64>,
    pub(super) q: Vec<Vec<f64>>,
    pub(super) qd: Option<Vec<Vec<f64>>>,
    pub(super) qdd: Option<Vec<Vec<f64>>>,
    pub(super) summary: Option<Summary>,
    pub(super) sampling: Option<Sampling>,
    pub(super) ignored: Vec<String>,
}

/// A parse error of `source_name` with the parser's message.
pub(super) fn parse_error(source_name: &str, e: impl std::fmt::Display) -> PlanError {
    PlanError::Parse {
        source_name: source_name.into(),
        message: e.to_string(),
    }
}

/// A bad value of the file `source_name`: its field (key or column), sample, value and why.
pub(super) fn bad(
    source_name: &str,
    field: &str,
    sample: Option<usize>,
    value: impl std::fmt::Display,
    reason: &str,
) -> PlanError {
    PlanError::BadTrajectory {
        source_name: source_name.into(),
        field: field.into(),
        sample,
        value: value.to_string(),
        reason: reason.into(),
    }
}
