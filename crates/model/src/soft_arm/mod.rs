//! The pressure-driven continuum arm: a [`RobotModel`] built from a [`RobotDescription`] (the
//! versioned TOML format of [`description`]), in two steps: [`validate`] (every field, in order,
//! with typed errors naming the field and value) and [`compile`] (the chain of constant-curvature
//! sub-joints and rigid links, the coordinates, limits, passive elements and chambers).

mod compile;
pub(crate) mod description;
mod parameters;
mod validate;

use std::path::Path;

use self::compile::compile;
use self::description::RobotDescription;
use self::validate::{Ctx, validate};
use crate::actuation::PressureActuation;
use crate::chain::Chain;
use crate::error::ModelError;
use crate::model::{JointLimits, PassiveElements, RobotModel};
use crate::perturbable::PerturbableModel;

/// The default robot shipped with softplan: the BYU 3-joint bellows arm of model-spec §4.
pub const DEFAULT_ROBOT_TOML: &str = include_str!("../../../../robots/bellows_arm.toml");

/// A hybrid chain of constant-curvature soft joints and rigid links, pressure driven.
#[derive(Clone, Debug)]
pub struct SoftArm {
    description: RobotDescription,
    chain: Chain,
    names: Vec<String>,
    limits: JointLimits,
    passive: PassiveElements,
    actuation: Option<PressureActuation>,
}

impl SoftArm {
    /// The shipped default robot (`robots/bellows_arm.toml`).
    pub fn default_robot() -> Self {
        // The shipped file is tested; failure here would be a build defect.
        match Self::from_toml_str(DEFAULT_ROBOT_TOML, "robots/bellows_arm.toml") {
            Ok(arm) => arm,
            Err(e) => unreachable!("the shipped default robot is invalid: {e}"),
        }
    }

    /// Parse and build from TOML text.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ModelError> {
        let d = RobotDescription::from_toml_str(text, source_name)?;
        Self::from_description(d, source_name)
    }

    /// Read, parse and build from a TOML file.
    pub fn from_path(path: &Path) -> Result<Self, ModelError> {
        let d = RobotDescription::from_path(path)?;
        Self::from_description(d, &path.display().to_string())
    }

    /// The description this model was built from.
    pub fn description(&self) -> &RobotDescription {
        &self.description
    }

    /// Validate a description and build the model; errors name `source_name`, the field and the
    /// value. Two steps: `validate` checks every field in order (the first error is returned),
    /// `compile` builds the chain, coordinates, limits, passive elements and chambers.
    pub fn from_description(d: RobotDescription, source_name: &str) -> Result<Self, ModelError> {
        let ctx = Ctx {
            source: source_name,
        };
        let poses = validate(&d, &ctx)?;
        let c = compile(&d, &poses)?;
        Ok(SoftArm {
            chain: c.chain,
            names: c.names,
            limits: c.limits,
            passive: c.passive,
            actuation: c.actuation,
            description: d,
        })
    }
}

impl RobotModel for SoftArm {
    fn name(&self) -> &str {
        &self.description.name
    }
    fn chain(&self) -> &Chain {
        &self.chain
    }
    fn coordinate_names(&self) -> &[String] {
        &self.names
    }
    fn limits(&self) -> &JointLimits {
        &self.limits
    }
    fn passive(&self) -> Option<&PassiveElements> {
        Some(&self.passive)
    }
    fn actuation(&self) -> Option<&PressureActuation> {
        self.actuation.as_ref()
    }
    fn as_perturbable(&self) -> Option<&dyn PerturbableModel> {
        Some(self)
    }
}
