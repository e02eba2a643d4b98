//! Problem traits: one capability each, combined by [`Problem`].
//!
//! The problem solved is
//!
//! ```text
//! minimize    f(x)          x ∈ R^n
//! subject to  g(x) <= 0     g: R^n -> R^m_I   (Constraints::ineq)
//!             h(x)  = 0     h: R^n -> R^m_E   (Constraints::eq)
//!             l <= x <= u   (Domain::bounds, ±inf allowed)
//! ```
//!
//! | trait | capability | required? |
//! | --- | --- | --- |
//! | [`Domain`] | `n`, bounds `l`, `u` | yes |
//! | [`Cost`] | `f(x)` | yes |
//! | [`Constraints`] | `g(x)`, `h(x)` (all methods have "no constraints" defaults) | yes (`impl Constraints for P {}` when unconstrained) |
//! | [`Gradient`] | `∇f(x)` | optional |
//! | [`Jacobians`] | `∂g/∂x`, `∂h/∂x`, dense, row-major | optional |
//! | [`LagrangianHessian`] | `σ∇²f + Σλᵢ∇²gᵢ + Σμⱼ∇²hⱼ` | optional |
//! | [`GaussNewtonHessian`] | a PSD model of `∇²f` (e.g. `JᵀJ`) | optional |
//!
//! Optional capabilities are announced to the (object-safe) [`Problem`] trait through its
//! `as_*` methods, which return `Some(self)` when implemented:
//!
//! ```
//! # use softplan_optim::*;
//! struct P;
//! impl Domain for P {
//!     fn dim(&self) -> usize { 1 }
//!     fn bounds(&self) -> (&[f64], &[f64]) { (&[-1.0], &[1.0]) }
//! }
//! impl Cost for P {
//!     fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> { Ok(x[0] * x[0]) }
//! }
//! impl Constraints for P {}
//! impl Gradient for P {
//!     fn gradient(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
//!         g[0] = 2.0 * x[0];
//!         Ok(())
//!     }
//! }
//! impl Problem for P {
//!     fn as_gradient(&mut self) -> Option<&mut dyn Gradient> { Some(self) }
//! }
//! ```
//!
//! All evaluation methods take `&mut self` so a problem can own its scratch buffers (no
//! interior mutability). Every method may return an [`EvalError`]; a NaN or infinite value
//! returned by any of them is treated the same way (the solve stops with
//! [`Status::EvaluationFailed`](crate::Status::EvaluationFailed)).
//!
//! Backends that need a derivative the problem does not provide fall back to finite
//! differences ([`FiniteDifference`](crate::FiniteDifference)); the report says so in
//! [`Report::finite_differences`](crate::Report::finite_differences).

use crate::EvalError;

/// Dimension and box bounds of the decision vector.
pub trait Domain {
    /// Number of decision variables `n`.
    fn dim(&self) -> usize;

    /// Lower and upper bounds, each of length [`dim`](Domain::dim). Use
    /// `f64::NEG_INFINITY` / `f64::INFINITY` for a free side. `lower[i] == upper[i]` fixes a
    /// variable.
    fn bounds(&self) -> (&[f64], &[f64]);
}

/// The cost (objective) `f(x)` to minimize.
pub trait Cost: Domain {
    /// Evaluates `f(x)`; `x.len() == dim()`.
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError>;
}

/// Vector-valued constraints `g(x) <= 0` and `h(x) = 0`.
///
/// Every method has a default for an unconstrained problem (`m_I = m_E = 0`).
pub trait Constraints: Domain {
    /// Number of inequality constraints `m_I`.
    fn num_ineq(&self) -> usize {
        0
    }

    /// Number of equality constraints `m_E`.
    fn num_eq(&self) -> usize {
        0
    }

    /// Writes `g(x)` into `g` (`g.len() == num_ineq()`); feasible means every entry `<= 0`.
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        let _ = x;
        if g.is_empty() {
            Ok(())
        } else {
            Err(EvalError::not_provided("Constraints::ineq"))
        }
    }

    /// Writes `h(x)` into `h` (`h.len() == num_eq()`); feasible means every entry `== 0`.
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        let _ = x;
        if h.is_empty() {
            Ok(())
        } else {
            Err(EvalError::not_provided("Constraints::eq"))
        }
    }
}

/// The cost gradient `∇f(x)`.
pub trait Gradient: Cost {
    /// Writes `∇f(x)` into `grad` (`grad.len() == dim()`).
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError>;
}

/// Dense constraint Jacobians, row-major: entry `(i, j)` = `∂c_i/∂x_j` at `jac[i * n + j]`.
pub trait Jacobians: Constraints {
    /// Writes `∂g/∂x` (`num_ineq() × dim()`, row-major) into `jac`.
    fn ineq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError>;

    /// Writes `∂h/∂x` (`num_eq() × dim()`, row-major) into `jac`. The default is for
    /// problems without equality constraints.
    fn eq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        let _ = x;
        if jac.is_empty() {
            Ok(())
        } else {
            Err(EvalError::not_provided("Jacobians::eq_jacobian"))
        }
    }
}

/// The Hessian of the Lagrangian
/// `∇²L = σ ∇²f(x) + Σᵢ λᵢ ∇²gᵢ(x) + Σⱼ μⱼ ∇²hⱼ(x)` (used by `sqp` with
/// [`HessianMode::Exact`](crate::HessianMode::Exact)).
pub trait LagrangianHessian: Constraints {
    /// Writes the full symmetric `n × n` matrix (row-major; both triangles) into `hess`.
    /// `lambda.len() == num_ineq()` (all `>= 0`), `mu.len() == num_eq()`.
    fn lagrangian_hessian(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        mu: &[f64],
        hess: &mut [f64],
    ) -> Result<(), EvalError>;
}

/// A positive semidefinite model of the cost Hessian, typically `JᵣᵀJᵣ` for a least-squares
/// cost `½‖r(x)‖²` (used by `sqp` with
/// [`HessianMode::GaussNewton`](crate::HessianMode::GaussNewton); constraint curvature is
/// ignored).
pub trait GaussNewtonHessian: Cost {
    /// Writes the full symmetric `n × n` matrix (row-major) into `hess`.
    fn gauss_newton_hessian(&mut self, x: &[f64], hess: &mut [f64]) -> Result<(), EvalError>;
}

/// A complete problem as the optimizers see it (object safe: backends take
/// `&mut dyn Problem`).
///
/// Implement [`Domain`], [`Cost`] and [`Constraints`], then `impl Problem for P {}`, and
/// override the `as_*` methods with `Some(self)` for each optional capability implemented.
/// [`evaluate`](Problem::evaluate) and [`evaluate_derivatives`](Problem::evaluate_derivatives)
/// are fast paths for problems that compute everything from one model pass; their defaults
/// call the single-capability methods.
pub trait Problem: Cost + Constraints {
    /// The [`Gradient`] capability, if the problem has it.
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        None
    }

    /// The [`Jacobians`] capability, if the problem has it.
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        None
    }

    /// The [`LagrangianHessian`] capability, if the problem has it.
    fn as_lagrangian_hessian(&mut self) -> Option<&mut dyn LagrangianHessian> {
        None
    }

    /// The [`GaussNewtonHessian`] capability, if the problem has it.
    fn as_gauss_newton_hessian(&mut self) -> Option<&mut dyn GaussNewtonHessian> {
        None
    }

    /// Cost and all constraints at one point: returns `f(x)`, writes `g(x)` and `h(x)`.
    fn evaluate(&mut self, x: &[f64], g: &mut [f64], h: &mut [f64]) -> Result<f64, EvalError> {
        let f = self.cost(x)?;
        self.ineq(x, g)?;
        self.eq(x, h)?;
        Ok(f)
    }

    /// `∇f`, `∂g/∂x` and `∂h/∂x` at one point. Only called when both [`as_gradient`] and
    /// [`as_jacobians`] return `Some` (or the problem is unconstrained and has a gradient).
    ///
    /// [`as_gradient`]: Problem::as_gradient
    /// [`as_jacobians`]: Problem::as_jacobians
    fn evaluate_derivatives(
        &mut self,
        x: &[f64],
        grad: &mut [f64],
        jac_ineq: &mut [f64],
        jac_eq: &mut [f64],
    ) -> Result<(), EvalError> {
        match self.as_gradient() {
            Some(p) => p.gradient(x, grad)?,
            None => return Err(EvalError::not_provided("Gradient")),
        }
        if jac_ineq.is_empty() && jac_eq.is_empty() {
            return Ok(());
        }
        match self.as_jacobians() {
            Some(p) => {
                p.ineq_jacobian(x, jac_ineq)?;
                p.eq_jacobian(x, jac_eq)
            }
            None => Err(EvalError::not_provided("Jacobians")),
        }
    }
}
