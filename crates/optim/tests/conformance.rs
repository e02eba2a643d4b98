//! The conformance suite: every registered, built backend on every problem of
//! `softplan_optim_testproblems`. Adding a backend to the registry adds it here.
//!
//! Rules checked for every (backend, problem) run:
//! 1. The report is self-consistent: `cost` and `max_violation` are the values at `x`, `x` is
//!    inside the bounds, `backend` is the registry name.
//! 2. **Never a wrong "converged"**: `Converged` implies the known optimum to the stated
//!    tolerance — `|f − f*| <= 1e-6 (1 + |f*|)`, `‖x − x*‖∞ <= 1e-3 (1 + ‖x*‖∞)` — and a worst
//!    violation `<= 1e-6`. (The x tolerance is looser because first-order methods stopping on
//!    `xtol` end up to ~1e-4 away along flat directions of `planner_like` with the cost
//!    right to 1e-7; whether NLopt CCSAQ gets there inside its 3 s limit depends on the load.)
//! 3. The pairs in [`MUST_CONVERGE`] converge (a backend that regresses fails the suite).
//!
//! Runs of pairs that must converge get a 60 s wall-time limit (generous for a loaded 2-core
//! machine), all others 3 s, so slow pairs (MMA / CCSA with 200 constraints) end with
//! `MaxTime` instead of running for minutes.

use softplan_optim::*;
use softplan_optim_testproblems::{self as test_problems, Masked, TestCase};

const F_TOL: f64 = 1e-6;
const X_TOL: f64 = 1e-3;
const VIOL_TOL: f64 = 1e-6;

/// (backend, problem) pairs that must converge with default settings.
const MUST_CONVERGE: &[(&str, &[&str])] = &[
    (
        "cobyla",
        &[
            "hs71",
            "hs35",
            "hs21",
            "hs76",
            "hs6",
            "hs7",
            "random_qp200",
            "planner_like",
        ],
    ),
    (
        "nlopt-cobyla",
        &[
            "hs71",
            "hs35",
            "hs21",
            "hs76",
            "hs6",
            "hs7",
            "random_qp200",
            "planner_like",
        ],
    ),
    (
        "sqp",
        &[
            "hs71",
            "hs35",
            "hs21",
            "hs76",
            "hs6",
            "hs7",
            "rosenbrock20",
            "random_qp200",
            "planner_like",
        ],
    ),
    (
        "argmin-auglag-lbfgs",
        &[
            "hs71",
            "hs35",
            "hs21",
            "hs76",
            "hs6",
            "hs7",
            "rosenbrock20",
            "random_qp200",
            "planner_like",
        ],
    ),
    (
        "nlopt-slsqp",
        &[
            "hs71",
            "hs35",
            "hs21",
            "hs76",
            "hs6",
            "hs7",
            "rosenbrock20",
            "random_qp200",
            "planner_like",
        ],
    ),
    ("nlopt-ccsaq", &["hs35", "hs21", "hs76", "rosenbrock20"]),
    ("nlopt-mma", &["hs35", "hs21", "hs76", "rosenbrock20"]),
    (
        "nlopt-auglag",
        &[
            "hs71",
            "hs35",
            "hs21",
            "hs6",
            "rosenbrock20",
            "random_qp200",
            "planner_like",
        ],
    ),
];

fn settings_with_time(t: f64) -> SolverSettings {
    let mut s = SolverSettings::default();
    s.cobyla.max_time_s = Some(t);
    s.sqp.max_time_s = Some(t);
    s.auglag.max_time_s = Some(t);
    s.nlopt.max_time_s = Some(t);
    s
}

fn settings() -> SolverSettings {
    settings_with_time(60.0)
}

fn must_converge(backend: &str, case: &str) -> bool {
    MUST_CONVERGE
        .iter()
        .any(|(b, cases)| *b == backend && cases.contains(&case))
}

fn inf_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Re-evaluates the problem at `report.x` and checks rule 1.
fn check_consistent(case: &mut TestCase, r: &Report, backend: &str) {
    assert_eq!(r.backend, backend);
    let p = &mut case.problem;
    assert_eq!(r.x.len(), p.dim(), "{backend}/{}: x length", case.name);
    let (lb, ub) = p.bounds();
    for (i, v) in r.x.iter().enumerate() {
        assert!(
            *v >= lb[i] && *v <= ub[i],
            "{backend}/{}: x[{i}] = {v} outside bounds",
            case.name
        );
    }
    let mut g = vec![0.0; p.num_ineq()];
    let mut h = vec![0.0; p.num_eq()];
    let f = p
        .evaluate(&r.x, &mut g, &mut h)
        .expect("test problems always evaluate");
    let viol = g
        .iter()
        .fold(0.0f64, |m, v| m.max(*v))
        .max(h.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    assert!(
        (f - r.cost).abs() <= 1e-12 * (1.0 + f.abs()),
        "{backend}/{}: reported cost {} but f(x) = {f}",
        case.name,
        r.cost
    );
    assert!(
        (viol - r.max_violation).abs() <= 1e-12 * (1.0 + viol),
        "{backend}/{}: reported violation {} but it is {viol}",
        case.name,
        r.max_violation
    );
}

/// Rule 2.
fn check_converged_is_right(case: &TestCase, r: &Report, backend: &str) {
    if r.status != Status::Converged {
        return;
    }
    let df = (r.cost - case.f_star).abs();
    let xs = case.x_star.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let dx = inf_dist(&r.x, &case.x_star);
    assert!(
        df <= F_TOL * (1.0 + case.f_star.abs()),
        "{backend}/{}: wrong Converged: f = {} vs f* = {} ({r:?})",
        case.name,
        r.cost,
        case.f_star
    );
    assert!(
        dx <= X_TOL * (1.0 + xs),
        "{backend}/{}: wrong Converged: |x - x*| = {dx:e} ({r:?})",
        case.name
    );
    assert!(
        r.max_violation <= VIOL_TOL,
        "{backend}/{}: wrong Converged: violation {:e}",
        case.name,
        r.max_violation
    );
}

fn built_backends() -> Vec<BackendInfo> {
    backends().into_iter().filter(|b| b.built).collect()
}

fn run(backend: &BackendInfo, case: &mut TestCase) -> Result<Report, OptimError> {
    let t = if must_converge(backend.name, case.name) {
        60.0
    } else {
        3.0
    };
    let mut opt =
        create(backend.name, &settings_with_time(t)).expect("built backend must be creatable");
    assert_eq!(opt.name(), backend.name);
    opt.solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
}

#[test]
fn every_backend_on_every_problem() {
    let mut failures = Vec::new();
    for b in built_backends() {
        for mut case in test_problems::all() {
            let unsupported = case.problem.num_eq() > 0 && !b.equality;
            let r = match run(&b, &mut case) {
                Ok(r) => r,
                Err(OptimError::UnsupportedProblem { .. }) if unsupported => continue,
                Err(e) => panic!("{}/{}: unexpected error {e}", b.name, case.name),
            };
            assert!(
                !unsupported,
                "{}/{}: should have been rejected",
                b.name, case.name
            );
            check_consistent(&mut case, &r, b.name);
            check_converged_is_right(&case, &r, b.name);
            if must_converge(b.name, case.name) && r.status != Status::Converged {
                failures.push(format!(
                    "{}/{}: {:?} ({}; {})",
                    b.name, case.name, r.status, r.backend_status, r.message
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "expected convergence failed:\n{}",
        failures.join("\n")
    );
}

/// The must-converge table names only registered backends and known problems.
#[test]
fn must_converge_table_is_valid() {
    let names = backend_names();
    let cases: Vec<&str> = test_problems::all().iter().map(|c| c.name).collect();
    for (b, cs) in MUST_CONVERGE {
        assert!(names.contains(b), "{b} is not registered");
        for c in *cs {
            assert!(cases.contains(c), "{c} is not a test problem");
        }
    }
    // every built backend has at least one problem it must solve
    for b in built_backends() {
        assert!(
            MUST_CONVERGE.iter().any(|(n, _)| *n == b.name),
            "{} has no expectations",
            b.name
        );
    }
}

/// A backend that stops early must never claim convergence: cap evaluations far below what
/// is needed and check the status.
#[test]
fn starved_backends_do_not_claim_convergence() {
    for b in built_backends() {
        let mut s = settings();
        s.cobyla.max_evaluations = 5;
        s.sqp.max_evaluations = 3;
        s.auglag.max_evaluations = 5;
        s.nlopt.max_evaluations = 3;
        for mut case in [test_problems::hs71(), test_problems::planner_like()] {
            if case.problem.num_eq() > 0 && !b.equality {
                continue;
            }
            let mut opt = create(b.name, &s).unwrap();
            let r = opt
                .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
                .unwrap();
            assert_ne!(
                r.status,
                Status::Converged,
                "{}/{}: {r:?}",
                b.name,
                case.name
            );
            check_consistent(&mut case, &r, b.name);
        }
    }
}

/// Gradient-based backends fall back to finite differences and say so.
#[test]
fn finite_difference_fallback_is_reported() {
    for b in built_backends().into_iter().filter(|b| b.uses_derivatives) {
        for mut case in [
            test_problems::hs71(),
            test_problems::hs76(),
            test_problems::hs7(),
        ] {
            if case.problem.num_eq() > 0 && !b.equality {
                continue;
            }
            let mut masked = Masked::values_only(&mut *case.problem);
            let mut opt = create(b.name, &settings()).unwrap();
            let r = opt
                .solve(&mut masked, &WarmStart::new(case.x0.clone()), None)
                .unwrap();
            assert!(r.finite_differences.gradient, "{}/{}", b.name, case.name);
            assert_eq!(r.evaluations.gradient, 0, "{}/{}", b.name, case.name);
            if r.status == Status::Converged {
                // finite differences cost accuracy: a looser check
                assert!(
                    (r.cost - case.f_star).abs() <= 1e-5 * (1.0 + case.f_star.abs()),
                    "{}/{}: {r:?}",
                    b.name,
                    case.name
                );
            }
            if b.name == "sqp" {
                assert_eq!(
                    r.status,
                    Status::Converged,
                    "sqp with finite differences on {}",
                    case.name
                );
            }
        }
        // with analytic derivatives the flag stays off
        let mut case = test_problems::hs35();
        let mut opt = create(b.name, &settings()).unwrap();
        let r = opt
            .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
            .unwrap();
        assert!(!r.finite_differences.any(), "{}", b.name);
        assert!(r.evaluations.gradient > 0, "{}", b.name);
    }
}

/// Both SQP Hessian alternatives solve the problems that provide them.
#[test]
fn sqp_hessian_modes() {
    for mode in [HessianMode::Exact, HessianMode::Bfgs] {
        for mut case in test_problems::all() {
            let mut s = settings();
            s.sqp.hessian = mode;
            let mut opt = create("sqp", &s).unwrap();
            let r = opt
                .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
                .unwrap();
            assert_eq!(r.status, Status::Converged, "{mode:?}/{}: {r:?}", case.name);
            check_converged_is_right(&case, &r, "sqp");
            assert!(
                r.iterations < 50,
                "{mode:?}/{}: {} iterations",
                case.name,
                r.iterations
            );
        }
    }
    let mut case = test_problems::planner_like();
    let mut s = settings();
    s.sqp.hessian = HessianMode::GaussNewton;
    let r = create("sqp", &s)
        .unwrap()
        .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
        .unwrap();
    assert_eq!(r.status, Status::Converged);
    check_converged_is_right(&case, &r, "sqp");
}

/// Both QP solvers of the SQP (`qp_solver`) solve every problem with every Hessian the problem
/// provides, to the same point, in about the same number of iterations (the QPs have unique
/// solutions, but BFGS paths drift apart from differences at the QP accuracy: within 25 %).
#[test]
fn sqp_qp_solvers_agree() {
    for mode in [HessianMode::Bfgs, HessianMode::Exact] {
        for name in test_problems::all().iter().map(|c| c.name) {
            let mut out = Vec::new();
            for qp in [QpSolver::ActiveSet, QpSolver::Clarabel] {
                let mut case = test_problems::by_name(name).unwrap();
                let mut s = settings();
                s.sqp.hessian = mode;
                s.sqp.qp_solver = qp;
                let r = create("sqp", &s)
                    .unwrap()
                    .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
                    .unwrap();
                assert_eq!(r.status, Status::Converged, "{qp:?}/{mode:?}/{name}: {r:?}");
                check_converged_is_right(&case, &r, "sqp");
                out.push(r);
            }
            let (a, c) = (&out[0], &out[1]);
            let xs = a.x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            assert!(
                inf_dist(&a.x, &c.x) <= 1e-5 * xs,
                "{mode:?}/{name}: active-set and clarabel end apart: {:?} vs {:?}",
                a.x,
                c.x
            );
            assert!(
                a.iterations <= c.iterations + c.iterations / 4 + 3,
                "{mode:?}/{name}: active-set {} vs clarabel {} iterations",
                a.iterations,
                c.iterations
            );
        }
    }
}

/// The target: 18 variables / 180 inequalities in fewer than 30 SQP iterations with
/// exact derivatives.
#[test]
fn sqp_planner_like_iteration_target() {
    for mode in [HessianMode::Exact, HessianMode::Bfgs] {
        let mut case = test_problems::planner_like();
        let mut s = settings();
        s.sqp.hessian = mode;
        let r = create("sqp", &s)
            .unwrap()
            .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
            .unwrap();
        assert_eq!(r.status, Status::Converged);
        assert!(r.iterations < 30, "{mode:?}: {} iterations", r.iterations);
        assert!(!r.finite_differences.any());
    }
}

/// Warm starting the SQP from its own report converges at once.
#[test]
fn sqp_warm_start_from_report() {
    let mut case = test_problems::planner_like();
    let mut opt = create("sqp", &settings()).unwrap();
    let cold = opt
        .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
        .unwrap();
    assert_eq!(cold.status, Status::Converged);
    assert_eq!(cold.multipliers_ineq.as_ref().map(Vec::len), Some(180));
    assert!(cold.hessian.is_some());
    let warm = opt
        .solve(&mut *case.problem, &WarmStart::from_report(&cold), None)
        .unwrap();
    assert_eq!(warm.status, Status::Converged);
    assert!(warm.iterations <= 2, "{} iterations", warm.iterations);
    assert!((warm.cost - cold.cost).abs() < 1e-9);
    // a shifted warm start (receding horizon) still converges
    let mut shifted = WarmStart::from_report(&cold);
    shifted.shift(6, 60, 0);
    let r = opt.solve(&mut *case.problem, &shifted, None).unwrap();
    assert_eq!(r.status, Status::Converged);
}

/// The two COBYLA implementations agree to 1e-6 on every problem both converge on.
#[cfg(feature = "nlopt")]
#[test]
fn cobyla_and_nlopt_cobyla_agree() {
    let mut compared = 0;
    for case_name in test_problems::all().iter().map(|c| c.name) {
        let mut a = test_problems::by_name(case_name).unwrap();
        let mut b = test_problems::by_name(case_name).unwrap();
        let ra = create("cobyla", &settings())
            .unwrap()
            .solve(&mut *a.problem, &WarmStart::new(a.x0.clone()), None)
            .unwrap();
        let rb = create("nlopt-cobyla", &settings())
            .unwrap()
            .solve(&mut *b.problem, &WarmStart::new(b.x0.clone()), None)
            .unwrap();
        if ra.status == Status::Converged && rb.status == Status::Converged {
            compared += 1;
            assert!(
                inf_dist(&ra.x, &rb.x) <= 1e-6,
                "{case_name}: {:?} vs {:?}",
                ra.x,
                rb.x
            );
            assert!((ra.cost - rb.cost).abs() <= 1e-6, "{case_name}");
        }
    }
    assert!(compared >= 6, "only {compared} problems compared");
}
