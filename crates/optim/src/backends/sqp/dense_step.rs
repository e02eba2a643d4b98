//! The regular QP subproblem on the dense active-set solver ([`crate::qp::DenseQp`]): the
//! data in the solver's form, the warm active set carried from one subproblem to the next, and
//! the second-order correction (same QP, new constants, warm from the step's active set).

use super::kkt::mult_threshold;
use super::state::SqpState;
use crate::OptimError;
use crate::qp::{DenseQp, DenseQpSettings, QpData, QpStatus};

/// Violation tolerance of the active-set QP (relative, see [`DenseQpSettings::tol`]).
const DENSE_TOL: f64 = 1e-11;

/// The active-set QP of one SQP solve and its buffers (allocated once).
pub(super) struct DenseStep {
    qp: DenseQp,
    /// `−g`, `−h` (the constants of the linearization).
    ineq_rhs: Vec<f64>,
    eq_rhs: Vec<f64>,
    /// Bounds on the step, `lb − x` and `ub − x`.
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// The active set of the last regular QP (the next one's warm start).
    warm: Vec<usize>,
    /// Whether `warm` holds a QP's active set (else the first QP takes the warm-start
    /// multipliers).
    have_warm: bool,
}

impl DenseStep {
    pub(super) fn new(n: usize, mi: usize, me: usize, max_iterations: u32) -> Self {
        Self {
            qp: DenseQp::new(
                n,
                me,
                mi,
                DenseQpSettings {
                    max_iterations: max_iterations as usize,
                    tol: DENSE_TOL,
                },
            ),
            ineq_rhs: vec![0.0; mi],
            eq_rhs: vec![0.0; me],
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            warm: Vec::with_capacity(n),
            have_warm: false,
        }
    }
}

impl SqpState {
    /// Solves the regular QP at `x` with the active-set solver; on success its step and
    /// multipliers are in `self.step`, `lam_qp`, `mu_qp`, `z_bound`.
    pub(super) fn solve_dense(&mut self, ds: &mut DenseStep) -> Result<QpStatus, OptimError> {
        let n = self.n;
        for (o, v) in ds.ineq_rhs.iter_mut().zip(&self.g) {
            *o = -v;
        }
        for (o, v) in ds.eq_rhs.iter_mut().zip(&self.h) {
            *o = -v;
        }
        for j in 0..n {
            ds.lower[j] = self.lb[j] - self.x[j];
            ds.upper[j] = self.ub[j] - self.x[j];
        }
        if !ds.have_warm {
            // the first QP: the rows with positive warm-start multipliers
            let thr = mult_threshold(&self.lambda);
            ds.warm.clear();
            ds.warm
                .extend((0..self.mi).filter(|&i| self.lambda[i] > thr));
        }
        let st = self.dense_solve(ds)?;
        if st == QpStatus::Solved {
            ds.warm.clear();
            ds.warm.extend_from_slice(ds.qp.active_set());
            ds.have_warm = true;
            self.take_dense(ds);
        }
        Ok(st)
    }

    /// The second-order correction: the same QP with the constants of `g_trial`, `h_trial`
    /// (already `c(x + d) − ∂c(x) d`), warm from the step's active set. The corrected step is
    /// in the solver (`ds.step()`); `false` if that QP has no solution.
    pub(super) fn dense_correction(&mut self, ds: &mut DenseStep) -> Result<bool, OptimError> {
        for (o, v) in ds.ineq_rhs.iter_mut().zip(&self.g_trial) {
            *o = -v;
        }
        for (o, v) in ds.eq_rhs.iter_mut().zip(&self.h_trial) {
            *o = -v;
        }
        Ok(self.dense_solve(ds)? == QpStatus::Solved)
    }

    fn dense_solve(&self, ds: &mut DenseStep) -> Result<QpStatus, OptimError> {
        let data = QpData {
            hessian: &self.qp_hessian,
            linear: &self.grad,
            eq_matrix: &self.jh,
            eq_rhs: &ds.eq_rhs,
            ineq_matrix: &self.jg,
            ineq_rhs: &ds.ineq_rhs,
            lower: &ds.lower,
            upper: &ds.upper,
        };
        ds.qp.solve(&data, &ds.warm)
    }

    /// The solver's step and multipliers become the QP solution of this iteration.
    fn take_dense(&mut self, ds: &DenseStep) {
        self.step.copy_from_slice(ds.qp.x());
        self.lam_qp.copy_from_slice(ds.qp.multipliers_ineq());
        self.mu_qp.copy_from_slice(ds.qp.multipliers_eq());
        self.z_bound.copy_from_slice(ds.qp.multipliers_bounds());
        self.lin_viol = 0.0;
    }
}

impl DenseStep {
    /// The step of the last solve.
    pub(super) fn step(&self) -> &[f64] {
        self.qp.x()
    }
}
