//! Chamber pressure dynamics behind one trait, [`PressureDynamics`], with two implementations:
//!
//! - [`FirstOrderLag`]: model-spec §3.4, `p_dot = (clamp(p_cmd, p_min, p_max) - p) / tau_p` per
//!   chamber. Its input is a pressure command \[Pa\]; the lag stands for the valves and the inner
//!   pressure loop together (the way every public BYU model treats it).
//! - [`OrificeValves`]: each chamber is filled from a supply through one PWM-driven solenoid valve
//!   and vented to the atmosphere through another, with compressible (choked / unchoked) orifice
//!   flow and a chamber volume that depends on `q` through the chamber length of model-spec §3.1.
//!   Its input is a PWM duty in `[-1, 1]` per chamber (positive: fill, negative: vent).
//!
//! Pressures are gauge pressures \[Pa\] at the interface, as in the model crate; the orifice model
//! works internally with absolute pressures. See `docs/simulation.md` for the equations.

use serde::{Deserialize, Serialize};
use softplan_model::{JointKind, RobotModel};

use crate::error::{SimError, check};

/// What a pressure model takes as its per-chamber input.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CommandKind {
    /// A pressure command \[Pa\] (gauge).
    PressureCommand,
    /// A PWM duty in `[-1, 1]`: positive opens the fill valve for that fraction of each PWM
    /// period, negative the vent valve.
    PwmDuty,
}

/// Chamber pressure dynamics: `p_dot_i = f_i(p_i, input_i, q, qd)`, one scalar ODE per chamber
/// coupled to the arm only through `q` and `qd`.
///
/// The plant holds each chamber's valve input constant over an integration sub-step (obtained
/// from the controller's command by [`Self::valve_input`], which is where PWM switching and
/// deadbands live) and evaluates [`Self::rate`] at the integrator's stages.
pub trait PressureDynamics: Send + Sync + std::fmt::Debug {
    /// Short name (`lag`, `orifice`).
    fn name(&self) -> &str;
    /// What the commands mean.
    fn command_kind(&self) -> CommandKind;
    /// Number of chambers.
    fn num_chambers(&self) -> usize;
    /// The input held over the sub-step `[t, t + h]` for the controller's `command`. The default
    /// passes the command through.
    fn valve_input(&self, chamber: usize, command: f64, t: f64, h: f64) -> f64 {
        let _ = (chamber, t, h);
        command
    }
    /// Pressure rate of one chamber [Pa/s] at gauge pressure `p` \[Pa\], held input `input`, and
    /// arm state `(q, qd)`.
    fn rate(&self, chamber: usize, p: f64, input: f64, q: &[f64], qd: &[f64]) -> f64;
    /// `d rate / d p` of one chamber [1/s] (for the linearly implicit update of the
    /// semi-implicit integrator). The default is a central difference with a 1 Pa step.
    fn rate_derivative(&self, chamber: usize, p: f64, input: f64, q: &[f64], qd: &[f64]) -> f64 {
        let d = 1.0;
        (self.rate(chamber, p + d, input, q, qd) - self.rate(chamber, p - d, input, q, qd))
            / (2.0 * d)
    }
    /// Parameters for the run record (one entry per chamber and parameter).
    fn parameters(&self) -> Vec<ValveParameter>;
}

/// One recorded parameter of a pressure model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValveParameter {
    /// Chamber name (or `all`).
    pub chamber: String,
    /// Parameter name with its unit, e.g. `fill_area_m2`.
    pub name: String,
    /// Value.
    pub value: f64,
}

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

fn actuation_of(model: &dyn RobotModel) -> Result<&softplan_model::PressureActuation, SimError> {
    model
        .pressure_actuation()
        .map_err(SimError::model("building the pressure dynamics"))
}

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
        let act = actuation_of(model)?;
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

/// Settings of the [`OrificeValves`] model. Pressures: `supply_pressure_pa` is gauge,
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

/// Compressible orifice flow: the ideal-gas nozzle (Saint-Venant-Wantzel) with choking, mass flow
/// per unit effective area [kg/(s m^2)] from absolute `p_up` to absolute `p_down <= p_up`.
#[derive(Clone, Copy, Debug)]
struct Nozzle {
    k: f64,
    rt: f64,
    critical_ratio: f64,
    choked_coefficient: f64,
    subsonic_coefficient: f64,
    laminar_ratio: f64,
    laminar_flow: f64,
}

impl Nozzle {
    fn new(k: f64, rt: f64, laminar_ratio: f64) -> Self {
        let critical_ratio = (2.0 / (k + 1.0)).powf(k / (k - 1.0));
        let choked_coefficient =
            (k / rt).sqrt() * (2.0 / (k + 1.0)).powf((k + 1.0) / (2.0 * (k - 1.0)));
        let subsonic_coefficient = (2.0 * k / ((k - 1.0) * rt)).sqrt();
        let mut n = Nozzle {
            k,
            rt,
            critical_ratio,
            choked_coefficient,
            subsonic_coefficient,
            laminar_ratio,
            laminar_flow: 0.0,
        };
        n.laminar_flow = n.psi_nozzle(laminar_ratio);
        n
    }
    /// Flow per unit area per unit upstream pressure at ratio `r` (ideal nozzle).
    fn psi_nozzle(&self, r: f64) -> f64 {
        if r <= self.critical_ratio {
            self.choked_coefficient
        } else {
            let k = self.k;
            let x = r.powf(2.0 / k) - r.powf((k + 1.0) / k);
            self.subsonic_coefficient * x.max(0.0).sqrt()
        }
    }
    /// Flow per unit area per unit upstream pressure, linear to zero above the laminar ratio.
    fn psi(&self, r: f64) -> f64 {
        if r >= 1.0 {
            0.0
        } else if r > self.laminar_ratio {
            self.laminar_flow * (1.0 - r) / (1.0 - self.laminar_ratio)
        } else {
            self.psi_nozzle(r)
        }
    }
    /// Signed mass flow per unit area from `pa` to `pb` (absolute) [kg/(s m^2)].
    fn flow(&self, pa: f64, pb: f64) -> f64 {
        if pa >= pb {
            if pa <= 0.0 {
                return 0.0;
            }
            pa * self.psi(pb / pa)
        } else {
            if pb <= 0.0 {
                return 0.0;
            }
            -pb * self.psi(pa / pb)
        }
    }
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
        let act = actuation_of(model)?;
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
pub fn pwm_on_fraction(d: f64, period: f64, t: f64, h: f64) -> f64 {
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
    use softplan_model::SoftArm;

    #[test]
    fn nozzle_flow_is_continuous_at_the_critical_and_laminar_ratios() {
        let n = Nozzle::new(1.4, 287.05 * 293.15, 0.999);
        let rc = n.critical_ratio;
        assert!((rc - 0.5283).abs() < 1e-3);
        let a = n.psi(rc - 1e-9);
        let b = n.psi(rc + 1e-9);
        assert!((a - b).abs() < 1e-6 * a, "{a} {b}");
        let a = n.psi(0.999 - 1e-12);
        let b = n.psi(0.999 + 1e-12);
        assert!((a - b).abs() < 1e-6 * a, "{a} {b}");
        assert_eq!(n.psi(1.0), 0.0);
        // Flow reverses with the pressure difference.
        assert!(n.flow(2e5, 1e5) > 0.0 && n.flow(1e5, 2e5) < 0.0);
        assert!((n.flow(2e5, 1e5) + n.flow(1e5, 2e5)).abs() < 1e-12);
    }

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
