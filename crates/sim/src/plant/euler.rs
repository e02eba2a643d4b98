//! The Euler sub-steps: semi-implicit Euler (`IntegratorMethod::SemiImplicitEuler`, `M + h D`
//! factorized) and IMEX Euler (`IntegratorMethod::ImexEuler`, `M + h D + h^2 K`), which share one
//! refresh of the factor and one update of `(q, qd)`.

use softplan_model::{ModelError, algorithms};

use super::{Plant, PlantData, PlantState, finite, finite_state};

impl Plant {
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

    /// One semi-implicit Euler sub-step (see `IntegratorMethod::SemiImplicitEuler`).
    pub(super) fn semi_implicit_substep(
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
    /// One IMEX Euler sub-step (see `IntegratorMethod::ImexEuler`).
    pub(super) fn imex_substep(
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
}
