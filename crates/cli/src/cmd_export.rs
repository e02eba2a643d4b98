//! `softplan export`: a plan (its trajectory JSON) or a simulation (`simulation.json`) as a
//! rosbag2 MCAP bag, a JointTrajectory YAML message or FollowJointTrajectory goal, or an NPZ
//! archive (docs/interop.md). The mapping is `softplan_experiment::export`'s.

use std::path::PathBuf;

use clap::Args;
use softplan_experiment::{ExportFormat, ExportOptions, ExportSource, export, read_export_input};

use crate::{output, robot};

fn format_parser() -> impl clap::builder::TypedValueParser<Value = ExportFormat> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(ExportFormat::ALL.map(|(name, _)| name))
        .try_map(|s| s.parse::<ExportFormat>())
}

/// Arguments of `softplan export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// A plan directory (its trajectory.json), a simulation directory (its simulation.json), or
    /// one of those files (any trajectory JSON the planner writes).
    pub input: PathBuf,
    /// Output format: `rosbag` (a rosbag2 bag: a directory with metadata.yaml and one MCAP
    /// file, CDR messages), `yaml` (one trajectory_msgs/msg/JointTrajectory, as `ros2 topic pub`
    /// takes it), `goal-yaml` (a control_msgs/action/FollowJointTrajectory goal, as `ros2 action
    /// send_goal` takes it) or `npz` (numpy's NPZ: one array per field, units in the names).
    #[arg(long, value_parser = format_parser())]
    pub format: ExportFormat,
    /// Output path (a directory for `rosbag`); default in the input's directory: `rosbag/`,
    /// `joint_trajectory.yaml`, `follow_joint_trajectory_goal.yaml`, `trajectory.npz` or
    /// `simulation.npz`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Resample the plan's joint trajectory at this rate [Hz] (quintic Hermite, as
    /// `softplan plan` resamples); default: the planner's knots.
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Rate of the pressure references of a plan's bag [Hz] (one message per control tick).
    #[arg(long, default_value_t = 200.0)]
    pub control_rate_hz: f64,
    /// Bag time of t = 0 [ns since the Unix epoch]; the JointTrajectory's header.stamp.
    #[arg(long, default_value_t = 0)]
    pub start_time_ns: u64,
    /// `header.frame_id` of the JointTrajectory / JointState messages.
    #[arg(long, default_value = "")]
    pub frame_id: String,
    /// Robot description of the plan (default: the shipped robots/bellows_arm.toml); used to
    /// resample, and must be the robot the plan was made for.
    #[arg(long)]
    pub robot: Option<PathBuf>,
}

/// Run `softplan export`.
pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    let input = read_export_input(&a.input)?;
    let format = a.format;
    // A plan is resampled with its robot; a simulation needs none.
    let model = match &input.source {
        ExportSource::Plan(_) => Some(robot::load(a.robot.as_deref(), None)?),
        ExportSource::Simulation(_) => None,
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| input.dir.join(format.default_name(&input.source)));
    let options = ExportOptions {
        rate_hz: a.rate_hz,
        control_rate_hz: a.control_rate_hz,
        start_time_ns: a.start_time_ns,
        frame_id: a.frame_id.clone(),
        source: input.file.display().to_string(),
    };
    let done = export(&input.source, format, &out, &options, model.as_deref())?;
    output::line(format!(
        "wrote {} ({})",
        done.path.display(),
        done.description
    ))
}
