//! Stops that do not come from convergence: NaN or errors from the problem, observer stop
//! requests, time limits. Every built backend must end with the right status and report the
//! best feasible point it saw.

use softplan_optim::*;
use softplan_optim_testproblems::{
    self as test_problems, Capability, Delegate, Intercept, TestCase,
};

/// From call `fail_after` on, the cost is NaN or an error (gradient and Jacobians passed
/// through, Hessians hidden).
struct Faulty {
    calls: usize,
    fail_after: usize,
    nan: bool,
}

impl Intercept for Faulty {
    fn cost(&mut self, inner: &mut dyn Problem, x: &[f64]) -> Result<f64, EvalError> {
        self.calls += 1;
        if self.calls > self.fail_after {
            if self.nan {
                return Ok(f64::NAN);
            }
            return Err(EvalError::new("model blew up"));
        }
        inner.cost(x)
    }
    /// Through the failing cost (not the inner problem's fast path).
    fn evaluate(
        &mut self,
        inner: &mut dyn Problem,
        x: &[f64],
        g: &mut [f64],
        h: &mut [f64],
    ) -> Result<f64, EvalError> {
        let f = self.cost(inner, x)?;
        inner.ineq(x, g)?;
        inner.eq(x, h)?;
        Ok(f)
    }
    fn exposes(&self, capability: Capability) -> bool {
        capability != Capability::Hessians
    }
}

fn built() -> Vec<BackendInfo> {
    backends().into_iter().filter(|b| b.built).collect()
}

fn feasible_case() -> TestCase {
    // hs76: the start (0.5, …) is feasible, so a best feasible point always exists
    test_problems::hs76()
}

fn check_best_point(case: &mut TestCase, r: &Report) {
    let p = &mut case.problem;
    let mut g = vec![0.0; p.num_ineq()];
    let mut h = vec![0.0; p.num_eq()];
    let f = p.evaluate(&r.x, &mut g, &mut h).unwrap();
    assert!(r.cost.is_finite() && (r.cost - f).abs() < 1e-12, "{r:?}");
    assert!(
        g.iter().all(|v| *v <= 1e-6),
        "best point must be feasible: {g:?}"
    );
}

#[test]
fn nan_and_errors_stop_with_evaluation_failed() {
    for b in built() {
        for nan in [true, false] {
            let mut case = feasible_case();
            let r = {
                let mut faulty = Delegate::new(
                    &mut *case.problem,
                    Faulty {
                        calls: 0,
                        fail_after: 3,
                        nan,
                    },
                );
                create(b.name, &SolverSettings::default())
                    .unwrap()
                    .solve(&mut faulty, &WarmStart::new(case.x0.clone()), None)
                    .unwrap()
            };
            assert_eq!(
                r.status,
                Status::EvaluationFailed,
                "{} nan={nan}: {r:?}",
                b.name
            );
            assert!(!r.message.is_empty());
            if !nan {
                assert!(r.message.contains("model blew up"), "{}", r.message);
            }
            check_best_point(&mut case, &r);
        }
    }
}

#[test]
fn nan_on_the_first_evaluation() {
    for b in built() {
        let mut case = feasible_case();
        let mut faulty = Delegate::new(
            &mut *case.problem,
            Faulty {
                calls: 0,
                fail_after: 0,
                nan: true,
            },
        );
        let r = create(b.name, &SolverSettings::default())
            .unwrap()
            .solve(&mut faulty, &WarmStart::new(case.x0.clone()), None)
            .unwrap();
        assert_eq!(r.status, Status::EvaluationFailed, "{}", b.name);
        assert_eq!(
            r.x, case.x0,
            "{}: no point seen, the start is returned",
            b.name
        );
    }
}

#[test]
fn observer_stop_request() {
    for b in built() {
        let mut case = feasible_case();
        let mut seen = 0usize;
        let mut obs = |rec: &IterationRecord<'_>| {
            seen += 1;
            assert!(rec.iteration >= 1);
            assert_eq!(rec.x.len(), 4);
            if seen >= 2 {
                Control::Stop
            } else {
                Control::Continue
            }
        };
        let r = create(b.name, &SolverSettings::default())
            .unwrap()
            .solve(
                &mut *case.problem,
                &WarmStart::new(case.x0.clone()),
                Some(&mut obs),
            )
            .unwrap();
        assert_eq!(r.status, Status::StoppedByCallback, "{}: {r:?}", b.name);
        assert_eq!(
            seen, 2,
            "{}: the observer is not called after it asked to stop",
            b.name
        );
        check_best_point(&mut case, &r);
    }
}

#[test]
fn stop_flag_raised_before_the_solve() {
    for b in built() {
        let mut case = feasible_case();
        let mut flag = StopFlag::new();
        flag.request_stop();
        let r = create(b.name, &SolverSettings::default())
            .unwrap()
            .solve(
                &mut *case.problem,
                &WarmStart::new(case.x0.clone()),
                Some(&mut flag),
            )
            .unwrap();
        assert_eq!(r.status, Status::StoppedByCallback, "{}", b.name);
        flag.reset();
        assert!(!flag.is_stop_requested());
    }
}

#[test]
fn time_limit() {
    for b in built() {
        let mut s = SolverSettings::default();
        s.cobyla.max_time_s = Some(1e-4);
        s.sqp.max_time_s = Some(1e-4);
        s.auglag.max_time_s = Some(1e-4);
        s.nlopt.max_time_s = Some(1e-4);
        let mut case = test_problems::random_qp200();
        let r = create(b.name, &s)
            .unwrap()
            .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
            .unwrap();
        assert_eq!(r.status, Status::MaxTime, "{}: {r:?}", b.name);
        assert!(
            r.wall_time.as_secs_f64() < 1.0,
            "{}: {:?}",
            b.name,
            r.wall_time
        );
    }
}

#[test]
fn history_observer_records_iterations() {
    let mut case = test_problems::hs71();
    let mut hist = History::default();
    let r = create("sqp", &SolverSettings::default())
        .unwrap()
        .solve(
            &mut *case.problem,
            &WarmStart::new(case.x0.clone()),
            Some(&mut hist),
        )
        .unwrap();
    assert_eq!(r.status, Status::Converged);
    // one record per accepted step (the converged iteration takes no step)
    assert_eq!(hist.entries.len() + 1, r.iterations);
    assert!(hist.entries.iter().all(|e| e.3.is_some()));
}

/// `x0 <= 0.5` and `x0 >= 0.6` (plus a smooth cost): no feasible point exists. SQP's QP is
/// inconsistent at every iterate, so it runs in elastic mode and must end `Infeasible`; no
/// backend may report `Converged`.
struct Inconsistent {
    lb: [f64; 2],
    ub: [f64; 2],
}
impl Domain for Inconsistent {
    fn dim(&self) -> usize {
        2
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
}
impl Cost for Inconsistent {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x[0] * x[0] + (x[1] - 0.3) * (x[1] - 0.3))
    }
}
impl Constraints for Inconsistent {
    fn num_ineq(&self) -> usize {
        2
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        g[0] = x[0] - 0.5;
        g[1] = 0.6 - x[0] + 0.1 * x[1] * x[1];
        Ok(())
    }
}
impl Gradient for Inconsistent {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        grad[0] = 2.0 * x[0];
        grad[1] = 2.0 * (x[1] - 0.3);
        Ok(())
    }
}
impl Jacobians for Inconsistent {
    fn ineq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        jac.copy_from_slice(&[1.0, 0.0, -1.0, 0.2 * x[1]]);
        Ok(())
    }
}
impl Problem for Inconsistent {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
}

#[test]
fn infeasible_problem_is_never_converged() {
    for b in built() {
        let mut p = Inconsistent {
            lb: [-1.0, -1.0],
            ub: [1.0, 1.0],
        };
        let mut s = SolverSettings::default();
        s.cobyla.max_time_s = Some(5.0);
        s.sqp.max_time_s = Some(5.0);
        s.auglag.max_time_s = Some(5.0);
        s.nlopt.max_time_s = Some(5.0);
        let r = create(b.name, &s)
            .unwrap()
            .solve(&mut p, &WarmStart::new(vec![0.0, 0.0]), None)
            .unwrap();
        assert_ne!(r.status, Status::Converged, "{}: {r:?}", b.name);
        assert!(r.max_violation > 0.04, "{}: {r:?}", b.name);
        if b.name == "sqp" {
            assert_eq!(r.status, Status::Infeasible, "{r:?}");
            // a least-violation point of the l1 merit: 0.5 <= x0 <= 0.6, x1 near 0
            assert!(
                r.x[0] > 0.5 - 1e-6 && r.x[0] < 0.6 + 1e-6 && r.x[1].abs() < 1e-2,
                "{:?}",
                r.x
            );
        }
    }
}
