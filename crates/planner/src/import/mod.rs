//! Joint trajectories from files, as another tool exports them: the planner's own trajectory JSON
//! (`plan`), a plain JSON object (`json`), or CSV (`csv`), turned into a [`Trajectory`] whose
//! pressures, pressure rates and tips are **always computed from the model**
//! (`p = alloc(ID(q, qd, qdd))`, `p_dot` by backward differences, `tip = fk(q)`), never taken
//! from the file.
//!
//! - **plan**: the trajectory JSON of `softplan plan` (`schema_version`, ...; docs/planner.md §7).
//!   Its `t`, `q`, `qd`, `qdd`, `robot`, `coordinates` and `summary` are used; `pressures`,
//!   `p_dot` and `tip` are ignored.
//! - **json**: `{"t": [...], "q": [[...], ...]}` with optional `qd`, `qdd` (same shape as `q`),
//!   `robot` (a name), `dof` (the number of coordinates) and `coordinates` (names in `q` order);
//!   `pressures`, `p_dot` and `tip` are accepted and ignored; any other key is an error.
//! - **csv**: a header row, then one row per sample. The first column is `t`; every other column
//!   is a joint angle named by the model's coordinate name (`joint0.u`), `q.<name>` or `q<i>`,
//!   a velocity (`qd.<name>`, `qd_<name>`, `qd<i>`, `qd_q<i>`) or an acceleration (`qdd.` /
//!   `qdd_` likewise). The planner's own CSV columns `p.*`, `p_dot.*` and `tip.*` are accepted and
//!   ignored. Either all or none of the velocities (accelerations) must be present.
//! - **rosbag**: a rosbag2 bag, binary: `softplan-interop` reads its joint samples (the CLI
//!   joins the two) and [`import_samples`] builds the trajectory exactly as from a file.
//!
//! A `.csv` file is read as CSV; a `.json` file as `plan` when it has a `schema_version` key,
//! else as plain JSON; [`TrajectoryFormat`] overrides the choice.
//!
//! **Missing derivatives** come from the not-a-knot cubic spline through the samples (the
//! interpolant of de Boor, MATLAB's `spline`, scipy's `CubicSpline` default): `qd` and `qdd` are
//! the spline's first and second derivatives at the samples when only `q` is given (errors
//! `O(h^3)` and `O(h^2)` in the sample spacing `h`; exact for cubic motions); when `qd` is given
//! but not `qdd`, `qdd` is the derivative of the spline through `qd` (`O(h^3)`). Three samples use
//! the parabola through them, two a straight line (`qdd = 0`), one sample is at rest.
//!
//! Errors are typed and name the file, the key or column, the sample and the value
//! ([`PlanError::BadTrajectory`]); a file recorded for another robot (name or number of
//! coordinates) is refused naming both ([`PlanError::RobotMismatch`]).
//!
//! One reader per file format: `plan_json.rs`, `plain_json.rs`, `csv_file.rs`; joint samples
//! read elsewhere enter through `samples.rs`; every reader hands its samples to `build.rs`,
//! which checks them and computes the model's pressures.

mod build;
mod csv_file;
mod plain_json;
mod plan_json;
mod samples;

use std::path::Path;

use serde::{Deserialize, Serialize};
use softplan_model::RobotModel;

use crate::error::PlanError;
use crate::trajectory::{Sampling, Summary, Trajectory};

pub use samples::{RawSamples, import_samples};

/// How a trajectory file is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrajectoryFormat {
    /// A plain JSON object: `t`, `q` and optional `qd`, `qdd`, `robot`, `dof`, `coordinates`.
    Json,
    /// CSV with a header row (`t,<coordinates...>` or `t,q0,q1,...`, optional `qd_*`, `qdd_*`).
    Csv,
    /// The planner's trajectory JSON (`schema_version` 1).
    Plan,
    /// A rosbag2 bag (MCAP): binary, so not parsed here; `softplan-interop` reads its joint
    /// samples and [`import_samples`] builds the trajectory.
    Rosbag,
}

impl std::str::FromStr for TrajectoryFormat {
    type Err = PlanError;
    fn from_str(s: &str) -> Result<Self, PlanError> {
        match s {
            "json" => Ok(TrajectoryFormat::Json),
            "csv" => Ok(TrajectoryFormat::Csv),
            "plan" => Ok(TrajectoryFormat::Plan),
            "rosbag" => Ok(TrajectoryFormat::Rosbag),
            _ => Err(PlanError::setting(
                "format",
                s,
                "must be `json`, `csv`, `plan` or `rosbag`",
            )),
        }
    }
}

impl std::fmt::Display for TrajectoryFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            TrajectoryFormat::Json => "json",
            TrajectoryFormat::Csv => "csv",
            TrajectoryFormat::Plan => "plan",
            TrajectoryFormat::Rosbag => "rosbag",
        })
    }
}

/// Where a derivative of an imported trajectory came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DerivativeSource {
    /// Read from the file.
    File,
    /// From the not-a-knot cubic spline through the samples (module documentation).
    CubicSpline,
}

/// A trajectory read from a file, with how it was read.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedTrajectory {
    /// The trajectory; its pressures, rates and tips are computed from the model.
    pub trajectory: Trajectory,
    /// The format it was read as.
    pub format: TrajectoryFormat,
    /// Where the velocities came from.
    pub qd: DerivativeSource,
    /// Where the accelerations came from.
    pub qdd: DerivativeSource,
    /// Columns or keys of the file that were ignored (pressures, rates, tips: recomputed).
    pub ignored: Vec<String>,
}

/// The joint samples as read, before the model is applied.
struct Raw {
    robot: Option<String>,
    dof: Option<usize>,
    /// The coordinate and chamber names the file was recorded with (the planner's format).
    names: Option<(Vec<String>, Vec<String>)>,
    t: Vec<f64>,
    q: Vec<Vec<f64>>,
    qd: Option<Vec<Vec<f64>>>,
    qdd: Option<Vec<Vec<f64>>>,
    summary: Option<Summary>,
    sampling: Option<Sampling>,
    ignored: Vec<String>,
}

/// Read the trajectory file `path` for `model`: the format from `format`, else from the file's
/// extension and content (module documentation).
pub fn read_trajectory(
    path: &Path,
    format: Option<TrajectoryFormat>,
    model: &dyn RobotModel,
) -> Result<ImportedTrajectory, PlanError> {
    let text = std::fs::read_to_string(path).map_err(|source| PlanError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let csv_ext = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let format = format.unwrap_or(if csv_ext {
        TrajectoryFormat::Csv
    } else {
        TrajectoryFormat::Json
    });
    parse_trajectory(&text, &path.display().to_string(), format, model)
}

/// Parse trajectory text (`source_name` names it in errors) in `format` for `model`. A `json`
/// text with a `schema_version` key is read as `plan`.
pub fn parse_trajectory(
    text: &str,
    source_name: &str,
    format: TrajectoryFormat,
    model: &dyn RobotModel,
) -> Result<ImportedTrajectory, PlanError> {
    let format = match format {
        TrajectoryFormat::Json if plan_json::has_schema_version(text) => TrajectoryFormat::Plan,
        f => f,
    };
    let raw = match format {
        TrajectoryFormat::Plan => plan_json::parse(text, source_name)?,
        TrajectoryFormat::Json => plain_json::parse(text, source_name)?,
        TrajectoryFormat::Csv => csv_file::parse(text, source_name, model)?,
        TrajectoryFormat::Rosbag => {
            return Err(PlanError::setting(
                "format",
                "rosbag",
                "is a binary bag, not text: read its samples with softplan-interop and build the trajectory with `import_samples`",
            ));
        }
    };
    build::build(raw, source_name, format, model)
}

fn parse_error(source_name: &str, e: impl std::fmt::Display) -> PlanError {
    PlanError::Parse {
        source_name: source_name.into(),
        message: e.to_string(),
    }
}

fn bad(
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
