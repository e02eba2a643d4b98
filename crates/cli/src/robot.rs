//! Loading the robot named by `--robot` (the shipped default when absent): the one loader of
//! every command.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use softplan_model::{RobotDescription, RobotModel, SoftArm};

/// Load a robot description through the model's format registry (`softplan_model::ROBOT_FORMATS`:
/// `.toml` soft arm, `.urdf` rigid chain whose tip link `tip` names). `None` gives the shipped
/// default robot. Errors name the file (and, from the model's parser, the field and value at
/// fault); a `tip` for a format whose description fixes its tip is refused. Commands that need
/// chambers (plan, check, simulate, experiment, compare) get the model's `NotPressureActuated`
/// error from the library for a robot without them.
pub fn load(path: Option<&Path>, tip: Option<&str>) -> anyhow::Result<Arc<dyn RobotModel>> {
    let Some(p) = path else {
        if let Some(t) = tip {
            anyhow::bail!(
                "--tip {t} names a URDF link, but the default robot robots/bellows_arm.toml is a TOML soft arm (its tip is the end of its last segment)"
            );
        }
        return Ok(Arc::new(SoftArm::default_robot()));
    };
    let model = softplan_model::load_robot(p, tip)
        .with_context(|| format!("loading robot {}", p.display()))?;
    Ok(Arc::from(model))
}

/// The description a soft-arm robot file holds (`None` for other formats: a URDF has no soft
/// segments); the shipped default's when `path` is `None`. For drawings (radii, link names).
pub fn description(path: Option<&Path>) -> anyhow::Result<Option<RobotDescription>> {
    match path {
        None => Ok(Some(SoftArm::default_robot().description().clone())),
        Some(p) if p.extension().is_some_and(|e| e == "toml") => {
            Ok(Some(RobotDescription::from_path(p).with_context(|| {
                format!("loading robot {}", p.display())
            })?))
        }
        Some(_) => Ok(None),
    }
}
