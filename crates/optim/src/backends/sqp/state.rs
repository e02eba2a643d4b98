//! The working state of one SQP solve: every buffer (allocated once), the scratch of the steps,
//! and how a step hands over (`Stop`). The steps that change it live with their concern
//! (`driver.rs`, `hessian.rs`, `subproblem.rs`, `kkt.rs`, `merit.rs`).

use crate::eval::BackendResult;
use crate::{OptimError, SqpSettings};

/// Why a step of an iteration did not hand over to the next step.
pub(super) enum Stop {
    /// Start the next iteration now (after a Hessian reset).
    Retry,
    /// The solve ends with this result (boxed: it is large and rare).
    Done(Box<BackendResult>),
    /// The QP setup is broken: the solve ends with this error.
    Broken(OptimError),
}

impl From<OptimError> for Stop {
    fn from(e: OptimError) -> Self {
        Stop::Broken(e)
    }
}

/// Scratch vectors, one per role (all written before they are read in each iteration).
pub(super) struct Scratch {
    /// `∇f + Jgᵀλ + Jhᵀμ + z_bounds` at `x` (the KKT stationarity residual).
    pub(super) kkt_residual: Vec<f64>,
    /// `B d` (penalty update).
    pub(super) b_step: Vec<f64>,
    /// BFGS `s = x+ − x`.
    pub(super) bfgs_s: Vec<f64>,
    /// BFGS `y = ∇L(x+) − ∇L(x)`.
    pub(super) bfgs_y: Vec<f64>,
    /// `∇L(x)` for the BFGS `y`.
    pub(super) lag_grad_old: Vec<f64>,
    /// `B s` inside the BFGS update.
    pub(super) bfgs_bs: Vec<f64>,
    /// The damped `r` inside the BFGS update.
    pub(super) bfgs_r: Vec<f64>,
    /// `n x n` scratch for Cholesky tests and the eigenvectors of the Hessian modification.
    pub(super) hess_scratch: Vec<f64>,
}

impl Scratch {
    pub(super) fn new(n: usize) -> Self {
        Self {
            kkt_residual: vec![0.0; n],
            b_step: vec![0.0; n],
            bfgs_s: vec![0.0; n],
            bfgs_y: vec![0.0; n],
            lag_grad_old: vec![0.0; n],
            bfgs_bs: vec![0.0; n],
            bfgs_r: vec![0.0; n],
            hess_scratch: vec![0.0; n * n],
        }
    }
}

/// Working state of one SQP solve (all buffers allocated once).
pub(super) struct SqpState {
    pub(super) settings: SqpSettings,
    pub(super) n: usize,
    pub(super) mi: usize,
    pub(super) me: usize,
    /// Variable bounds.
    pub(super) lb: Vec<f64>,
    pub(super) ub: Vec<f64>,
    /// The iterate and its values and derivatives.
    pub(super) x: Vec<f64>,
    pub(super) f: f64,
    pub(super) g: Vec<f64>,
    pub(super) h: Vec<f64>,
    pub(super) grad: Vec<f64>,
    pub(super) jg: Vec<f64>,
    pub(super) jh: Vec<f64>,
    /// Accepted multipliers (inequalities, equalities).
    pub(super) lambda: Vec<f64>,
    pub(super) mu: Vec<f64>,
    /// The QP Hessian `B` (n×n row-major, positive definite).
    pub(super) qp_hessian: Vec<f64>,
    /// The ℓ1 merit penalty `ν`.
    pub(super) penalty: f64,
    /// Trial point of the line search and its values.
    pub(super) x_trial: Vec<f64>,
    pub(super) g_trial: Vec<f64>,
    pub(super) h_trial: Vec<f64>,
    /// Derivatives at the accepted trial point.
    pub(super) grad_trial: Vec<f64>,
    pub(super) jg_trial: Vec<f64>,
    pub(super) jh_trial: Vec<f64>,
    /// The current QP solution: step, multipliers, bound multipliers (`+` upper, `−` lower),
    /// ℓ1 violation of the linearized constraints.
    pub(super) step: Vec<f64>,
    pub(super) lam_qp: Vec<f64>,
    pub(super) mu_qp: Vec<f64>,
    pub(super) z_bound: Vec<f64>,
    pub(super) lin_viol: f64,
    /// The problem's (exact or Gauss–Newton) Hessian before convexification.
    pub(super) problem_hessian: Vec<f64>,
    pub(super) scratch: Scratch,
    /// Stationarity residual of the last KKT test.
    pub(super) last_kkt: Option<f64>,
    /// Hessian resets since the last accepted step.
    pub(super) resets: usize,
    /// The next BFGS update is the first (Shanno–Phua scaling pending).
    pub(super) first_update: bool,
    /// Screening radius of the next QP (see `subproblem.rs`).
    pub(super) radius: f64,
}
