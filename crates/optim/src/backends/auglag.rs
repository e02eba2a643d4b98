//! `argmin-auglag-lbfgs`: an augmented-Lagrangian method (Powell–Hestenes–Rockafellar, as in
//! LANCELOT / ALGENCAN) whose unconstrained inner problems are solved by argmin's L-BFGS with
//! a Moré–Thuente line search (argmin has no constrained solvers; this backend adds the
//! constraint handling around it).
//!
//! The inner function, for penalty `ρ`, multipliers `λ >= 0` (inequalities and finite bounds)
//! and `μ` (equalities), is
//!
//! ```text
//! L(x) = f(π(x)) + Σⱼ (μⱼ hⱼ + ρ/2 hⱼ²) + 1/(2ρ) Σᵢ (max(0, λᵢ + ρ gᵢ)² − λᵢ²)
//! ```
//!
//! where `π` clamps `x` into the box, so the problem is never evaluated outside its bounds;
//! the bounds themselves enter as inequalities `l − x <= 0`, `x − u <= 0` (evaluated at the
//! unclamped `x`). After each inner solve the multipliers are updated
//! (`λ ← max(0, λ + ρg)`, `μ ← μ + ρh`) and `ρ` grows by `penalty_growth` when the
//! complementarity-aware infeasibility did not halve. Converged when the worst violation is
//! below `feasibility_tol` and the projected KKT stationarity below `stationarity_tol`.

use std::cell::RefCell;

use argmin::core::{CostFunction, Error as ArgminError, Executor, Gradient, State};
use argmin::solver::linesearch::MoreThuenteLineSearch;
use argmin::solver::quasinewton::LBFGS;

use softplan_dense::inf_norm;

use crate::eval::{BackendResult, EvalLimits, Evaluator};
use crate::{AugLagSettings, Observer, OptimError, Optimizer, Problem, Report, Status, WarmStart};

/// Registry name of this backend.
pub const NAME: &str = "argmin-auglag-lbfgs";

/// The augmented-Lagrangian backend on argmin's L-BFGS (`argmin-auglag-lbfgs`).
#[derive(Debug, Clone)]
pub struct AugLag {
    settings: AugLagSettings,
}

impl AugLag {
    /// An augmented-Lagrangian backend with validated settings.
    pub fn new(settings: AugLagSettings) -> Result<Self, OptimError> {
        settings.validate()?;
        Ok(Self { settings })
    }

    /// The settings in use.
    pub fn settings(&self) -> &AugLagSettings {
        &self.settings
    }
}

/// Shared state of the inner solves (argmin's problem traits take `&self`).
struct Inner<'p, 'o> {
    ev: Evaluator<'p, 'o>,
    rho: f64,
    lambda: Vec<f64>,
    mu: Vec<f64>,
    /// multipliers of the finite bounds: upper then lower, in `up` / `lo` order
    lam_up: Vec<f64>,
    lam_lo: Vec<f64>,
    up: Vec<usize>,
    lo: Vec<usize>,
    // scratch at the clamped point
    xc: Vec<f64>,
    g: Vec<f64>,
    h: Vec<f64>,
    grad: Vec<f64>,
    jg: Vec<f64>,
    jh: Vec<f64>,
    // best inner point (lowest L) of the current inner solve
    best_l: f64,
    best_x: Vec<f64>,
}

impl<'p, 'o> Inner<'p, 'o> {
    /// The state of a solve from `start`: its multipliers (inequalities clipped at 0) or zeros,
    /// the bound multipliers zero, the penalty `rho`.
    fn new(ev: Evaluator<'p, 'o>, start: &WarmStart, rho: f64) -> Self {
        let (n, mi, me) = (ev.n, ev.mi, ev.me);
        let up: Vec<usize> = (0..n).filter(|&j| ev.ub[j].is_finite()).collect();
        let lo: Vec<usize> = (0..n).filter(|&j| ev.lb[j].is_finite()).collect();
        let lambda = start
            .multipliers_ineq
            .clone()
            .map(|l| l.into_iter().map(|v| v.max(0.0)).collect())
            .unwrap_or_else(|| vec![0.0; mi]);
        let mu = start
            .multipliers_eq
            .clone()
            .unwrap_or_else(|| vec![0.0; me]);
        Inner {
            ev,
            rho,
            lambda,
            mu,
            lam_up: vec![0.0; up.len()],
            lam_lo: vec![0.0; lo.len()],
            up,
            lo,
            xc: vec![0.0; n],
            g: vec![0.0; mi],
            h: vec![0.0; me],
            grad: vec![0.0; n],
            jg: vec![0.0; mi * n],
            jh: vec![0.0; me * n],
            best_l: f64::INFINITY,
            best_x: Vec::new(),
        }
    }

    /// The first-order multiplier update at `x` with constraint values `g`, `h`
    /// (`λ ← max(0, λ + ρg)`, `μ ← μ + ρh`, the same for the finite bounds); returns the
    /// complementarity-aware infeasibility before the update.
    fn update_multipliers(&mut self, x: &[f64], g: &[f64], h: &[f64]) -> f64 {
        let rho = self.rho;
        let mut infeas = 0.0f64;
        for i in 0..g.len() {
            infeas = infeas.max(g[i].max(-self.lambda[i] / rho).abs());
            self.lambda[i] = (self.lambda[i] + rho * g[i]).max(0.0);
        }
        for j in 0..h.len() {
            infeas = infeas.max(h[j].abs());
            self.mu[j] += rho * h[j];
        }
        for k in 0..self.up.len() {
            let j = self.up[k];
            self.lam_up[k] = (self.lam_up[k] + rho * (x[j] - self.ev.ub[j])).max(0.0);
        }
        for k in 0..self.lo.len() {
            let j = self.lo[k];
            self.lam_lo[k] = (self.lam_lo[k] + rho * (self.ev.lb[j] - x[j])).max(0.0);
        }
        infeas
    }

    /// The projected KKT stationarity `‖∇f + Jgᵀλ + Jhᵀμ‖∞` at `x` (components pushing out of
    /// an active bound dropped) with the updated multipliers, and the gradient's scale
    /// `max(1, ‖∇f‖∞)`; `None` when the derivatives fail.
    fn stationarity(&mut self, x: &[f64], f: f64, g: &[f64], h: &[f64]) -> Option<(f64, f64)> {
        let (n, mi, me) = (x.len(), g.len(), h.len());
        let mut grad = vec![0.0; n];
        let mut jg = vec![0.0; mi * n];
        let mut jh = vec![0.0; me * n];
        if self
            .ev
            .derivatives(x, f, g, h, &mut grad, &mut jg, &mut jh)
            .is_err()
        {
            return None;
        }
        let gscale = inf_norm(&grad).max(1.0);
        let mut r = grad.clone();
        for i in 0..mi {
            for c in 0..n {
                r[c] += self.lambda[i] * jg[i * n + c];
            }
        }
        for j in 0..me {
            for c in 0..n {
                r[c] += self.mu[j] * jh[j * n + c];
            }
        }
        for c in 0..n {
            if x[c] <= self.ev.lb[c] {
                r[c] = r[c].min(0.0);
            }
            if x[c] >= self.ev.ub[c] {
                r[c] = r[c].max(0.0);
            }
        }
        Some((inf_norm(&r), gscale))
    }

    fn clamp_into(&mut self, x: &[f64]) {
        for j in 0..x.len() {
            self.xc[j] = x[j].clamp(self.ev.lb[j], self.ev.ub[j]);
        }
    }

    /// The augmented Lagrangian at `x` (and its gradient if `grad_out` is given).
    fn value(&mut self, x: &[f64], grad_out: Option<&mut Vec<f64>>) -> Result<f64, ArgminError> {
        let n = x.len();
        self.clamp_into(x);
        let xc = std::mem::take(&mut self.xc);
        let r = self.ev.eval(&xc, &mut self.g, &mut self.h);
        let f = match r {
            Ok(f) => f,
            Err(_) => {
                self.xc = xc;
                return Err(ArgminError::msg("evaluation stopped"));
            }
        };
        let rho = self.rho;
        let mut l = f;
        for (j, &hj) in self.h.iter().enumerate() {
            l += self.mu[j] * hj + 0.5 * rho * hj * hj;
        }
        for (i, &gi) in self.g.iter().enumerate() {
            let t = (self.lambda[i] + rho * gi).max(0.0);
            l += (t * t - self.lambda[i] * self.lambda[i]) / (2.0 * rho);
        }
        for (k, &j) in self.up.iter().enumerate() {
            let t = (self.lam_up[k] + rho * (x[j] - self.ev.ub[j])).max(0.0);
            l += (t * t - self.lam_up[k] * self.lam_up[k]) / (2.0 * rho);
        }
        for (k, &j) in self.lo.iter().enumerate() {
            let t = (self.lam_lo[k] + rho * (self.ev.lb[j] - x[j])).max(0.0);
            l += (t * t - self.lam_lo[k] * self.lam_lo[k]) / (2.0 * rho);
        }
        if let Some(out) = grad_out {
            let r = self.ev.derivatives(
                &xc,
                f,
                &self.g,
                &self.h,
                &mut self.grad,
                &mut self.jg,
                &mut self.jh,
            );
            if r.is_err() {
                self.xc = xc;
                return Err(ArgminError::msg("evaluation stopped"));
            }
            out.clear();
            out.extend_from_slice(&self.grad);
            for (i, &gi) in self.g.iter().enumerate() {
                let t = (self.lambda[i] + rho * gi).max(0.0);
                if t != 0.0 {
                    for c in 0..n {
                        out[c] += t * self.jg[i * n + c];
                    }
                }
            }
            for (j, &hj) in self.h.iter().enumerate() {
                let t = self.mu[j] + rho * hj;
                for c in 0..n {
                    out[c] += t * self.jh[j * n + c];
                }
            }
            // f∘π has zero derivative in clamped coordinates
            for c in 0..n {
                if x[c] != xc[c] {
                    out[c] = 0.0;
                }
            }
            for (k, &j) in self.up.iter().enumerate() {
                out[j] += (self.lam_up[k] + rho * (x[j] - self.ev.ub[j])).max(0.0);
            }
            for (k, &j) in self.lo.iter().enumerate() {
                out[j] -= (self.lam_lo[k] + rho * (self.ev.lb[j] - x[j])).max(0.0);
            }
        }
        self.xc = xc;
        if l < self.best_l {
            self.best_l = l;
            self.best_x.clear();
            self.best_x.extend_from_slice(x);
        }
        Ok(l)
    }
}

/// The argmin-facing problem: a shared reference to the inner state.
struct AlProblem<'a, 'p, 'o>(&'a RefCell<Inner<'p, 'o>>);

impl CostFunction for AlProblem<'_, '_, '_> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, x: &Self::Param) -> Result<f64, ArgminError> {
        self.0.borrow_mut().value(x, None)
    }
}

impl Gradient for AlProblem<'_, '_, '_> {
    type Param = Vec<f64>;
    type Gradient = Vec<f64>;
    fn gradient(&self, x: &Self::Param) -> Result<Vec<f64>, ArgminError> {
        let mut g = Vec::with_capacity(x.len());
        self.0.borrow_mut().value(x, Some(&mut g))?;
        Ok(g)
    }
}

/// The inner solve of outer iteration `outer`: argmin's L-BFGS on the augmented Lagrangian from
/// `x`, to the gradient tolerance `max(0.1^outer, stationarity_tol / 10)`; its best point, or
/// `None` when argmin stopped without one (then the best point the evaluations saw is used).
fn inner_solve(
    inner: &RefCell<Inner<'_, '_>>,
    x: &[f64],
    s: &AugLagSettings,
    outer: usize,
) -> Result<Option<Vec<f64>>, OptimError> {
    let eps = (0.1f64.powi(outer as i32)).max(s.stationarity_tol * 0.1);
    {
        let mut st = inner.borrow_mut();
        st.best_l = f64::INFINITY;
        st.best_x.clear();
    }
    let solver = match LBFGS::new(MoreThuenteLineSearch::new(), s.lbfgs_memory)
        .with_tolerance_grad(eps)
        .and_then(|l| l.with_tolerance_cost(0.0))
    {
        Ok(l) => l,
        Err(e) => {
            return Err(OptimError::Backend {
                backend: NAME,
                message: format!("argmin rejected the L-BFGS settings: {e}"),
            });
        }
    };
    let res = Executor::new(AlProblem(inner), solver)
        .configure(|c| c.param(x.to_vec()).max_iters(s.max_inner_iterations))
        .run();
    Ok(match res {
        Ok(r) => r
            .state
            .get_best_param()
            .cloned()
            .or_else(|| r.state.get_param().cloned()),
        Err(_) => None,
    })
}

impl Optimizer for AugLag {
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
        let ev = Evaluator::new(problem, start, observer, s.eval_options())?;
        let n = ev.n;
        let inner = RefCell::new(Inner::new(ev, start, s.penalty_initial));
        let mut x = start.x.clone();
        let mut prev_infeas = f64::INFINITY;
        let mut status = Status::MaxIterations;
        let mut text = String::from("outer iteration limit");
        let mut kkt = None;
        let mut iterations = 0;
        for outer in 1..=s.max_outer_iterations {
            iterations = outer;
            let inner_x = inner_solve(&inner, &x, &s, outer)?;
            let mut st = inner.borrow_mut();
            if st.ev.aborted().is_some() {
                text = "stopped".into();
                break;
            }
            let cand = inner_x.unwrap_or_else(|| st.best_x.clone());
            if cand.len() == n {
                x = cand;
            }
            // multiplier update and convergence test at the clamped point
            for j in 0..n {
                x[j] = x[j].clamp(st.ev.lb[j], st.ev.ub[j]);
            }
            let (mut g, mut h) = (vec![0.0; st.ev.mi], vec![0.0; st.ev.me]);
            let f = match st.ev.eval(&x, &mut g, &mut h) {
                Ok(f) => f,
                Err(_) => break,
            };
            let infeas = st.update_multipliers(&x, &g, &h);
            let Some((stat, gscale)) = st.stationarity(&x, f, &g, &h) else {
                break;
            };
            kkt = Some(stat);
            let viol = st.ev.violation(&x, &g, &h);
            if st.ev.observe(outer, &x, f, viol, None, Some(stat)).is_err() {
                text = "stopped".into();
                break;
            }
            if viol <= s.feasibility_tol
                && stat <= s.stationarity_tol * gscale
                && infeas <= s.feasibility_tol.max(1e-12) * 10.0
            {
                status = Status::Converged;
                text = "KKT conditions satisfied".into();
                break;
            }
            if infeas > 0.5 * prev_infeas {
                if st.rho >= s.penalty_max {
                    if outer > 3 && viol > s.feasibility_tol {
                        status = Status::Infeasible;
                        text = "penalty at its maximum and the violation does not decrease".into();
                        break;
                    }
                } else {
                    st.rho = (st.rho * s.penalty_growth).min(s.penalty_max);
                }
            }
            prev_infeas = infeas;
        }
        let st = inner.into_inner();
        let mut out = BackendResult::new(status, x, iterations, text);
        out.kkt_residual = kkt;
        out.multipliers_ineq = Some(st.lambda.clone());
        out.multipliers_eq = Some(st.mu.clone());
        Ok(st.ev.finish(NAME, out))
    }
}
