//! Loading the robot named by `--robot` (the shipped default when absent): the one loader of
//! every command.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use softplan_model::{RobotModel, SoftArm};

/// A loaded robot description.
pub enum Robot {
    /// A pressure-driven soft arm (`.toml`, or the shipped default).
    Soft(Box<SoftArm>),
    /// Any other model (a rigid `.urdf` chain), with the file it came from.
    Other(Box<dyn RobotModel>, PathBuf),
}

impl Robot {
    /// The robot as a model, whatever its kind.
    pub fn model(&self) -> &dyn RobotModel {
        match self {
            Robot::Soft(arm) => arm.as_ref(),
            Robot::Other(m, _) => m.as_ref(),
        }
    }

    /// The soft arm, for commands that need pressure actuation and the simulator (`command`
    /// names the command in the error otherwise).
    pub fn into_soft_arm(self, command: &str) -> anyhow::Result<SoftArm> {
        match self {
            Robot::Soft(arm) => Ok(*arm),
            Robot::Other(_, p) => bail!(
                "{}: `{command}` needs a pressure-driven soft arm description (.toml)",
                p.display()
            ),
        }
    }
}

/// Load a robot description: `.toml` (soft arm) or `.urdf` (rigid chain, `tip` names the tip
/// link). `None` gives the shipped default robot. Errors name the file (and, from the model's
/// parser, the field and value at fault).
pub fn load(path: Option<&Path>, tip: Option<&str>) -> anyhow::Result<Robot> {
    let Some(p) = path else {
        return Ok(Robot::Soft(Box::new(SoftArm::default_robot())));
    };
    let context = || format!("loading robot {}", p.display());
    let is_toml = p
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
    if is_toml {
        Ok(Robot::Soft(Box::new(
            SoftArm::from_path(p).with_context(context)?,
        )))
    } else {
        let model = softplan_model::load_robot(p, tip).with_context(context)?;
        Ok(Robot::Other(model, p.to_path_buf()))
    }
}
