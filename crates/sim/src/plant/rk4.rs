//! The classical Runge-Kutta sub-step (`IntegratorMethod::Rk4`) over `(q, qd, p)`, with the
//! mass matrix held between sub-steps when `mass_matrix_interval > 1`.

use softplan_model::{ModelError, algorithms};

use super::{Plant, PlantData, PlantState, finite};

impl Plant {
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

    /// One RK4 sub-step.
    pub(super) fn rk4_substep(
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
}
