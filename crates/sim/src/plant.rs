//! The plant: the arm's rigid/soft-body dynamics (the paper's Eq. 1, through the model crate's
//! forward dynamics) coupled to the chamber pressure dynamics, integrated with a fixed step.
//!
//! State: `q`, `qd` (nq each) and the chamber pressures `p` (gauge, Pa). The [`Plant`] is the
//! immutable Model part; [`PlantData`] is its scratch (the model's [`Data`] and every buffer of
//! the step), created once, so that [`Plant::step`] does not allocate.

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use softplan_model::{Data, ModelError, PressureActuation, RobotModel, algorithms};

use crate::error::SimError;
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
        let act = model
            .pressure_actuation()
            .map_err(SimError::model("building the plant"))?;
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

    /// Accelerations at `(q, qd)` with actuation `d.tau` into `qdd`. With `fresh`, the full
    /// forward dynamics (and, when the mass matrix is held between sub-steps, its factorization);
    /// otherwise the bias only, solved with the held factor of `M`.
    fn accelerations(
        &self,
        d: &mut PlantData,
        q: &[f64],
        qd: &[f64],
        fresh: bool,
        qdd: &mut [f64],
    ) -> Result<(), ModelError> {
        let m = self.model.as_ref();
        if fresh || !d.chol_valid {
            // Forward dynamics keeps the factor of M in the model's Data for the held steps.
            let a = algorithms::forward_dynamics(m, &mut d.data, q, qd, &d.tau)?;
            qdd.copy_from_slice(a.as_slice());
            d.mass_matrix_evaluations += 1;
            d.chol_valid = true;
            d.chol_h = 0.0;
        } else {
            self.bias_residual(d, q, qd, qdd)?;
            algorithms::solve_mass(&d.data, qdd)?;
        }
        Ok(())
    }

    fn rk4_substep(
        &self,
        d: &mut PlantData,
        state: &mut PlantState,
        h: f64,
        fresh: bool,
    ) -> Result<(), ModelError> {
        let (nq, nc) = (self.nq, self.nc);
        let coeff = [0.0, 0.5 * h, 0.5 * h, h];
        for stage in 0..4 {
            // Stage state.
            for i in 0..nq {
                if stage == 0 {
                    d.sq[i] = state.q[i];
                    d.sv[i] = state.qd[i];
                } else {
                    d.sq[i] = state.q[i] + coeff[stage] * d.kq[stage - 1][i];
                    d.sv[i] = state.qd[i] + coeff[stage] * d.kv[stage - 1][i];
                }
            }
            for i in 0..nc {
                d.sp[i] = if stage == 0 {
                    state.p[i]
                } else {
                    state.p[i] + coeff[stage] * d.kp[stage - 1][i]
                };
            }
            finite("p", &d.sp)?;
            finite("q", &d.sq)?;
            finite("qd", &d.sv)?;
            let sp = std::mem::take(&mut d.sp);
            self.actuation_torque(d, &sp);
            let (sq, sv) = (std::mem::take(&mut d.sq), std::mem::take(&mut d.sv));
            let mut kv = std::mem::take(&mut d.kv[stage]);
            let held = self.settings.mass_matrix_interval > 1;
            let res = self.accelerations(d, &sq, &sv, fresh && (stage == 0 || !held), &mut kv);
            d.kv[stage] = kv;
            res?;
            d.kq[stage].copy_from_slice(&sv);
            for i in 0..nc {
                d.kp[stage][i] = self.pressure.rate(i, sp[i], d.input[i], &sq, &sv);
            }
            d.sp = sp;
            d.sq = sq;
            d.sv = sv;
        }
        let w = h / 6.0;
        for i in 0..nq {
            state.q[i] += w * (d.kq[0][i] + 2.0 * d.kq[1][i] + 2.0 * d.kq[2][i] + d.kq[3][i]);
            state.qd[i] += w * (d.kv[0][i] + 2.0 * d.kv[1][i] + 2.0 * d.kv[2][i] + d.kv[3][i]);
        }
        for i in 0..nc {
            state.p[i] += w * (d.kp[0][i] + 2.0 * d.kp[1][i] + 2.0 * d.kp[2][i] + d.kp[3][i]);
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

    /// Forward dynamics at `state` with the torques `d.tau` (`M` and `qdd` into `d.data`), then
    /// `M + h D + k h^2 K` (`k` 0 or 1) factorized in place into `d.chol` and held for the
    /// sub-step `h`. `M` is exactly symmetric, so its storage order does not matter.
    fn refresh_factor(
        &self,
        d: &mut PlantData,
        state: &PlantState,
        h: f64,
        k: f64,
    ) -> Result<(), ModelError> {
        let (nq, m) = (self.nq, self.model.as_ref());
        algorithms::forward_dynamics(m, &mut d.data, &state.q, &state.qd, &d.tau)?;
        d.mass_matrix_evaluations += 1;
        d.chol.copy_from_slice(d.data.mass_matrix.as_slice());
        if let Some(pe) = m.passive() {
            for j in 0..nq {
                d.chol[j * nq + j] += h * pe.damping[j] + k * h * h * pe.stiffness[j];
            }
        }
        d.chol_valid = false;
        softplan_dense::cholesky_in_place(&mut d.chol, nq)?;
        d.chol_valid = true;
        d.chol_h = h;
        Ok(())
    }

    /// Semi-implicit update: `qd += dv`, then `q += h qd`.
    fn advance(state: &mut PlantState, dv: &[f64], h: f64) {
        for ((q, qd), dv) in state.q.iter_mut().zip(state.qd.iter_mut()).zip(dv) {
            *qd += dv;
            *q += h * *qd;
        }
    }

    fn semi_implicit_substep(
        &self,
        d: &mut PlantData,
        state: &mut PlantState,
        h: f64,
        fresh: bool,
    ) -> Result<(), ModelError> {
        let nq = self.nq;
        finite_state(state)?;
        self.actuation_torque(d, &state.p);
        if fresh || !d.chol_valid || d.chol_h != h {
            // Full forward dynamics gives M and qdd_explicit with M qdd = tau - h(q, qd); M + h D
            // is factorized.
            self.refresh_factor(d, state, h, 0.0)?;
            let (mm, a) = (&d.data.mass_matrix, &d.data.qdd);
            for i in 0..nq {
                d.rhs[i] = h * (0..nq).map(|j| mm[(i, j)] * a[j]).sum::<f64>();
            }
        } else {
            let mut rhs = std::mem::take(&mut d.rhs);
            let res = self.bias_residual(d, &state.q, &state.qd, &mut rhs);
            for r in rhs.iter_mut() {
                *r *= h;
            }
            d.rhs = rhs;
            res?;
        }
        // Pressures first, at the old (q, qd).
        self.implicit_pressure_step(&d.input, state, h, 1.0);
        softplan_dense::cholesky_solve(&d.chol, nq, &mut d.rhs);
        Self::advance(state, &d.rhs, h);
        Ok(())
    }
    /// One IMEX Euler sub-step (see [`IntegratorMethod::ImexEuler`]).
    fn imex_substep(
        &self,
        d: &mut PlantData,
        state: &mut PlantState,
        h: f64,
        fresh: bool,
    ) -> Result<(), ModelError> {
        let nq = self.nq;
        let m = self.model.as_ref();
        finite_state(state)?;
        // Chambers: linearly implicit Euler at the old (q, qd).
        self.implicit_pressure_step(&d.input, state, h, 1.0);
        finite("p", &state.p)?;
        self.actuation().torque(&state.p, &mut d.tau);
        let passive = m.passive();
        if fresh || !d.chol_valid || d.chol_h != h {
            // One pass gives the nonlinear effects and M(q); M + h D + h^2 K is factorized once
            // and held with M until the next refresh.
            self.refresh_factor(d, state, h, 1.0)?;
        } else {
            algorithms::bias(m, &mut d.data, &state.q, &state.qd)?;
            d.bias_evaluations += 1;
        }
        let nle = &d.data.nle;
        for i in 0..nq {
            let linear = match passive {
                Some(pe) => {
                    pe.stiffness[i] * (state.q[i] - pe.rest[i])
                        + (pe.damping[i] + h * pe.stiffness[i]) * state.qd[i]
                }
                None => 0.0,
            };
            d.rhs[i] = h * (d.tau[i] - nle[i] - linear);
        }
        softplan_dense::cholesky_solve(&d.chol, nq, &mut d.rhs);
        Self::advance(state, &d.rhs, h);
        Ok(())
    }
    /// Record the exact mass matrix of `d.data` as the one at sub-step index `at`.
    fn push_mass_matrix(d: &mut PlantData, at: u64) {
        std::mem::swap(&mut d.m_old, &mut d.m_new);
        d.m_old_at = d.m_new_at;
        d.m_new.copy_from_slice(d.data.mass_matrix.as_slice());
        d.m_new_at = at;
        d.m_count = (d.m_count + 1).min(2);
        d.mass_matrix_evaluations += 1;
    }

    /// `M` at sub-step index `at` into `d.m_work`: linear extrapolation in time from the last two
    /// exact ones (the last one alone until there are two).
    fn mass_matrix_at(d: &mut PlantData, at: u64) {
        if d.m_count < 2 || d.m_new_at == d.m_old_at {
            d.m_work.copy_from_slice(&d.m_new);
            return;
        }
        let s = (at as f64 - d.m_new_at as f64) / (d.m_new_at as f64 - d.m_old_at as f64);
        for ((w, a), b) in d.m_work.iter_mut().zip(&d.m_old).zip(&d.m_new) {
            *w = b + s * (b - a);
        }
    }

    /// The energy guard of [`IntegratorMethod::ImexVerletGuarded`], after a sub-step from
    /// `(d.guard_q, d.guard_qd, d.guard_p)` to `state` whose last model pass (bias or forward
    /// dynamics, at the new `q`) is in `d.data`: the exact energy at the new state from one O(n)
    /// sweep over that pass's kinematics, and the new velocities scaled down where it grew by more
    /// than the work put in.
    fn energy_guard(
        &self,
        d: &mut PlantData,
        state: &mut PlantState,
        h: f64,
    ) -> Result<(), ModelError> {
        let nq = self.nq;
        let passive = self.model.passive();
        // Work of the chamber torques (trapezoidal pressures) and of the damping (midpoint
        // velocities) over the sub-step.
        for i in 0..self.nc {
            d.sp[i] = 0.5 * (d.guard_p[i] + state.p[i]);
        }
        let sp = std::mem::take(&mut d.sp);
        self.actuation().torque(&sp, &mut d.passive);
        d.sp = sp;
        let mut work = 0.0;
        for i in 0..nq {
            work += (state.q[i] - d.guard_q[i]) * d.passive[i];
            if let Some(pe) = passive {
                let v = 0.5 * (d.guard_qd[i] + state.qd[i]);
                work -= h * pe.damping[i] * v * v;
            }
        }
        let bound = d.guard_energy + work;
        let (kinetic, potential) = self.energy_from_pass(d, state)?;
        if potential + kinetic > bound {
            let s = if kinetic > 0.0 && bound > potential {
                ((bound - potential) / kinetic).sqrt()
            } else {
                0.0
            };
            for v in state.qd.iter_mut() {
                *v *= s;
            }
            d.energy_guard_activations += 1;
            d.guard_energy = potential + s * s * kinetic;
        } else {
            d.guard_energy = potential + kinetic;
        }
        Ok(())
    }

    /// Kinetic and potential (gravity + springs) energy at `state` \[J\], from the configuration of
    /// the last model pass on `d.data` (which must have been at `state.q`): one O(n) sweep, no
    /// mass matrix.
    fn energy_from_pass(
        &self,
        d: &PlantData,
        state: &PlantState,
    ) -> Result<(f64, f64), ModelError> {
        let m = self.model.as_ref();
        let e = algorithms::energy_at_last_configuration(m, &d.data, &state.qd)?;
        let spring = m.passive().map_or(0.0, |p| p.spring_energy(&state.q));
        Ok((e.kinetic, e.gravity + spring))
    }

    /// One Verlet-IMEX sub-step (see [`IntegratorMethod::ImexVerlet`] and
    /// [`IntegratorMethod::ImexVerletGuarded`]).
    fn verlet_substep(
        &self,
        d: &mut PlantData,
        state: &mut PlantState,
        h: f64,
        guard: bool,
    ) -> Result<(), ModelError> {
        let nq = self.nq;
        let m = self.model.as_ref();
        finite_state(state)?;
        let at = d.substep_count;
        let same = d.acc_valid && state.q == d.end_q && state.qd == d.end_qd && state.p == d.end_p;
        if !same {
            // A fresh start (or a state set from outside): the acceleration at the start.
            self.actuation().torque(&state.p, &mut d.tau);
            let a = algorithms::forward_dynamics(m, &mut d.data, &state.q, &state.qd, &d.tau)?;
            d.acc.copy_from_slice(a.as_slice());
            d.m_count = 0;
            Self::push_mass_matrix(d, at);
            if guard {
                let (kinetic, potential) = self.energy_from_pass(d, state)?;
                d.guard_energy = kinetic + potential;
            }
        }
        if guard {
            d.guard_q.copy_from_slice(&state.q);
            d.guard_qd.copy_from_slice(&state.qd);
            d.guard_p.copy_from_slice(&state.p);
        }
        // Chambers: linearly implicit trapezoidal rule at the old (q, qd).
        self.implicit_pressure_step(&d.input, state, h, 0.5);
        finite("p", &state.p)?;
        // Kick and drift; the velocity predicted to the end of the step for the nonlinear effects.
        for i in 0..nq {
            let v = state.qd[i];
            d.sv[i] = v + 0.5 * h * d.acc[i];
            d.kq[0][i] = v + h * d.acc[i];
            state.q[i] += h * d.sv[i];
        }
        finite("q", &state.q)?;
        self.actuation().torque(&state.p, &mut d.tau);
        let fresh = (at + 1).is_multiple_of(u64::from(self.settings.mass_matrix_interval));
        let vpred = std::mem::take(&mut d.kq[0]);
        let res = if fresh {
            algorithms::forward_dynamics(m, &mut d.data, &state.q, &vpred, &d.tau).map(|_| ())
        } else {
            d.bias_evaluations += 1;
            algorithms::bias(m, &mut d.data, &state.q, &vpred).map(|_| ())
        };
        d.kq[0] = vpred;
        res?;
        if fresh {
            Self::push_mass_matrix(d, at + 1);
        }
        Self::mass_matrix_at(d, at + 1);
        // Second half kick, damping implicit (trapezoidal over the step):
        // (M + h/2 D) qd' = M v_half + h/2 (tau - nle - K (q' - q_rest)).
        let passive = m.passive();
        for i in 0..nq {
            let mut r = 0.0;
            for j in 0..nq {
                r += d.m_work[j * nq + i] * d.sv[j];
            }
            let spring = passive.map_or(0.0, |pe| pe.stiffness[i] * (state.q[i] - pe.rest[i]));
            d.rhs[i] = r + 0.5 * h * (d.tau[i] - d.data.nle[i] - spring);
        }
        d.chol.copy_from_slice(&d.m_work);
        if let Some(pe) = passive {
            for j in 0..nq {
                d.chol[j * nq + j] += 0.5 * h * pe.damping[j];
            }
        }
        softplan_dense::cholesky_in_place(&mut d.chol, nq)?;
        softplan_dense::cholesky_solve(&d.chol, nq, &mut d.rhs);
        for i in 0..nq {
            state.qd[i] = d.rhs[i];
            d.acc[i] = (d.rhs[i] - d.sv[i]) * (2.0 / h);
        }
        finite("qd", &state.qd)?;
        if guard {
            self.energy_guard(d, state, h)?;
        }
        d.end_q.copy_from_slice(&state.q);
        d.end_qd.copy_from_slice(&state.qd);
        d.end_p.copy_from_slice(&state.p);
        d.acc_valid = true;
        Ok(())
    }
}

/// A non-finite stage value stops the step with [`ModelError::NonFinite`] naming it (before it
/// reaches the dynamics, where it would surface as a failed factorization).
/// The state a sub-step starts from is finite (pressures, angles, velocities).
fn finite_state(state: &PlantState) -> Result<(), ModelError> {
    finite("p", &state.p)?;
    finite("q", &state.q)?;
    finite("qd", &state.qd)
}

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
