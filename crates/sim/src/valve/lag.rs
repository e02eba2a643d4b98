//! The first-order lag of every chamber (model-spec §3.4): the lag stands for the valves and the
//! inner pressure loop together.

use softplan_model::RobotModel;

use super::{CommandKind, PressureDynamics, ValveParameter};
use crate::error::{SimError, actuation_of};

/// The first-order lag `p_dot = (clamp(p_cmd, p_min, p_max) - p) / tau_p` (model-spec §3.4),
/// with an optional deadband: errors `|p_cmd - p|` below `deadband (p_max - p_min)` do not move
/// the chamber, larger ones are reduced by it (a continuous dead zone).
#[derive(Clone, Debug)]
pub struct FirstOrderLag {
    names: Vec<String>,
    p_min: Vec<f64>,
    p_max: Vec<f64>,
    tau_p: Vec<f64>,
    deadband_pa: Vec<f64>,
}

impl FirstOrderLag {
    /// The lag of every chamber of `model` (its `tau_p`, `p_min`, `p_max`).
    pub fn new(model: &dyn RobotModel, deadband: f64) -> Result<Self, SimError> {
        let act = actuation_of(model, "building the pressure dynamics")?;
        let ch = act.chambers();
        Ok(FirstOrderLag {
            names: ch.iter().map(|c| c.name.clone()).collect(),
            p_min: ch.iter().map(|c| c.p_min).collect(),
            p_max: ch.iter().map(|c| c.p_max).collect(),
            tau_p: ch.iter().map(|c| c.tau_p).collect(),
            deadband_pa: ch.iter().map(|c| deadband * (c.p_max - c.p_min)).collect(),
        })
    }
}

impl PressureDynamics for FirstOrderLag {
    fn name(&self) -> &str {
        "lag"
    }
    fn command_kind(&self) -> CommandKind {
        CommandKind::PressureCommand
    }
    fn num_chambers(&self) -> usize {
        self.tau_p.len()
    }
    fn rate(&self, i: usize, p: f64, input: f64, _q: &[f64], _qd: &[f64]) -> f64 {
        let e = input.clamp(self.p_min[i], self.p_max[i]) - p;
        let db = self.deadband_pa[i];
        let e = if e > db {
            e - db
        } else if e < -db {
            e + db
        } else {
            0.0
        };
        e / self.tau_p[i]
    }
    fn rate_derivative(&self, i: usize, p: f64, input: f64, _q: &[f64], _qd: &[f64]) -> f64 {
        let e = input.clamp(self.p_min[i], self.p_max[i]) - p;
        if e.abs() > self.deadband_pa[i] {
            -1.0 / self.tau_p[i]
        } else {
            0.0
        }
    }
    fn parameters(&self) -> Vec<ValveParameter> {
        let mut v = Vec::new();
        for (i, n) in self.names.iter().enumerate() {
            v.push(ValveParameter {
                chamber: n.clone(),
                name: "tau_p_s".into(),
                value: self.tau_p[i],
            });
            v.push(ValveParameter {
                chamber: n.clone(),
                name: "deadband_pa".into(),
                value: self.deadband_pa[i],
            });
        }
        v
    }
}
