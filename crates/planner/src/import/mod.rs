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
//!
//! Samples read elsewhere (a rosbag2 bag: `softplan-experiment` reads it with `softplan-interop`)
//! become a trajectory through [`import_samples`], exactly as from a file.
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
//! read elsewhere enter through `samples.rs`; every reader hands its samples (`raw.rs`) to
//! `build.rs`, which checks them and computes the model's pressures. The formats by name are
//! `format.rs`; this file chooses the reader.

pub(crate) mod build;
mod csv_file;
pub(crate) mod format;
mod plain_json;
mod plan_json;
mod raw;
pub(crate) mod samples;

use std::path::Path;

use softplan_model::RobotModel;

use build::ImportedTrajectory;
use format::TrajectoryFormat;

use crate::error::PlanError;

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
    };
    build::build(raw, source_name, Some(format), model)
}
