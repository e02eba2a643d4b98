//! [`FnProblem`]: a small problem given by plain functions.

use softplan_optim::{
    Constraints, Cost, Domain, EvalError, Gradient, Jacobians, LagrangianHessian, Problem,
};

type F = fn(&[f64]) -> f64;
type V = fn(&[f64], &mut [f64]);
type H = fn(&[f64], f64, &[f64], &[f64], &mut [f64]);

/// A small problem given by plain functions (used for the Hock–Schittkowski set).
#[derive(Clone)]
pub struct FnProblem {
    pub(crate) n: usize,
    pub(crate) mi: usize,
    pub(crate) me: usize,
    pub(crate) lb: Vec<f64>,
    pub(crate) ub: Vec<f64>,
    pub(crate) f: F,
    pub(crate) df: V,
    pub(crate) g: V,
    pub(crate) jg: V,
    pub(crate) h: V,
    pub(crate) jh: V,
    pub(crate) hess: H,
}

impl std::fmt::Debug for FnProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FnProblem")
            .field("n", &self.n)
            .field("mi", &self.mi)
            .field("me", &self.me)
            .finish()
    }
}

impl Domain for FnProblem {
    fn dim(&self) -> usize {
        self.n
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
}
impl Cost for FnProblem {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((self.f)(x))
    }
}
impl Constraints for FnProblem {
    fn num_ineq(&self) -> usize {
        self.mi
    }
    fn num_eq(&self) -> usize {
        self.me
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        (self.g)(x, g);
        Ok(())
    }
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        (self.h)(x, h);
        Ok(())
    }
}
impl Gradient for FnProblem {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        (self.df)(x, grad);
        Ok(())
    }
}
impl Jacobians for FnProblem {
    fn ineq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        (self.jg)(x, jac);
        Ok(())
    }
    fn eq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        (self.jh)(x, jac);
        Ok(())
    }
}
impl LagrangianHessian for FnProblem {
    fn lagrangian_hessian(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        mu: &[f64],
        hess: &mut [f64],
    ) -> Result<(), EvalError> {
        (self.hess)(x, sigma, lambda, mu, hess);
        Ok(())
    }
}
impl Problem for FnProblem {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
    fn as_lagrangian_hessian(&mut self) -> Option<&mut dyn LagrangianHessian> {
        Some(self)
    }
}

pub(crate) fn none(_: &[f64], _: &mut [f64]) {}
