//! What the evaluation layer enforces for each backend family, read from its settings in one
//! place: the time limit and feasibility tolerance always; the evaluation limit only where the
//! backend does not count its own (SQP, AugLag; COBYLA and NLopt stop at `max_evaluations`
//! themselves); the finite-difference scheme for derivatives the problem lacks (forward
//! differences for COBYLA, which asks for none).

use crate::{AugLagSettings, CobylaSettings, FiniteDifference, NloptSettings, SqpSettings};

/// Limits and derivative options the evaluation layer enforces for a backend.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EvalOptions {
    pub max_evaluations: Option<usize>,
    pub max_time_s: Option<f64>,
    pub feasibility_tol: f64,
    pub finite_difference: FiniteDifference,
    pub fd_step: Option<f64>,
}

/// Settings that say what the evaluation layer enforces for their backend.
pub(crate) trait EvalLimits {
    /// The evaluation layer's options for a solve with these settings.
    fn eval_options(&self) -> EvalOptions;
}

impl EvalLimits for SqpSettings {
    fn eval_options(&self) -> EvalOptions {
        EvalOptions {
            max_evaluations: Some(self.max_evaluations),
            max_time_s: self.max_time_s,
            feasibility_tol: self.feasibility_tol,
            finite_difference: self.finite_difference,
            fd_step: self.fd_step,
        }
    }
}

impl EvalLimits for AugLagSettings {
    fn eval_options(&self) -> EvalOptions {
        EvalOptions {
            max_evaluations: Some(self.max_evaluations),
            max_time_s: self.max_time_s,
            feasibility_tol: self.feasibility_tol,
            finite_difference: self.finite_difference,
            fd_step: self.fd_step,
        }
    }
}

impl EvalLimits for CobylaSettings {
    fn eval_options(&self) -> EvalOptions {
        EvalOptions {
            max_evaluations: None,
            max_time_s: self.max_time_s,
            feasibility_tol: self.constraint_tol,
            finite_difference: FiniteDifference::Forward,
            fd_step: None,
        }
    }
}

impl EvalLimits for NloptSettings {
    fn eval_options(&self) -> EvalOptions {
        EvalOptions {
            max_evaluations: None,
            max_time_s: self.max_time_s,
            feasibility_tol: self.constraint_tol,
            finite_difference: self.finite_difference,
            fd_step: self.fd_step,
        }
    }
}
