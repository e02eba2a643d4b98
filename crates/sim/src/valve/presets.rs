//! Which pressure model the plant uses, chosen by name (`lag`, `orifice`, `orifice-averaged`),
//! and the building of it for a robot.

use serde::{Deserialize, Serialize};
use softplan_model::RobotModel;

use super::PressureDynamics;
use super::lag::FirstOrderLag;
use super::orifice::OrificeValves;
use super::orifice_settings::{OrificeSettings, PwmMode};
use crate::error::{SimError, check};

/// Which pressure model the plant uses, with its settings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ValveSettings {
    /// First-order lag (the default) with each chamber's `tau_p` from the (plant's) robot
    /// description.
    #[default]
    Lag,
    /// PWM solenoid valves with orifice flow.
    Orifice(OrificeSettings),
}

impl ValveSettings {
    /// Names accepted by [`Self::preset`].
    pub const PRESETS: &'static [&'static str] = &["lag", "orifice", "orifice-averaged"];

    /// A named preset: `lag`, `orifice` (switched PWM, [`OrificeSettings::default`]) or
    /// `orifice-averaged` (the same valves with duty-averaged flow).
    pub fn preset(name: &str) -> Result<Self, SimError> {
        match name {
            "lag" => Ok(ValveSettings::Lag),
            "orifice" => Ok(ValveSettings::Orifice(OrificeSettings::default())),
            "orifice-averaged" => Ok(ValveSettings::Orifice(OrificeSettings {
                pwm: PwmMode::Averaged,
                ..OrificeSettings::default()
            })),
            _ => Err(SimError::UnknownPreset {
                kind: "valve",
                name: name.to_string(),
                known: Self::PRESETS.join(", "),
            }),
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<(), SimError> {
        match self {
            ValveSettings::Lag => Ok(()),
            ValveSettings::Orifice(o) => o.validate(),
        }
    }

    /// Build the pressure model for `model`'s chambers. `deadband` is the valve deadband (a
    /// fraction: of the duty for the orifice valves, of each chamber's pressure range for the lag).
    pub fn build(
        &self,
        model: &dyn RobotModel,
        deadband: f64,
    ) -> Result<Box<dyn PressureDynamics>, SimError> {
        self.validate()?;
        check::in_range("plant.valve_deadband", deadband, 0.0, 0.5)?;
        match self {
            ValveSettings::Lag => Ok(Box::new(FirstOrderLag::new(model, deadband)?)),
            ValveSettings::Orifice(o) => Ok(Box::new(OrificeValves::new(model, o, deadband)?)),
        }
    }
}
