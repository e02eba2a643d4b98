//! The horizon as a `softplan-optim` problem: domain, cost, constraints, gradient, Jacobians and
//! the Gauss-Newton Hessian.

use softplan_optim::{
    Constraints, Cost, Domain, EvalError, GaussNewtonHessian, Gradient, Jacobians, Problem,
};

use super::HorizonProblem;

impl Domain for HorizonProblem<'_> {
    fn dim(&self) -> usize {
        self.model.n
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.model.lower, &self.model.upper)
    }
}

impl Cost for HorizonProblem<'_> {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.ensure_values(x)?;
        self.ensure_rows();
        Ok(self.cost.value())
    }
}

impl Constraints for HorizonProblem<'_> {
    fn num_ineq(&self) -> usize {
        self.model.nk * self.rows_per_knot()
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_values(x)?;
        self.ineq_values(g);
        Ok(())
    }
    fn num_eq(&self) -> usize {
        self.model.nk * self.eq_rows_per_knot()
    }
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_values(x)?;
        h.copy_from_slice(&self.data.eq);
        Ok(())
    }
}

impl Gradient for HorizonProblem<'_> {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        self.ensure_rows();
        self.cost_gradient(grad);
        Ok(())
    }
}

impl Jacobians for HorizonProblem<'_> {
    fn ineq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        self.ineq_jacobian_into(jac);
        Ok(())
    }
    fn eq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        jac.copy_from_slice(&self.data.deq);
        Ok(())
    }
}

impl GaussNewtonHessian for HorizonProblem<'_> {
    fn gauss_newton_hessian(&mut self, x: &[f64], hess: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        self.ensure_rows();
        self.cost_gauss_newton(hess);
        Ok(())
    }
}

impl Problem for HorizonProblem<'_> {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
    fn as_gauss_newton_hessian(&mut self) -> Option<&mut dyn GaussNewtonHessian> {
        Some(self)
    }
    fn evaluate(&mut self, x: &[f64], g: &mut [f64], h: &mut [f64]) -> Result<f64, EvalError> {
        self.ensure_values(x)?;
        self.ineq_values(g);
        h.copy_from_slice(&self.data.eq);
        self.ensure_rows();
        Ok(self.cost.value())
    }
    fn evaluate_derivatives(
        &mut self,
        x: &[f64],
        grad: &mut [f64],
        jac_ineq: &mut [f64],
        jac_eq: &mut [f64],
    ) -> Result<(), EvalError> {
        self.gradient(x, grad)?;
        self.ineq_jacobian(x, jac_ineq)?;
        self.eq_jacobian(x, jac_eq)
    }
}
