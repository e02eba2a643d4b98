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
//! works internally with absolute pressures. See `docs/simulation.md` for the equations.//!
//! The trait and its vocabulary are this file; the lag is `lag.rs`, the valves `orifice.rs`
//! (their settings `orifice_settings.rs`, the orifice flow `nozzle.rs`), and the choice of
//! model by name `presets.rs`.

pub(crate) mod lag;
mod nozzle;
pub(crate) mod orifice;
pub(crate) mod orifice_settings;
pub(crate) mod presets;

use serde::{Deserialize, Serialize};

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
