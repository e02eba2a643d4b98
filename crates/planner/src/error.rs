//! The crate's error type. Bad input (settings, tasks, start states, files) is an `Err`; how a
//! plan ended (reached, stalled, ...) is data in [`crate::Outcome`].

use std::path::PathBuf;

use softplan_model::ModelError;
use softplan_optim::{EvalError, OptimError};

/// Everything that can go wrong in `softplan-planner`.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// The robot model rejected an evaluation (dimension mismatch, non-finite input, ...) or is
    /// not pressure driven ([`ModelError::NotPressureActuated`]).
    #[error("robot model: {0}")]
    Model(#[from] ModelError),
    /// The optimizer layer rejected a backend name, its settings or a start point.
    #[error("optimizer: {0}")]
    Optim(#[from] OptimError),
    /// Evaluating a horizon at a point failed: the robot model rejected a sampled state. The
    /// model's own error is the source ([`PlanError::model_error`]).
    #[error("evaluating the horizon: {0}")]
    Evaluation(#[from] EvalError),
    /// A planner setting is invalid.
    #[error("invalid planner setting `{field}` = {value}: {reason}")]
    InvalidSetting {
        /// Field name (dotted for nested fields, e.g. `weights.r`).
        field: String,
        /// The offending value, as written.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A task (goal, way points, circle, start) is invalid.
    #[error("invalid task field `{field}` = {value}: {reason}")]
    InvalidTask {
        /// Field name (dotted, e.g. `task.radius_m` or `task.points[3]`).
        field: String,
        /// The offending value, as written.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A task point lies farther from the robot's base than the robot can reach.
    #[error(
        "task field `{field}` = {point:?} is outside the workspace: {distance_m:.3} m from the base, the robot reaches at most {reach_m:.3} m"
    )]
    OutsideWorkspace {
        /// Field name (e.g. `task.goal`).
        field: String,
        /// The point [m].
        point: [f64; 3],
        /// Its distance from the base [m].
        distance_m: f64,
        /// The robot's reach (backbone length) [m].
        reach_m: f64,
    },
    /// No configuration was found that puts the tip at the point at rest with static pressures
    /// inside the chamber limits moved inwards by the required margin, within the joint limits
    /// (see [`crate::statics::static_ik`]).
    #[error(
        "no statically feasible configuration found for the tip at {position:?}: closest tip {residual_m:.4} m away, best static pressure margin {} (required {required_fraction} of each chamber's range){}",
        describe_margin(*margin_pa, *margin_fraction),
        describe_unbalanced(unbalanced)
    )]
    NoStaticConfiguration {
        /// The requested tip position [m].
        position: [f64; 3],
        /// Distance of the closest tip found [m].
        residual_m: f64,
        /// Best static pressure margin to `[p_min, p_max]` among configurations that reach the
        /// point [Pa] (negative: outside the limits); `None` when none reached it.
        margin_pa: Option<f64>,
        /// The same as a fraction of the chamber's range.
        margin_fraction: Option<f64>,
        /// The margin asked for, as a fraction of each chamber's range.
        required_fraction: f64,
        /// Configurations reached the point but their static torque has a part no chamber makes
        /// (an unactuated direction under load): the smallest such residual seen, with its
        /// coordinate `(name, residual [N m])`; `None` when no configuration was refused for it.
        unbalanced: Option<(String, f64)>,
    },
    /// Holding the start configuration at rest needs pressures outside the chamber limits.
    #[error("infeasible start: {}", describe(violations))]
    InfeasibleStart {
        /// Every violated bound at the start.
        violations: Vec<crate::violation::Violation>,
    },
    /// A trajectory to check has no samples (there is nothing to call feasible).
    #[error("the trajectory has no samples: nothing to check")]
    EmptyTrajectory,
    /// The robot has torque directions no chamber can produce (a passive coordinate), which the
    /// planner constrains with equality rows, and the chosen backend does not take equality
    /// constraints.
    #[error(
        "solver `{solver}` does not take equality constraints, but the robot has {directions} unactuated torque direction(s) ({coordinates}) that the planner constrains with equality rows; choose a backend that takes them (`softplan solvers`, e.g. sqp)"
    )]
    EqualityUnsupported {
        /// The backend's registry name.
        solver: String,
        /// Number of unactuated torque directions.
        directions: usize,
        /// The coordinates they involve, by name.
        coordinates: String,
    },
    /// No preset has this name.
    #[error("unknown preset `{name}`; known presets: {}", known.join(", "))]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// Every preset name.
        known: Vec<String>,
    },
    /// A task or trajectory file could not be parsed.
    #[error("{source_name}: {message}")]
    Parse {
        /// File path or `<string>`.
        source_name: String,
        /// The parser's message (line, key).
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}", path = path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A trajectory file has a schema version this build does not read.
    #[error(
        "{source_name}: trajectory schema_version {found} is not supported (this build reads {supported})"
    )]
    UnsupportedSchema {
        /// File path or `<string>`.
        source_name: String,
        /// The version in the file.
        found: u32,
        /// The version this build reads and writes.
        supported: u32,
    },
    /// A joint-trajectory file (plan JSON, plain JSON or CSV) holds a bad value: a time that does
    /// not increase, a ragged row, a non-finite number, a wrong or unknown column.
    #[error("{source_name}: `{field}`{} = {value}: {reason}", sample.map(|s| format!(" at sample {s}")).unwrap_or_default())]
    BadTrajectory {
        /// File path or `<string>`.
        source_name: String,
        /// The key or column (`t`, `q`, `qd[3]`, `joint0.u`, `header`, ...).
        field: String,
        /// The sample (row of data, from 0), when the error is in one.
        sample: Option<usize>,
        /// The offending value, as read.
        value: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A path cannot be retimed at a position: no time law keeps its pressures (or their rates)
    /// within the limits there, or the chambers cannot make the torque a new time law needs.
    #[error("cannot retime the path at s = {s:.4} (near input time {t_s:.3} s): {reason}")]
    PathNotRetimeable {
        /// Path position, from 0 (start) to 1 (end) along the joint-space chord length.
        s: f64,
        /// The input trajectory's time at that position [s].
        t_s: f64,
        /// Why.
        reason: String,
    },
    /// A trajectory file was recorded for another robot (its name or its number of coordinates
    /// differs from the robot it is checked or simulated on).
    #[error(
        "{source_name}: the trajectory was recorded for {what} {in_file}, but the robot `{robot}` has {what} {robot_value}"
    )]
    RobotMismatch {
        /// File path or `<string>`.
        source_name: String,
        /// `robot` (the name) or `dof` (the number of coordinates).
        what: String,
        /// The value recorded in the file.
        in_file: String,
        /// The robot's name.
        robot: String,
        /// The robot's value.
        robot_value: String,
    },
}

fn describe_margin(pa: Option<f64>, fraction: Option<f64>) -> String {
    match (pa, fraction) {
        (Some(pa), Some(f)) => format!("{:.1} kPa ({:.4} of the range)", pa / 1e3, f),
        _ => "none (no configuration reached the point)".to_string(),
    }
}

fn describe_unbalanced(u: &Option<(String, f64)>) -> String {
    match u {
        Some((name, r)) => format!(
            "; configurations that reach it leave a static torque no chamber makes (smallest: {} N m on `{name}`)",
            softplan_model::serde_util::number(*r)
        ),
        None => String::new(),
    }
}

fn describe(v: &[crate::violation::Violation]) -> String {
    let mut s: Vec<String> = v.iter().take(6).map(|x| x.to_string()).collect();
    if v.len() > 6 {
        s.push(format!("... and {} more", v.len() - 6));
    }
    s.join("; ")
}

use softplan_model::serde_util::ErrorValue;

impl PlanError {
    /// The robot model's error behind this one, when there is one: a
    /// [`PlanError::Model`], or the typed source of a [`PlanError::Evaluation`].
    pub fn model_error(&self) -> Option<&ModelError> {
        match self {
            PlanError::Model(e) => Some(e),
            PlanError::Evaluation(e) => std::error::Error::source(e)?.downcast_ref(),
            _ => None,
        }
    }

    pub(crate) fn setting(field: &str, value: impl ErrorValue, reason: &str) -> Self {
        PlanError::InvalidSetting {
            field: field.to_string(),
            value: value.error_text(),
            reason: reason.to_string(),
        }
    }
    pub(crate) fn task(field: impl Into<String>, value: impl ErrorValue, reason: &str) -> Self {
        PlanError::InvalidTask {
            field: field.into(),
            value: value.error_text(),
            reason: reason.to_string(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_error_behind_a_failed_evaluation_is_exposed() {
        let model = ModelError::DimensionMismatch {
            what: "q",
            expected: 6,
            got: 5,
        };
        let text = model.to_string();
        let e = PlanError::from(EvalError::from_source(model));
        assert!(matches!(
            e.model_error(),
            Some(ModelError::DimensionMismatch { got: 5, .. })
        ));
        assert!(e.to_string().contains(&text), "{e}");
        assert!(PlanError::from(EvalError::new("x")).model_error().is_none());
        assert!(PlanError::EmptyTrajectory.model_error().is_none());
    }
}
