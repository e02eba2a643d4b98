//! `sqp`: a line-search SQP method whose QP subproblems are solved by clarabel.
//!
//! At iterate `x` with multipliers `(λ, μ)` and Hessian model `B ≻ 0`, the subproblem is
//!
//! ```text
//! min_d  ½ dᵀBd + ∇f(x)ᵀd
//! s.t.   h(x) + ∂h(x) d  = 0          (clarabel ZeroCone rows)
//!        g(x) + ∂g(x) d <= 0          (NonnegativeCone rows)
//!        l − x <= d <= u − x          (NonnegativeCone rows, finite bounds only)
//! ```
//!
//! * **Inconsistent linearizations** are handled by an elastic QP (as in SNOPT / Sℓ1QP): the
//!   constraints are relaxed by nonnegative slacks penalized by `elastic_penalty · Σ slacks`.
//!   If the elastic QP's step vanishes while the point is still infeasible, the solve ends
//!   with [`Status::Infeasible`] (a local minimizer of the violation).
//! * **Hessian**: damped BFGS (Powell, threshold `bfgs_damping`), with Shanno–Phua scaling of
//!   the initial identity; or the problem's exact Lagrangian / Gauss–Newton Hessian with a
//!   diagonal shift found by Cholesky attempts so that the QP is strictly convex.
//! * **Globalization**: backtracking line search on the ℓ1 exact-penalty merit
//!   `φ(x) = f(x) + ν (Σ max(0, gᵢ) + Σ |hⱼ|)`, with `ν` raised above the multipliers and to make
//!   the QP step a descent direction (Nocedal & Wright, 18.36).
//! * **Maratos effect**: when the full step is rejected, a second-order correction
//!   `d̂` (same QP with constraint constants `c(x+d) − ∂c(x) d`, only `b` updated in place)
//!   is tried before backtracking.
//! * **Convergence**: KKT residuals at `x` with the QP multipliers — stationarity
//!   `‖∇f + ∂gᵀλ + ∂hᵀμ + z_bounds‖∞`, worst violation, and complementarity `max λᵢ|gᵢ|`.
//! * **Reuse**: the clarabel solver is created once per solve; every later subproblem updates
//!   `P`, `q`, `A`, `b` in place (dense fixed sparsity pattern, presolve off).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT,
    ZeroConeT,
};

use crate::eval::{EvalOptions, Evaluator, Outcome};
use crate::{
    HessianMode, Observer, OptimError, Optimizer, Problem, Report, SqpSettings, Status, WarmStart,
};

/// Registry name of this backend.
pub const NAME: &str = "sqp";

/// The SQP backend (`sqp`).
#[derive(Debug, Clone)]
pub struct Sqp {
    settings: SqpSettings,
}

impl Sqp {
    /// An SQP backend with validated settings.
    pub fn new(settings: SqpSettings) -> Result<Self, OptimError> {
        settings.validate()?;
        Ok(Self { settings })
    }

    /// The settings in use.
    pub fn settings(&self) -> &SqpSettings {
        &self.settings
    }
}

/// Result of one QP solve.
enum QpResult {
    Solved,
    Infeasible,
    Failed(SolverStatus),
}

/// One QP subproblem with a fixed sparsity pattern, solved by clarabel with in-place
/// updates.
struct Qp {
    n: usize,
    /// Included inequality rows (indices into g).
    ineq: Vec<usize>,
    me: usize,
    elastic: bool,
    /// Number of QP variables (`n`, plus `mi + 2 me` slacks when elastic).
    nv: usize,
    /// Variables with a finite upper / lower bound.
    up: Vec<usize>,
    lo: Vec<usize>,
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
    d: Vec<f64>,
    lambda: Vec<f64>,
    mu: Vec<f64>,
    z_bound: Vec<f64>,
    /// ℓ1 violation of the linearized constraints at d (elastic slacks).
    lin_viol: f64,
    iterations: u32,
}

impl Qp {
    /// A QP over the inequality rows `ineq` (indices into g) and the bound rows `up` / `lo`
    /// (variable indices with a finite upper / lower bound); equalities are always included.
    #[allow(clippy::too_many_arguments)]
    fn new(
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
        // P: dense upper triangle of the n×n block; slack columns empty.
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
        let p_nz = vec![0.0; p_rowval.len()];
        // A: column j < n holds Jacobian column j (rows 0..me+mi) and its bound rows.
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
            for r in 0..me + mi {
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
        if elastic {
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
    fn set_data(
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
    fn set_constants(&mut self, g: &[f64], h: &[f64]) {
        for r in 0..self.me {
            self.b[r] = -h[r];
        }
        for (r, &i) in self.ineq.iter().enumerate() {
            self.b[self.me + r] = -g[i];
        }
    }

    /// Solves the QP with clarabel to relative / absolute tolerance `tol`.
    fn solve(&mut self, tol: f64) -> Result<QpResult, OptimError> {
        let settings = DefaultSettings {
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
        };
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
            return Err(OptimError::Backend {
                backend: NAME,
                message: "QP solver missing".into(),
            });
        };
        if s.settings().tol_gap_abs != tol {
            s.update_settings(settings)
                .map_err(|e| OptimError::Backend {
                    backend: NAME,
                    message: format!("clarabel rejected its settings: {e}"),
                })?;
        }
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

/// In-place Cholesky of a symmetric n×n row-major matrix (lower factor); `false` if not PD.
fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut s = a[j * n + j];
        for k in 0..j {
            s -= a[j * n + k] * a[j * n + k];
        }
        if s.is_nan() || s <= 0.0 || !s.is_finite() {
            return false;
        }
        let d = s.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    true
}

/// Makes `h` (symmetric) positive definite by adding `δI` with the smallest δ of a geometric
/// sequence that passes Cholesky. Returns δ.
fn regularize(h: &mut [f64], n: usize, scratch: &mut [f64]) -> f64 {
    // symmetrize
    for i in 0..n {
        for j in i + 1..n {
            let v = 0.5 * (h[i * n + j] + h[j * n + i]);
            h[i * n + j] = v;
            h[j * n + i] = v;
        }
    }
    let scale = (0..n)
        .map(|i| h[i * n + i].abs())
        .fold(0.0, f64::max)
        .max(1.0);
    let mut delta = 0.0;
    loop {
        scratch.copy_from_slice(h);
        for i in 0..n {
            scratch[i * n + i] += delta;
        }
        if cholesky(scratch, n) {
            for i in 0..n {
                h[i * n + i] += delta;
            }
            return delta;
        }
        delta = if delta == 0.0 {
            1e-8 * scale
        } else {
            delta * 10.0
        };
        if delta > 1e12 * scale {
            // give up: use a scaled identity
            h.iter_mut().for_each(|v| *v = 0.0);
            for i in 0..n {
                h[i * n + i] = scale;
            }
            return f64::INFINITY;
        }
    }
}

/// Replaces symmetric `h` by `V max(|Λ|, ε) Vᵀ` (cyclic Jacobi eigen-decomposition,
/// `ε = 1e-8 · max |λ|`). `v` is n×n scratch. Returns `false` if Jacobi did not converge.
fn eigen_modify(h: &mut [f64], n: usize, v: &mut [f64]) -> bool {
    v.iter_mut().for_each(|x| *x = 0.0);
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    let norm: f64 = h.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
    let mut converged = false;
    for _sweep in 0..50 {
        let mut off = 0.0;
        for p in 0..n {
            for q in p + 1..n {
                off += h[p * n + q] * h[p * n + q];
            }
        }
        if off.sqrt() <= 1e-15 * norm {
            converged = true;
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = h[p * n + q];
                if apq.abs() <= 1e-300 {
                    continue;
                }
                let theta = (h[q * n + q] - h[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let akp = h[k * n + p];
                    let akq = h[k * n + q];
                    h[k * n + p] = c * akp - s * akq;
                    h[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let apk = h[p * n + k];
                    let aqk = h[q * n + k];
                    h[p * n + k] = c * apk - s * aqk;
                    h[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let vkp = v[k * n + p];
                    let vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    if !converged {
        return false;
    }
    let lam: Vec<f64> = (0..n).map(|i| h[i * n + i]).collect();
    let lmax = lam.iter().fold(0.0f64, |m, l| m.max(l.abs())).max(1e-12);
    let lam: Vec<f64> = lam.iter().map(|l| l.abs().max(1e-8 * lmax)).collect();
    for i in 0..n {
        for j in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += v[i * n + k] * lam[k] * v[j * n + k];
            }
            h[i * n + j] = s;
        }
    }
    true
}

/// Multipliers above this count as "active" (clarabel's are strictly positive).
fn mult_threshold(lam: &[f64]) -> f64 {
    1e-7 * inf_norm(lam).max(1.0)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn inf_norm(a: &[f64]) -> f64 {
    a.iter().fold(0.0, |m, v| m.max(v.abs()))
}

fn mat_vec(m: &[f64], v: &[f64], out: &mut [f64]) {
    let n = v.len();
    for i in 0..out.len() {
        out[i] = dot(&m[i * n..(i + 1) * n], v);
    }
}

/// `out = ∇f + Jgᵀλ + Jhᵀμ`.
fn lagrangian_gradient(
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

fn l1_violation(g: &[f64], h: &[f64]) -> f64 {
    g.iter().map(|v| v.max(0.0)).sum::<f64>() + h.iter().map(|v| v.abs()).sum::<f64>()
}

/// Damped BFGS update of `b` (n×n row-major) with step `s` and gradient change `y`.
fn bfgs_update(
    b: &mut [f64],
    s: &[f64],
    y: &[f64],
    theta_min: f64,
    bs: &mut [f64],
    r: &mut [f64],
) -> bool {
    let n = s.len();
    mat_vec(b, s, bs);
    let sbs = dot(s, bs);
    let sy = dot(s, y);
    if sbs.is_nan() || sbs <= 0.0 || !sbs.is_finite() {
        return false;
    }
    let theta = if sy >= theta_min * sbs {
        1.0
    } else {
        (1.0 - theta_min) * sbs / (sbs - sy)
    };
    for i in 0..n {
        r[i] = theta * y[i] + (1.0 - theta) * bs[i];
    }
    let sr = dot(s, r);
    if sr.is_nan() || sr <= 0.0 || !sr.is_finite() {
        return false;
    }
    for i in 0..n {
        for j in 0..n {
            b[i * n + j] += -bs[i] * bs[j] / sbs + r[i] * r[j] / sr;
        }
    }
    true
}

impl Optimizer for Sqp {
    fn name(&self) -> &str {
        NAME
    }

    fn solve(
        &mut self,
        problem: &mut dyn Problem,
        start: &WarmStart,
        observer: Option<&mut dyn Observer>,
    ) -> Result<Report, OptimError> {
        let s = self.settings.clone();
        match s.hessian {
            HessianMode::Exact if problem.as_lagrangian_hessian().is_none() => {
                return Err(OptimError::MissingCapability {
                    backend: NAME,
                    capability: "LagrangianHessian",
                });
            }
            HessianMode::GaussNewton if problem.as_gauss_newton_hessian().is_none() => {
                return Err(OptimError::MissingCapability {
                    backend: NAME,
                    capability: "GaussNewtonHessian",
                });
            }
            _ => {}
        }
        let mut ev = Evaluator::new(
            problem,
            start,
            observer,
            EvalOptions {
                max_evaluations: Some(s.max_evaluations),
                max_time_s: s.max_time_s,
                feasibility_tol: s.feasibility_tol,
                finite_difference: s.finite_difference,
                fd_step: s.fd_step,
            },
        )?;
        let mut run = Run::new(&s, &ev, start);
        let out = run.iterate(&mut ev)?;
        Ok(ev.finish(NAME, out))
    }
}

/// Working state of one SQP solve (all buffers allocated once).
struct Run {
    s: SqpSettings,
    n: usize,
    mi: usize,
    me: usize,
    x: Vec<f64>,
    f: f64,
    g: Vec<f64>,
    h: Vec<f64>,
    grad: Vec<f64>,
    jg: Vec<f64>,
    jh: Vec<f64>,
    lambda: Vec<f64>,
    mu: Vec<f64>,
    b: Vec<f64>,
    b_warm: bool,
    nu: f64,
    // trial point
    xt: Vec<f64>,
    gt: Vec<f64>,
    ht: Vec<f64>,
    // new derivatives
    grad_n: Vec<f64>,
    jg_n: Vec<f64>,
    jh_n: Vec<f64>,
    // scratch
    w1: Vec<f64>,
    w2: Vec<f64>,
    w3: Vec<f64>,
    wn: Vec<f64>,
    wnn: Vec<f64>,
    // current QP solution
    g_old: Vec<f64>,
    h_old: Vec<f64>,
    d: Vec<f64>,
    lam_qp: Vec<f64>,
    mu_qp: Vec<f64>,
    zb: Vec<f64>,
    lin_viol: f64,
    hess: Vec<f64>,
}

impl Run {
    fn new(s: &SqpSettings, ev: &Evaluator<'_, '_>, start: &WarmStart) -> Self {
        let (n, mi, me) = (ev.n, ev.mi, ev.me);
        let mut b = vec![0.0; n * n];
        let mut b_warm = false;
        if s.hessian == HessianMode::Bfgs
            && let Some(h) = &start.hessian
        {
            let mut c = h.clone();
            if cholesky(&mut c, n) {
                b.copy_from_slice(h);
                b_warm = true;
            }
        }
        if !b_warm {
            for i in 0..n {
                b[i * n + i] = 1.0;
            }
        }
        let lambda = start
            .multipliers_ineq
            .clone()
            .map(|l| l.into_iter().map(|v| v.max(0.0)).collect())
            .unwrap_or_else(|| vec![0.0; mi]);
        let mu = start
            .multipliers_eq
            .clone()
            .unwrap_or_else(|| vec![0.0; me]);
        let nu = s.penalty_initial.max(inf_norm(&lambda)).max(inf_norm(&mu));
        let x: Vec<f64> = start
            .x
            .iter()
            .enumerate()
            .map(|(i, v)| v.clamp(ev.lb[i], ev.ub[i]))
            .collect();
        Self {
            s: s.clone(),
            n,
            mi,
            me,
            x,
            f: 0.0,
            g: vec![0.0; mi],
            h: vec![0.0; me],
            grad: vec![0.0; n],
            jg: vec![0.0; mi * n],
            jh: vec![0.0; me * n],
            lambda,
            mu,
            b,
            b_warm,
            nu,
            xt: vec![0.0; n],
            gt: vec![0.0; mi],
            ht: vec![0.0; me],
            grad_n: vec![0.0; n],
            jg_n: vec![0.0; mi * n],
            jh_n: vec![0.0; me * n],
            w1: vec![0.0; n],
            w2: vec![0.0; n],
            w3: vec![0.0; n],
            wn: vec![0.0; n],
            wnn: vec![0.0; n * n],
            g_old: vec![0.0; mi],
            h_old: vec![0.0; me],
            d: vec![0.0; n],
            lam_qp: vec![0.0; mi],
            mu_qp: vec![0.0; me],
            zb: vec![0.0; n],
            lin_viol: 0.0,
            hess: vec![0.0; n * n],
        }
    }

    fn outcome(
        &self,
        status: Status,
        iterations: usize,
        backend_status: &str,
        kkt: Option<f64>,
    ) -> Outcome {
        let mut o = Outcome::new(
            status,
            self.x.clone(),
            iterations,
            backend_status.to_string(),
        );
        o.kkt_residual = kkt;
        o.multipliers_ineq = Some(self.lambda.clone());
        o.multipliers_eq = Some(self.mu.clone());
        if self.s.hessian == HessianMode::Bfgs {
            o.hessian = Some(self.b.clone());
        }
        o
    }

    /// The SQP loop. `Err` only for a broken QP setup; every other ending is an `Outcome`.
    fn iterate(&mut self, ev: &mut Evaluator<'_, '_>) -> Result<Outcome, OptimError> {
        let (n, mi, me) = (self.n, self.mi, self.me);
        let lb = ev.lb.clone();
        let ub = ev.ub.clone();
        macro_rules! tryev {
            ($e:expr, $it:expr, $kkt:expr) => {
                match $e {
                    Ok(v) => v,
                    Err(a) => return Ok(self.outcome(a.status(), $it, "stopped", $kkt)),
                }
            };
        }
        self.f = tryev!(ev.eval(&self.x, &mut self.g, &mut self.h), 0, None);
        tryev!(
            ev.derivatives(
                &self.x,
                self.f,
                &self.g,
                &self.h,
                &mut self.grad,
                &mut self.jg,
                &mut self.jh
            ),
            0,
            None
        );
        let all_ineq: Vec<usize> = (0..mi).collect();
        let all_up: Vec<usize> = (0..n).filter(|&j| ub[j].is_finite()).collect();
        let all_lo: Vec<usize> = (0..n).filter(|&j| lb[j].is_finite()).collect();
        let (rho_el, qp_iter) = (self.s.elastic_penalty, self.s.qp_max_iterations);
        let mut qp = Qp::new(
            n,
            mi,
            me,
            all_ineq.clone(),
            all_up.clone(),
            all_lo.clone(),
            false,
            rho_el,
            qp_iter,
        );
        let mut qp_el: Option<Qp> = None;
        // Screening radius: 0 for the first QP (only rows that are violated, active or have a
        // positive warm-start multiplier; the check after the solve adds the rest as needed),
        // then a quarter of the last step (SQP steps shrink; misses are caught the same way).
        // (Small QPs keep every row: rebuilding clarabel for a new row set costs more there.)
        let screening = self.s.qp_screening && mi + all_up.len() + all_lo.len() > 4 * n;
        let mut radius: Option<f64> = Some(0.0);
        let mut last_kkt = None;
        let mut resets = 0usize;
        let mut first_update = !self.b_warm;
        for it in 1..=self.s.max_iterations {
            tryev!(ev.check_time(), it - 1, last_kkt);
            // Hessian model
            match self.s.hessian {
                HessianMode::Bfgs => {}
                HessianMode::Exact | HessianMode::GaussNewton => {
                    let r = if self.s.hessian == HessianMode::Exact {
                        let (x, lam, mu, hs) = (&self.x, &self.lambda, &self.mu, &mut self.hess);
                        ev.problem()
                            .as_lagrangian_hessian()
                            .map(|p| p.lagrangian_hessian(x, 1.0, lam, mu, hs))
                    } else {
                        let (x, hs) = (&self.x, &mut self.hess);
                        ev.problem()
                            .as_gauss_newton_hessian()
                            .map(|p| p.gauss_newton_hessian(x, hs))
                    };
                    ev.count_hessian();
                    match r {
                        Some(Ok(())) if self.hess.iter().all(|v| v.is_finite()) => {}
                        Some(Err(e)) => {
                            let _ = ev.fail::<()>(crate::eval::Abort::Evaluation(format!(
                                "Hessian evaluation failed: {e}"
                            )));
                            return Ok(self.outcome(
                                Status::EvaluationFailed,
                                it - 1,
                                "stopped",
                                last_kkt,
                            ));
                        }
                        _ => {
                            let _ = ev.fail::<()>(crate::eval::Abort::Evaluation(
                                "Hessian is not finite".into(),
                            ));
                            return Ok(self.outcome(
                                Status::EvaluationFailed,
                                it - 1,
                                "stopped",
                                last_kkt,
                            ));
                        }
                    }
                    self.convexify_hessian(&lb, &ub);
                }
            }
            // QP accuracy (inexact QPs far from the solution cost more SQP iterations than
            // they save in clarabel iterations, so it is fixed)
            let qp_tol = 1e-10;
            // QP subproblem, over the screened rows; rows left out are checked afterwards
            if screening && let Some(r) = radius {
                let (ri, ru, rl) = self.screen(r, &qp, &lb, &ub);
                if ri != qp.ineq || ru != qp.up || rl != qp.lo {
                    qp = Qp::new(n, mi, me, ri, ru, rl, false, rho_el, qp_iter);
                }
            }
            let mut elastic = false;
            let mut res;
            let mut rounds = 0;
            loop {
                qp.set_data(
                    &self.b, &self.grad, &self.jg, &self.jh, &self.g, &self.h, &self.x, &lb, &ub,
                );
                res = qp.solve(qp_tol)?;
                if !matches!(res, QpResult::Solved) {
                    break;
                }
                let Some((ri, ru, rl)) = self.add_violated(&qp, &lb, &ub) else {
                    break;
                };
                rounds += 1;
                qp = if rounds < 8 {
                    Qp::new(n, mi, me, ri, ru, rl, false, rho_el, qp_iter)
                } else {
                    Qp::new(
                        n,
                        mi,
                        me,
                        all_ineq.clone(),
                        all_up.clone(),
                        all_lo.clone(),
                        false,
                        rho_el,
                        qp_iter,
                    )
                };
            }
            let res = match res {
                QpResult::Solved => QpResult::Solved,
                other => {
                    if let QpResult::Failed(st) = &other
                        && *st == SolverStatus::MaxTime
                    {
                        let _ = ev.fail::<()>(crate::eval::Abort::MaxTime);
                        return Ok(self.outcome(Status::MaxTime, it - 1, "QP MaxTime", last_kkt));
                    }
                    // inconsistent (or troublesome) linearization: elastic QP
                    let qe = qp_el.get_or_insert_with(|| {
                        Qp::new(
                            n,
                            mi,
                            me,
                            all_ineq.clone(),
                            all_up.clone(),
                            all_lo.clone(),
                            true,
                            rho_el,
                            qp_iter,
                        )
                    });
                    qe.set_data(
                        &self.b, &self.grad, &self.jg, &self.jh, &self.g, &self.h, &self.x, &lb,
                        &ub,
                    );
                    elastic = true;
                    qe.solve(qp_tol)?
                }
            };
            if !matches!(res, QpResult::Solved) {
                // a QP with a PD Hessian and consistent bounds should not fail: reset the Hessian once
                if resets < 2 && self.s.hessian == HessianMode::Bfgs {
                    resets += 1;
                    self.reset_hessian();
                    continue;
                }
                let msg = match res {
                    QpResult::Failed(st) => format!("QP subproblem failed: {st:?}"),
                    _ => "elastic QP infeasible".to_string(),
                };
                return Ok(self.outcome(Status::NumericalFailure, it - 1, &msg, last_kkt));
            }
            {
                let q: &Qp = if elastic {
                    qp_el.as_ref().unwrap_or(&qp)
                } else {
                    &qp
                };
                self.d.copy_from_slice(&q.d);
                self.lam_qp.copy_from_slice(&q.lambda);
                self.mu_qp.copy_from_slice(&q.mu);
                self.zb.copy_from_slice(&q.z_bound);
                self.lin_viol = q.lin_viol;
            }
            // KKT test at x with the QP multipliers
            lagrangian_gradient(
                &self.grad,
                &self.jg,
                &self.jh,
                &self.lam_qp,
                &self.mu_qp,
                &mut self.w1,
            );
            for j in 0..n {
                self.w1[j] += self.zb[j];
            }
            let stat = inf_norm(&self.w1);
            let gscale = inf_norm(&self.grad).max(1.0);
            let viol = ev.violation(&self.x, &self.g, &self.h);
            let mut compl = 0.0f64;
            for i in 0..mi {
                compl = compl.max(self.lam_qp[i] * self.g[i].abs());
            }
            for j in 0..n {
                let zb = self.zb[j];
                if zb > 0.0 {
                    compl = compl.max(zb * (ub[j] - self.x[j]).abs());
                } else if zb < 0.0 {
                    compl = compl.max(-zb * (self.x[j] - lb[j]).abs());
                }
            }
            last_kkt = Some(stat);
            let (st_tol, fe_tol, co_tol) = (
                self.s.stationarity_tol,
                self.s.feasibility_tol,
                self.s.complementarity_tol,
            );
            let kkt_ok = |f: f64| {
                stat <= f * st_tol * gscale && viol <= fe_tol && compl <= f * co_tol * gscale
            };
            let dn = inf_norm(&self.d);
            if kkt_ok(1.0) {
                self.take_qp_multipliers();
                return Ok(self.outcome(
                    Status::Converged,
                    it,
                    "KKT conditions satisfied",
                    last_kkt,
                ));
            }
            let xscale = inf_norm(&self.x).max(1.0);
            if dn <= self.s.step_tol * xscale {
                self.take_qp_multipliers();
                if kkt_ok(100.0) {
                    return Ok(self.outcome(
                        Status::Converged,
                        it,
                        "step below step_tol, KKT nearly satisfied",
                        last_kkt,
                    ));
                }
                if elastic && viol > fe_tol {
                    return Ok(self.outcome(
                        Status::Infeasible,
                        it,
                        "elastic step vanished at an infeasible point (local minimizer of the violation)",
                        last_kkt,
                    ));
                }
                return Ok(self.outcome(
                    Status::NumericalFailure,
                    it,
                    "step below step_tol but KKT conditions not met",
                    last_kkt,
                ));
            }
            // penalty parameter
            mat_vec(&self.b, &self.d, &mut self.w2);
            let dbd = dot(&self.d, &self.w2);
            let gd = dot(&self.grad, &self.d);
            let c1 = l1_violation(&self.g, &self.h);
            let lam_max = inf_norm(&self.lam_qp).max(inf_norm(&self.mu_qp));
            let mut nu_req = lam_max * 1.1;
            let dec = c1 - self.lin_viol;
            if dec > 1e-14 * (1.0 + c1) {
                nu_req = nu_req.max((gd + 0.5 * dbd) / (0.5 * dec));
            }
            if self.nu < nu_req {
                self.nu = nu_req.max(1.5 * self.nu).max(1e-8);
            }
            let phi0 = self.f + self.nu * c1;
            let mut dphi = gd - self.nu * dec;
            if dphi >= 0.0 {
                dphi = -dbd.max(1e-16);
            }
            // line search with second-order correction
            let mut alpha = 1.0;
            let mut accepted = false;
            let mut tried_soc = false;
            let mut step_norm = 0.0;
            while alpha >= self.s.min_step {
                for j in 0..n {
                    self.xt[j] = (self.x[j] + alpha * self.d[j]).clamp(lb[j], ub[j]);
                }
                let ft = tryev!(ev.eval(&self.xt, &mut self.gt, &mut self.ht), it, last_kkt);
                let phit = ft + self.nu * l1_violation(&self.gt, &self.ht);
                if phit <= phi0 + self.s.armijo * alpha * dphi {
                    self.f = ft;
                    accepted = true;
                    step_norm = alpha * dn;
                    break;
                }
                if alpha == 1.0
                    && !tried_soc
                    && self.s.second_order_correction
                    && !elastic
                    && mi + me > 0
                {
                    tried_soc = true;
                    // constants c(x+d) - J d; only b changes in the QP
                    for i in 0..mi {
                        self.gt[i] -= dot(&self.jg[i * n..(i + 1) * n], &self.d);
                    }
                    for i in 0..me {
                        self.ht[i] -= dot(&self.jh[i * n..(i + 1) * n], &self.d);
                    }
                    qp.set_constants(&self.gt, &self.ht);
                    let soc = qp.solve(qp_tol)?;
                    if matches!(soc, QpResult::Solved) {
                        for j in 0..n {
                            self.xt[j] = (self.x[j] + qp.d[j]).clamp(lb[j], ub[j]);
                        }
                        let fs =
                            tryev!(ev.eval(&self.xt, &mut self.gt, &mut self.ht), it, last_kkt);
                        let phis = fs + self.nu * l1_violation(&self.gt, &self.ht);
                        if phis <= phi0 + self.s.armijo * dphi {
                            self.f = fs;
                            accepted = true;
                            step_norm = inf_norm(&qp.d);
                            break;
                        }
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
            if !accepted {
                if resets < 2 && self.s.hessian == HessianMode::Bfgs {
                    resets += 1;
                    self.reset_hessian();
                    continue;
                }
                self.take_qp_multipliers();
                if kkt_ok(100.0) {
                    return Ok(self.outcome(
                        Status::Converged,
                        it,
                        "line search stalled, KKT nearly satisfied",
                        last_kkt,
                    ));
                }
                if elastic && viol > fe_tol {
                    return Ok(self.outcome(
                        Status::Infeasible,
                        it,
                        "line search failed in elastic mode at an infeasible point (likely locally infeasible)",
                        last_kkt,
                    ));
                }
                return Ok(self.outcome(
                    Status::NumericalFailure,
                    it,
                    "line search failed",
                    last_kkt,
                ));
            }
            resets = 0;
            radius = Some(0.25 * step_norm);
            // accept: new point, new derivatives
            self.g_old.copy_from_slice(&self.g);
            self.h_old.copy_from_slice(&self.h);
            self.g.copy_from_slice(&self.gt);
            self.h.copy_from_slice(&self.ht);
            tryev!(
                ev.derivatives(
                    &self.xt,
                    self.f,
                    &self.gt,
                    &self.ht,
                    &mut self.grad_n,
                    &mut self.jg_n,
                    &mut self.jh_n
                ),
                it,
                last_kkt
            );
            if self.s.hessian == HessianMode::Bfgs {
                // s = x+ - x, y = ∇L(x+) - ∇L(x), both with the new multipliers
                for j in 0..n {
                    self.w3[j] = self.xt[j] - self.x[j];
                }
                lagrangian_gradient(
                    &self.grad_n,
                    &self.jg_n,
                    &self.jh_n,
                    &self.lam_qp,
                    &self.mu_qp,
                    &mut self.w1,
                );
                lagrangian_gradient(
                    &self.grad,
                    &self.jg,
                    &self.jh,
                    &self.lam_qp,
                    &self.mu_qp,
                    &mut self.w2,
                );
                for j in 0..n {
                    self.w1[j] -= self.w2[j];
                }
                if first_update && self.s.bfgs_initial_scaling {
                    let sy = dot(&self.w3, &self.w1);
                    let yy = dot(&self.w1, &self.w1);
                    if sy > 0.0 && yy > 0.0 {
                        let scale = yy / sy;
                        self.b.iter_mut().for_each(|v| *v = 0.0);
                        for i in 0..n {
                            self.b[i * n + i] = scale;
                        }
                        first_update = false;
                    }
                }
                if !bfgs_update(
                    &mut self.b,
                    &self.w3,
                    &self.w1,
                    self.s.bfgs_damping,
                    &mut self.w2,
                    &mut self.wn,
                ) {
                    self.reset_hessian();
                }
            }
            self.take_qp_multipliers();
            std::mem::swap(&mut self.x, &mut self.xt);
            std::mem::swap(&mut self.grad, &mut self.grad_n);
            std::mem::swap(&mut self.jg, &mut self.jg_n);
            std::mem::swap(&mut self.jh, &mut self.jh_n);
            let viol = ev.violation(&self.x, &self.g, &self.h);
            tryev!(
                ev.observe(it, &self.x, self.f, viol, Some(step_norm), last_kkt),
                it,
                last_kkt
            );
        }
        Ok(self.outcome(
            Status::MaxIterations,
            self.s.max_iterations,
            "iteration limit",
            last_kkt,
        ))
    }

    /// Whether inequality `i` is (predicted) active: positive multiplier or nearly binding.
    /// (Interior-point multipliers of inactive constraints are tiny but positive, hence the
    /// relative threshold.)
    fn ineq_active(&self, i: usize, lam: &[f64]) -> bool {
        lam[i] > mult_threshold(lam) || self.g[i] > -1e-8 * (1.0 + self.g[i].abs())
    }

    /// Exact / Gauss-Newton mode: makes the Hessian in `self.hess` positive definite for the
    /// QP without spoiling Newton steps. If it is indefinite, curvature `ρ JₐᵀJₐ` along the
    /// predicted active constraints is added first (this leaves the equality-constrained QP
    /// step unchanged and is positive definite whenever the reduced Hessian is, by Finsler's
    /// lemma); only if that fails is a multiple of the identity added.
    fn convexify_hessian(&mut self, lb: &[f64], ub: &[f64]) {
        let n = self.n;
        for i in 0..n {
            for j in i + 1..n {
                let v = 0.5 * (self.hess[i * n + j] + self.hess[j * n + i]);
                self.hess[i * n + j] = v;
                self.hess[j * n + i] = v;
            }
        }
        self.wnn.copy_from_slice(&self.hess);
        if cholesky(&mut self.wnn, n) {
            self.b.copy_from_slice(&self.hess);
            return;
        }
        let scale = (0..n)
            .map(|i| self.hess[i * n + i].abs())
            .fold(0.0, f64::max)
            .max(1e-8);
        // the active rows: all equalities, active inequalities, active bounds
        let mut rows: Vec<usize> = Vec::new();
        for i in 0..self.mi {
            if self.ineq_active(i, &self.lambda) {
                rows.push(i);
            }
        }
        let mut jnorm = 0.0f64;
        for &i in &rows {
            jnorm = jnorm.max(dot(
                &self.jg[i * n..(i + 1) * n],
                &self.jg[i * n..(i + 1) * n],
            ));
        }
        for i in 0..self.me {
            jnorm = jnorm.max(dot(
                &self.jh[i * n..(i + 1) * n],
                &self.jh[i * n..(i + 1) * n],
            ));
        }
        let zb_thr = mult_threshold(&self.zb);
        let bound_active: Vec<usize> = (0..n)
            .filter(|&j| self.zb[j].abs() > zb_thr || self.x[j] <= lb[j] || self.x[j] >= ub[j])
            .collect();
        if !bound_active.is_empty() {
            jnorm = jnorm.max(1.0);
        }
        if !rows.is_empty() || self.me > 0 || !bound_active.is_empty() {
            let mut rho = scale / jnorm.max(1e-12);
            for _ in 0..3 {
                self.b.copy_from_slice(&self.hess);
                for &i in &rows {
                    let r = &self.jg[i * n..(i + 1) * n];
                    for a in 0..n {
                        if r[a] != 0.0 {
                            for c in 0..n {
                                self.b[a * n + c] += rho * r[a] * r[c];
                            }
                        }
                    }
                }
                for i in 0..self.me {
                    let r = &self.jh[i * n..(i + 1) * n];
                    for a in 0..n {
                        if r[a] != 0.0 {
                            for c in 0..n {
                                self.b[a * n + c] += rho * r[a] * r[c];
                            }
                        }
                    }
                }
                for &j in &bound_active {
                    self.b[j * n + j] += rho;
                }
                self.wnn.copy_from_slice(&self.b);
                if cholesky(&mut self.wnn, n) {
                    return;
                }
                rho *= 10.0;
            }
        }
        // Indefinite on the predicted null space too (e.g. near a saddle): flip and floor the
        // eigenvalues ("absolute-value" modification), which keeps Newton scaling.
        self.b.copy_from_slice(&self.hess);
        if !eigen_modify(&mut self.b, n, &mut self.wnn) {
            self.b.copy_from_slice(&self.hess);
            regularize(&mut self.b, n, &mut self.wnn);
        }
    }

    /// Rows of the next QP: an inequality is kept if it may become active within a step of
    /// ∞-norm `radius` (`gᵢ >= −‖∇gᵢ‖₁·radius`), if its multiplier is positive, or
    /// (hysteresis) if it was in the last QP and `gᵢ >= −10‖∇gᵢ‖₁·radius`; bounds likewise.
    fn screen(
        &self,
        radius: f64,
        qp: &Qp,
        lb: &[f64],
        ub: &[f64],
    ) -> (Vec<usize>, Vec<usize>, Vec<usize>) {
        let n = self.n;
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
        let zthr = mult_threshold(&self.zb);
        let keep = |dist: f64, active: bool, prev: bool| {
            dist <= radius || active || (prev && dist <= 20.0 * radius)
        };
        let up = (0..n)
            .filter(|&j| {
                ub[j].is_finite() && keep(ub[j] - self.x[j], self.zb[j] > zthr, qp.up.contains(&j))
            })
            .collect();
        let lo = (0..n)
            .filter(|&j| {
                lb[j].is_finite() && keep(self.x[j] - lb[j], self.zb[j] < -zthr, qp.lo.contains(&j))
            })
            .collect();
        (ineq, up, lo)
    }

    /// After a screened QP: the rows it left out that its step violates, merged with the rows
    /// it had (`None` if there are none).
    fn add_violated(
        &self,
        qp: &Qp,
        lb: &[f64],
        ub: &[f64],
    ) -> Option<(Vec<usize>, Vec<usize>, Vec<usize>)> {
        let n = self.n;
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

    fn take_qp_multipliers(&mut self) {
        self.lambda.copy_from_slice(&self.lam_qp);
        self.mu.copy_from_slice(&self.mu_qp);
    }

    fn reset_hessian(&mut self) {
        let n = self.n;
        self.b.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            self.b[i * n + i] = 1.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_detects_indefinite() {
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky(&mut a, 2));
        let mut b = vec![4.0, 2.0, 2.0, 3.0];
        assert!(cholesky(&mut b, 2));
        assert!((b[0] - 2.0).abs() < 1e-15);
    }

    #[test]
    fn regularize_makes_pd() {
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        let mut w = vec![0.0; 4];
        let d = regularize(&mut a, 2, &mut w);
        assert!(d > 0.0 && d.is_finite());
        let mut c = a.clone();
        assert!(cholesky(&mut c, 2));
    }

    #[test]
    fn eigen_modify_flips_negative_eigenvalues() {
        // eigenvalues 3 and -1
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        let mut w = vec![0.0; 4];
        assert!(eigen_modify(&mut a, 2, &mut w));
        // |Λ| = diag(3, 1) in the same eigenbasis: [[2, 1], [1, 2]]
        for (got, want) in a.iter().zip([2.0, 1.0, 1.0, 2.0]) {
            assert!((got - want).abs() < 1e-12, "{a:?}");
        }
    }

    #[test]
    fn damped_bfgs_keeps_pd() {
        let mut b = vec![1.0, 0.0, 0.0, 1.0];
        let s = [1.0, 0.0];
        let y = [-1.0, 0.5]; // negative curvature: damping must keep B PD
        let mut w1 = vec![0.0; 2];
        let mut w2 = vec![0.0; 2];
        assert!(bfgs_update(&mut b, &s, &y, 0.2, &mut w1, &mut w2));
        let mut c = b.clone();
        assert!(cholesky(&mut c, 2));
    }
}
