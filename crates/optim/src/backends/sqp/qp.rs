//! The QP subproblem of the SQP: a fixed sparsity pattern (dense Hessian and Jacobian
//! blocks, bound rows, elastic slacks) solved by clarabel, with the data updated in place
//! between solves.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};

use super::NAME;
use crate::OptimError;

/// Result of one QP solve.
pub(super) enum QpResult {
    Solved,
    Infeasible,
    Failed(SolverStatus),
}

/// One QP subproblem with a fixed sparsity pattern, solved by clarabel with in-place
/// updates.
pub(super) struct Qp {
    n: usize,
    /// Included inequality rows (indices into g).
    pub(super) ineq: Vec<usize>,
    me: usize,
    elastic: bool,
    /// Number of QP variables (`n`, plus `mi + 2 me` slacks when elastic).
    nv: usize,
    /// Variables with a finite upper / lower bound.
    pub(super) up: Vec<usize>,
    pub(super) lo: Vec<usize>,
    /// Row offset of the bound rows.
    row_bounds: usize,
    rows: usize,
    p_nz: Vec<f64>,
    q: Vec<f64>,
    a_colptr: Vec<usize>,
    a_nz: Vec<f64>,
    b: Vec<f64>,
    a_rowval: Vec<usize>,
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    cones: Vec<SupportedConeT<f64>>,
    solver: Option<DefaultSolver<f64>>,
    max_iter: u32,
    // solution
    pub(super) d: Vec<f64>,
    pub(super) lambda: Vec<f64>,
    pub(super) mu: Vec<f64>,
    pub(super) z_bound: Vec<f64>,
    /// ℓ1 violation of the linearized constraints at d (elastic slacks).
    pub(super) lin_viol: f64,
    iterations: u32,
}

impl Qp {
    /// A QP over the inequality rows `ineq` (indices into g) and the bound rows `up` / `lo`
    /// (variable indices with a finite upper / lower bound); equalities are always included.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        n: usize,
        mi_total: usize,
        me: usize,
        ineq: Vec<usize>,
        up: Vec<usize>,
        lo: Vec<usize>,
        elastic: bool,
        rho: f64,
        max_iter: u32,
    ) -> Self {
        let mi = ineq.len();
        let ns = if elastic { mi + 2 * me } else { 0 };
        let nv = n + ns;
        let row_bounds = me + mi;
        let row_slack = row_bounds + up.len() + lo.len();
        let rows = row_slack + ns;
        let (p_colptr, p_rowval) = hessian_pattern(n, nv);
        let p_nz = vec![0.0; p_rowval.len()];
        let (mut a_colptr, mut a_rowval, mut a_nz) =
            jacobian_pattern(n, me + mi, row_bounds, &up, &lo);
        if elastic {
            push_slack_columns(mi, me, row_slack, &mut a_colptr, &mut a_rowval, &mut a_nz);
        }
        let mut cones = Vec::new();
        if me > 0 {
            cones.push(ZeroConeT(me));
        }
        if rows > me {
            cones.push(NonnegativeConeT(rows - me));
        }
        let mut q = vec![0.0; nv];
        for v in q.iter_mut().skip(n) {
            *v = rho;
        }
        Self {
            n,
            ineq,
            me,
            elastic,
            nv,
            up,
            lo,
            row_bounds,
            rows,
            p_nz,
            q,
            a_colptr,
            a_nz,
            b: vec![0.0; rows],
            a_rowval,
            p_colptr,
            p_rowval,
            cones,
            solver: None,
            max_iter,
            d: vec![0.0; n],
            lambda: vec![0.0; mi_total],
            mu: vec![0.0; me],
            z_bound: vec![0.0; n],
            lin_viol: 0.0,
            iterations: 0,
        }
    }

    /// Writes the model data: Hessian `bm` (n×n row-major), gradient, Jacobians, constraint
    /// values (constants of the linearization), and the bound distances at `x`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn set_data(
        &mut self,
        bm: &[f64],
        grad: &[f64],
        jg: &[f64],
        jh: &[f64],
        g: &[f64],
        h: &[f64],
        x: &[f64],
        lb: &[f64],
        ub: &[f64],
    ) {
        let n = self.n;
        let mut k = 0;
        for j in 0..n {
            for i in 0..=j {
                self.p_nz[k] = bm[i * n + j];
                k += 1;
            }
        }
        self.q[..n].copy_from_slice(grad);
        for j in 0..n {
            let base = self.a_colptr[j];
            for r in 0..self.me {
                self.a_nz[base + r] = jh[r * n + j];
            }
            for (r, &i) in self.ineq.iter().enumerate() {
                self.a_nz[base + self.me + r] = jg[i * n + j];
            }
        }
        self.set_constants(g, h);
        for (k, &j) in self.up.iter().enumerate() {
            self.b[self.row_bounds + k] = ub[j] - x[j];
        }
        let nu = self.up.len();
        for (k, &j) in self.lo.iter().enumerate() {
            self.b[self.row_bounds + nu + k] = x[j] - lb[j];
        }
        // slack rows: b = 0 (already)
    }

    /// Sets the constants of the linearized constraints (`b = -c`).
    pub(super) fn set_constants(&mut self, g: &[f64], h: &[f64]) {
        for r in 0..self.me {
            self.b[r] = -h[r];
        }
        for (r, &i) in self.ineq.iter().enumerate() {
            self.b[self.me + r] = -g[i];
        }
    }

    /// clarabel's settings for a QP solved to relative / absolute tolerance `tol`.
    fn clarabel_settings(&self, tol: f64) -> DefaultSettings<f64> {
        DefaultSettings {
            verbose: false,
            presolve_enable: false,
            max_iter: self.max_iter,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            tol_ktratio: tol.sqrt().min(1e-6),
            // the SQP checks KKT residuals itself; refinement costs ~30% of the QP time
            iterative_refinement_enable: false,
            ..DefaultSettings::default()
        }
    }

    /// Hands the current data to clarabel: in place when a solver exists and accepts the
    /// update, else by building a new solver; then makes its tolerance `tol`.
    fn prepare_solver(&mut self, tol: f64) -> Result<(), OptimError> {
        let settings = self.clarabel_settings(tol);
        let update_ok = match self.solver.as_mut() {
            Some(s) => {
                s.update_P(&self.p_nz).is_ok()
                    && s.update_q(&self.q).is_ok()
                    && s.update_A(&self.a_nz).is_ok()
                    && s.update_b(&self.b).is_ok()
            }
            None => false,
        };
        if !update_ok {
            let p = CscMatrix::new(
                self.nv,
                self.nv,
                self.p_colptr.clone(),
                self.p_rowval.clone(),
                self.p_nz.clone(),
            );
            let a = CscMatrix::new(
                self.rows,
                self.nv,
                self.a_colptr.clone(),
                self.a_rowval.clone(),
                self.a_nz.clone(),
            );
            let s = DefaultSolver::new(&p, &self.q, &a, &self.b, &self.cones, settings.clone())
                .map_err(|e| OptimError::Backend {
                    backend: NAME,
                    message: format!("clarabel rejected the QP subproblem: {e}"),
                })?;
            self.solver = Some(s);
        }
        let Some(s) = self.solver.as_mut() else {
            return Err(missing_solver());
        };
        if s.settings().tol_gap_abs != tol {
            s.update_settings(settings)
                .map_err(|e| OptimError::Backend {
                    backend: NAME,
                    message: format!("clarabel rejected its settings: {e}"),
                })?;
        }
        Ok(())
    }

    /// Solves the QP with clarabel to relative / absolute tolerance `tol` and stores the step,
    /// the multipliers and the linearized violation.
    pub(super) fn solve(&mut self, tol: f64) -> Result<QpResult, OptimError> {
        self.prepare_solver(tol)?;
        let Some(s) = self.solver.as_mut() else {
            return Err(missing_solver());
        };
        s.solve();
        let sol = &s.solution;
        self.iterations = sol.iterations;
        match sol.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                return Ok(QpResult::Infeasible);
            }
            st => return Ok(QpResult::Failed(st)),
        }
        let n = self.n;
        self.d.copy_from_slice(&sol.x[..n]);
        for j in 0..self.me {
            self.mu[j] = sol.z[j];
        }
        self.lambda.iter_mut().for_each(|v| *v = 0.0);
        for (r, &i) in self.ineq.iter().enumerate() {
            self.lambda[i] = sol.z[self.me + r].max(0.0);
        }
        self.z_bound.iter_mut().for_each(|v| *v = 0.0);
        for (k, &j) in self.up.iter().enumerate() {
            self.z_bound[j] += sol.z[self.row_bounds + k].max(0.0);
        }
        let nu = self.up.len();
        for (k, &j) in self.lo.iter().enumerate() {
            self.z_bound[j] -= sol.z[self.row_bounds + nu + k].max(0.0);
        }
        self.lin_viol = if self.elastic {
            sol.x[n..].iter().map(|v| v.max(0.0)).sum()
        } else {
            0.0
        };
        if self.d.iter().any(|v| !v.is_finite()) {
            return Ok(QpResult::Failed(SolverStatus::NumericalError));
        }
        Ok(QpResult::Solved)
    }
}

/// The error for a solver that `prepare_solver` should have created.
fn missing_solver() -> OptimError {
    OptimError::Backend {
        backend: NAME,
        message: "QP solver missing".into(),
    }
}

/// CSC pattern of `P`: the dense upper triangle of the `n x n` block; the slack columns
/// `n..nv` are empty.
fn hessian_pattern(n: usize, nv: usize) -> (Vec<usize>, Vec<usize>) {
    let mut p_colptr = vec![0];
    let mut p_rowval = Vec::with_capacity(n * (n + 1) / 2);
    for j in 0..nv {
        if j < n {
            for i in 0..=j {
                p_rowval.push(i);
            }
        }
        p_colptr.push(p_rowval.len());
    }
    (p_colptr, p_rowval)
}

/// CSC pattern and fixed values of the first `n` columns of `A`: column `j` holds Jacobian
/// column `j` (rows `0..jac_rows`, values written later) and its bound rows (`+1` upper,
/// `-1` lower).
fn jacobian_pattern(
    n: usize,
    jac_rows: usize,
    row_bounds: usize,
    up: &[usize],
    lo: &[usize],
) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
    let mut a_colptr = vec![0];
    let mut a_rowval = Vec::new();
    let mut a_nz = Vec::new();
    let mut up_row = vec![usize::MAX; n];
    let mut lo_row = vec![usize::MAX; n];
    for (k, &j) in up.iter().enumerate() {
        up_row[j] = row_bounds + k;
    }
    for (k, &j) in lo.iter().enumerate() {
        lo_row[j] = row_bounds + up.len() + k;
    }
    for j in 0..n {
        for r in 0..jac_rows {
            a_rowval.push(r);
            a_nz.push(0.0);
        }
        if up_row[j] != usize::MAX {
            a_rowval.push(up_row[j]);
            a_nz.push(1.0);
        }
        if lo_row[j] != usize::MAX {
            a_rowval.push(lo_row[j]);
            a_nz.push(-1.0);
        }
        a_colptr.push(a_rowval.len());
    }
    (a_colptr, a_rowval, a_nz)
}

/// Appends the elastic slack columns to `A`: `t_i` for the inequalities, `v_j` and `w_j` for
/// the equalities, each with its nonnegativity row at `row_slack..`.
fn push_slack_columns(
    mi: usize,
    me: usize,
    row_slack: usize,
    a_colptr: &mut Vec<usize>,
    a_rowval: &mut Vec<usize>,
    a_nz: &mut Vec<f64>,
) {
    // t_i (ineq slack): Jg d - t <= -g, -t <= 0
    for i in 0..mi {
        a_rowval.push(me + i);
        a_nz.push(-1.0);
        a_rowval.push(row_slack + i);
        a_nz.push(-1.0);
        a_colptr.push(a_rowval.len());
    }
    // v_j: Jh d - v + w = -h, -v <= 0
    for j in 0..me {
        a_rowval.push(j);
        a_nz.push(-1.0);
        a_rowval.push(row_slack + mi + j);
        a_nz.push(-1.0);
        a_colptr.push(a_rowval.len());
    }
    // w_j
    for j in 0..me {
        a_rowval.push(j);
        a_nz.push(1.0);
        a_rowval.push(row_slack + mi + me + j);
        a_nz.push(-1.0);
        a_colptr.push(a_rowval.len());
    }
}
