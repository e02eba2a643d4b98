//! `nlopt-*`: NLopt's local constrained algorithms through the `nlopt` crate (cargo feature
//! `nlopt`; builds the bundled NLopt 2.9.1 C library with cmake and links it statically — LGPL).
//!
//! | name | NLopt algorithm | derivatives | equalities |
//! | --- | --- | --- | --- |
//! | `nlopt-cobyla` | `LN_COBYLA` | no | yes |
//! | `nlopt-slsqp` | `LD_SLSQP` | yes | yes |
//! | `nlopt-ccsaq` | `LD_CCSAQ` | yes | no |
//! | `nlopt-mma` | `LD_MMA` | yes | no |
//! | `nlopt-auglag` | `AUGLAG` + local `LD_LBFGS` / `LD_MMA` / `LD_SLSQP` | yes | yes |
//!
//! Constraints are passed as NLopt vector ("m") constraints, so each evaluation is one call
//! to the problem. NLopt cannot be stopped from inside a callback through the safe API of the
//! `nlopt` crate, so stop requests, time limits and evaluation failures "poison" the
//! callbacks: from then on the cost returns `-f64::MAX` with a zero gradient and every
//! constraint returns a satisfied value, which makes NLopt stop at once with
//! `STOPVAL_REACHED` (the stop value is set to `-1e300`). The report then carries the abort
//! status and the best point seen before the stop, never the poisoned values.

use std::cell::RefCell;

use nlopt::{Algorithm, FailState, Nlopt as NloptC, SuccessState, Target};

use crate::eval::{BackendResult, EvalLimits, Evaluator};
use crate::{
    CobylaSettings, NloptLocal, NloptSettings, Observer, OptimError, Optimizer, Problem, Report,
    Status, WarmStart,
};

/// Cost value returned after a stop was triggered.
const POISON: f64 = -f64::MAX;
/// Stop value given to NLopt; only the poisoned cost reaches it.
const STOPVAL: f64 = -1e300;

/// Which NLopt algorithm a [`Nlopt`] backend runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum NloptAlgorithm {
    /// `NLOPT_LN_COBYLA` (derivative-free), configured by [`CobylaSettings`].
    Cobyla,
    /// `NLOPT_LD_SLSQP`.
    Slsqp,
    /// `NLOPT_LD_CCSAQ` (no equality constraints).
    Ccsaq,
    /// `NLOPT_LD_MMA` (no equality constraints).
    Mma,
    /// `NLOPT_AUGLAG` with the local solver of [`NloptSettings::auglag_local`].
    Auglag,
}

impl NloptAlgorithm {
    /// The registry name.
    pub fn name(self) -> &'static str {
        match self {
            NloptAlgorithm::Cobyla => "nlopt-cobyla",
            NloptAlgorithm::Slsqp => "nlopt-slsqp",
            NloptAlgorithm::Ccsaq => "nlopt-ccsaq",
            NloptAlgorithm::Mma => "nlopt-mma",
            NloptAlgorithm::Auglag => "nlopt-auglag",
        }
    }

    /// Whether the algorithm accepts equality constraints.
    pub fn supports_equalities(self) -> bool {
        !matches!(self, NloptAlgorithm::Ccsaq | NloptAlgorithm::Mma)
    }
}

/// An NLopt backend.
#[derive(Debug, Clone)]
pub struct Nlopt {
    algorithm: NloptAlgorithm,
    settings: NloptSettings,
    cobyla: CobylaSettings,
}

impl Nlopt {
    /// A gradient-based NLopt backend (`algorithm` other than `Cobyla`).
    pub fn new(algorithm: NloptAlgorithm, settings: NloptSettings) -> Result<Self, OptimError> {
        settings.validate()?;
        Ok(Self {
            algorithm,
            settings,
            cobyla: CobylaSettings::default(),
        })
    }

    /// `nlopt-cobyla`, configured exactly like the pure-Rust `cobyla` backend.
    pub fn cobyla(settings: CobylaSettings) -> Result<Self, OptimError> {
        settings.validate()?;
        Ok(Self {
            algorithm: NloptAlgorithm::Cobyla,
            settings: NloptSettings::default(),
            cobyla: settings,
        })
    }

    /// The algorithm.
    pub fn algorithm(&self) -> NloptAlgorithm {
        self.algorithm
    }
}

struct State<'p, 'o> {
    ev: Evaluator<'p, 'o>,
    poisoned: bool,
    // values at xv
    xv: Vec<f64>,
    f: f64,
    g: Vec<f64>,
    h: Vec<f64>,
    valid: bool,
    // derivatives at xd
    xd: Vec<f64>,
    grad: Vec<f64>,
    jg: Vec<f64>,
    jh: Vec<f64>,
    dvalid: bool,
    calls: usize,
}

impl State<'_, '_> {
    /// Values at `x`; `false` if poisoned.
    fn values(&mut self, x: &[f64]) -> bool {
        if self.poisoned {
            return false;
        }
        if self.valid && self.xv == x {
            return true;
        }
        match self.ev.eval(x, &mut self.g, &mut self.h) {
            Ok(f) => {
                self.f = f;
                self.xv.copy_from_slice(x);
                self.valid = true;
                true
            }
            Err(_) => {
                self.poisoned = true;
                false
            }
        }
    }

    /// Derivatives at `x` (values first); `false` if poisoned.
    fn derivatives(&mut self, x: &[f64]) -> bool {
        if !self.values(x) {
            return false;
        }
        if self.dvalid && self.xd == x {
            return true;
        }
        let r = self.ev.derivatives(
            x,
            self.f,
            &self.g,
            &self.h,
            &mut self.grad,
            &mut self.jg,
            &mut self.jh,
        );
        if r.is_err() {
            self.poisoned = true;
            return false;
        }
        self.xd.copy_from_slice(x);
        self.dvalid = true;
        true
    }

    fn objective(&mut self, x: &[f64], grad: Option<&mut [f64]>) -> f64 {
        let ok = match &grad {
            Some(_) => self.derivatives(x),
            None => self.values(x),
        };
        if !ok {
            if let Some(gr) = grad {
                gr.iter_mut().for_each(|v| *v = 0.0);
            }
            return POISON;
        }
        if let Some(gr) = grad {
            gr.copy_from_slice(&self.grad);
        }
        self.calls += 1;
        let viol = self.ev.violation(x, &self.g, &self.h);
        let f = self.f;
        if self.ev.observe(self.calls, x, f, viol, None, None).is_err() {
            self.poisoned = true;
        }
        f
    }

    fn constraints(&mut self, eq: bool, result: &mut [f64], x: &[f64], grad: Option<&mut [f64]>) {
        let ok = match &grad {
            Some(_) => self.derivatives(x),
            None => self.values(x),
        };
        if !ok {
            result
                .iter_mut()
                .for_each(|v| *v = if eq { 0.0 } else { -1.0 });
            if let Some(gr) = grad {
                gr.iter_mut().for_each(|v| *v = 0.0);
            }
            return;
        }
        if eq {
            result.copy_from_slice(&self.h);
            if let Some(gr) = grad {
                gr.copy_from_slice(&self.jh);
            }
        } else {
            result.copy_from_slice(&self.g);
            if let Some(gr) = grad {
                gr.copy_from_slice(&self.jg);
            }
        }
    }
}

fn backend_err(name: &'static str, what: &str, e: FailState) -> OptimError {
    OptimError::Backend {
        backend: name,
        message: format!("NLopt rejected {what}: {e:?}"),
    }
}

impl Optimizer for Nlopt {
    fn name(&self) -> &str {
        self.algorithm.name()
    }

    fn solve(
        &mut self,
        problem: &mut dyn Problem,
        start: &WarmStart,
        observer: Option<&mut dyn Observer>,
    ) -> Result<Report, OptimError> {
        let name = self.algorithm.name();
        let is_cobyla = self.algorithm == NloptAlgorithm::Cobyla;
        if problem.num_eq() > 0 && !self.algorithm.supports_equalities() {
            crate::eval::validate_input(&*problem, start)?;
            return Err(OptimError::UnsupportedProblem {
                backend: name,
                reason: "equality constraints are not supported (use nlopt-slsqp, nlopt-auglag, sqp or cobyla)".into(),
            });
        }
        let options = if is_cobyla {
            self.cobyla.eval_options()
        } else {
            self.settings.eval_options()
        };
        let ev = Evaluator::new(problem, start, observer, options)?;
        let (n, mi, me) = (ev.n, ev.mi, ev.me);
        let (lb, ub) = (ev.lb.clone(), ev.ub.clone());
        let state = RefCell::new(State {
            ev,
            poisoned: false,
            xv: vec![0.0; n],
            f: 0.0,
            g: vec![0.0; mi],
            h: vec![0.0; me],
            valid: false,
            xd: vec![0.0; n],
            grad: vec![0.0; n],
            jg: vec![0.0; mi * n],
            jh: vec![0.0; me * n],
            dvalid: false,
            calls: 0,
        });
        let mut x = start.x.clone();
        let algo = match self.algorithm {
            NloptAlgorithm::Cobyla => Algorithm::Cobyla,
            NloptAlgorithm::Slsqp => Algorithm::Slsqp,
            NloptAlgorithm::Ccsaq => Algorithm::Ccsaq,
            NloptAlgorithm::Mma => Algorithm::Mma,
            NloptAlgorithm::Auglag => Algorithm::Auglag,
        };
        let result = {
            let objective = |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
                state.borrow_mut().objective(x, grad)
            };
            let mut opt = NloptC::new(algo, n, objective, Target::Minimize, ());
            let e = |w: &str, r: Result<SuccessState, FailState>| {
                r.map(|_| ()).map_err(|f| backend_err(name, w, f))
            };
            e("the lower bounds", opt.set_lower_bounds(&lb))?;
            e("the upper bounds", opt.set_upper_bounds(&ub))?;
            e("the stop value", opt.set_stopval(STOPVAL))?;
            let ctol = if is_cobyla {
                0.0
            } else {
                self.settings.constraint_tol
            };
            if mi > 0 {
                let c = |r: &mut [f64], x: &[f64], g: Option<&mut [f64]>, _: &mut ()| {
                    state.borrow_mut().constraints(false, r, x, g)
                };
                e(
                    "the inequality constraints",
                    opt.add_inequality_mconstraint(mi, c, (), &vec![ctol; mi]),
                )?;
            }
            if me > 0 {
                let c = |r: &mut [f64], x: &[f64], g: Option<&mut [f64]>, _: &mut ()| {
                    state.borrow_mut().constraints(true, r, x, g)
                };
                e(
                    "the equality constraints",
                    opt.add_equality_mconstraint(me, c, (), &vec![ctol; me]),
                )?;
            }
            if is_cobyla {
                let s = &self.cobyla;
                e("maxeval", opt.set_maxeval(s.max_evaluations as u32))?;
                e("the initial step", opt.set_initial_step1(s.rho_begin))?;
                e("xtol_abs", opt.set_xtol_abs1(s.rho_end))?;
                e("ftol_rel", opt.set_ftol_rel(s.ftol_rel))?;
                e("ftol_abs", opt.set_ftol_abs(s.ftol_abs))?;
                if let Some(t) = s.max_time_s {
                    e("maxtime", opt.set_maxtime(t))?;
                }
            } else {
                let s = &self.settings;
                e("maxeval", opt.set_maxeval(s.max_evaluations as u32))?;
                e("ftol_rel", opt.set_ftol_rel(s.ftol_rel))?;
                e("ftol_abs", opt.set_ftol_abs(s.ftol_abs))?;
                e("xtol_rel", opt.set_xtol_rel(s.xtol_rel))?;
                e("xtol_abs", opt.set_xtol_abs1(s.xtol_abs))?;
                if let Some(t) = s.max_time_s {
                    e("maxtime", opt.set_maxtime(t))?;
                }
                if self.algorithm == NloptAlgorithm::Auglag {
                    let local_algo = match s.auglag_local {
                        NloptLocal::Lbfgs => Algorithm::Lbfgs,
                        NloptLocal::Mma => Algorithm::Mma,
                        NloptLocal::Slsqp => Algorithm::Slsqp,
                    };
                    let mut local = opt.get_local_optimizer(local_algo);
                    e(
                        "the local ftol_rel",
                        local.set_ftol_rel(s.ftol_rel.max(1e-14)),
                    )?;
                    e(
                        "the local xtol_rel",
                        local.set_xtol_rel(s.xtol_rel.max(1e-12)),
                    )?;
                    e(
                        "the local maxeval",
                        local.set_maxeval(s.max_evaluations as u32),
                    )?;
                    e("the local optimizer", opt.set_local_optimizer(local))?;
                }
            }
            opt.optimize(&mut x)
        };
        let state = state.into_inner();
        let iterations = state.calls;
        let ev = state.ev;
        let (status, text) = match result {
            Ok((code, _)) => {
                let st = match code {
                    SuccessState::Success
                    | SuccessState::FtolReached
                    | SuccessState::XtolReached => Status::Converged,
                    // Only the poisoned cost reaches the stop value; `finish` reports the abort.
                    SuccessState::StopValReached => Status::NumericalFailure,
                    SuccessState::MaxEvalReached => Status::MaxEvaluations,
                    SuccessState::MaxTimeReached => Status::MaxTime,
                };
                (st, format!("{code:?}"))
            }
            Err((code, _)) => {
                let st = match code {
                    FailState::InvalidArgs => {
                        return Err(OptimError::Backend {
                            backend: name,
                            message: "NLopt returned INVALID_ARGS".into(),
                        });
                    }
                    FailState::ForcedStop => Status::StoppedByCallback,
                    FailState::RoundoffLimited | FailState::Failure | FailState::OutOfMemory => {
                        Status::NumericalFailure
                    }
                };
                (st, format!("{code:?}"))
            }
        };
        Ok(ev.finish(name, BackendResult::new(status, x, iterations, text)))
    }
}
