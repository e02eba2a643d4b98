//! [`Delegate`]: a problem that passes every call to another one, except what an [`Intercept`]
//! changes (hide capabilities, fail after some calls, ...). Test wrappers are one small
//! `Intercept` each instead of four trait impls of forwarding code.

use softplan_optim::{
    Constraints, Cost, Domain, EvalError, GaussNewtonHessian, Gradient, Jacobians,
    LagrangianHessian, Problem,
};

/// The derivative capabilities an [`Intercept`] can hide.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Capability {
    /// [`Gradient`].
    Gradient,
    /// [`Jacobians`].
    Jacobians,
    /// [`LagrangianHessian`] and [`GaussNewtonHessian`].
    Hessians,
}

/// What a [`Delegate`] changes about the problem it wraps. Every method defaults to passing
/// the call through, so an implementation overrides only what it changes.
pub trait Intercept {
    /// The cost at `x` (default: the inner problem's).
    fn cost(&mut self, inner: &mut dyn Problem, x: &[f64]) -> Result<f64, EvalError> {
        inner.cost(x)
    }

    /// Cost and constraints at one point (default: the inner problem's
    /// [`evaluate`](Problem::evaluate), its fast path included).
    fn evaluate(
        &mut self,
        inner: &mut dyn Problem,
        x: &[f64],
        g: &mut [f64],
        h: &mut [f64],
    ) -> Result<f64, EvalError> {
        inner.evaluate(x, g, h)
    }

    /// Whether the wrapper exposes the inner problem's `capability` (default: yes, when the
    /// inner problem has it).
    fn exposes(&self, capability: Capability) -> bool {
        let _ = capability;
        true
    }
}

/// A problem that delegates to `inner` through `intercept`.
pub struct Delegate<'a, I> {
    inner: &'a mut dyn Problem,
    /// What the wrapper changes.
    pub intercept: I,
}

impl<'a, I: Intercept> Delegate<'a, I> {
    /// `inner` seen through `intercept`.
    pub fn new(inner: &'a mut dyn Problem, intercept: I) -> Self {
        Self { inner, intercept }
    }
}

impl<I: Intercept> Domain for Delegate<'_, I> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        self.inner.bounds()
    }
}

impl<I: Intercept> Cost for Delegate<'_, I> {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.intercept.cost(&mut *self.inner, x)
    }
}

impl<I: Intercept> Constraints for Delegate<'_, I> {
    fn num_ineq(&self) -> usize {
        self.inner.num_ineq()
    }
    fn num_eq(&self) -> usize {
        self.inner.num_eq()
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.inner.ineq(x, g)
    }
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        self.inner.eq(x, h)
    }
}

impl<I: Intercept> Problem for Delegate<'_, I> {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        if self.intercept.exposes(Capability::Gradient) {
            self.inner.as_gradient()
        } else {
            None
        }
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        if self.intercept.exposes(Capability::Jacobians) {
            self.inner.as_jacobians()
        } else {
            None
        }
    }
    fn as_lagrangian_hessian(&mut self) -> Option<&mut dyn LagrangianHessian> {
        if self.intercept.exposes(Capability::Hessians) {
            self.inner.as_lagrangian_hessian()
        } else {
            None
        }
    }
    fn as_gauss_newton_hessian(&mut self) -> Option<&mut dyn GaussNewtonHessian> {
        if self.intercept.exposes(Capability::Hessians) {
            self.inner.as_gauss_newton_hessian()
        } else {
            None
        }
    }
    fn evaluate(&mut self, x: &[f64], g: &mut [f64], h: &mut [f64]) -> Result<f64, EvalError> {
        self.intercept.evaluate(&mut *self.inner, x, g, h)
    }
}
