//! The planned-pressure feedforward: the planned pressures added to the joint PID's output,
//! optionally compensated for the pressure loop's lag.

use serde::{Deserialize, Serialize};

use crate::valve::CommandKind;

/// The feedforward of the planned pressures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FeedforwardSettings {
    /// Add the planned pressures to the joint PID's output. Planned pressures come from the
    /// reference when it carries them, otherwise from the controller model's inverse dynamics of
    /// the resampled reference (a step's feedforward is the static pressures of its target).
    pub enabled: bool,
    /// Compensate the pressure loop's lag: `p_ff = clamp(p_plan + T p_dot_plan, p_min, p_max)`
    /// with `T = lag_scale tau_p`, each chamber's `tau_p` from the controller model.
    pub lag_compensation: bool,
    /// Multiplier of the compensated time constant. `None` (the default): the pressure loop's
    /// small-signal time constant as the controller knows it: `tau_p` itself when the plant takes
    /// pressure commands (the lag model), `tau_p / kp` for PWM valves under the pressure PID
    /// (valves sized to the lag's rate, [`crate::OrificeSizing::MatchLag`], give
    /// `p_dot = kp (p_ref - p) / tau_p` for small errors).
    pub lag_scale: Option<f64>,
}

impl FeedforwardSettings {
    /// The multiplier of `tau_p` used for a plant taking `kind` commands with pressure-PID gain
    /// `pressure_kp` (see [`Self::lag_scale`]).
    pub fn effective_lag_scale(&self, kind: CommandKind, pressure_kp: f64) -> f64 {
        match (self.lag_scale, kind) {
            (Some(s), _) => s,
            (None, CommandKind::PressureCommand) => 1.0,
            (None, CommandKind::PwmDuty) => {
                if pressure_kp > 0.0 {
                    1.0 / pressure_kp
                } else {
                    1.0
                }
            }
        }
    }
}

impl Default for FeedforwardSettings {
    fn default() -> Self {
        FeedforwardSettings {
            enabled: true,
            lag_compensation: true,
            lag_scale: None,
        }
    }
}
