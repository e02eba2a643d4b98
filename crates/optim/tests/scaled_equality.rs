//! The SQP on an equality constraint of large scale: `min x0 + x1` subject to
//! `s (x0^2 + x1^2 - 1) = 0`, optimum `-(1, 1)/sqrt(2)` for every `s > 0`. The multiplier is
//! `1/(s sqrt(2))`, so an l1 merit penalty that stays at its initial 1 weighs the constraint's
//! curvature `s` times too much and the line search cuts every step to a sliver; with the
//! penalty relaxed toward the multipliers (Powell's rule) the solve converges at every scale
//! tried (1 to 1e4; the monotone penalty failed from 1e3 on).
//! The planner's torque-residual rows of an under-actuated arm are of this kind (scale 1e3 to
//! 1e5).

use softplan_optim::*;

struct ScaledCircle {
    s: f64,
    lb: [f64; 2],
    ub: [f64; 2],
}

impl Domain for ScaledCircle {
    fn dim(&self) -> usize {
        2
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
}
impl Cost for ScaledCircle {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x[0] + x[1])
    }
}
impl Constraints for ScaledCircle {
    fn num_ineq(&self) -> usize {
        0
    }
    fn num_eq(&self) -> usize {
        1
    }
    fn ineq(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        h[0] = self.s * (x[0] * x[0] + x[1] * x[1] - 1.0);
        Ok(())
    }
}
impl Gradient for ScaledCircle {
    fn gradient(&mut self, _: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g.copy_from_slice(&[1.0, 1.0]);
        Ok(())
    }
}
impl Jacobians for ScaledCircle {
    fn ineq_jacobian(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
    fn eq_jacobian(&mut self, x: &[f64], j: &mut [f64]) -> Result<(), EvalError> {
        j.copy_from_slice(&[2.0 * self.s * x[0], 2.0 * self.s * x[1]]);
        Ok(())
    }
}
impl Problem for ScaledCircle {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
}

#[test]
fn sqp_converges_on_an_equality_of_any_scale() {
    let opt = -std::f64::consts::FRAC_1_SQRT_2;
    for s in [1.0, 1e2, 1e3, 1e4] {
        for qp in [QpSolver::ActiveSet, QpSolver::Clarabel] {
            let mut p = ScaledCircle {
                s,
                lb: [-2.0; 2],
                ub: [2.0; 2],
            };
            let mut settings = SolverSettings::default();
            settings.sqp.qp_solver = qp;
            let mut o = create("sqp", &settings).unwrap();
            // Start on the circle, a quarter turn from the optimum.
            let r = o
                .solve(&mut p, &WarmStart::new(vec![0.0, -1.0]), None)
                .unwrap();
            assert_eq!(r.status, Status::Converged, "s = {s:e}, {qp:?}: {r:?}");
            assert!(
                (r.x[0] - opt).abs() < 1e-7 && (r.x[1] - opt).abs() < 1e-7,
                "s = {s:e}, {qp:?}: {:?}",
                r.x
            );
            assert!(
                r.iterations <= 50,
                "s = {s:e}, {qp:?}: {} iterations",
                r.iterations
            );
        }
    }
}
