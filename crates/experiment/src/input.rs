//! Reading the joint trajectory a command takes (`check`, `simulate`): the planner's readers
//! (its JSON, plain JSON, CSV) and rosbag2 bags (`softplan-interop`), one entry point for all.
//! Pressures, rates and tips are always computed from the model, never read.

use std::path::Path;

use serde::Serialize;
use softplan_model::RobotModel;
use softplan_planner::{DerivativeSource, RateLimit, RawSamples, Trajectory, TrajectoryFormat};

use crate::error::ExperimentError;

/// How a trajectory input is read.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InputFormat {
    /// A plain JSON object: `t`, `q` and optional `qd`, `qdd`, `robot`, `dof`, `coordinates`.
    Json,
    /// CSV with a header row.
    Csv,
    /// The planner's trajectory JSON (`schema_version` 1).
    Plan,
    /// A rosbag2 bag: a directory with `metadata.yaml`, or one `.mcap` file.
    Rosbag,
}

impl InputFormat {
    /// The planner's text format, `None` for a bag.
    fn text(self) -> Option<TrajectoryFormat> {
        match self {
            InputFormat::Json => Some(TrajectoryFormat::Json),
            InputFormat::Csv => Some(TrajectoryFormat::Csv),
            InputFormat::Plan => Some(TrajectoryFormat::Plan),
            InputFormat::Rosbag => None,
        }
    }
}

impl From<TrajectoryFormat> for InputFormat {
    fn from(f: TrajectoryFormat) -> Self {
        match f {
            TrajectoryFormat::Json => InputFormat::Json,
            TrajectoryFormat::Csv => InputFormat::Csv,
            TrajectoryFormat::Plan => InputFormat::Plan,
        }
    }
}

impl std::str::FromStr for InputFormat {
    type Err = ExperimentError;
    fn from_str(s: &str) -> Result<Self, ExperimentError> {
        match s {
            "json" => Ok(InputFormat::Json),
            "csv" => Ok(InputFormat::Csv),
            "plan" => Ok(InputFormat::Plan),
            "rosbag" => Ok(InputFormat::Rosbag),
            _ => Err(ExperimentError::invalid(
                "format",
                s,
                "must be `json`, `csv`, `plan` or `rosbag`",
            )),
        }
    }
}

impl std::fmt::Display for InputFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            InputFormat::Json => "json",
            InputFormat::Csv => "csv",
            InputFormat::Plan => "plan",
            InputFormat::Rosbag => "rosbag",
        })
    }
}

/// A trajectory read for a robot, with how it was read.
#[derive(Clone, Debug, PartialEq)]
pub struct Input {
    /// The trajectory; its pressures, rates and tips computed from the model.
    pub trajectory: Trajectory,
    /// The format it was read as.
    pub format: InputFormat,
    /// Where the velocities came from.
    pub qd: DerivativeSource,
    /// Where the accelerations came from.
    pub qdd: DerivativeSource,
    /// What the source held that was not used (columns, keys, topics, joints).
    pub ignored: Vec<String>,
    /// The rate limit a bag written by `softplan export` records (`None` for other sources).
    pub rate_limit: Option<RateLimit>,
}

/// `true` when `path` is read as a bag: format `rosbag`, or no format and a directory or an
/// `.mcap` file.
fn is_bag(path: &Path, format: Option<InputFormat>) -> bool {
    match format {
        Some(f) => f == InputFormat::Rosbag,
        None => {
            path.is_dir()
                || path
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
        }
    }
}

/// The trajectory in `path` for `model` (`format`: from the path when `None`: a directory or
/// `.mcap` file is a bag, `.csv` CSV, else JSON). `topic` picks a bag's topic (default: its only
/// JointTrajectory topic, else its only JointState topic).
pub fn read_trajectory(
    path: &Path,
    format: Option<InputFormat>,
    topic: Option<&str>,
    model: &dyn RobotModel,
) -> Result<Input, ExperimentError> {
    if !is_bag(path, format) {
        if let Some(t) = topic {
            return Err(ExperimentError::invalid(
                "topic",
                t,
                format!("is for rosbag2 bags; {} is not read as one", path.display()),
            ));
        }
        let imported =
            softplan_planner::read_trajectory(path, format.and_then(InputFormat::text), model)?;
        return Ok(Input {
            format: imported.format.map_or(InputFormat::Json, InputFormat::from),
            trajectory: imported.trajectory,
            qd: imported.qd,
            qdd: imported.qdd,
            ignored: imported.ignored,
            rate_limit: None,
        });
    }
    let bag = softplan_interop::read_bag(path)?;
    let samples =
        softplan_interop::joint_samples(&bag, topic)?.reorder(model.coordinate_names(), path)?;
    let meta = bag.metadata.get(softplan_interop::METADATA_RECORD);
    let rate_limit = match meta.and_then(|m| m.get("rate_limit")) {
        Some(text) => Some(serde_json::from_str::<RateLimit>(text).map_err(|e| {
            ExperimentError::bad_input(
                path,
                format!(
                    "metadata record `{}` key `rate_limit` = {text}: {e}",
                    softplan_interop::METADATA_RECORD
                ),
            )
        })?),
        None => None,
    };
    let raw = RawSamples {
        robot: meta.and_then(|m| m.get("robot")).cloned(),
        t: samples.t,
        q: samples.q,
        qd: samples.qd,
        qdd: samples.qdd,
        ignored: samples.ignored,
    };
    let name = format!("{} ({})", path.display(), samples.topic);
    let imported = softplan_planner::import_samples(raw, &name, model)?;
    Ok(Input {
        trajectory: imported.trajectory,
        format: InputFormat::Rosbag,
        qd: imported.qd,
        qdd: imported.qdd,
        ignored: imported.ignored,
        rate_limit,
    })
}
