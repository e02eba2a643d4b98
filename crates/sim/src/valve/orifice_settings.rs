//! The settings of the orifice valves: gas, supply, volumes, how the orifices are sized and how
//! the PWM switching enters the flow.

use serde::{Deserialize, Serialize};

use crate::error::{SimError, check};

/// How the PWM valves' on/off switching enters the flow.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PwmMode {
    /// The valve is fully open during the first `|duty|` fraction of every PWM period (periods
    /// aligned to t = 0, the duty compared continuously); the flow over a sub-step is scaled by
    /// the exact fraction of the sub-step the valve is open.
    Switched,
    /// The flow is the duty times the open-valve flow (the PWM average; no ripple).
    Averaged,
}

/// How the orifice areas are chosen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "kebab-case", deny_unknown_fields)]
pub enum OrificeSizing {
    /// Size each chamber's valves so that, fully open at `q = 0`, the fill valve raises the
    /// pressure from `p_min` and the vent valve lowers it from `p_max` at
    /// `factor * (p_max - p_min) / tau_p` (the first-order lag's fastest rate), using that
    /// chamber's `tau_p`.
    MatchLag {
        /// Rate multiplier (1 = the lag model's initial rate).
        factor: f64,
    },
    /// Explicit effective areas `C_d A` per chamber [m^2].
    Areas {
        /// Fill (supply) valve areas, one per chamber [m^2].
        fill: Vec<f64>,
        /// Vent (exhaust) valve areas, one per chamber [m^2].
        vent: Vec<f64>,
    },
}

/// Settings of the [`OrificeValves`](crate::OrificeValves) model. Pressures: `supply_pressure_pa` is gauge,
/// `atmospheric_pressure_pa` absolute.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OrificeSettings {
    /// Supply pressure, gauge \[Pa\]. Must exceed every chamber's `p_max`.
    #[serde(alias = "supply_pressure")]
    pub supply_pressure_pa: f64,
    /// Atmospheric (vent) pressure, absolute \[Pa\].
    #[serde(alias = "atmospheric_pressure")]
    pub atmospheric_pressure_pa: f64,
    /// Gas temperature, assumed constant \[K\].
    #[serde(alias = "temperature")]
    pub temperature_k: f64,
    /// Specific gas constant [J/(kg K)] (air: 287.05).
    #[serde(alias = "gas_constant")]
    pub gas_constant_j_kg_k: f64,
    /// Heat-capacity ratio `k` of the gas, used in the orifice-flow function (air: 1.4).
    pub heat_capacity_ratio: f64,
    /// Polytropic index `n` of the chamber process: 1 isothermal, 1.4 adiabatic.
    pub polytropic_index: f64,
    /// Dead volume of each chamber group (tubing, valve manifold, end caps) [m^3].
    #[serde(alias = "dead_volume")]
    pub dead_volume_m3: f64,
    /// Above this downstream/upstream pressure ratio the flow is linearized to zero at ratio 1
    /// (the ideal-nozzle formula has an infinite slope there, which would make the ODE stiff).
    pub laminar_ratio: f64,
    /// Orifice areas.
    pub sizing: OrificeSizing,
    /// PWM switching model.
    pub pwm: PwmMode,
    /// PWM frequency \[Hz\].
    #[serde(alias = "pwm_frequency")]
    pub pwm_frequency_hz: f64,
}

impl Default for OrificeSettings {
    fn default() -> Self {
        OrificeSettings {
            supply_pressure_pa: 400e3,
            atmospheric_pressure_pa: 101_325.0,
            temperature_k: 293.15,
            gas_constant_j_kg_k: 287.05,
            heat_capacity_ratio: 1.4,
            polytropic_index: 1.2,
            dead_volume_m3: 5e-5,
            laminar_ratio: 0.999,
            sizing: OrificeSizing::MatchLag { factor: 1.0 },
            pwm: PwmMode::Switched,
            pwm_frequency_hz: 100.0,
        }
    }
}

impl OrificeSettings {
    /// Check every field.
    pub fn validate(&self) -> Result<(), SimError> {
        check::positive("valve.supply_pressure_pa", self.supply_pressure_pa)?;
        check::positive(
            "valve.atmospheric_pressure_pa",
            self.atmospheric_pressure_pa,
        )?;
        check::positive("valve.temperature_k", self.temperature_k)?;
        check::positive("valve.gas_constant_j_kg_k", self.gas_constant_j_kg_k)?;
        check::in_range(
            "valve.heat_capacity_ratio",
            self.heat_capacity_ratio,
            1.01,
            2.0,
        )?;
        check::in_range("valve.polytropic_index", self.polytropic_index, 1.0, 2.0)?;
        check::positive("valve.dead_volume_m3", self.dead_volume_m3)?;
        check::in_range("valve.laminar_ratio", self.laminar_ratio, 0.9, 0.999_999)?;
        check::positive("valve.pwm_frequency_hz", self.pwm_frequency_hz)?;
        match &self.sizing {
            OrificeSizing::MatchLag { factor } => {
                check::positive("valve.sizing.factor", *factor)?;
            }
            OrificeSizing::Areas { fill, vent } => {
                for (i, &a) in fill.iter().enumerate() {
                    check::positive(&format!("valve.sizing.fill[{i}]"), a)?;
                }
                for (i, &a) in vent.iter().enumerate() {
                    check::positive(&format!("valve.sizing.vent[{i}]"), a)?;
                }
            }
        }
        Ok(())
    }
}
