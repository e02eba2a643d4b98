//! The whole cascade's settings: rates, the gains of both loops, the feedforward, and the named
//! presets (`default`, `paper-pid`, `feedforward-uncompensated`).

use serde::{Deserialize, Serialize};

use super::feedforward::FeedforwardSettings;
use super::joint_pid::JointPidSettings;
use super::pressure_pid::PressurePidSettings;
use crate::error::{SimError, check};

/// The whole cascade: rates and gains.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSettings {
    /// Joint-controller rate \[Hz\] (paper: 200).
    #[serde(alias = "joint_rate")]
    pub joint_rate_hz: f64,
    /// Pressure-controller rate \[Hz\] (paper: 1000); also the plant's step rate. Must be an
    /// integer multiple of `joint_rate_hz`.
    #[serde(alias = "pressure_rate")]
    pub pressure_rate_hz: f64,
    /// Rate at which reference pressures are passed from the joint to the pressure controller
    /// \[Hz\] (paper: 475; `None`: at every pressure tick). Each transfer happens at the first
    /// pressure tick at or after its nominal time.
    #[serde(alias = "pressure_command_rate")]
    pub pressure_command_rate_hz: Option<f64>,
    /// Joint PID.
    pub joint: JointPidSettings,
    /// Pressure PID (orifice valves only).
    pub pressure: PressurePidSettings,
    /// Planned-pressure feedforward.
    pub feedforward: FeedforwardSettings,
}

impl Default for ControllerSettings {
    fn default() -> Self {
        ControllerSettings {
            joint_rate_hz: 200.0,
            pressure_rate_hz: 1000.0,
            pressure_command_rate_hz: Some(475.0),
            joint: JointPidSettings::default(),
            pressure: PressurePidSettings::default(),
            feedforward: FeedforwardSettings::default(),
        }
    }
}

impl ControllerSettings {
    /// Names accepted by [`Self::preset`].
    pub const PRESETS: &'static [&'static str] =
        &["default", "paper-pid", "feedforward-uncompensated"];

    /// Named presets: `default` (PID plus lag-compensated planned-pressure feedforward),
    /// `paper-pid` (the paper's PID-only cascade, same gains), `feedforward-uncompensated` (the
    /// planned pressures without lag compensation).
    pub fn preset(name: &str) -> Result<Self, SimError> {
        match name {
            "default" => Ok(Self::default()),
            "paper-pid" => Ok(Self::paper_pid()),
            "feedforward-uncompensated" => Ok(ControllerSettings {
                feedforward: FeedforwardSettings {
                    lag_compensation: false,
                    ..FeedforwardSettings::default()
                },
                ..Self::default()
            }),
            _ => Err(SimError::UnknownPreset {
                kind: "controller",
                name: name.to_string(),
                known: Self::PRESETS.join(", "),
            }),
        }
    }

    /// The paper's cascade: joint PID and pressure PID only, no feedforward.
    pub fn paper_pid() -> Self {
        ControllerSettings {
            feedforward: FeedforwardSettings {
                enabled: false,
                lag_compensation: false,
                lag_scale: None,
            },
            ..Self::default()
        }
    }

    /// Pressure ticks per joint tick.
    pub fn joint_divider(&self) -> usize {
        (self.pressure_rate_hz / self.joint_rate_hz).round() as usize
    }

    /// Check every field for a robot with `nq` coordinates.
    pub fn validate(&self, nq: usize) -> Result<(), SimError> {
        check::positive("controller.joint_rate_hz", self.joint_rate_hz)?;
        check::positive("controller.pressure_rate_hz", self.pressure_rate_hz)?;
        let ratio = self.pressure_rate_hz / self.joint_rate_hz;
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-9 {
            return Err(SimError::invalid(
                "controller.pressure_rate_hz",
                self.pressure_rate_hz,
                format!(
                    "must be an integer multiple of joint_rate_hz = {} Hz",
                    self.joint_rate_hz
                ),
            ));
        }
        if let Some(r) = self.pressure_command_rate_hz {
            check::positive("controller.pressure_command_rate_hz", r)?;
            if r > self.pressure_rate_hz * (1.0 + 1e-12) {
                return Err(SimError::invalid(
                    "controller.pressure_command_rate_hz",
                    r,
                    "cannot exceed pressure_rate_hz",
                ));
            }
        }
        for (name, v) in [
            ("controller.joint.kp", &self.joint.kp),
            ("controller.joint.ki", &self.joint.ki),
            ("controller.joint.kd", &self.joint.kd),
        ] {
            if !v.is_empty() && v.len() != 1 && v.len() != nq {
                return Err(SimError::DimensionMismatch {
                    what: name.into(),
                    expected: nq,
                    got: v.len(),
                });
            }
            check::all_non_negative(name, v)?;
        }
        check::positive(
            "controller.joint.velocity_filter_hz",
            self.joint.velocity_filter_hz,
        )?;
        check::non_negative("controller.pressure.kp", self.pressure.kp)?;
        check::non_negative("controller.pressure.ki", self.pressure.ki)?;
        check::non_negative("controller.pressure.kd", self.pressure.kd)?;
        if let Some(x) = self.feedforward.lag_scale {
            check::non_negative("controller.feedforward.lag_scale", x)?;
        }
        Ok(())
    }
}
