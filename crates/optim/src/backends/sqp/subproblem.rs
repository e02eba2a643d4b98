//! Which QP is solved for the step: the rows each subproblem gets (active-set screening,
//! rows added back when the step violates them), and the elastic fallback for inconsistent
//! linearizations.
//!
//! With `qp_solver = "active-set"` the regular QP is the dense active-set solver's over every
//! row (`dense_step.rs`); an infeasible one goes to the elastic QP, one it cannot solve to
//! clarabel's regular QP.
//!
//! Screening radius (clarabel): 0 for the first QP (only rows that are violated, active or have a
//! positive warm-start multiplier; the check after the solve adds the rest as needed), then a
//! quarter of the last step (SQP steps shrink; misses are caught the same way). Small QPs keep
//! every row: rebuilding clarabel for a new row set costs more there.

use clarabel::solver::SolverStatus;
use softplan_dense::dot;

use super::kkt::mult_threshold;
use super::qp::{Qp, QpResult};
use super::qp_set::{QP_TOL, Subproblems};
use super::state::{SqpState, Stop};
use crate::eval::{Abort, Evaluator};
use crate::qp::QpStatus;
use crate::{HessianMode, Status};

impl SqpState {
    /// Solves the QP for the step and stores its solution; returns whether it is the elastic
    /// QP's. A QP failure resets a BFGS model (twice at most in a row) and retries the
    /// iteration, else ends the solve.
    pub(super) fn solve_subproblem(
        &mut self,
        ev: &mut Evaluator<'_, '_>,
        qps: &mut Subproblems,
        it: usize,
    ) -> Result<bool, Stop> {
        qps.last_dense = false;
        let mut dense_infeasible = false;
        if let Some(ds) = qps.dense.as_mut() {
            match self.solve_dense(ds)? {
                QpStatus::Solved => {
                    qps.last_dense = true;
                    return Ok(false);
                }
                QpStatus::Infeasible => dense_infeasible = true,
                // clarabel below
                QpStatus::NotConvex | QpStatus::MaxIterations => {}
            }
        }
        if dense_infeasible {
            let res = self.solve_elastic(qps)?;
            return self.finish_subproblem(qps, res, true, it);
        }
        qps.ensure_clarabel();
        if qps.screening {
            let (ri, ru, rl) = self.screen(self.radius, &qps.qp);
            if ri != qps.qp.ineq || ru != qps.qp.up || rl != qps.qp.lo {
                qps.qp = qps.with_rows(ri, ru, rl);
            }
        }
        let mut elastic = false;
        let res = match self.solve_regular(qps)? {
            QpResult::Solved => QpResult::Solved,
            other => {
                if let QpResult::Failed(st) = &other
                    && *st == SolverStatus::MaxTime
                {
                    let _ = ev.fail::<()>(Abort::MaxTime);
                    return Err(self.done(Status::MaxTime, it - 1, "QP MaxTime"));
                }
                // inconsistent (or troublesome) linearization: elastic QP
                elastic = true;
                self.solve_elastic(qps)?
            }
        };
        self.finish_subproblem(qps, res, elastic, it)
    }

    /// After a clarabel QP: a failure resets the Hessian (or ends the solve), a solution is
    /// copied into the state.
    fn finish_subproblem(
        &mut self,
        qps: &mut Subproblems,
        res: QpResult,
        elastic: bool,
        it: usize,
    ) -> Result<bool, Stop> {
        if !matches!(res, QpResult::Solved) {
            // a QP with a PD Hessian and consistent bounds should not fail: reset the Hessian once
            if self.resets < 2 && self.settings.hessian == HessianMode::Bfgs {
                self.resets += 1;
                self.reset_hessian();
                return Err(Stop::Retry);
            }
            let msg = match res {
                QpResult::Failed(st) => format!("QP subproblem failed: {st:?}"),
                _ => "elastic QP infeasible".to_string(),
            };
            return Err(self.done(Status::NumericalFailure, it - 1, &msg));
        }
        let q: &Qp = if elastic {
            qps.elastic.as_ref().unwrap_or(&qps.qp)
        } else {
            &qps.qp
        };
        self.step.copy_from_slice(&q.d);
        self.lam_qp.copy_from_slice(&q.lambda);
        self.mu_qp.copy_from_slice(&q.mu);
        self.z_bound.copy_from_slice(&q.z_bound);
        self.lin_viol = q.lin_viol;
        Ok(elastic)
    }

    /// The regular QP over the screened rows; while its step violates rows left out, again
    /// with those rows added (over all rows after 8 rounds).
    fn solve_regular(&self, qps: &mut Subproblems) -> Result<QpResult, Stop> {
        let mut rounds = 0;
        loop {
            self.set_qp_data(&mut qps.qp);
            let res = qps.qp.solve(QP_TOL)?;
            if !matches!(res, QpResult::Solved) {
                return Ok(res);
            }
            let Some((ri, ru, rl)) = self.add_violated(&qps.qp) else {
                return Ok(res);
            };
            rounds += 1;
            qps.qp = if rounds < 8 {
                qps.with_rows(ri, ru, rl)
            } else {
                qps.full(false)
            };
        }
    }

    /// The elastic QP over all rows (built on first use).
    fn solve_elastic(&self, qps: &mut Subproblems) -> Result<QpResult, Stop> {
        let qe = match qps.elastic.take() {
            Some(q) => q,
            None => qps.full(true),
        };
        let qe = qps.elastic.insert(qe);
        self.set_qp_data(qe);
        Ok(qe.solve(QP_TOL)?)
    }

    /// Writes the model at `x` into `qp`.
    fn set_qp_data(&self, qp: &mut Qp) {
        qp.set_data(
            &self.qp_hessian,
            &self.grad,
            &self.jg,
            &self.jh,
            &self.g,
            &self.h,
            &self.x,
            &self.lb,
            &self.ub,
        );
    }

    /// Rows of the next QP: an inequality is kept if it may become active within a step of
    /// ∞-norm `radius` (`gᵢ >= −‖∇gᵢ‖₁·radius`), if its multiplier is positive, or
    /// (hysteresis) if it was in the last QP and `gᵢ >= −10‖∇gᵢ‖₁·radius`; bounds likewise.
    fn screen(&self, radius: f64, qp: &Qp) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
        let n = self.n;
        let (lb, ub) = (&self.lb, &self.ub);
        let thr = mult_threshold(&self.lambda);
        let mut was = vec![false; self.mi];
        for &i in &qp.ineq {
            was[i] = true;
        }
        let mut ineq = Vec::new();
        for i in 0..self.mi {
            let reach = self.jg[i * n..(i + 1) * n]
                .iter()
                .map(|v| v.abs())
                .sum::<f64>()
                * radius;
            let gi = self.g[i];
            if gi >= -reach || self.lambda[i] > thr || (was[i] && gi >= -10.0 * reach) {
                ineq.push(i);
            }
        }
        let zthr = mult_threshold(&self.z_bound);
        let keep = |dist: f64, active: bool, prev: bool| {
            dist <= radius || active || (prev && dist <= 20.0 * radius)
        };
        let up = (0..n)
            .filter(|&j| {
                ub[j].is_finite()
                    && keep(
                        ub[j] - self.x[j],
                        self.z_bound[j] > zthr,
                        qp.up.contains(&j),
                    )
            })
            .collect();
        let lo = (0..n)
            .filter(|&j| {
                lb[j].is_finite()
                    && keep(
                        self.x[j] - lb[j],
                        self.z_bound[j] < -zthr,
                        qp.lo.contains(&j),
                    )
            })
            .collect();
        (ineq, up, lo)
    }

    /// After a screened QP: the rows it left out that its step violates, merged with the rows
    /// it had (`None` if there are none).
    fn add_violated(&self, qp: &Qp) -> Option<(Vec<usize>, Vec<usize>, Vec<usize>)> {
        let n = self.n;
        let (lb, ub) = (&self.lb, &self.ub);
        let d = &qp.d;
        let mut inc = vec![false; self.mi];
        for &i in &qp.ineq {
            inc[i] = true;
        }
        let mut changed = false;
        for i in 0..self.mi {
            if !inc[i] && self.g[i] + dot(&self.jg[i * n..(i + 1) * n], d) > 0.0 {
                inc[i] = true;
                changed = true;
            }
        }
        let mut up = qp.up.clone();
        let mut lo = qp.lo.clone();
        for j in 0..n {
            if ub[j].is_finite() && !up.contains(&j) && self.x[j] + d[j] > ub[j] {
                up.push(j);
                changed = true;
            }
            if lb[j].is_finite() && !lo.contains(&j) && self.x[j] + d[j] < lb[j] {
                lo.push(j);
                changed = true;
            }
        }
        if !changed {
            return None;
        }
        up.sort_unstable();
        lo.sort_unstable();
        let ineq = (0..self.mi).filter(|&i| inc[i]).collect();
        Some((ineq, up, lo))
    }
}
