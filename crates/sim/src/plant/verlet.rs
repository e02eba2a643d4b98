//! The Verlet-IMEX sub-step (`IntegratorMethod::ImexVerlet`): kick-drift-kick with the
//! chambers' trapezoidal step, the mass matrix extrapolated between exact evaluations, and the
//! energy guard of `IntegratorMethod::ImexVerletGuarded`.

use softplan_model::{ModelError, algorithms};

use super::{Plant, PlantData, PlantState, finite, finite_state};

impl Plant {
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

    /// The energy guard of `IntegratorMethod::ImexVerletGuarded`, after a sub-step from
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

    /// One Verlet-IMEX sub-step (see `IntegratorMethod::ImexVerlet` and
    /// `IntegratorMethod::ImexVerletGuarded`).
    pub(super) fn verlet_substep(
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
