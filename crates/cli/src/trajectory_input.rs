//! Reading the joint trajectory of `check` and `simulate`: the planner's readers (JSON, CSV)
//! and rosbag2 bags (`softplan-interop`), one entry point for both commands.

use std::path::Path;

use anyhow::Context;
use softplan_model::RobotModel;
use softplan_planner::{ImportedTrajectory, RateLimit, RawSamples, TrajectoryFormat};

/// `true` when `path` is read as a bag: `--format rosbag`, or no format and a directory or an
/// `.mcap` file.
fn is_bag(path: &Path, format: Option<TrajectoryFormat>) -> bool {
    match format {
        Some(f) => f == TrajectoryFormat::Rosbag,
        None => {
            path.is_dir()
                || path
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
        }
    }
}

/// The trajectory in `path` for `model`, and the rate limit a bag written by `softplan export`
/// records (`None` for other sources). `topic` picks a bag's topic (default: its only
/// JointTrajectory topic, else its only JointState topic).
pub fn read(
    path: &Path,
    format: Option<TrajectoryFormat>,
    topic: Option<&str>,
    model: &dyn RobotModel,
) -> anyhow::Result<(ImportedTrajectory, Option<RateLimit>)> {
    if !is_bag(path, format) {
        if topic.is_some() {
            anyhow::bail!(
                "--topic is for rosbag2 bags; {} is not read as one",
                path.display()
            );
        }
        return Ok((
            softplan_planner::read_trajectory(path, format, model)?,
            None,
        ));
    }
    let bag = softplan_interop::read_bag(path)?;
    let samples =
        softplan_interop::joint_samples(&bag, topic)?.reorder(model.coordinate_names(), path)?;
    let meta = bag.metadata.get(softplan_interop::METADATA_RECORD);
    let rate_limit = match meta.and_then(|m| m.get("rate_limit")) {
        Some(text) => Some(serde_json::from_str::<RateLimit>(text).with_context(|| {
            format!(
                "{}: metadata record `{}` key `rate_limit` = {text}",
                path.display(),
                softplan_interop::METADATA_RECORD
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
    let imported = softplan_planner::import_samples(raw, &name, TrajectoryFormat::Rosbag, model)?;
    Ok((imported, rate_limit))
}
