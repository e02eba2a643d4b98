//! The plant: the arm's rigid/soft-body dynamics (the paper's Eq. 1, through the model crate's
//! forward dynamics) coupled to the chamber pressure dynamics, integrated with a fixed step.
//!
//! State: `q`, `qd` (nq each) and the chamber pressures `p` (gauge, Pa). The [`Plant`] is the
//! immutable Model part; [`PlantData`] is its scratch (the model's [`Data`] and every buffer of
//! the step), created once, so that [`Plant::step`] does not allocate.
//!
//! This file holds the state, the energy, the plant and its scratch, and the sub-step dispatch
//! with the pieces every integrator shares; the integrator steps are `rk4.rs`, `euler.rs`
//! (semi-implicit and IMEX Euler) and `verlet.rs` (Verlet-IMEX, with its energy guard).

mod euler;
mod rk4;
mod verlet;

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use softplan_model::{Data, ModelError, PressureActuation, RobotModel, algorithms};

use crate::error::{SimError, actuation_of};
use crate::integrator::{IntegratorMethod, IntegratorSettings};
use crate::valve::PressureDynamics;

/// The state of the plant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantState {
    /// Joint angles \[rad\].
    pub q: Vec<f64>,
    /// Joint velocities [rad/s].
    pub qd: Vec<f64>,
    /// Chamber pressures, gauge \[Pa\].
    pub p: Vec<f64>,
}

/// Energy of the arm (without the chambers' gas): kinetic `1/2 qd^T M qd`, gravitational
/// `-sum m g . c` over every body, and spring `1/2 sum K (q - q_rest)^2` \[J\].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Energy {
    /// Kinetic energy \[J\].
    pub kinetic: f64,
    /// Gravitational potential energy (zero at the world origin's height) \[J\].
    pub gravity: f64,
    /// Elastic energy of the joint springs \[J\].
    pub spring: f64,
}

impl Energy {
    /// The sum \[J\].
    pub fn total(&self) -> f64 {
        self.kinetic + self.gravity + self.spring
    }
}

/// The plant: robot model (possibly perturbed from the controller's), pressure dynamics, and
/// integrator settings.
#[derive(Debug)]
pub struct Plant {
    model: Arc<dyn RobotModel>,
    pressure: Box<dyn PressureDynamics>,
    settings: IntegratorSettings,
    nq: usize,
    nc: usize,
}

/// Scratch of a [`Plant`] (create with [`Plant::create_data`]).
#[derive(Clone, Debug)]
pub struct PlantData {
    data: Data,
    tau: Vec<f64>,
    input: Vec<f64>,
    // RK4 stages: slopes of q, qd, p and the stage state.
    kq: [Vec<f64>; 4],
    kv: [Vec<f64>; 4],
    kp: [Vec<f64>; 4],
    sq: Vec<f64>,
    sv: Vec<f64>,
    sp: Vec<f64>,
    rhs: Vec<f64>,
    /// Passive spring and damping torques of the current stage.
    passive: Vec<f64>,
    /// Cholesky factor (row-major lower triangle) of `M + h D` (semi-implicit Euler) or of
    /// `M + h D + h^2 K` (IMEX Euler); RK4 uses the factor of `M` that the model's forward
    /// dynamics keeps in its `Data`.
    chol: Vec<f64>,
    chol_h: f64,
    chol_valid: bool,
    substep_count: u64,
    /// Verlet-IMEX: the acceleration at the end of the last sub-step (first-same-as-last) and the
    /// state it belongs to (a state changed between steps invalidates it).
    acc: Vec<f64>,
    end_q: Vec<f64>,
    end_qd: Vec<f64>,
    end_p: Vec<f64>,
    acc_valid: bool,
    /// Verlet-IMEX: the last two exact mass matrices (column-major) and the sub-step indices of
    /// their configurations; `M` in between is extrapolated linearly in time.
    m_old: Vec<f64>,
    m_new: Vec<f64>,
    m_old_at: u64,
    m_new_at: u64,
    m_count: u8,
    m_work: Vec<f64>,
    /// Energy guard: the energy after the last sub-step \[J\] and the state at its start.
    guard_energy: f64,
    guard_q: Vec<f64>,
    guard_qd: Vec<f64>,
    guard_p: Vec<f64>,
    /// Energy guard: sub-steps at which the velocities were scaled down.
    pub energy_guard_activations: u64,
    /// Mass-matrix evaluations (full forward dynamics) so far.
    pub mass_matrix_evaluations: u64,
    /// Bias-only evaluations so far.
    pub bias_evaluations: u64,
}

impl PlantData {
    /// The model scratch (e.g. for forward kinematics between steps). It also holds the mass-matrix
    /// factorization that RK4 reuses between sub-steps: a `forward_dynamics` call on it between two
    /// steps replaces that factor.
    pub fn model_data(&mut self) -> &mut Data {
        &mut self.data
    }
}

impl Plant {
    /// A plant from a pressure-actuated robot model, its pressure dynamics, and integrator
    /// settings.
    pub fn new(
        model: Arc<dyn RobotModel>,
        pressure: Box<dyn PressureDynamics>,
        settings: IntegratorSettings,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        let act = actuation_of(model.as_ref(), "building the plant")?;
        let nq = model.nq();
        let nc = act.num_chambers();
        if pressure.num_chambers() != nc {
            return Err(SimError::DimensionMismatch {
                what: "pressure model chambers".into(),
                expected: nc,
                got: pressure.num_chambers(),
            });
        }
        Ok(Plant {
            model,
            pressure,
            settings,
            nq,
            nc,
        })
    }

    /// The plant's robot model.
    pub fn model(&self) -> &Arc<dyn RobotModel> {
        &self.model
    }
    /// The plant's pressure actuation.
    pub fn actuation(&self) -> &PressureActuation {
        // Checked in `new`.
        match self.model.actuation() {
            Some(a) => a,
            None => unreachable!("Plant::new checks the actuation"),
        }
    }
    /// The pressure dynamics.
    pub fn pressure_dynamics(&self) -> &dyn PressureDynamics {
        self.pressure.as_ref()
    }
    /// The integrator settings.
    pub fn integrator(&self) -> &IntegratorSettings {
        &self.settings
    }
    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// Number of chambers.
    pub fn num_chambers(&self) -> usize {
        self.nc
    }

    /// Fresh scratch.
    pub fn create_data(&self) -> PlantData {
        let (n, c) = (self.nq, self.nc);
        let z = |k: usize| vec![0.0; k];
        PlantData {
            data: self.model.create_data(),
            tau: z(n),
            input: z(c),
            kq: [z(n), z(n), z(n), z(n)],
            kv: [z(n), z(n), z(n), z(n)],
            kp: [z(c), z(c), z(c), z(c)],
            sq: z(n),
            sv: z(n),
            sp: z(c),
            rhs: z(n),
            passive: z(n),
            chol: z(n * n),
            chol_h: 0.0,
            chol_valid: false,
            substep_count: 0,
            acc: z(n),
            end_q: z(n),
            end_qd: z(n),
            end_p: z(c),
            acc_valid: false,
            m_old: z(n * n),
            m_new: z(n * n),
            m_old_at: 0,
            m_new_at: 0,
            m_count: 0,
            m_work: z(n * n),
            guard_energy: 0.0,
            guard_q: z(n),
            guard_qd: z(n),
            guard_p: z(c),
            energy_guard_activations: 0,
            mass_matrix_evaluations: 0,
            bias_evaluations: 0,
        }
    }

    /// A state at rest at `q`, with the pressures that hold it statically in this plant
    /// (`K_prs p = K q + G(q)` through the plant's allocation, clamped to the limits).
    pub fn rest_state(&self, data: &mut PlantData, q: &[f64]) -> Result<PlantState, SimError> {
        let p = self.static_pressures(data, q)?;
        Ok(PlantState {
            q: q.to_vec(),
            qd: vec![0.0; self.nq],
            p,
        })
    }

    /// The pressures that hold `q` at rest in this plant, clamped to the chamber limits \[Pa\].
    pub fn static_pressures(&self, data: &mut PlantData, q: &[f64]) -> Result<Vec<f64>, SimError> {
        let mut p = algorithms::static_pressures(self.model.as_ref(), &mut data.data, q)
            .map_err(SimError::model("computing the plant's static pressures"))?
            .as_slice()
            .to_vec();
        let act = self.actuation();
        for (x, c) in p.iter_mut().zip(act.chambers()) {
            *x = x.clamp(c.p_min, c.p_max);
        }
        Ok(p)
    }

    /// The arm's energy at `state` (see [`Energy`]).
    pub fn energy(&self, data: &mut PlantData, state: &PlantState) -> Result<Energy, ModelError> {
        let m = self.model.as_ref();
        let mm = algorithms::mass_matrix(m, &mut data.data, &state.q)?;
        let mut kinetic = 0.0;
        for i in 0..self.nq {
            for j in 0..self.nq {
                kinetic += 0.5 * state.qd[i] * mm[(i, j)] * state.qd[j];
            }
        }
        algorithms::forward_kinematics(m, &mut data.data, &state.q)?;
        let g = m.chain().gravity();
        let mut gravity = 0.0;
        for ((r, o), fr) in algorithms::frame_poses(&data.data).zip(m.chain().frames()) {
            let b = &fr.body;
            if b.mass == 0.0 {
                continue;
            }
            let c = r * nalgebra::Vector3::from(b.com) + o;
            gravity -= b.mass * (g[0] * c[0] + g[1] * c[1] + g[2] * c[2]);
        }
        let spring = m.passive().map_or(0.0, |p| p.spring_energy(&state.q));
        Ok(Energy {
            kinetic,
            gravity,
            spring,
        })
    }

    /// Advance `state` by `dt` (one controller period, split into the configured sub-steps) with
    /// the per-chamber valve `command` held (its meaning: [`PressureDynamics::command_kind`]). `t`
    /// is the time at the start of the step (it sets the PWM phase). A non-finite value in an
    /// integrator stage stops the step with [`ModelError::NonFinite`] (`what` is `q`, `qd` or
    /// `p`).
    pub fn step(
        &self,
        d: &mut PlantData,
        state: &mut PlantState,
        command: &[f64],
        t: f64,
        dt: f64,
    ) -> Result<(), ModelError> {
        let n_sub = self.settings.substeps;
        let h = dt / f64::from(n_sub);
        for s in 0..n_sub {
            let ts = t + f64::from(s) * h;
            for i in 0..self.nc {
                d.input[i] = self.pressure.valve_input(i, command[i], ts, h);
            }
            let fresh = d
                .substep_count
                .is_multiple_of(u64::from(self.settings.mass_matrix_interval))
                || !d.chol_valid;
            match self.settings.method {
                IntegratorMethod::Rk4 => self.rk4_substep(d, state, h, fresh)?,
                IntegratorMethod::SemiImplicitEuler => {
                    self.semi_implicit_substep(d, state, h, fresh)?
                }
                IntegratorMethod::ImexEuler => self.imex_substep(d, state, h, fresh)?,
                IntegratorMethod::ImexVerlet => self.verlet_substep(d, state, h, false)?,
                IntegratorMethod::ImexVerletGuarded => self.verlet_substep(d, state, h, true)?,
            }
            d.substep_count += 1;
        }
        Ok(())
    }

    /// `tau = K_prs p` into `d.tau`.
    fn actuation_torque(&self, d: &mut PlantData, p: &[f64]) {
        self.actuation().torque(p, &mut d.tau);
    }

    /// `out = tau_act - (C qd + G + K (q - q_rest) + D qd)` at `(q, qd)` from a bias-only pass
    /// (the model's nonlinear effects and passive torques).
    fn bias_residual(
        &self,
        d: &mut PlantData,
        q: &[f64],
        qd: &[f64],
        out: &mut [f64],
    ) -> Result<(), ModelError> {
        let m = self.model.as_ref();
        algorithms::bias(m, &mut d.data, q, qd)?;
        d.bias_evaluations += 1;
        match m.passive() {
            Some(p) => p.torque(q, qd, &mut d.passive),
            None => d.passive.fill(0.0),
        }
        for i in 0..self.nq {
            out[i] = d.tau[i] - (d.data.nle[i] + d.passive[i]);
        }
        Ok(())
    }

    /// The chambers' linearly implicit step at the old `(q, qd)`:
    /// `p' = p + h f / (1 - theta h min(df/dp, 0))` (`theta` 1: Euler, 0.5: trapezoidal). Only
    /// the damping direction of `df/dp` is implicit (a positive slope would make the denominator
    /// vanish).
    fn implicit_pressure_step(&self, input: &[f64], state: &mut PlantState, h: f64, theta: f64) {
        for i in 0..self.nc {
            let (p, u) = (state.p[i], input[i]);
            let f = self.pressure.rate(i, p, u, &state.q, &state.qd);
            let df = self.pressure.rate_derivative(i, p, u, &state.q, &state.qd);
            state.p[i] = p + h * f / (1.0 - theta * h * df.min(0.0));
        }
    }
}

/// The state a sub-step starts from is finite (pressures, angles, velocities).
fn finite_state(state: &PlantState) -> Result<(), ModelError> {
    finite("p", &state.p)?;
    finite("q", &state.q)?;
    finite("qd", &state.qd)
}

/// A non-finite stage value stops the step with [`ModelError::NonFinite`] naming it (before it
/// reaches the dynamics, where it would surface as a failed factorization).
fn finite(what: &'static str, v: &[f64]) -> Result<(), ModelError> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(ModelError::NonFinite {
            what,
            index,
            value: v[index],
        }),
    }
}
