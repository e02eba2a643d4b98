//! The QP subproblems held between iterations: the (screened) regular QP and the elastic QP.

use super::dense_step::DenseStep;
use super::qp::Qp;
use super::state::SqpState;
use crate::QpSolver;

/// QP accuracy (inexact QPs far from the solution cost more SQP iterations than they save in
/// clarabel iterations, so it is fixed).
pub(super) const QP_TOL: f64 = 1e-10;

/// The QP subproblems of one solve: the (screened) regular QP and the elastic QP, built on
/// first use over all rows.
pub(super) struct Subproblems {
    /// The regular QP over the current rows.
    pub(super) qp: Qp,
    /// The elastic QP over all rows.
    pub(super) elastic: Option<Qp>,
    /// The active-set solver of the regular QP (`qp_solver = "active-set"`).
    pub(super) dense: Option<DenseStep>,
    /// Whether the current step came from `dense` (the second-order correction then uses it).
    pub(super) last_dense: bool,
    /// Whether `qp` is a real clarabel QP (not the placeholder of the active-set mode).
    clarabel_ready: bool,
    /// All inequality rows, and the variables with a finite upper / lower bound.
    pub(super) all_ineq: Vec<usize>,
    pub(super) all_up: Vec<usize>,
    pub(super) all_lo: Vec<usize>,
    /// Whether rows are screened (large QPs only).
    pub(super) screening: bool,
    pub(super) n: usize,
    pub(super) mi: usize,
    pub(super) me: usize,
    pub(super) rho_el: f64,
    pub(super) qp_iter: u32,
}

impl Subproblems {
    /// The first regular QP over all rows.
    pub(super) fn new(state: &SqpState) -> Self {
        let (n, mi, me) = (state.n, state.mi, state.me);
        let all_ineq: Vec<usize> = (0..mi).collect();
        let all_up: Vec<usize> = (0..n).filter(|&j| state.ub[j].is_finite()).collect();
        let all_lo: Vec<usize> = (0..n).filter(|&j| state.lb[j].is_finite()).collect();
        let s = &state.settings;
        let screening = s.qp_screening && mi + all_up.len() + all_lo.len() > 4 * n;
        let (rho_el, qp_iter) = (s.elastic_penalty, s.qp_max_iterations);
        let dense =
            (s.qp_solver == QpSolver::ActiveSet).then(|| DenseStep::new(n, mi, me, qp_iter));
        // with the active-set solver, clarabel's regular QP is a rowless placeholder until a
        // fallback needs it (`ensure_clarabel`)
        let rows = |v: &Vec<usize>| {
            if dense.is_some() {
                Vec::new()
            } else {
                v.clone()
            }
        };
        let qp = Qp::new(
            n,
            mi,
            me,
            rows(&all_ineq),
            rows(&all_up),
            rows(&all_lo),
            false,
            rho_el,
            qp_iter,
        );
        Self {
            qp,
            elastic: None,
            clarabel_ready: dense.is_none(),
            dense,
            last_dense: false,
            all_ineq,
            all_up,
            all_lo,
            screening,
            n,
            mi,
            me,
            rho_el,
            qp_iter,
        }
    }

    /// Makes `qp` the clarabel QP over all rows if it is still the placeholder.
    pub(super) fn ensure_clarabel(&mut self) {
        if !self.clarabel_ready {
            self.qp = self.full(false);
            self.clarabel_ready = true;
        }
    }

    /// A regular QP over the given rows.
    pub(super) fn with_rows(&self, ineq: Vec<usize>, up: Vec<usize>, lo: Vec<usize>) -> Qp {
        let (n, mi, me) = (self.n, self.mi, self.me);
        Qp::new(n, mi, me, ineq, up, lo, false, self.rho_el, self.qp_iter)
    }

    /// A QP over all rows (elastic or not).
    pub(super) fn full(&self, elastic: bool) -> Qp {
        let (n, mi, me) = (self.n, self.mi, self.me);
        Qp::new(
            n,
            mi,
            me,
            self.all_ineq.clone(),
            self.all_up.clone(),
            self.all_lo.clone(),
            elastic,
            self.rho_el,
            self.qp_iter,
        )
    }
}
