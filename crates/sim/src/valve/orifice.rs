//! PWM solenoid valves with compressible orifice flow into chambers whose volume depends on `q`.

use softplan_model::{JointKind, RobotModel};

use super::nozzle::Nozzle;
use super::orifice_settings::{OrificeSettings, OrificeSizing, PwmMode};
use super::{CommandKind, PressureDynamics, ValveParameter};
use crate::error::{SimError, actuation_of};

/// Geometry and valves of one chamber of the orifice model.
#[derive(Clone, Debug)]
struct OrificeChamber {
    name: String,
    coord: usize,
    sin_psi: f64,
    cos_psi: f64,
    /// Total effective area of the group `count A` [m^2].
    area: f64,
    moment_arm: f64,
    length: f64,
    fill_area: f64,
    vent_area: f64,
}

/// PWM solenoid valves with compressible orifice flow into chambers whose volume depends on `q`.
///
/// Per chamber (absolute pressure `P = p + P_atm`, volume `V = count A L(q) + V_dead` with
/// `L = h + d (u sin psi - v cos psi)`):
/// `P_dot = n / V (R T mdot - P V_dot)`, `mdot = s+ A_fill m(P_s -> P) - s- A_vent m(P -> P_atm)`,
/// where `s+ / s-` is the held fill / vent opening from the PWM duty and `m` the orifice flow per
/// unit area. The gas temperature is held constant (`n = 1`: isothermal).
#[derive(Clone, Debug)]
pub struct OrificeValves {
    settings: OrificeSettings,
    chambers: Vec<OrificeChamber>,
    nozzle: Nozzle,
    supply_abs: f64,
    deadband: f64,
}

fn chamber_length(model: &dyn RobotModel, coord: usize) -> Option<f64> {
    model.chain().frames().iter().find_map(|f| match f.joint {
        JointKind::ConstantCurvature {
            coord: c, length, ..
        } if c == coord => Some(length),
        _ => None,
    })
}

impl OrificeValves {
    /// Build the valves of `model`'s chambers.
    pub fn new(
        model: &dyn RobotModel,
        settings: &OrificeSettings,
        deadband: f64,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        let act = actuation_of(model, "building the pressure dynamics")?;
        let s = settings;
        let rt = s.gas_constant_j_kg_k * s.temperature_k;
        let nozzle = Nozzle::new(s.heat_capacity_ratio, rt, s.laminar_ratio);
        let supply_abs = s.supply_pressure_pa + s.atmospheric_pressure_pa;
        let nc = act.num_chambers();
        if let OrificeSizing::Areas { fill, vent } = &s.sizing {
            for (what, v) in [("valve.sizing.fill", fill), ("valve.sizing.vent", vent)] {
                if v.len() != nc {
                    return Err(SimError::DimensionMismatch {
                        what: what.into(),
                        expected: nc,
                        got: v.len(),
                    });
                }
            }
        }
        let mut chambers = Vec::with_capacity(nc);
        for (i, c) in act.chambers().iter().enumerate() {
            if c.p_max >= s.supply_pressure_pa {
                return Err(SimError::invalid(
                    "valve.supply_pressure_pa",
                    s.supply_pressure_pa,
                    format!("must exceed chamber `{}`'s p_max = {} Pa", c.name, c.p_max),
                ));
            }
            let length = chamber_length(model, c.coord).ok_or_else(|| SimError::UnsupportedModel {
                robot: model.name().to_string(),
                reason: format!(
                    "chamber `{}` acts on coordinate {} which is not a constant-curvature joint",
                    c.name, c.coord
                ),
            })?;
            let area = f64::from(c.count) * c.area;
            let v0 = area * length + s.dead_volume_m3;
            let (fill_area, vent_area) = match &s.sizing {
                OrificeSizing::MatchLag { factor } => {
                    let rate = factor * c.default_box_rate();
                    let p_lo = c.p_min + s.atmospheric_pressure_pa;
                    let p_hi = c.p_max + s.atmospheric_pressure_pa;
                    // P_dot = n R T mdot / V0 at rest.
                    let need = rate * v0 / (s.polytropic_index * rt);
                    let fill = need / nozzle.flow(supply_abs, p_lo);
                    let vent = need / nozzle.flow(p_hi, s.atmospheric_pressure_pa);
                    (fill, vent)
                }
                OrificeSizing::Areas { fill, vent } => (fill[i], vent[i]),
            };
            chambers.push(OrificeChamber {
                name: c.name.clone(),
                coord: c.coord,
                sin_psi: c.angle.sin(),
                cos_psi: c.angle.cos(),
                area,
                moment_arm: c.moment_arm,
                length,
                fill_area,
                vent_area,
            });
        }
        Ok(OrificeValves {
            settings: settings.clone(),
            chambers,
            nozzle,
            supply_abs,
            deadband,
        })
    }

    /// Chamber volume [m^3] and its rate [m^3/s] at `(q, qd)`.
    pub fn volume(&self, chamber: usize, q: &[f64], qd: &[f64]) -> (f64, f64) {
        let c = &self.chambers[chamber];
        let (u, v) = (q[c.coord], q[c.coord + 1]);
        let (ud, vd) = (qd[c.coord], qd[c.coord + 1]);
        let dl = c.moment_arm * (u * c.sin_psi - v * c.cos_psi);
        // Guard against a non-physical (negative) length far outside the joint limits.
        let l = (c.length + dl).max(0.05 * c.length);
        let ldot = c.moment_arm * (ud * c.sin_psi - vd * c.cos_psi);
        (c.area * l + self.settings.dead_volume_m3, c.area * ldot)
    }

    /// Effective fill and vent areas of a chamber [m^2].
    pub fn areas(&self, chamber: usize) -> (f64, f64) {
        let c = &self.chambers[chamber];
        (c.fill_area, c.vent_area)
    }
}

/// Fraction of `[t, t + h]` during which a PWM output with period `period` and duty `d` (on for
/// the first `d period` of each period) is on.
fn pwm_on_fraction(d: f64, period: f64, t: f64, h: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    if d >= 1.0 {
        return 1.0;
    }
    let on = d * period;
    let integral = |x: f64| {
        let k = (x / period).floor();
        k * on + (x - k * period).min(on)
    };
    ((integral(t + h) - integral(t)) / h).clamp(0.0, 1.0)
}

impl PressureDynamics for OrificeValves {
    fn name(&self) -> &str {
        "orifice"
    }
    fn command_kind(&self) -> CommandKind {
        CommandKind::PwmDuty
    }
    fn num_chambers(&self) -> usize {
        self.chambers.len()
    }
    fn valve_input(&self, _chamber: usize, command: f64, t: f64, h: f64) -> f64 {
        let u = command.clamp(-1.0, 1.0);
        if u.abs() < self.deadband || u == 0.0 {
            return 0.0;
        }
        match self.settings.pwm {
            PwmMode::Averaged => u,
            PwmMode::Switched => {
                u.signum() * pwm_on_fraction(u.abs(), 1.0 / self.settings.pwm_frequency_hz, t, h)
            }
        }
    }
    fn rate(&self, i: usize, p: f64, input: f64, q: &[f64], qd: &[f64]) -> f64 {
        let c = &self.chambers[i];
        let s = &self.settings;
        let pa = p + s.atmospheric_pressure_pa;
        let mut mdot = 0.0;
        if input > 0.0 {
            mdot += input * c.fill_area * self.nozzle.flow(self.supply_abs, pa);
        } else if input < 0.0 {
            mdot -= -input * c.vent_area * self.nozzle.flow(pa, s.atmospheric_pressure_pa);
        }
        let (v, vdot) = self.volume(i, q, qd);
        s.polytropic_index / v * (self.nozzle.rt * mdot - pa.max(0.0) * vdot)
    }
    fn parameters(&self) -> Vec<ValveParameter> {
        let s = &self.settings;
        let mut v = vec![
            ValveParameter {
                chamber: "all".into(),
                name: "supply_pressure_pa".into(),
                value: s.supply_pressure_pa,
            },
            ValveParameter {
                chamber: "all".into(),
                name: "pwm_frequency_hz".into(),
                value: s.pwm_frequency_hz,
            },
            ValveParameter {
                chamber: "all".into(),
                name: "deadband_duty".into(),
                value: self.deadband,
            },
            ValveParameter {
                chamber: "all".into(),
                name: "dead_volume_m3".into(),
                value: s.dead_volume_m3,
            },
        ];
        for c in &self.chambers {
            v.push(ValveParameter {
                chamber: c.name.clone(),
                name: "fill_area_m2".into(),
                value: c.fill_area,
            });
            v.push(ValveParameter {
                chamber: c.name.clone(),
                name: "vent_area_m2".into(),
                value: c.vent_area,
            });
            v.push(ValveParameter {
                chamber: c.name.clone(),
                name: "volume_at_zero_m3".into(),
                value: c.area * c.length + s.dead_volume_m3,
            });
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::valve::lag::FirstOrderLag;
    use softplan_model::SoftArm;

    #[test]
    fn pwm_fraction_integrates_the_switching_signal() {
        let period = 0.01;
        // A full period sees exactly the duty.
        assert!((pwm_on_fraction(0.3, period, 0.0, period) - 0.3).abs() < 1e-12);
        assert!((pwm_on_fraction(0.3, period, 0.0123, period) - 0.3).abs() < 1e-12);
        // First millisecond of a period at 30 % duty: on.
        assert!((pwm_on_fraction(0.3, period, 0.02, 0.001) - 1.0).abs() < 1e-9);
        // Fifth millisecond: off.
        assert!(pwm_on_fraction(0.3, period, 0.024, 0.001).abs() < 1e-9);
        // Straddling the switch-off at 3 ms.
        assert!((pwm_on_fraction(0.3, period, 0.0025, 0.001) - 0.5).abs() < 1e-9);
    }

    #[test]
    fn matched_orifice_starts_at_the_lag_rate() {
        let arm = SoftArm::default_robot();
        let o = OrificeValves::new(&arm, &OrificeSettings::default(), 0.0).unwrap();
        let lag = FirstOrderLag::new(&arm, 0.0).unwrap();
        let q = [0.0; 6];
        for i in 0..12 {
            let fill = o.rate(i, 0.0, 1.0, &q, &q);
            let lag_fill = lag.rate(i, 0.0, 310e3, &q, &q);
            assert!(
                (fill / lag_fill - 1.0).abs() < 1e-9,
                "{i}: {fill} {lag_fill}"
            );
            let vent = o.rate(i, 310e3, -1.0, &q, &q);
            let lag_vent = lag.rate(i, 310e3, 0.0, &q, &q);
            assert!(
                (vent / lag_vent - 1.0).abs() < 1e-9,
                "{i}: {vent} {lag_vent}"
            );
        }
    }

    #[test]
    fn chamber_volume_follows_the_bend() {
        let arm = SoftArm::default_robot();
        let o = OrificeValves::new(&arm, &OrificeSettings::default(), 0.0).unwrap();
        // u > 0 lengthens the +u chamber (at +y, psi = 90 deg) and shortens the -u chamber.
        let q = [0.2, 0.0, 0.0, 0.0, 0.0, 0.0];
        let z = [0.0; 6];
        let (v0, _) = o.volume(0, &z, &z);
        let (vp, _) = o.volume(0, &q, &z);
        let (vm, _) = o.volume(1, &q, &z);
        assert!(vp > v0 && vm < v0);
        // Closed valves: expanding the chamber lowers its pressure.
        let qd = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert!(o.rate(0, 1e5, 0.0, &z, &qd) < 0.0);
        assert!(o.rate(1, 1e5, 0.0, &z, &qd) > 0.0);
    }
}
