//! Globalization: the ℓ1 exact-penalty merit `φ(x) = f(x) + ν (Σ max(0, gᵢ) + Σ |hⱼ|)`, its
//! penalty update, and the backtracking line search with a second-order correction.

use softplan_dense::{dot, inf_norm, mat_vec};

use super::kkt::Kkt;
use super::qp::QpResult;
use super::qp_set::{QP_TOL, Subproblems};
use super::state::{SqpState, Stop};
use crate::eval::Evaluator;
use crate::{HessianMode, Status};

/// The merit function at `x` along the QP step.
pub(super) struct Merit {
    /// `φ(x)`.
    phi0: f64,
    /// The directional derivative used in the Armijo test (negative).
    dphi: f64,
}

/// ℓ1 constraint violation `Σ max(0, gᵢ) + Σ |hⱼ|`.
pub(super) fn l1_violation(g: &[f64], h: &[f64]) -> f64 {
    g.iter().map(|v| v.max(0.0)).sum::<f64>() + h.iter().map(|v| v.abs()).sum::<f64>()
}

impl SqpState {
    /// Raises the penalty `ν` above the multipliers and so that the QP step is a descent
    /// direction of the merit (Nocedal & Wright, 18.36), or with `relax` (a regular, not an
    /// elastic, QP step) lowers a `ν` above that halfway toward it; returns the merit at `x`.
    pub(super) fn update_penalty(&mut self, relax: bool) -> Merit {
        mat_vec(&self.qp_hessian, &self.step, &mut self.scratch.b_step);
        let dbd = dot(&self.step, &self.scratch.b_step);
        let gd = dot(&self.grad, &self.step);
        let c1 = l1_violation(&self.g, &self.h);
        let lam_max = inf_norm(&self.lam_qp).max(inf_norm(&self.mu_qp));
        let mut nu_req = lam_max * 1.1;
        let dec = c1 - self.lin_viol;
        if dec > 1e-14 * (1.0 + c1) {
            nu_req = nu_req.max((gd + 0.5 * dbd) / (0.5 * dec));
        }
        if self.penalty < nu_req {
            self.penalty = nu_req.max(1.5 * self.penalty).max(1e-8);
        } else if relax {
            // Powell's rule: a penalty far above what the step needs is relaxed halfway toward
            // it. A stale large `nu` weighs the constraints' curvature so heavily that the line
            // search cuts every step to a sliver (the Maratos effect magnified): on a circle
            // constraint scaled by 1e3 the monotone penalty never left the start in 200
            // iterations. Not in elastic mode, where the slacks' multipliers are the elastic
            // penalty and a shrinking merit would hide the stall that proves infeasibility.
            self.penalty = (0.5 * (self.penalty + nu_req)).max(nu_req).max(1e-8);
        }
        let phi0 = self.f + self.penalty * c1;
        let mut dphi = gd - self.penalty * dec;
        if dphi >= 0.0 {
            dphi = -dbd.max(1e-16);
        }
        Merit { phi0, dphi }
    }

    /// Backtracking (safeguarded quadratic interpolation) on the merit from `x` along the
    /// step, trying a second-order correction when the full step is rejected. On acceptance
    /// the trial point holds the new point and the step's ∞-norm is returned; `None` if the
    /// step fell below `min_step`.
    pub(super) fn line_search(
        &mut self,
        ev: &mut Evaluator<'_, '_>,
        qps: &mut Subproblems,
        merit: &Merit,
        elastic: bool,
        it: usize,
    ) -> Result<Option<f64>, Stop> {
        let (n, mi, me) = (self.n, self.mi, self.me);
        let (phi0, dphi) = (merit.phi0, merit.dphi);
        let dn = inf_norm(&self.step);
        let mut alpha = 1.0;
        let mut tried_soc = false;
        while alpha >= self.settings.min_step {
            for j in 0..n {
                self.x_trial[j] = (self.x[j] + alpha * self.step[j]).clamp(self.lb[j], self.ub[j]);
            }
            let ft = ev
                .eval(&self.x_trial, &mut self.g_trial, &mut self.h_trial)
                .map_err(|a| self.abort(a, it))?;
            let phit = ft + self.penalty * l1_violation(&self.g_trial, &self.h_trial);
            if phit <= phi0 + self.settings.armijo * alpha * dphi {
                self.f = ft;
                return Ok(Some(alpha * dn));
            }
            if alpha == 1.0
                && !tried_soc
                && self.settings.second_order_correction
                && !elastic
                && mi + me > 0
            {
                tried_soc = true;
                if let Some(step_norm) = self.second_order_correction(ev, qps, merit, it)? {
                    return Ok(Some(step_norm));
                }
            }
            // backtrack (safeguarded quadratic interpolation)
            let denom = 2.0 * (phit - phi0 - alpha * dphi);
            let a_new = if denom > 0.0 {
                -dphi * alpha * alpha / denom
            } else {
                0.5 * alpha
            };
            alpha = a_new.clamp(0.1 * alpha, 0.5 * alpha);
        }
        Ok(None)
    }

    /// The Maratos-effect fix after a rejected full step: the same QP with the constraint
    /// constants `c(x+d) − ∂c(x) d` (only `b` changes), its step tried once. Returns the
    /// corrected step's ∞-norm if the merit accepts it.
    fn second_order_correction(
        &mut self,
        ev: &mut Evaluator<'_, '_>,
        qps: &mut Subproblems,
        merit: &Merit,
        it: usize,
    ) -> Result<Option<f64>, Stop> {
        let n = self.n;
        // constants c(x+d) - J d; only b changes in the QP
        for i in 0..self.mi {
            self.g_trial[i] -= dot(&self.jg[i * n..(i + 1) * n], &self.step);
        }
        for i in 0..self.me {
            self.h_trial[i] -= dot(&self.jh[i * n..(i + 1) * n], &self.step);
        }
        let d: &[f64] = match qps.dense.as_mut() {
            Some(ds) if qps.last_dense => {
                if !self.dense_correction(ds)? {
                    return Ok(None);
                }
                ds.step()
            }
            _ => {
                let qp = &mut qps.qp;
                qp.set_constants(&self.g_trial, &self.h_trial);
                if !matches!(qp.solve(QP_TOL)?, QpResult::Solved) {
                    return Ok(None);
                }
                &qp.d
            }
        };
        let dn = inf_norm(d);
        for j in 0..n {
            self.x_trial[j] = (self.x[j] + d[j]).clamp(self.lb[j], self.ub[j]);
        }
        let fs = ev
            .eval(&self.x_trial, &mut self.g_trial, &mut self.h_trial)
            .map_err(|a| self.abort(a, it))?;
        let phis = fs + self.penalty * l1_violation(&self.g_trial, &self.h_trial);
        if phis <= merit.phi0 + self.settings.armijo * merit.dphi {
            self.f = fs;
            return Ok(Some(dn));
        }
        Ok(None)
    }

    /// The line search found no acceptable step: reset a BFGS model (twice at most in a row)
    /// and retry, else end the solve (converged if the KKT conditions nearly hold).
    pub(super) fn line_search_failed(&mut self, kkt: &Kkt, elastic: bool, it: usize) -> Stop {
        if self.resets < 2 && self.settings.hessian == HessianMode::Bfgs {
            self.resets += 1;
            self.reset_hessian();
            return Stop::Retry;
        }
        self.take_qp_multipliers();
        if kkt.ok(100.0, &self.settings) {
            return self.done(
                Status::Converged,
                it,
                "line search stalled, KKT nearly satisfied",
            );
        }
        if elastic && kkt.viol > self.settings.feasibility_tol {
            return self.done(
                Status::Infeasible,
                it,
                "line search failed in elastic mode at an infeasible point (likely locally infeasible)",
            );
        }
        self.done(Status::NumericalFailure, it, "line search failed")
    }
}
