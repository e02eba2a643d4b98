//! The evaluation layer every backend goes through: input validation, call counting,
//! NaN / error detection, time and evaluation limits, finite-difference fallbacks, observer
//! calls, best-point tracking, and assembling the [`Report`].

mod finite_diff;
mod options;
mod validate;

pub(crate) use options::{EvalLimits, EvalOptions};
pub(crate) use validate::validate_input;

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use crate::{
    Control, EvalCounts, FiniteDifference, FiniteDifferenceUse, IterationRecord, Observer,
    OptimError, Problem, Report, Status, WarmStart,
};

/// Why the evaluation layer stopped a solve.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Abort {
    /// The problem returned an error or a non-finite value.
    Evaluation(String),
    /// The observer asked to stop.
    Observer,
    /// Wall-time limit.
    MaxTime,
    /// Evaluation limit.
    MaxEvaluations,
}

impl Abort {
    pub(crate) fn status(&self) -> Status {
        match self {
            Abort::Evaluation(_) => Status::EvaluationFailed,
            Abort::Observer => Status::StoppedByCallback,
            Abort::MaxTime => Status::MaxTime,
            Abort::MaxEvaluations => Status::MaxEvaluations,
        }
    }

    fn message(&self) -> String {
        match self {
            Abort::Evaluation(m) => m.clone(),
            Abort::Observer => "the observer requested a stop".into(),
            Abort::MaxTime => "wall-time limit reached".into(),
            Abort::MaxEvaluations => "evaluation limit reached".into(),
        }
    }
}

#[derive(Debug, Clone)]
struct Point {
    x: Vec<f64>,
    f: f64,
    viol: f64,
}

/// What a backend hands back to [`Evaluator::finish`].
#[derive(Debug, Clone)]
pub(crate) struct BackendResult {
    pub status: Status,
    pub x: Vec<f64>,
    pub iterations: usize,
    pub backend_status: String,
    pub message: String,
    pub kkt_residual: Option<f64>,
    pub multipliers_ineq: Option<Vec<f64>>,
    pub multipliers_eq: Option<Vec<f64>>,
    pub hessian: Option<Vec<f64>>,
}

impl BackendResult {
    pub(crate) fn new(
        status: Status,
        x: Vec<f64>,
        iterations: usize,
        backend_status: String,
    ) -> Self {
        Self {
            status,
            x,
            iterations,
            backend_status,
            message: String::new(),
            kkt_residual: None,
            multipliers_ineq: None,
            multipliers_eq: None,
            hessian: None,
        }
    }
}

/// The wrapper through which backends call the problem.
pub(crate) struct Evaluator<'p, 'o> {
    problem: &'p mut dyn Problem,
    observer: Option<&'o mut dyn Observer>,
    /// Number of variables.
    pub n: usize,
    /// Number of inequality constraints.
    pub mi: usize,
    /// Number of equality constraints.
    pub me: usize,
    /// Lower bounds.
    pub lb: Vec<f64>,
    /// Upper bounds.
    pub ub: Vec<f64>,
    counts: EvalCounts,
    fd_use: FiniteDifferenceUse,
    fd: FiniteDifference,
    fd_step: f64,
    start: Instant,
    max_time: Option<Duration>,
    max_evals: Option<usize>,
    feas_tol: f64,
    abort: Option<Abort>,
    best_feasible: Option<Point>,
    least_infeasible: Option<Point>,
    recent: VecDeque<Point>,
    start_x: Vec<f64>,
    has_grad: bool,
    has_jac: bool,
    // finite-difference scratch
    xs: Vec<f64>,
    gs: Vec<f64>,
    hs: Vec<f64>,
    gs2: Vec<f64>,
    hs2: Vec<f64>,
}

impl<'p, 'o> Evaluator<'p, 'o> {
    /// Validates input and wraps the problem.
    pub(crate) fn new(
        problem: &'p mut dyn Problem,
        start: &WarmStart,
        observer: Option<&'o mut dyn Observer>,
        opts: EvalOptions,
    ) -> Result<Self, OptimError> {
        validate_input(&*problem, start)?;
        let n = problem.dim();
        let mi = problem.num_ineq();
        let me = problem.num_eq();
        let (lb, ub) = problem.bounds();
        let (lb, ub) = (lb.to_vec(), ub.to_vec());
        let has_grad = problem.as_gradient().is_some();
        let has_jac = problem.as_jacobians().is_some();
        Ok(Self {
            problem,
            observer,
            n,
            mi,
            me,
            lb,
            ub,
            counts: EvalCounts::default(),
            fd_use: FiniteDifferenceUse::default(),
            fd: opts.finite_difference,
            fd_step: opts
                .fd_step
                .unwrap_or(opts.finite_difference.default_step()),
            start: Instant::now(),
            max_time: opts.max_time_s.map(Duration::from_secs_f64),
            max_evals: opts.max_evaluations,
            feas_tol: opts.feasibility_tol,
            abort: None,
            best_feasible: None,
            least_infeasible: None,
            recent: VecDeque::with_capacity(4),
            start_x: start.x.clone(),
            has_grad,
            has_jac,
            xs: vec![0.0; n],
            gs: vec![0.0; mi],
            hs: vec![0.0; me],
            gs2: vec![0.0; mi],
            hs2: vec![0.0; me],
        })
    }

    /// The problem, for capability queries (Hessians) by backends.
    pub(crate) fn problem(&mut self) -> &mut dyn Problem {
        &mut *self.problem
    }

    /// The abort reason, if a stop was triggered.
    pub(crate) fn aborted(&self) -> Option<&Abort> {
        self.abort.as_ref()
    }

    /// Counts one analytic Hessian evaluation.
    pub(crate) fn count_hessian(&mut self) {
        self.counts.hessian += 1;
    }

    /// Worst violation of `g <= 0`, `h = 0` and the bounds.
    pub(crate) fn violation(&self, x: &[f64], g: &[f64], h: &[f64]) -> f64 {
        let mut v = 0.0f64;
        for &gi in g {
            v = v.max(gi);
        }
        for &hj in h {
            v = v.max(hj.abs());
        }
        for i in 0..self.n {
            v = v.max(self.lb[i] - x[i]).max(x[i] - self.ub[i]);
        }
        v
    }

    /// Records an abort and returns it as an error.
    pub(crate) fn fail<T>(&mut self, a: Abort) -> Result<T, Abort> {
        if self.abort.is_none() {
            self.abort = Some(a.clone());
        }
        Err(self.abort.clone().unwrap_or(a))
    }

    fn check_limits(&mut self) -> Result<(), Abort> {
        if let Some(a) = &self.abort {
            return Err(a.clone());
        }
        if let Some(m) = self.max_evals
            && self.counts.cost >= m
        {
            return self.fail(Abort::MaxEvaluations);
        }
        self.check_time()
    }

    /// Checks the time limit only (for backends between iterations).
    pub(crate) fn check_time(&mut self) -> Result<(), Abort> {
        if let Some(a) = &self.abort {
            return Err(a.clone());
        }
        if let Some(t) = self.max_time
            && self.start.elapsed() >= t
        {
            return self.fail(Abort::MaxTime);
        }
        Ok(())
    }

    fn record(&mut self, x: &[f64], f: f64, viol: f64) {
        if viol <= self.feas_tol {
            if self.best_feasible.as_ref().is_none_or(|b| f < b.f) {
                self.best_feasible = Some(Point {
                    x: x.to_vec(),
                    f,
                    viol,
                });
            }
        } else if self.least_infeasible.as_ref().is_none_or(|b| viol < b.viol) {
            self.least_infeasible = Some(Point {
                x: x.to_vec(),
                f,
                viol,
            });
        }
        if self.recent.len() == 4
            && let Some(mut p) = self.recent.pop_front()
        {
            p.x.copy_from_slice(x);
            p.f = f;
            p.viol = viol;
            self.recent.push_back(p);
            return;
        }
        self.recent.push_back(Point {
            x: x.to_vec(),
            f,
            viol,
        });
    }

    /// `f(x)`, `g(x)`, `h(x)` in one call. Counts, checks limits and finiteness, tracks the
    /// best point.
    pub(crate) fn eval(&mut self, x: &[f64], g: &mut [f64], h: &mut [f64]) -> Result<f64, Abort> {
        self.check_limits()?;
        self.counts.cost += 1;
        if self.mi + self.me > 0 {
            self.counts.constraints += 1;
        }
        let f = match self.problem.evaluate(x, g, h) {
            Ok(f) => f,
            Err(e) => {
                return self.fail(Abort::Evaluation(format!("problem evaluation failed: {e}")));
            }
        };
        if !f.is_finite() {
            return self.fail(Abort::Evaluation(format!("cost is {f}")));
        }
        if let Some(i) = g.iter().position(|v| !v.is_finite()) {
            return self.fail(Abort::Evaluation(format!(
                "inequality constraint {i} is {}",
                g[i]
            )));
        }
        if let Some(i) = h.iter().position(|v| !v.is_finite()) {
            return self.fail(Abort::Evaluation(format!(
                "equality constraint {i} is {}",
                h[i]
            )));
        }
        let viol = self.violation(x, g, h);
        self.record(x, f, viol);
        Ok(f)
    }

    /// `f(x)` alone (for finite-difference gradients of constrained problems, where the
    /// point is not recorded as a candidate).
    fn cost_only(&mut self, x: &[f64]) -> Result<f64, Abort> {
        self.check_limits()?;
        self.counts.cost += 1;
        let f = match self.problem.cost(x) {
            Ok(f) => f,
            Err(e) => return self.fail(Abort::Evaluation(format!("cost evaluation failed: {e}"))),
        };
        if !f.is_finite() {
            return self.fail(Abort::Evaluation(format!("cost is {f}")));
        }
        if self.mi + self.me == 0 {
            let viol = self.violation(x, &[], &[]);
            self.record(x, f, viol);
        }
        Ok(f)
    }

    /// `∇f(x)` and the constraint Jacobians (row-major), analytic where the problem provides
    /// them, finite differences otherwise. `f0`, `g0`, `h0` are the values at `x`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn derivatives(
        &mut self,
        x: &[f64],
        f0: f64,
        g0: &[f64],
        h0: &[f64],
        grad: &mut [f64],
        jg: &mut [f64],
        jh: &mut [f64],
    ) -> Result<(), Abort> {
        self.check_limits()?;
        let constrained = self.mi + self.me > 0;
        let ag = self.has_grad;
        let aj = !constrained || self.has_jac;
        let res = if ag && aj {
            self.counts.gradient += 1;
            if constrained {
                self.counts.jacobian += 1;
            }
            self.problem.evaluate_derivatives(x, grad, jg, jh)
        } else {
            let mut r = Ok(());
            if ag {
                self.counts.gradient += 1;
                if let Some(p) = self.problem.as_gradient() {
                    r = p.gradient(x, grad);
                }
            }
            if r.is_ok() && aj && constrained {
                self.counts.jacobian += 1;
                if let Some(p) = self.problem.as_jacobians() {
                    r = p.ineq_jacobian(x, jg).and_then(|_| p.eq_jacobian(x, jh));
                }
            }
            r
        };
        if let Err(e) = res {
            return self.fail(Abort::Evaluation(format!(
                "derivative evaluation failed: {e}"
            )));
        }
        if !(ag && aj) {
            let gr = if ag { None } else { Some(&mut *grad) };
            let jac = if aj { None } else { Some((&mut *jg, &mut *jh)) };
            self.finite_differences(x, f0, g0, h0, gr, jac)?;
        }
        if grad.iter().any(|v| !v.is_finite()) {
            return self.fail(Abort::Evaluation("cost gradient is not finite".into()));
        }
        if jg.iter().chain(jh.iter()).any(|v| !v.is_finite()) {
            return self.fail(Abort::Evaluation(
                "constraint Jacobian is not finite".into(),
            ));
        }
        Ok(())
    }

    /// Calls the observer (if any) with one iteration record.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn observe(
        &mut self,
        iteration: usize,
        x: &[f64],
        cost: f64,
        max_violation: f64,
        step_norm: Option<f64>,
        kkt_residual: Option<f64>,
    ) -> Result<(), Abort> {
        if let Some(a) = &self.abort {
            return Err(a.clone());
        }
        if let Some(o) = self.observer.as_mut() {
            let rec = IterationRecord {
                iteration,
                evaluations: self.counts.cost,
                x,
                cost,
                max_violation,
                step_norm,
                kkt_residual,
                elapsed: self.start.elapsed(),
            };
            if o.observe(&rec) == Control::Stop {
                return self.fail(Abort::Observer);
            }
        }
        Ok(())
    }

    fn lookup(&self, x: &[f64]) -> Option<(f64, f64)> {
        self.recent
            .iter()
            .rev()
            .chain(self.best_feasible.iter())
            .chain(self.least_infeasible.iter())
            .find(|p| p.x == x)
            .map(|p| (p.f, p.viol))
    }

    fn best(&self) -> Option<&Point> {
        self.best_feasible
            .as_ref()
            .or(self.least_infeasible.as_ref())
    }

    /// Cost and violation of the backend's final point `x` (looked up, or evaluated once more
    /// with the limits lifted when it never was exactly); an abort or a failing evaluation sets
    /// `status` and extends `message`.
    fn final_values(
        &mut self,
        x: &[f64],
        status: &mut Status,
        message: &mut String,
    ) -> Option<(f64, f64)> {
        let mut values = if x.len() == self.n {
            self.lookup(x)
        } else {
            None
        };
        if let Some(a) = self.abort.clone() {
            *status = a.status();
            if !message.is_empty() {
                message.push_str("; ");
            }
            message.push_str(&a.message());
        } else if values.is_none() && x.len() == self.n {
            // The backend's point was never evaluated exactly (e.g. after clamping): do it now.
            let mut g = vec![0.0; self.mi];
            let mut h = vec![0.0; self.me];
            // Lift the evaluation limit for this one check.
            self.max_evals = None;
            self.max_time = None;
            match self.eval(x, &mut g, &mut h) {
                Ok(f) => values = Some((f, self.violation(x, &g, &h))),
                Err(a) => {
                    *status = a.status();
                    message.push_str(&a.message());
                }
            }
        }
        values
    }

    /// Whether the report takes the best point seen instead of the backend's final one (with
    /// its `values`): after an abort or a failed evaluation, without values, for a "converged"
    /// point that violates the constraints when a feasible one was seen, and for an unconverged
    /// point worse than the best seen.
    fn use_best(&self, values: Option<(f64, f64)>, status: Status) -> bool {
        match (
            values,
            self.abort.is_some() || status == Status::EvaluationFailed,
        ) {
            (_, true) => true,
            (None, _) => true,
            (Some((f, viol)), false) => {
                if status == Status::Converged {
                    // A "converged" point that violates the constraints (a conservative method
                    // that stepped out after its convergence tests kept failing by rounding)
                    // gives way to the best feasible point seen, when there is one.
                    viol > self.feas_tol && self.best_feasible.is_some()
                } else {
                    match &self.best_feasible {
                        Some(b) => viol > self.feas_tol || b.f < f,
                        None => self
                            .least_infeasible
                            .as_ref()
                            .is_some_and(|b| b.viol < viol),
                    }
                }
            }
        }
    }

    /// Builds the report. Applies the crate-wide rules: an aborted solve reports the abort
    /// status and the best point seen; a backend's "converged" at an infeasible point gives way to
    /// the best feasible point seen (the status stays converged, the message says so), or, when
    /// no feasible point was seen, becomes [`Status::Infeasible`]; a non-converged solve reports
    /// the best point seen.
    pub(crate) fn finish(mut self, backend: &str, mut out: BackendResult) -> Report {
        let mut status = out.status;
        let mut message = std::mem::take(&mut out.message);
        let mut x = std::mem::take(&mut out.x);
        for i in 0..self.n.min(x.len()) {
            x[i] = x[i].clamp(self.lb[i], self.ub[i]);
        }
        let values = self.final_values(&x, &mut status, &mut message);
        let use_best = self.use_best(values, status);
        if use_best
            && status == Status::Converged
            && let (Some((_, viol)), Some(b)) = (values, self.best_feasible.as_ref())
        {
            if !message.is_empty() {
                message.push_str("; ");
            }
            message.push_str(&format!(
                "the backend's final point violated the constraints by {viol:e}: the best feasible point seen (violation {:e}) is returned",
                b.viol
            ));
        }
        let (x, cost, max_violation) = if use_best {
            match self.best() {
                Some(p) => (p.x.clone(), p.f, p.viol),
                None => match values {
                    Some((f, v)) => (x, f, v),
                    None => (self.start_x.clone(), f64::NAN, f64::NAN),
                },
            }
        } else {
            let (f, v) = values.unwrap_or((f64::NAN, f64::NAN));
            (x, f, v)
        };
        if status == Status::Converged && (max_violation.is_nan() || max_violation > self.feas_tol)
        {
            status = Status::Infeasible;
            if !message.is_empty() {
                message.push_str("; ");
            }
            message.push_str(&format!(
                "the backend reported convergence but the worst constraint violation {max_violation:e} exceeds the tolerance {:e}",
                self.feas_tol
            ));
        }
        Report {
            backend: backend.to_string(),
            status,
            x,
            cost,
            max_violation,
            iterations: out.iterations,
            evaluations: self.counts,
            wall_time: self.start.elapsed(),
            backend_status: out.backend_status,
            message,
            finite_differences: self.fd_use,
            kkt_residual: out.kkt_residual,
            multipliers_ineq: out.multipliers_ineq,
            multipliers_eq: out.multipliers_eq,
            hessian: out.hessian,
        }
    }
}

#[cfg(test)]
mod tests;
