//! The planned trajectory: per-sample time, joint angles, velocities, accelerations, the 12
//! chamber pressures, their rates and the tip position, with a summary of how the plan went
//! (`summary.rs`). Serialized as JSON (versioned schema, [`SCHEMA_VERSION`]) and CSV (`io.rs`);
//! resampled to a controller rate by quintic Hermite interpolation of `(q, qd, qdd)` between
//! samples (`resample.rs`).
//!
//! See `docs/planner.md` ("Trajectory schema") for every key.

mod io;
pub(crate) mod resample;
pub(crate) mod summary;

use serde::{Deserialize, Serialize};
use softplan_model::RobotModel;

use crate::check::{CheckReport, CheckSettings, TrajectoryView, check_trajectory};
use crate::error::PlanError;

use summary::Summary;

/// Version of the trajectory JSON schema written by this build. Version 2 gathers the wall-clock
/// fields into `summary.timing` ([`PlanTiming`](crate::PlanTiming)); files of version 1 (wall times
/// in `summary.wall_time_s`, `summary.totals.solver_time_s` and each `per_step[i].wall_time_s`) are
/// still read, their wall times moved into `timing`.
pub const SCHEMA_VERSION: u32 = 2;

/// The oldest trajectory schema this build reads.
pub const OLDEST_SCHEMA_VERSION: u32 = 1;

/// How the samples of a [`Trajectory`] were produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sampling {
    /// The planner's knots, one per receding-horizon step (`dt` apart), after the start sample.
    Knots,
    /// Resampled at a fixed rate by quintic Hermite interpolation of the knots' `(q, qd, qdd)`.
    QuinticHermite,
    /// Read from a plain joint trajectory (JSON or CSV, [`crate::read_trajectory`]).
    Imported,
    /// Another trajectory's path under a new time law, sampled at the control rate
    /// ([`crate::retime()`]).
    Retimed,
}

/// A joint trajectory with its pressures (one row per sample).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// Schema version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// Robot name.
    pub robot: String,
    /// Coordinate names, in `q` order.
    pub coordinates: Vec<String>,
    /// Chamber names, in pressure order.
    pub chambers: Vec<String>,
    /// How the samples were produced.
    pub sampling: Sampling,
    /// Sample times [s], starting at 0.
    pub t: Vec<f64>,
    /// Joint angles [rad].
    pub q: Vec<Vec<f64>>,
    /// Joint velocities [rad/s].
    pub qd: Vec<Vec<f64>>,
    /// Joint accelerations [rad/s^2].
    pub qdd: Vec<Vec<f64>>,
    /// Chamber pressures [Pa] (gauge).
    pub pressures: Vec<Vec<f64>>,
    /// Pressure rates, backward differences [Pa/s].
    pub p_dot: Vec<Vec<f64>>,
    /// Tip positions [m].
    #[serde(deserialize_with = "softplan_model::serde_util::vec_of_arrays")]
    pub tip: Vec<[f64; 3]>,
    /// How the plan went (absent for trajectories that were not planned).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub summary: Option<Summary>,
}

impl Trajectory {
    /// An empty trajectory for `model`.
    pub fn new(model: &dyn RobotModel, sampling: Sampling) -> Self {
        Trajectory {
            schema_version: SCHEMA_VERSION,
            robot: model.name().to_string(),
            coordinates: model.coordinate_names().to_vec(),
            chambers: model
                .actuation()
                .map(|a| a.chambers().iter().map(|c| c.name.clone()).collect())
                .unwrap_or_default(),
            sampling,
            t: Vec::new(),
            q: Vec::new(),
            qd: Vec::new(),
            qdd: Vec::new(),
            pressures: Vec::new(),
            p_dot: Vec::new(),
            tip: Vec::new(),
            summary: None,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// `true` without samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Duration [s].
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0) - self.t.first().copied().unwrap_or(0.0)
    }

    /// Append one sample.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        t: f64,
        q: Vec<f64>,
        qd: Vec<f64>,
        qdd: Vec<f64>,
        p: Vec<f64>,
        p_dot: Vec<f64>,
        tip: [f64; 3],
    ) {
        self.t.push(t);
        self.q.push(q);
        self.qd.push(qd);
        self.qdd.push(qdd);
        self.pressures.push(p);
        self.p_dot.push(p_dot);
        self.tip.push(tip);
    }

    /// The checker's view of this trajectory (with its own velocities and accelerations). The
    /// first sample's rate is zero (the plan starts from its own pressures).
    pub fn view(&self) -> TrajectoryView<'_> {
        TrajectoryView {
            t: &self.t,
            q: &self.q,
            qd: Some(&self.qd),
            qdd: Some(&self.qdd),
            p_initial: None,
        }
    }

    /// Run the feasibility checker on this trajectory.
    pub fn check(
        &self,
        model: &dyn RobotModel,
        settings: &CheckSettings,
    ) -> Result<CheckReport, PlanError> {
        check_trajectory(model, &self.view(), settings)
    }
}
