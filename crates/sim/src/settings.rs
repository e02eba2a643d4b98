//! The settings of a closed-loop run: controller, plant, valves, integrator, divergence bounds,
//! timing of the recording.

use serde::{Deserialize, Serialize};

use crate::control::presets::ControllerSettings;
use crate::error::{SimError, check};
use crate::integrator::IntegratorSettings;
use crate::perturb::PlantSettings;
use crate::valve::presets::ValveSettings;

/// Size limit: simulated time, the reference's duration plus `settle_time_s` \[s\] (one hour).
pub const MAX_SIMULATED_S: f64 = 3600.0;
/// Size limit: joint-controller ticks of a run (simulated time times `joint_rate_hz`; one hour at
/// 1 kHz).
pub const MAX_JOINT_TICKS: usize = 3_600_000;

/// Bounds beyond which a run is declared diverged (the run stops with [`SimError::Diverged`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DivergenceSettings {
    /// Largest `|q_i|` \[rad\] (constant-curvature angles are only meaningful below pi).
    #[serde(alias = "max_angle")]
    pub max_angle_rad: f64,
    /// Largest `|qd_i|` [rad/s].
    #[serde(alias = "max_velocity")]
    pub max_velocity_rad_s: f64,
    /// Largest `|p_i|` \[Pa\].
    #[serde(alias = "max_pressure")]
    pub max_pressure_pa: f64,
}

impl Default for DivergenceSettings {
    fn default() -> Self {
        DivergenceSettings {
            max_angle_rad: 3.0,
            max_velocity_rad_s: 1e3,
            max_pressure_pa: 5e6,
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
    #[serde(alias = "settle_time")]
    pub settle_time_s: f64,
    /// Rate of the recorded time series \[Hz\]; rounded to a whole number of joint ticks
    /// (at most the joint rate).
    #[serde(alias = "output_rate")]
    pub output_rate_hz: f64,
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
            settle_time_s: 2.0,
            output_rate_hz: 100.0,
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
        check::non_negative("settle_time_s", self.settle_time_s)?;
        if self.settle_time_s > MAX_SIMULATED_S {
            return Err(SimError::invalid(
                "settle_time_s",
                self.settle_time_s,
                format!(
                    "must be at most {} s (the size limit of the simulated time)",
                    MAX_SIMULATED_S
                ),
            ));
        }
        check::positive("output_rate_hz", self.output_rate_hz)?;
        check::positive("divergence.max_angle_rad", self.divergence.max_angle_rad)?;
        check::positive(
            "divergence.max_velocity_rad_s",
            self.divergence.max_velocity_rad_s,
        )?;
        check::positive(
            "divergence.max_pressure_pa",
            self.divergence.max_pressure_pa,
        )?;
        Ok(())
    }
    /// Parse JSON settings.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<Self, SimError> {
        serde_json::from_str(text).map_err(|e| SimError::Parse {
            source_name: source_name.to_string(),
            message: softplan_model::serde_util::json_error_message(
                text,
                &e.to_string(),
                e.line(),
                e.column(),
            ),
        })
    }
}
