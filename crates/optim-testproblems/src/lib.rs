//! Classic constrained test problems with known optima, used by the conformance suite, the
//! benchmarks, and anyone who wants to try a backend (like Pinocchio's sample models).
//!
//! Every problem provides the analytic gradient, dense Jacobians and the Hessian of the
//! Lagrangian; wrap it in [`Masked`] to hide capabilities (e.g. to exercise the
//! finite-difference fallbacks), or in a [`Delegate`] with an [`Intercept`] of your own to
//! change any other call (a cost that fails after some calls, ...).
//!
//! | case | n | m_I | m_E | what it exercises |
//! | --- | --- | --- | --- | --- |
//! | `hs71` | 4 | 1 | 1 | active inequality + equality + bounds |
//! | `hs35` | 3 | 1 | 0 | active linear inequality, convex quadratic |
//! | `hs21` | 2 | 1 | 0 | active bound, inactive inequality |
//! | `hs76` | 4 | 3 | 0 | active linear inequality and active bound |
//! | `hs6` | 2 | 0 | 1 | nonlinear equality, unbounded variables |
//! | `hs7` | 2 | 0 | 1 | nonlinear equality, unbounded variables |
//! | `rosenbrock20` | 20 | 1 | 0 | tilted extended Rosenbrock with an active inequality |
//! | `random_qp200` | 30 | 200 | 0 | strictly convex QP, reference from clarabel |
//! | `planner_like` | 18 | 180 | 0 | planner-shaped: FK cost, pressure / rate limits |
//!
//! For QP solvers (not the NLP backends), [`KnownQp`] draws random strictly convex QPs with
//! equalities, rows and bounds around a chosen minimizer (known exactly), regular or degenerate.
//!
//! The problems live in one module per family (`hock_schittkowski`, `rosenbrock`,
//! `random_qp`, `planner_like`); all are re-exported at the crate root.

mod delegate;
mod fn_problem;
mod hock_schittkowski;
mod known_qp;
mod masked;
mod planner_like;
mod random_qp;
mod rosenbrock;

pub use delegate::{Capability, Delegate, Intercept};
pub use fn_problem::FnProblem;
pub use hock_schittkowski::{hs6, hs7, hs21, hs35, hs71, hs76};
pub use known_qp::{KnownQp, Shape};
pub use masked::{Mask, Masked};
pub use planner_like::{PLANNER_F_STAR, PLANNER_X_STAR, PlannerLike, planner_like};
pub use random_qp::{ConvexQp, SplitMix64, random_qp200};
pub use rosenbrock::rosenbrock20;

use softplan_optim::Problem;

/// A test problem with its start point and known solution.
pub struct TestCase {
    /// Short name (`"hs71"`, ...).
    pub name: &'static str,
    /// The problem.
    pub problem: Box<dyn Problem + Send>,
    /// Start point (inside the bounds).
    pub x0: Vec<f64>,
    /// Known minimizer.
    pub x_star: Vec<f64>,
    /// Known optimal cost.
    pub f_star: f64,
}

impl std::fmt::Debug for TestCase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TestCase")
            .field("name", &self.name)
            .field("x0", &self.x0)
            .field("x_star", &self.x_star)
            .field("f_star", &self.f_star)
            .finish()
    }
}

/// Every test case, in a fixed order.
pub fn all() -> Vec<TestCase> {
    vec![
        hs71(),
        hs35(),
        hs21(),
        hs76(),
        hs6(),
        hs7(),
        rosenbrock20(),
        random_qp200(),
        planner_like(),
    ]
}

/// The case named `name`.
pub fn by_name(name: &str) -> Option<TestCase> {
    all().into_iter().find(|c| c.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every analytic derivative agrees with central differences.
    #[test]
    fn derivatives_match_finite_differences() {
        for mut case in all() {
            let p = &mut case.problem;
            let n = p.dim();
            let (mi, me) = (p.num_ineq(), p.num_eq());
            // a point inside the bounds, off the start
            let (lb, ub) = p.bounds();
            let x: Vec<f64> = case
                .x0
                .iter()
                .enumerate()
                .map(|(i, v)| (v + 0.1 * (i as f64 + 1.0).sin()).clamp(lb[i] + 1e-3, ub[i] - 1e-3))
                .collect();
            let mut grad = vec![0.0; n];
            let mut jg = vec![0.0; mi * n];
            let mut jh = vec![0.0; me * n];
            p.evaluate_derivatives(&x, &mut grad, &mut jg, &mut jh)
                .unwrap();
            let lam: Vec<f64> = (0..mi).map(|i| 0.5 + (i % 3) as f64).collect();
            let mu: Vec<f64> = (0..me).map(|i| 0.7 - i as f64).collect();
            let mut hs = vec![0.0; n * n];
            p.as_lagrangian_hessian()
                .unwrap()
                .lagrangian_hessian(&x, 1.3, &lam, &mu, &mut hs)
                .unwrap();
            let eps = 1e-6;
            let mut g0 = vec![0.0; mi];
            let mut h0 = vec![0.0; me];
            let mut g1 = vec![0.0; mi];
            let mut h1 = vec![0.0; me];
            let mut grad_p = vec![0.0; n];
            let mut grad_m = vec![0.0; n];
            let mut jgp = vec![0.0; mi * n];
            let mut jgm = vec![0.0; mi * n];
            let mut jhp = vec![0.0; me * n];
            let mut jhm = vec![0.0; me * n];
            for j in 0..n {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[j] += eps;
                xm[j] -= eps;
                let fp = p.evaluate(&xp, &mut g0, &mut h0).unwrap();
                let fm = p.evaluate(&xm, &mut g1, &mut h1).unwrap();
                let fd = (fp - fm) / (2.0 * eps);
                assert!(
                    (fd - grad[j]).abs() < 1e-5 * (1.0 + fd.abs()),
                    "{} grad {j}: {fd} vs {}",
                    case.name,
                    grad[j]
                );
                for i in 0..mi {
                    let fd = (g0[i] - g1[i]) / (2.0 * eps);
                    assert!(
                        (fd - jg[i * n + j]).abs() < 1e-5 * (1.0 + fd.abs()),
                        "{} jg {i},{j}",
                        case.name
                    );
                }
                for i in 0..me {
                    let fd = (h0[i] - h1[i]) / (2.0 * eps);
                    assert!(
                        (fd - jh[i * n + j]).abs() < 1e-5 * (1.0 + fd.abs()),
                        "{} jh {i},{j}",
                        case.name
                    );
                }
                // Hessian column j from gradients of the Lagrangian
                p.evaluate_derivatives(&xp, &mut grad_p, &mut jgp, &mut jhp)
                    .unwrap();
                p.evaluate_derivatives(&xm, &mut grad_m, &mut jgm, &mut jhm)
                    .unwrap();
                for a in 0..n {
                    let mut lp = 1.3 * grad_p[a];
                    let mut lm = 1.3 * grad_m[a];
                    for i in 0..mi {
                        lp += lam[i] * jgp[i * n + a];
                        lm += lam[i] * jgm[i * n + a];
                    }
                    for i in 0..me {
                        lp += mu[i] * jhp[i * n + a];
                        lm += mu[i] * jhm[i * n + a];
                    }
                    let fd = (lp - lm) / (2.0 * eps);
                    assert!(
                        (fd - hs[a * n + j]).abs() < 1e-4 * (1.0 + fd.abs()),
                        "{} hess {a},{j}: {fd} vs {}",
                        case.name,
                        hs[a * n + j]
                    );
                }
            }
        }
    }

    #[test]
    fn references_are_feasible() {
        for mut case in all() {
            let p = &mut case.problem;
            let mut g = vec![0.0; p.num_ineq()];
            let mut h = vec![0.0; p.num_eq()];
            let f = p.evaluate(&case.x_star, &mut g, &mut h).unwrap();
            assert!(
                (f - case.f_star).abs() < 1e-6 * (1.0 + f.abs()),
                "{}: {f} vs {}",
                case.name,
                case.f_star
            );
            assert!(g.iter().all(|v| *v < 1e-6), "{}: {g:?}", case.name);
            assert!(h.iter().all(|v| v.abs() < 1e-6), "{}: {h:?}", case.name);
        }
    }
}
