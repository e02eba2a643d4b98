//! Loading the robot named by `--robot` (the shipped default when absent).

use std::path::Path;

use anyhow::Context;
use softplan_model::{RobotModel, SoftArm};

/// Load a robot description: `.toml` (soft arm) or `.urdf` (rigid chain, `tip` names the tip
/// link). `None` gives the shipped default robot.
pub fn load(path: Option<&Path>, tip: Option<&str>) -> anyhow::Result<Box<dyn RobotModel>> {
    match path {
        None => Ok(Box::new(SoftArm::default_robot())),
        Some(p) => softplan_model::load_robot(p, tip)
            .with_context(|| format!("loading robot {}", p.display())),
    }
}
