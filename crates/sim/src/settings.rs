//! The settings of a closed-loop run: controller, plant, valves, integrator, divergence bounds,
//! timing of the recording.

use serde::{Deserialize, Serialize};

use crate::control::ControllerSettings;
use crate::error::{SimError, check};
use crate::integrator::IntegratorSettings;
use crate::perturb::PlantSettings;
use crate::valve::ValveSettings;

/// Bounds beyond which a run is declared diverged (the run stops with [`SimError::Diverged`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DivergenceSettings {
    /// Largest `|q_i|` \[rad\] (constant-curvature angles are only meaningful below pi).
    pub max_angle: f64,
    /// Largest `|qd_i|` [rad/s].
    pub max_velocity: f64,
    /// Largest `|p_i|` \[Pa\].
    pub max_pressure: f64,
}

impl Default for DivergenceSettings {
    fn default() -> Self {
        DivergenceSettings {
            max_angle: 3.0,
            max_velocity: 1e3,
            max_pressure: 5e6,
        }
    }
}

/// Everything that defines a run besides the robot and the reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationSettings {
    /// Plant integration.
    pub integrator: IntegratorSettings,
    /// Pressure dynamics of the plant.
    pub valve: ValveSettings,
    /// Plant deviations from the controller's model (nominal, hardware-like, ...).
    pub plant: PlantSettings,
    /// The control cascade.
    pub controller: ControllerSettings,
    /// Hold at the reference's final point after it ends \[s\].
    pub settle_time: f64,
    /// Rate of the recorded time series \[Hz\]; rounded to a whole number of joint ticks
    /// (at most the joint rate).
    pub output_rate: f64,
    /// Divergence bounds.
    pub divergence: DivergenceSettings,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        SimulationSettings {
            integrator: IntegratorSettings::default(),
            valve: ValveSettings::default(),
            plant: PlantSettings::default(),
            controller: ControllerSettings::default(),
            settle_time: 2.0,
            output_rate: 100.0,
            divergence: DivergenceSettings::default(),
        }
    }
}

impl SimulationSettings {
    /// Check every field for a robot with `nq` coordinates.
    pub fn validate(&self, nq: usize) -> Result<(), SimError> {
        self.integrator.validate()?;
        self.valve.validate()?;
        self.plant.validate()?;
        self.controller.validate(nq)?;
        check::non_negative("settle_time", self.settle_time)?;
        check::positive("output_rate", self.output_rate)?;
        check::positive("divergence.max_angle", self.divergence.max_angle)?;
        check::positive("divergence.max_velocity", self.divergence.max_velocity)?;
        check::positive("divergence.max_pressure", self.divergence.max_pressure)?;
        Ok(())
    }
    /// Parse JSON settings.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<Self, SimError> {
        serde_json::from_str(text).map_err(|e| SimError::Parse {
            source_name: source_name.to_string(),
            message: e.to_string(),
        })
    }
}
