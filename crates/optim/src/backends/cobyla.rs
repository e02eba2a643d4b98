//! `cobyla`: the pure-Rust COBYLA of the `cobyla` crate (a translation of NLopt 2.7.1's
//! COBYLA). Derivative-free; inequality constraints, equality constraints (as two
//! inequalities each) and bounds.

use std::cell::RefCell;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};

use cobyla::{FailStatus, RhoBeg, StopTols, SuccessStatus};

use crate::eval::{Abort, BackendResult, EvalLimits, Evaluator};
use crate::{CobylaSettings, Observer, OptimError, Optimizer, Problem, Report, Status, WarmStart};

/// Registry name of this backend.
pub const NAME: &str = "cobyla";

/// The pure-Rust COBYLA backend (`cobyla`).
///
/// Every cost evaluation is one "iteration" for the observer and in
/// [`Report::iterations`]. Stop requests, time limits and evaluation failures interrupt the
/// translated C code by unwinding out of the callback (with `resume_unwind`, which prints
/// nothing); in a build with `panic = "abort"` they instead freeze the function values so
/// COBYLA shrinks its trust region and stops within a few hundred cheap evaluations.
#[derive(Debug, Clone)]
pub struct Cobyla {
    settings: CobylaSettings,
}

impl Cobyla {
    /// A COBYLA backend with validated settings.
    pub fn new(settings: CobylaSettings) -> Result<Self, OptimError> {
        settings.validate()?;
        Ok(Self { settings })
    }

    /// The settings in use.
    pub fn settings(&self) -> &CobylaSettings {
        &self.settings
    }
}

/// Unwinding payload used to leave the COBYLA iteration early.
struct Interrupt;

struct State<'p, 'o> {
    ev: Evaluator<'p, 'o>,
    x: Vec<f64>,
    f: f64,
    g: Vec<f64>,
    h: Vec<f64>,
    valid: bool,
    evaluations: usize,
}

impl State<'_, '_> {
    /// Makes the cached values those at `x` (evaluating if needed). On abort, either unwinds
    /// or (panic = "abort" builds) keeps the old values.
    fn ensure(&mut self, x: &[f64]) {
        if self.valid && self.x == x {
            return;
        }
        if self.ev.aborted().is_some() {
            self.interrupt();
            return;
        }
        let r = self.ev.eval(x, &mut self.g, &mut self.h);
        match r {
            Ok(f) => {
                self.f = f;
                self.x.copy_from_slice(x);
                self.valid = true;
                self.evaluations += 1;
                let viol = self.ev.violation(x, &self.g, &self.h);
                if self
                    .ev
                    .observe(self.evaluations, x, f, viol, None, None)
                    .is_err()
                {
                    self.interrupt();
                }
            }
            Err(_) => self.interrupt(),
        }
    }

    fn interrupt(&mut self) {
        if cfg!(panic = "unwind") {
            resume_unwind(Box::new(Interrupt));
        }
        // panic = "abort": freeze the values at the last point (or a constant if none).
        if !self.valid {
            self.f = 0.0;
            self.g.iter_mut().for_each(|v| *v = 0.0);
            self.h.iter_mut().for_each(|v| *v = 0.0);
            self.valid = true;
        }
    }
}

impl Optimizer for Cobyla {
    fn name(&self) -> &str {
        NAME
    }

    fn solve(
        &mut self,
        problem: &mut dyn Problem,
        start: &WarmStart,
        observer: Option<&mut dyn Observer>,
    ) -> Result<Report, OptimError> {
        let s = &self.settings;
        let ev = Evaluator::new(problem, start, observer, s.eval_options())?;
        let (n, mi, me) = (ev.n, ev.mi, ev.me);
        let bounds: Vec<(f64, f64)> = ev.lb.iter().copied().zip(ev.ub.iter().copied()).collect();
        let state = RefCell::new(State {
            ev,
            x: vec![0.0; n],
            f: 0.0,
            g: vec![0.0; mi],
            h: vec![0.0; me],
            valid: false,
            evaluations: 0,
        });
        let (settings_rho, settings_rho_end) = (s.rho_begin, s.rho_end);
        let result = {
            let objective = |x: &[f64], _: &mut ()| -> f64 {
                let mut st = state.borrow_mut();
                st.ensure(x);
                st.f
            };
            // The cobyla crate wants c(x) >= 0: inequalities as -g, equalities as h and -h.
            let make = |k: usize| {
                let state = &state;
                move |x: &[f64], _: &mut ()| -> f64 {
                    let mut st = state.borrow_mut();
                    st.ensure(x);
                    if k < mi {
                        -st.g[k]
                    } else if k < mi + me {
                        st.h[k - mi]
                    } else {
                        -st.h[k - mi - me]
                    }
                }
            };
            let cons: Vec<_> = (0..mi + 2 * me).map(make).collect();
            let tols = StopTols {
                ftol_rel: s.ftol_rel,
                ftol_abs: s.ftol_abs,
                xtol_rel: 0.0,
                xtol_abs: vec![settings_rho_end; n],
            };
            catch_unwind(AssertUnwindSafe(|| {
                cobyla::minimize(
                    objective,
                    &start.x,
                    &bounds,
                    &cons,
                    (),
                    s.max_evaluations,
                    RhoBeg::All(settings_rho),
                    Some(tols),
                )
            }))
        };
        let state = state.into_inner();
        let iterations = state.evaluations;
        let ev = state.ev;
        let out = match result {
            Err(payload) => {
                if !payload.is::<Interrupt>() {
                    resume_unwind(payload);
                }
                let st = ev
                    .aborted()
                    .map(Abort::status)
                    .unwrap_or(Status::NumericalFailure);
                BackendResult::new(st, start.x.clone(), iterations, "interrupted".into())
            }
            Ok(Ok((code, x, _f))) => {
                let status = match code {
                    SuccessStatus::Success
                    | SuccessStatus::FtolReached
                    | SuccessStatus::XtolReached
                    | SuccessStatus::StopValReached => Status::Converged,
                    SuccessStatus::MaxEvalReached => Status::MaxEvaluations,
                    SuccessStatus::MaxTimeReached => Status::MaxTime,
                };
                BackendResult::new(status, x, iterations, format!("{code:?}"))
            }
            Ok(Err((code, x, _f))) => {
                let status = match code {
                    FailStatus::InvalidArgs => {
                        return Err(OptimError::Backend {
                            backend: NAME,
                            message: "the cobyla crate rejected its arguments (InvalidArgs)".into(),
                        });
                    }
                    FailStatus::ForcedStop => Status::StoppedByCallback,
                    _ => Status::NumericalFailure,
                };
                BackendResult::new(status, x, iterations, format!("{code:?}"))
            }
        };
        Ok(ev.finish(NAME, out))
    }
}
