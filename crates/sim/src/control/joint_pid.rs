//! The joint-angle PID of the cascade (200 Hz): its gains, derived from the robot when not given,
//! its state, and the default outer controller built on it. Anti-windup: conditional
//! integration (a coordinate's integrator is frozen while its torque saturates the chambers and
//! the error would drive it further).

use serde::{Deserialize, Serialize};
use softplan_model::{PressureActuation, RobotModel};

use super::{OuterController, TickInput};
use crate::error::{SimError, actuation_of};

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
/// joints). For a new robot it is a starting point; `cargo run --release -p softplan-tools
/// --bin tune_joint_pid` tunes it properly. A coordinate without stiffness (a rigid joint)
/// gets `kp = 4 M_ii / tau^2` (a closed-loop bandwidth of half the lag's corner), one without
/// chambers zero gains.
pub fn derive_joint_gains(
    model: &dyn RobotModel,
    q_start: &[f64],
) -> Result<JointPidSettings, SimError> {
    let nq = model.nq();
    let act = actuation_of(model, "deriving the joint gains")?;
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
