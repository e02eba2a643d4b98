//! Loading the robot named by `--robot` (the shipped default when absent): the one loader of
//! every command.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use softplan_model::{RobotModel, SoftArm};

/// Load a robot description: `.toml` (soft arm) or `.urdf` (rigid chain, `tip` names the tip
/// link). `None` gives the shipped default robot. Errors name the file (and, from the model's
/// parser, the field and value at fault). Commands that need chambers (plan, check, simulate,
/// experiment, compare) get the model's `NotPressureActuated` error from the library for a
/// robot without them.
pub fn load(path: Option<&Path>, tip: Option<&str>) -> anyhow::Result<Arc<dyn RobotModel>> {
    let is_urdf = path.is_some_and(|p| {
        p.extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
    });
    if let Some(t) = tip
        && !is_urdf
    {
        anyhow::bail!(
            "--tip {t} names a URDF link, but robot {} is a TOML soft arm (its tip is the end of its last segment)",
            path.map_or("robots/bellows_arm.toml (the default)".into(), |p| p
                .display()
                .to_string())
        );
    }
    let Some(p) = path else {
        return Ok(Arc::new(SoftArm::default_robot()));
    };
    let model = softplan_model::load_robot(p, tip)
        .with_context(|| format!("loading robot {}", p.display()))?;
    Ok(Arc::from(model))
}
