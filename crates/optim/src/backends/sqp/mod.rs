//! `sqp`: a line-search SQP method whose QP subproblems are solved by the dense dual
//! active-set solver [`crate::qp::DenseQp`] (default, warm-started from the previous
//! subproblem's active set) or by clarabel (`SqpSettings::qp_solver`).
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
//! * **QP solver**: the active-set solver takes every row (`dense_step.rs`); an infeasible QP
//!   goes to the elastic QP (clarabel), a QP it cannot solve to clarabel's regular QP.
//! * **Inconsistent linearizations** are handled by an elastic QP (as in SNOPT / Sℓ1QP): the
//!   constraints are relaxed by nonnegative slacks penalized by `elastic_penalty · Σ slacks`.
//!   If the elastic QP's step vanishes while the point is still infeasible, the solve ends
//!   with [`Status::Infeasible`](crate::Status::Infeasible) (a local minimizer of the violation).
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
//! * **Reuse**: the clarabel solver (when used) is created once per solve; every later subproblem updates
//!   `P`, `q`, `A`, `b` in place (dense fixed sparsity pattern, presolve off).
//!
//! Source layout (`backends/sqp/`): `dense_step.rs` (the active-set subproblem), `qp.rs` (the
//! clarabel subproblem), `qp_set.rs` (the subproblems of one solve), `subproblem.rs` (which
//! rows each QP gets, the elastic fallback), `hessian.rs` (BFGS, convexification), `kkt.rs`
//! (the optimality test), `merit.rs` (penalty and line search with second-order correction),
//! `driver.rs` (the iteration state and the loop).

mod dense_step;
mod driver;
mod hessian;
mod kkt;
mod merit;
mod qp;
mod qp_set;
mod state;
mod subproblem;

use crate::eval::{EvalLimits, Evaluator};
use crate::{
    HessianMode, Observer, OptimError, Optimizer, Problem, Report, SqpSettings, WarmStart,
};
use state::SqpState;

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
        let mut ev = Evaluator::new(problem, start, observer, s.eval_options())?;
        let mut state = SqpState::new(&s, &ev, start);
        let out = state.iterate(&mut ev)?;
        Ok(ev.finish(NAME, out))
    }
}
