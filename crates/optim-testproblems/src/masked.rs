//! [`Masked`]: a problem with some capabilities hidden.

use softplan_optim::{
    Constraints, Cost, Domain, EvalError, GaussNewtonHessian, Gradient, Jacobians,
    LagrangianHessian, Problem,
};

/// Hides capabilities of a problem (e.g. to test finite-difference fallbacks, or to run a
/// gradient-based backend on "derivative-free" data).
pub struct Masked<'a> {
    inner: &'a mut dyn Problem,
    /// Expose the gradient.
    pub gradient: bool,
    /// Expose the Jacobians.
    pub jacobians: bool,
    /// Expose the Hessians.
    pub hessians: bool,
}

impl<'a> Masked<'a> {
    /// Hides every derivative of `inner`.
    pub fn values_only(inner: &'a mut dyn Problem) -> Self {
        Self {
            inner,
            gradient: false,
            jacobians: false,
            hessians: false,
        }
    }
    /// Hides only the Hessians of `inner`.
    pub fn first_order(inner: &'a mut dyn Problem) -> Self {
        Self {
            inner,
            gradient: true,
            jacobians: true,
            hessians: false,
        }
    }
}

impl Domain for Masked<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        self.inner.bounds()
    }
}
impl Cost for Masked<'_> {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.inner.cost(x)
    }
}
impl Constraints for Masked<'_> {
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
impl Problem for Masked<'_> {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        if self.gradient {
            self.inner.as_gradient()
        } else {
            None
        }
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        if self.jacobians {
            self.inner.as_jacobians()
        } else {
            None
        }
    }
    fn as_lagrangian_hessian(&mut self) -> Option<&mut dyn LagrangianHessian> {
        if self.hessians {
            self.inner.as_lagrangian_hessian()
        } else {
            None
        }
    }
    fn as_gauss_newton_hessian(&mut self) -> Option<&mut dyn GaussNewtonHessian> {
        if self.hessians {
            self.inner.as_gauss_newton_hessian()
        } else {
            None
        }
    }
    fn evaluate(&mut self, x: &[f64], g: &mut [f64], h: &mut [f64]) -> Result<f64, EvalError> {
        self.inner.evaluate(x, g, h)
    }
}
