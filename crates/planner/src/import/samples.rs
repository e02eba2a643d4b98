//! Joint samples read elsewhere (a ROS 2 bag, ...), imported exactly as a file is.

use softplan_model::RobotModel;

use super::build::{ImportedTrajectory, build};
use super::raw::Raw;
use crate::error::PlanError;

/// Joint samples read elsewhere (a ROS 2 bag, ...), columns in the model's coordinate order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawSamples {
    /// The robot they were recorded for, if the source names it.
    pub robot: Option<String>,
    /// Sample times [s], strictly increasing.
    pub t: Vec<f64>,
    /// Joint angles [rad].
    pub q: Vec<Vec<f64>>,
    /// Velocities [rad/s], if the source has them.
    pub qd: Option<Vec<Vec<f64>>>,
    /// Accelerations [rad/s^2], if the source has them.
    pub qdd: Option<Vec<Vec<f64>>>,
    /// What the source held that was not used.
    pub ignored: Vec<String>,
}

/// Build the trajectory of `samples` for `model` exactly as a file is imported: the same
/// checks, spline derivatives where missing, pressures, rates and tips from the model.
pub fn import_samples(
    samples: RawSamples,
    source_name: &str,
    model: &dyn RobotModel,
) -> Result<ImportedTrajectory, PlanError> {
    let raw = Raw {
        robot: samples.robot,
        dof: samples.q.first().map(Vec::len),
        // Already in the model's coordinate order (the caller matched the names).
        names: None,
        t: samples.t,
        q: samples.q,
        qd: samples.qd,
        qdd: samples.qdd,
        summary: None,
        sampling: None,
        ignored: samples.ignored,
    };
    build(raw, source_name, None, model)
}
