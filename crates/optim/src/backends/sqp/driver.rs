//! The main loop of one SQP solve. Each iteration runs the steps below in
//! order; the steps themselves live with their concern (`hessian.rs`, `subproblem.rs`,
//! `kkt.rs`, `merit.rs`).

use softplan_dense::{cholesky_in_place, inf_norm};

use super::qp_set::Subproblems;
use super::state::{Scratch, SqpState, Stop};
use crate::eval::{Abort, BackendResult, Evaluator};
use crate::{HessianMode, OptimError, SqpSettings, Status, WarmStart};

impl SqpState {
    /// The state at the (bound-clamped) start, with the warm-start multipliers and Hessian.
    pub(super) fn new(s: &SqpSettings, ev: &Evaluator<'_, '_>, start: &WarmStart) -> Self {
        let (n, mi, me) = (ev.n, ev.mi, ev.me);
        let mut b = vec![0.0; n * n];
        let mut b_warm = false;
        if s.hessian == HessianMode::Bfgs
            && let Some(h) = &start.hessian
        {
            let mut c = h.clone();
            if cholesky_in_place(&mut c, n).is_ok() {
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
            settings: s.clone(),
            n,
            mi,
            me,
            lb: ev.lb.clone(),
            ub: ev.ub.clone(),
            x,
            f: 0.0,
            g: vec![0.0; mi],
            h: vec![0.0; me],
            grad: vec![0.0; n],
            jg: vec![0.0; mi * n],
            jh: vec![0.0; me * n],
            lambda,
            mu,
            qp_hessian: b,
            penalty: nu,
            x_trial: vec![0.0; n],
            g_trial: vec![0.0; mi],
            h_trial: vec![0.0; me],
            grad_trial: vec![0.0; n],
            jg_trial: vec![0.0; mi * n],
            jh_trial: vec![0.0; me * n],
            step: vec![0.0; n],
            lam_qp: vec![0.0; mi],
            mu_qp: vec![0.0; me],
            z_bound: vec![0.0; n],
            lin_viol: 0.0,
            problem_hessian: vec![0.0; n * n],
            scratch: Scratch::new(n),
            last_kkt: None,
            resets: 0,
            first_update: !b_warm,
            // 0 for the first QP: see `subproblem.rs`
            radius: 0.0,
        }
    }

    /// The result handed to `Evaluator::finish`: the current point and multipliers (and the
    /// BFGS Hessian, for a warm start).
    pub(super) fn outcome(
        &self,
        status: Status,
        iterations: usize,
        backend_status: &str,
        kkt: Option<f64>,
    ) -> BackendResult {
        let mut o = BackendResult::new(
            status,
            self.x.clone(),
            iterations,
            backend_status.to_string(),
        );
        o.kkt_residual = kkt;
        o.multipliers_ineq = Some(self.lambda.clone());
        o.multipliers_eq = Some(self.mu.clone());
        if self.settings.hessian == HessianMode::Bfgs {
            o.hessian = Some(self.qp_hessian.clone());
        }
        o
    }

    /// The result for an evaluation abort (limit, time, callback, failed evaluation).
    pub(super) fn stopped(&self, a: Abort, iterations: usize) -> BackendResult {
        self.outcome(a.status(), iterations, "stopped", self.last_kkt)
    }

    /// [`Self::stopped`] as a [`Stop`], for `map_err`.
    pub(super) fn abort(&self, a: Abort, iterations: usize) -> Stop {
        Stop::Done(Box::new(self.stopped(a, iterations)))
    }

    /// `Stop::Done` with [`Self::outcome`] at the last KKT residual.
    pub(super) fn done(&self, status: Status, iterations: usize, backend_status: &str) -> Stop {
        Stop::Done(Box::new(self.outcome(
            status,
            iterations,
            backend_status,
            self.last_kkt,
        )))
    }

    /// The SQP loop. `Err` only for a broken QP setup; every other ending is a
    /// [`BackendResult`].
    pub(super) fn iterate(
        &mut self,
        ev: &mut Evaluator<'_, '_>,
    ) -> Result<BackendResult, OptimError> {
        if let Err(a) = self.evaluate_start(ev) {
            return Ok(self.stopped(a, 0));
        }
        let mut qps = Subproblems::new(self);
        for it in 1..=self.settings.max_iterations {
            match self.iteration(ev, &mut qps, it) {
                Ok(()) | Err(Stop::Retry) => {}
                Err(Stop::Done(out)) => return Ok(*out),
                Err(Stop::Broken(e)) => return Err(e),
            }
        }
        Ok(self.outcome(
            Status::MaxIterations,
            self.settings.max_iterations,
            "iteration limit",
            self.last_kkt,
        ))
    }

    /// Values and derivatives at the start point.
    fn evaluate_start(&mut self, ev: &mut Evaluator<'_, '_>) -> Result<(), Abort> {
        self.f = ev.eval(&self.x, &mut self.g, &mut self.h)?;
        ev.derivatives(
            &self.x,
            self.f,
            &self.g,
            &self.h,
            &mut self.grad,
            &mut self.jg,
            &mut self.jh,
        )
    }

    /// One iteration: Hessian model, QP step, KKT test, penalty, line search, accepted step.
    fn iteration(
        &mut self,
        ev: &mut Evaluator<'_, '_>,
        qps: &mut Subproblems,
        it: usize,
    ) -> Result<(), Stop> {
        ev.check_time().map_err(|a| self.abort(a, it - 1))?;
        self.update_hessian_model(ev, it)?;
        let elastic = self.solve_subproblem(ev, qps, it)?;
        let kkt = self.kkt_test(ev);
        self.test_convergence(&kkt, elastic, it)?;
        let merit = self.update_penalty(!elastic);
        match self.line_search(ev, qps, &merit, elastic, it)? {
            Some(step_norm) => self.accept_step(ev, step_norm, it),
            None => Err(self.line_search_failed(&kkt, elastic, it)),
        }
    }

    /// Moves to the accepted trial point: new derivatives, BFGS update, the QP multipliers,
    /// and the observer.
    fn accept_step(
        &mut self,
        ev: &mut Evaluator<'_, '_>,
        step_norm: f64,
        it: usize,
    ) -> Result<(), Stop> {
        self.resets = 0;
        self.radius = 0.25 * step_norm;
        self.g.copy_from_slice(&self.g_trial);
        self.h.copy_from_slice(&self.h_trial);
        ev.derivatives(
            &self.x_trial,
            self.f,
            &self.g_trial,
            &self.h_trial,
            &mut self.grad_trial,
            &mut self.jg_trial,
            &mut self.jh_trial,
        )
        .map_err(|a| self.abort(a, it))?;
        if self.settings.hessian == HessianMode::Bfgs {
            self.update_bfgs();
        }
        self.take_qp_multipliers();
        std::mem::swap(&mut self.x, &mut self.x_trial);
        std::mem::swap(&mut self.grad, &mut self.grad_trial);
        std::mem::swap(&mut self.jg, &mut self.jg_trial);
        std::mem::swap(&mut self.jh, &mut self.jh_trial);
        let viol = ev.violation(&self.x, &self.g, &self.h);
        ev.observe(it, &self.x, self.f, viol, Some(step_norm), self.last_kkt)
            .map_err(|a| self.abort(a, it))
    }

    /// The QP multipliers become the accepted ones.
    pub(super) fn take_qp_multipliers(&mut self) {
        self.lambda.copy_from_slice(&self.lam_qp);
        self.mu.copy_from_slice(&self.mu_qp);
    }
}
