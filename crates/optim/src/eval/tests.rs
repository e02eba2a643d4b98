//! The evaluation layer's own rules: which point a finished solve reports.

use super::*;
use crate::{Constraints, Cost, Domain, EvalError, Problem};

/// min x0 + x1 subject to 1 - x0 <= 0 (optimum (1, 0) on the box [0, 2]^2).
struct HalfPlane;
impl Domain for HalfPlane {
    fn dim(&self) -> usize {
        2
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&[0.0, 0.0], &[2.0, 2.0])
    }
}
impl Cost for HalfPlane {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x[0] + x[1])
    }
}
impl Constraints for HalfPlane {
    fn num_ineq(&self) -> usize {
        1
    }
    fn num_eq(&self) -> usize {
        0
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = 1.0 - x[0];
        Ok(())
    }
    fn eq(&mut self, _: &[f64], _: &mut [f64]) -> Result<(), EvalError> {
        Ok(())
    }
}
impl Problem for HalfPlane {}

fn evaluator<'p>(p: &'p mut HalfPlane) -> Evaluator<'p, 'static> {
    Evaluator::new(
        p,
        &WarmStart::new(vec![1.5, 0.5]),
        None,
        EvalOptions {
            max_evaluations: None,
            max_time_s: None,
            feasibility_tol: 1e-6,
            finite_difference: FiniteDifference::Forward,
            fd_step: None,
        },
    )
    .unwrap()
}

/// A backend that reports convergence at an infeasible point after it saw feasible ones
/// (NLopt's CCSAQ stepping out once its convergence tests fail by rounding) gets the best
/// feasible point it saw, still converged, with the reason in the message.
#[test]
fn converged_at_an_infeasible_point_gives_the_best_feasible_one() {
    let mut p = HalfPlane;
    let mut ev = evaluator(&mut p);
    let (mut g, mut h) = (vec![0.0], vec![]);
    for x in [[1.5, 0.5], [1.1, 0.2], [1.3, 0.0]] {
        ev.eval(&x, &mut g, &mut h).unwrap();
    }
    // The final point: cheaper, but it violates 1 - x0 <= 0 by 0.5.
    ev.eval(&[0.5, 0.0], &mut g, &mut h).unwrap();
    let r = ev.finish(
        "test",
        BackendResult::new(Status::Converged, vec![0.5, 0.0], 4, "XtolReached".into()),
    );
    assert_eq!(r.status, Status::Converged, "{r:?}");
    assert_eq!(r.x, vec![1.1, 0.2]);
    assert!(
        (r.cost - 1.3).abs() < 1e-15 && r.max_violation == 0.0,
        "{r:?}"
    );
    assert!(
        r.message.contains("best feasible point seen"),
        "{}",
        r.message
    );
}

/// With no feasible point seen, a converged-but-infeasible point is reported infeasible.
#[test]
fn converged_at_an_infeasible_point_with_none_feasible_is_infeasible() {
    let mut p = HalfPlane;
    let mut ev = evaluator(&mut p);
    let (mut g, mut h) = (vec![0.0], vec![]);
    ev.eval(&[0.5, 0.0], &mut g, &mut h).unwrap();
    let r = ev.finish(
        "test",
        BackendResult::new(Status::Converged, vec![0.5, 0.0], 1, "XtolReached".into()),
    );
    assert_eq!(r.status, Status::Infeasible, "{r:?}");
    assert_eq!(r.x, vec![0.5, 0.0]);
    assert!((r.max_violation - 0.5).abs() < 1e-15);
}
