//! The optimality test: the Lagrangian gradient, the KKT residuals at `x` with the QP
//! multipliers, and which inequalities count as active.

use softplan_dense::inf_norm;

use super::state::{SqpState, Stop};
use crate::eval::Evaluator;
use crate::{SqpSettings, Status};

/// The KKT residuals at `x` with the QP multipliers.
pub(super) struct Kkt {
    /// Stationarity `‖∇f + Jgᵀλ + Jhᵀμ + z_bounds‖∞`.
    pub(super) stat: f64,
    /// Scale of the relative tests: `max(‖∇f‖∞, 1)`.
    pub(super) gscale: f64,
    /// Worst constraint or bound violation.
    pub(super) viol: f64,
    /// Complementarity `max(λᵢ|gᵢ|, |z_bound| · distance to the bound)`.
    pub(super) compl: f64,
}

impl Kkt {
    /// Whether the KKT conditions hold with the stationarity and complementarity tolerances
    /// loosened by `f` (the feasibility tolerance is never loosened).
    pub(super) fn ok(&self, f: f64, s: &SqpSettings) -> bool {
        let (st_tol, fe_tol, co_tol) =
            (s.stationarity_tol, s.feasibility_tol, s.complementarity_tol);
        self.stat <= f * st_tol * self.gscale
            && self.viol <= fe_tol
            && self.compl <= f * co_tol * self.gscale
    }
}

impl SqpState {
    /// The KKT residuals at `x` with the multipliers of the QP just solved (also recorded as
    /// `last_kkt`).
    pub(super) fn kkt_test(&mut self, ev: &Evaluator<'_, '_>) -> Kkt {
        let n = self.n;
        let r = &mut self.scratch.kkt_residual;
        lagrangian_gradient(&self.grad, &self.jg, &self.jh, &self.lam_qp, &self.mu_qp, r);
        for j in 0..n {
            r[j] += self.z_bound[j];
        }
        let stat = inf_norm(r);
        let gscale = inf_norm(&self.grad).max(1.0);
        let viol = ev.violation(&self.x, &self.g, &self.h);
        let mut compl = 0.0f64;
        for i in 0..self.mi {
            compl = compl.max(self.lam_qp[i] * self.g[i].abs());
        }
        for j in 0..n {
            let zb = self.z_bound[j];
            if zb > 0.0 {
                compl = compl.max(zb * (self.ub[j] - self.x[j]).abs());
            } else if zb < 0.0 {
                compl = compl.max(-zb * (self.x[j] - self.lb[j]).abs());
            }
        }
        self.last_kkt = Some(stat);
        Kkt {
            stat,
            gscale,
            viol,
            compl,
        }
    }

    /// Ends the solve when the KKT conditions hold, or when the step is below `step_tol`
    /// (converged if the KKT conditions nearly hold, else infeasible or a numerical failure).
    pub(super) fn test_convergence(
        &mut self,
        kkt: &Kkt,
        elastic: bool,
        it: usize,
    ) -> Result<(), Stop> {
        let dn = inf_norm(&self.step);
        if kkt.ok(1.0, &self.settings) {
            self.take_qp_multipliers();
            return Err(self.done(Status::Converged, it, "KKT conditions satisfied"));
        }
        let xscale = inf_norm(&self.x).max(1.0);
        if dn <= self.settings.step_tol * xscale {
            self.take_qp_multipliers();
            if kkt.ok(100.0, &self.settings) {
                return Err(self.done(
                    Status::Converged,
                    it,
                    "step below step_tol, KKT nearly satisfied",
                ));
            }
            if elastic && kkt.viol > self.settings.feasibility_tol {
                return Err(self.done(
                    Status::Infeasible,
                    it,
                    "elastic step vanished at an infeasible point (local minimizer of the violation)",
                ));
            }
            return Err(self.done(
                Status::NumericalFailure,
                it,
                "step below step_tol but KKT conditions not met",
            ));
        }
        Ok(())
    }

    /// Whether inequality `i` is (predicted) active: positive multiplier or nearly binding.
    /// (Interior-point multipliers of inactive constraints are tiny but positive, hence the
    /// relative threshold.)
    pub(super) fn ineq_active(&self, i: usize, lam: &[f64]) -> bool {
        lam[i] > mult_threshold(lam) || self.g[i] > -1e-8 * (1.0 + self.g[i].abs())
    }
}

/// Multipliers above this count as "active" (clarabel's are strictly positive).
pub(super) fn mult_threshold(lam: &[f64]) -> f64 {
    1e-7 * inf_norm(lam).max(1.0)
}

/// `out = ∇f + Jgᵀλ + Jhᵀμ`.
pub(super) fn lagrangian_gradient(
    grad: &[f64],
    jg: &[f64],
    jh: &[f64],
    lambda: &[f64],
    mu: &[f64],
    out: &mut [f64],
) {
    let n = grad.len();
    out.copy_from_slice(grad);
    for (i, &l) in lambda.iter().enumerate() {
        if l != 0.0 {
            for j in 0..n {
                out[j] += l * jg[i * n + j];
            }
        }
    }
    for (i, &m) in mu.iter().enumerate() {
        if m != 0.0 {
            for j in 0..n {
                out[j] += m * jh[i * n + j];
            }
        }
    }
}
