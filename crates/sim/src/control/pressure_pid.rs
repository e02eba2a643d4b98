//! The per-chamber pressure PID of the cascade (1 kHz): reference and measured pressures to PWM
//! duties for the orifice valves. Anti-windup: conditional integration.

use serde::{Deserialize, Serialize};
use softplan_model::PressureActuation;

/// Pressure PID gains on the normalized error `e = (p_ref - p_measured) / (p_max - p_min)`:
/// `duty = kp e + ki int(e) + kd de/dt`, saturated to `[-1, 1]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PressurePidSettings {
    /// Proportional gain \[1\].
    pub kp: f64,
    /// Integral gain [1/s].
    pub ki: f64,
    /// Derivative gain \[s\].
    pub kd: f64,
}

impl Default for PressurePidSettings {
    fn default() -> Self {
        // Tuned by the common-mode step test of docs/simulation.md (`tune_pressure_pid`).
        PressurePidSettings {
            kp: 12.0,
            ki: 5.0,
            kd: 0.0,
        }
    }
}

/// State of the per-chamber pressure PIDs.
#[derive(Clone, Debug)]
pub struct PressurePid {
    settings: PressurePidSettings,
    dt: f64,
    range: Vec<f64>,
    integral: Vec<f64>,
    e_prev: Vec<f64>,
    sat: Vec<i8>,
    first: bool,
}

impl PressurePid {
    /// Pressure PIDs at period `dt` \[s\] for the chambers of `act`.
    pub fn new(settings: &PressurePidSettings, act: &PressureActuation, dt: f64) -> Self {
        let nc = act.num_chambers();
        PressurePid {
            settings: settings.clone(),
            dt,
            range: act.chambers().iter().map(|c| c.p_max - c.p_min).collect(),
            integral: vec![0.0; nc],
            e_prev: vec![0.0; nc],
            sat: vec![0; nc],
            first: true,
        }
    }

    /// One update: reference and measured pressures \[Pa\] to duties in `[-1, 1]`.
    pub fn update(&mut self, p_ref: &[f64], p_meas: &[f64], duty: &mut [f64]) {
        let s = &self.settings;
        for i in 0..p_ref.len() {
            let e = (p_ref[i] - p_meas[i]) / self.range[i];
            if self.first {
                self.e_prev[i] = e;
            }
            let frozen = (self.sat[i] > 0 && e > 0.0) || (self.sat[i] < 0 && e < 0.0);
            if !frozen {
                self.integral[i] = (self.integral[i] + s.ki * e * self.dt).clamp(-1.0, 1.0);
            }
            let de = (e - self.e_prev[i]) / self.dt;
            self.e_prev[i] = e;
            let u = s.kp * e + self.integral[i] + s.kd * de;
            duty[i] = u.clamp(-1.0, 1.0);
            self.sat[i] = if u > 1.0 {
                1
            } else if u < -1.0 {
                -1
            } else {
                0
            };
        }
        self.first = false;
    }
}
