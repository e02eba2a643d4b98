//! The control cascade of the paper's Fig. 2 (section III-D): a joint-angle PID at 200 Hz computes
//! a joint torque, the controller model's pressure allocation turns it (plus, on the default
//! preset, the lag-compensated planned pressures) into 12 reference pressures, saturated at the
//! chamber limits; a pressure PID at 1 kHz turns each reference into a PWM duty for the valves.
//! With the first-order lag plant, whose lag stands for valves and pressure loop together, the
//! reference pressure is the lag's command (the pressure PID is bypassed).
//!
//! Anti-windup, both loops: conditional integration. The integrator of a coordinate (chamber) is
//! frozen while its output is saturated and the error would drive it further into saturation.

use serde::{Deserialize, Serialize};
use softplan_model::{PressureActuation, RobotModel};

use crate::error::{SimError, check};

/// Joint-angle PID gains, per coordinate: `tau = kp e + ki int(e) + kd (qd_ref - qd_est)` with
/// `e = q_ref - q_measured` \[rad\] and torques in N m.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct JointPidSettings {
    /// Proportional gains [N m/rad], one per coordinate (or one for all).
    pub kp: Vec<f64>,
    /// Integral gains [N m/(rad s)].
    pub ki: Vec<f64>,
    /// Derivative gains [N m s/rad].
    pub kd: Vec<f64>,
    /// Cut-off of the first-order low-pass filter on the finite-difference velocity estimate of
    /// the measured angles \[Hz\].
    #[serde(alias = "velocity_filter")]
    pub velocity_filter_hz: f64,
}

impl Default for JointPidSettings {
    /// Gains derived from the robot (empty `kp`, `ki`, `kd`: see [`derive_joint_gains`]); on the
    /// default arm they are the step-response-tuned gains of docs/simulation.md.
    fn default() -> Self {
        JointPidSettings {
            kp: Vec::new(),
            ki: Vec::new(),
            kd: Vec::new(),
            velocity_filter_hz: 20.0,
        }
    }
}

impl JointPidSettings {
    /// Whether every gain vector is given (else [`Self::resolved`] derives the missing ones).
    pub fn is_complete(&self) -> bool {
        !self.kp.is_empty() && !self.ki.is_empty() && !self.kd.is_empty()
    }

    /// These settings with every empty gain vector filled in by [`derive_joint_gains`] for
    /// `model` at the configuration `q_start` (given vectors are kept as they are).
    pub fn resolved(&self, model: &dyn RobotModel, q_start: &[f64]) -> Result<Self, SimError> {
        if self.is_complete() {
            return Ok(self.clone());
        }
        let derived = derive_joint_gains(model, q_start)?;
        let pick = |given: &Vec<f64>, d: Vec<f64>| if given.is_empty() { d } else { given.clone() };
        Ok(JointPidSettings {
            kp: pick(&self.kp, derived.kp),
            ki: pick(&self.ki, derived.ki),
            kd: pick(&self.kd, derived.kd),
            velocity_filter_hz: self.velocity_filter_hz,
        })
    }
}

/// Joint-PID gains for any pressure-driven robot, per coordinate `i`, from its stiffness `K_i`
/// (the model's passive elements), its effective inertia `M_ii(q_start)` and the mean lag `tau_i`
/// of the chambers acting on it:
///
/// `rho_i = tau_i sqrt(K_i / M_ii)` (the chamber lag against the joint's own time scale) picks
/// the regime, and with it `kp = a K`, `T_i = kp / ki` and `kd = 0.4 kp`:
///
/// | regime | `rho` | `a` | `T_i` |
/// |---|---|---|---|
/// | lag faster than the mechanics | `<= 2.5` | 1 | `2.5 tau` |
/// | lag and mechanics comparable | `2.5 .. 10` | 0.5 | `tau` |
/// | quasi-static joint (inertia negligible behind the lag) | `> 10` | 4 | `2.5 tau` |
///
/// The rule distils the step-response tuning of the default arm (docs/simulation.md §4: the
/// grid `a in {0.25..4}`, `T_i in {0.5..4} s`, `kd = c kp`), and reproduces its tuned gains
/// exactly at the paper's start configuration (rho = 1.6 / 1.4, 3.8 / 3.7 and 72 for the three
/// joints). For a new robot it is a starting point; `cargo run --release -p softplan-sim
/// --example tune_joint_pid` tunes it properly. A coordinate without stiffness (a rigid joint)
/// gets `kp = 4 M_ii / tau^2` (a closed-loop bandwidth of half the lag's corner), one without
/// chambers zero gains.
pub fn derive_joint_gains(
    model: &dyn RobotModel,
    q_start: &[f64],
) -> Result<JointPidSettings, SimError> {
    let nq = model.nq();
    let act = model
        .pressure_actuation()
        .map_err(SimError::model("deriving the joint gains"))?;
    let mut data = model.create_data();
    let m = softplan_model::algorithms::mass_matrix(model, &mut data, q_start).map_err(
        SimError::model("deriving the joint gains (mass matrix at the start)"),
    )?;
    let k_prs = act.pressure_to_torque();
    let (mut kp, mut ki, mut kd) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
    for i in 0..nq {
        let acting: Vec<f64> = act
            .chambers()
            .iter()
            .enumerate()
            .filter(|(c, _)| k_prs[(i, *c)].abs() > 0.0)
            .map(|(_, ch)| ch.tau_p)
            .collect();
        if acting.is_empty() {
            continue;
        }
        let tau = if acting.iter().all(|&t| t == acting[0]) {
            acting[0]
        } else {
            acting.iter().sum::<f64>() / acting.len() as f64
        };
        let stiffness = model.passive().map_or(0.0, |p| p.stiffness[i]);
        let inertia = m[(i, i)];
        let (p, ti) = if stiffness > 0.0 {
            let rho = tau * (stiffness / inertia).sqrt();
            let (a, ti) = if rho <= 2.5 {
                (1.0, 2.5 * tau)
            } else if rho <= 10.0 {
                (0.5, tau)
            } else {
                (4.0, 2.5 * tau)
            };
            (a * stiffness, ti)
        } else {
            (4.0 * inertia / (tau * tau), 2.5 * tau)
        };
        kp[i] = p;
        ki[i] = p / ti;
        // 0.4 kp, written so that it rounds like the decimal gains of the tuning table.
        kd[i] = 2.0 * p / 5.0;
    }
    Ok(JointPidSettings {
        kp,
        ki,
        kd,
        velocity_filter_hz: JointPidSettings::default().velocity_filter_hz,
    })
}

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
    pub fn effective_lag_scale(&self, kind: crate::valve::CommandKind, pressure_kp: f64) -> f64 {
        match (self.lag_scale, kind) {
            (Some(s), _) => s,
            (None, crate::valve::CommandKind::PressureCommand) => 1.0,
            (None, crate::valve::CommandKind::PwmDuty) => {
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

/// The gain of coordinate `i`: one value for all, one per coordinate, or zero when the vector is
/// empty (a [`JointPid`] built from unresolved settings; [`crate::Simulation`] resolves them
/// with [`JointPidSettings::resolved`] first).
fn gain(v: &[f64], i: usize) -> f64 {
    match v.len() {
        0 => 0.0,
        1 => v[0],
        _ => v[i],
    }
}

/// State of the joint PID (created once per run; no allocation per tick).
#[derive(Clone, Debug)]
pub struct JointPid {
    settings: JointPidSettings,
    dt: f64,
    alpha: f64,
    integral: Vec<f64>,
    integral_limit: Vec<f64>,
    q_prev: Vec<f64>,
    qd_est: Vec<f64>,
    sat_hi: Vec<bool>,
    sat_lo: Vec<bool>,
    tau: Vec<f64>,
    tau_req: Vec<f64>,
    tau_ach: Vec<f64>,
    p_unclamped: Vec<f64>,
    offset: Vec<f64>,
    first: bool,
}

impl JointPid {
    /// A joint PID at period `dt` \[s\] for `act` (the controller model's actuation), with its
    /// integrators preset to `integral0` [N m] (a bumpless start).
    pub fn new(
        settings: &JointPidSettings,
        act: &PressureActuation,
        nq: usize,
        dt: f64,
        integral0: &[f64],
    ) -> Self {
        let nc = act.num_chambers();
        let mut offset = vec![0.0; nc];
        act.allocate(&vec![0.0; nq], &mut offset);
        // The largest torque the chambers can produce on each coordinate (both directions).
        let k = act.pressure_to_torque();
        let integral_limit = (0..nq)
            .map(|i| {
                act.chambers()
                    .iter()
                    .enumerate()
                    .map(|(j, c)| k[(i, j)].abs() * (c.p_max - c.p_min))
                    .sum::<f64>()
            })
            .collect();
        let wc = std::f64::consts::TAU * settings.velocity_filter_hz;
        JointPid {
            settings: settings.clone(),
            dt,
            alpha: (wc * dt) / (1.0 + wc * dt),
            integral: integral0.to_vec(),
            integral_limit,
            q_prev: vec![0.0; nq],
            qd_est: vec![0.0; nq],
            sat_hi: vec![false; nq],
            sat_lo: vec![false; nq],
            tau: vec![0.0; nq],
            tau_req: vec![0.0; nq],
            tau_ach: vec![0.0; nq],
            p_unclamped: vec![0.0; nc],
            offset,
            first: true,
        }
    }

    /// The PID torque of the last update [N m].
    pub fn torque(&self) -> &[f64] {
        &self.tau
    }
    /// The filtered velocity estimate [rad/s].
    pub fn velocity_estimate(&self) -> &[f64] {
        &self.qd_est
    }

    /// One update: measured angles, reference `(q_ref, qd_ref)`, and the feedforward pressures
    /// (`None`: the allocation's bias). Writes the saturated reference pressures into `p_ref`.
    pub fn update(
        &mut self,
        act: &PressureActuation,
        q_meas: &[f64],
        q_ref: &[f64],
        qd_ref: &[f64],
        p_ff: Option<&[f64]>,
        p_ref: &mut [f64],
    ) {
        let nq = q_meas.len();
        let s = &self.settings;
        if self.first {
            self.q_prev.copy_from_slice(q_meas);
            self.first = false;
        }
        for i in 0..nq {
            let raw = (q_meas[i] - self.q_prev[i]) / self.dt;
            self.qd_est[i] += self.alpha * (raw - self.qd_est[i]);
            self.q_prev[i] = q_meas[i];
            let e = q_ref[i] - q_meas[i];
            let frozen = (self.sat_hi[i] && e > 0.0) || (self.sat_lo[i] && e < 0.0);
            if !frozen {
                let lim = self.integral_limit[i];
                self.integral[i] =
                    (self.integral[i] + gain(&s.ki, i) * e * self.dt).clamp(-lim, lim);
            }
            self.tau[i] = gain(&s.kp, i) * e
                + self.integral[i]
                + gain(&s.kd, i) * (qd_ref[i] - self.qd_est[i]);
        }
        act.allocate(&self.tau, &mut self.p_unclamped);
        for (j, c) in act.chambers().iter().enumerate() {
            let base = match p_ff {
                Some(ff) => ff[j] - self.offset[j],
                None => 0.0,
            };
            self.p_unclamped[j] += base;
            p_ref[j] = self.p_unclamped[j].clamp(c.p_min, c.p_max);
        }
        act.torque(&self.p_unclamped, &mut self.tau_req);
        act.torque(p_ref, &mut self.tau_ach);
        for i in 0..nq {
            let tol = 1e-9 * (1.0 + self.tau_req[i].abs());
            self.sat_hi[i] = self.tau_ach[i] < self.tau_req[i] - tol;
            self.sat_lo[i] = self.tau_ach[i] > self.tau_req[i] + tol;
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

/// What the outer (joint-level) controller sees at one joint tick: the measurements and the
/// resampled reference of this tick. Times are relative to the reference's start.
#[derive(Clone, Copy, Debug)]
pub struct TickInput<'a> {
    /// Joint tick index `j` (from 0).
    pub tick: usize,
    /// Time of the tick since the reference's start \[s\].
    pub t: f64,
    /// Joint-controller period \[s\].
    pub dt: f64,
    /// Measured joint angles (with the plant's joint noise) \[rad\].
    pub q_meas: &'a [f64],
    /// Measured chamber pressures (with the plant's pressure noise, drawn from a stream of its
    /// own so that controllers that ignore them see the same angle noise) \[Pa\].
    pub p_meas: &'a [f64],
    /// The reference angles at the tick \[rad\].
    pub q_ref: &'a [f64],
    /// The reference velocities at the tick \[rad/s\].
    pub qd_ref: &'a [f64],
    /// The planned-pressure feedforward at the tick (when enabled) \[Pa\].
    pub p_ff: Option<&'a [f64]>,
    /// The reference tip at the tick \[m\].
    pub tip_ref: [f64; 3],
}

/// Real-time figures of an outer controller that solves something at every tick (status as
/// data: a fallback is counted, not an error).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ControllerSummary {
    /// The controller's name (e.g. `mpc`).
    pub name: String,
    /// Ticks the controller ran.
    pub ticks: usize,
    /// Solves attempted.
    pub solves: usize,
    /// Solves that failed or ran over their budget, replaced by the shifted previous solution.
    pub fallbacks: usize,
    /// `fallbacks / solves`.
    pub fallback_fraction: f64,
    /// Median wall-clock time of a solve \[s\].
    pub solve_time_median_s: f64,
    /// 99th percentile of the solve times \[s\].
    pub solve_time_p99_s: f64,
    /// Largest solve time \[s\].
    pub solve_time_max_s: f64,
    /// Median number of iterations of a solve.
    pub iterations_median: f64,
    /// Largest number of iterations of a solve.
    pub iterations_max: usize,
}

/// The outer loop of the cascade: at every joint tick, the measured state and the reference in,
/// reference pressures for the pressure loop out. [`JointPidController`] (the paper's joint PID
/// with the planned-pressure feedforward) is the simulator's own; the closed-loop replanner of
/// `softplan-mpc` is another. The sim crate knows no planner: a controller that needs one is
/// built outside and passed to [`crate::Simulation::run_with`].
pub trait OuterController {
    /// One joint tick: write the reference pressures \[Pa\] (saturated at the chamber limits)
    /// into `p_ref`.
    fn tick(&mut self, input: &TickInput<'_>, p_ref: &mut [f64]) -> Result<(), SimError>;

    /// Real-time figures of the run so far (`None` for a controller that solves nothing).
    fn summary(&self) -> Option<ControllerSummary> {
        None
    }
}

/// The default outer loop: [`JointPid`] on the measured angles, plus the planned-pressure
/// feedforward of the reference when the settings enable it.
#[derive(Clone, Debug)]
pub struct JointPidController<'a> {
    act: &'a PressureActuation,
    pid: JointPid,
}

impl<'a> JointPidController<'a> {
    /// The joint PID of `settings` at period `dt` for `act`, integrators preset to `integral0`.
    pub fn new(
        settings: &JointPidSettings,
        act: &'a PressureActuation,
        dt: f64,
        integral0: &[f64],
    ) -> Self {
        let nq = act.pressure_to_torque().nrows();
        JointPidController {
            act,
            pid: JointPid::new(settings, act, nq, dt, integral0),
        }
    }
}

impl OuterController for JointPidController<'_> {
    fn tick(&mut self, input: &TickInput<'_>, p_ref: &mut [f64]) -> Result<(), SimError> {
        self.pid.update(
            self.act,
            input.q_meas,
            input.q_ref,
            input.qd_ref,
            input.p_ff,
            p_ref,
        );
        Ok(())
    }
}
