//! Bad input gives typed errors, never a panic, for every built backend.

use softplan_optim::*;
use softplan_optim_testproblems as test_problems;

/// A problem whose bounds can be set to anything.
struct Box2 {
    lb: Vec<f64>,
    ub: Vec<f64>,
}
impl Domain for Box2 {
    fn dim(&self) -> usize {
        2
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
}
impl Cost for Box2 {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x[0] * x[0] + x[1] * x[1])
    }
}
impl Constraints for Box2 {}
impl Problem for Box2 {}

fn built() -> Vec<&'static str> {
    backends()
        .into_iter()
        .filter(|b| b.built)
        .map(|b| b.name)
        .collect()
}

fn solve(name: &str, p: &mut dyn Problem, start: WarmStart) -> Result<Report, OptimError> {
    create(name, &SolverSettings::default())?.solve(p, &start, None)
}

#[test]
fn start_of_wrong_length() {
    for b in built() {
        let mut p = Box2 {
            lb: vec![-1.0; 2],
            ub: vec![1.0; 2],
        };
        let e = solve(b, &mut p, WarmStart::new(vec![0.0; 3])).unwrap_err();
        assert_eq!(
            e,
            OptimError::DimensionMismatch {
                what: "start point",
                expected: 2,
                got: 3
            },
            "{b}"
        );
    }
}

#[test]
fn bounds_of_wrong_length() {
    for b in built() {
        let mut p = Box2 {
            lb: vec![-1.0; 3],
            ub: vec![1.0; 2],
        };
        let e = solve(b, &mut p, WarmStart::new(vec![0.0; 2])).unwrap_err();
        assert!(
            matches!(
                e,
                OptimError::DimensionMismatch {
                    what: "lower bounds",
                    expected: 2,
                    got: 3
                }
            ),
            "{b}: {e}"
        );
        let mut p = Box2 {
            lb: vec![-1.0; 2],
            ub: vec![1.0; 1],
        };
        let e = solve(b, &mut p, WarmStart::new(vec![0.0; 2])).unwrap_err();
        assert!(
            matches!(
                e,
                OptimError::DimensionMismatch {
                    what: "upper bounds",
                    ..
                }
            ),
            "{b}: {e}"
        );
    }
}

#[test]
fn lower_bound_above_upper() {
    for b in built() {
        let mut p = Box2 {
            lb: vec![-1.0, 2.0],
            ub: vec![1.0, 1.0],
        };
        let e = solve(b, &mut p, WarmStart::new(vec![0.0; 2])).unwrap_err();
        assert!(
            matches!(e, OptimError::InvalidBounds { index: 1, .. }),
            "{b}: {e}"
        );
        let mut p = Box2 {
            lb: vec![f64::NAN, -1.0],
            ub: vec![1.0, 1.0],
        };
        let e = solve(b, &mut p, WarmStart::new(vec![0.0; 2])).unwrap_err();
        assert!(
            matches!(e, OptimError::InvalidBounds { index: 0, .. }),
            "{b}: {e}"
        );
    }
}

#[test]
fn start_outside_bounds() {
    for b in built() {
        let mut p = Box2 {
            lb: vec![-1.0; 2],
            ub: vec![1.0; 2],
        };
        let e = solve(b, &mut p, WarmStart::new(vec![0.0, 1.5])).unwrap_err();
        assert_eq!(
            e,
            OptimError::StartOutsideBounds {
                index: 1,
                value: 1.5,
                lower: -1.0,
                upper: 1.0
            },
            "{b}"
        );
    }
}

#[test]
fn nan_or_infinite_start() {
    for b in built() {
        let mut p = Box2 {
            lb: vec![f64::NEG_INFINITY; 2],
            ub: vec![f64::INFINITY; 2],
        };
        let e = solve(b, &mut p, WarmStart::new(vec![0.0, f64::NAN])).unwrap_err();
        assert!(
            matches!(
                e,
                OptimError::NonFinite {
                    what: "start point",
                    index: 1,
                    ..
                }
            ),
            "{b}: {e}"
        );
        let e = solve(b, &mut p, WarmStart::new(vec![f64::INFINITY, 0.0])).unwrap_err();
        assert!(
            matches!(e, OptimError::NonFinite { index: 0, .. }),
            "{b}: {e}"
        );
    }
}

#[test]
fn warm_start_of_wrong_size() {
    for b in built() {
        let mut case = test_problems::hs76();
        let mut w = WarmStart::new(case.x0.clone());
        w.multipliers_ineq = Some(vec![0.0; 2]);
        let e = solve(b, &mut *case.problem, w).unwrap_err();
        assert!(
            matches!(
                e,
                OptimError::DimensionMismatch {
                    expected: 3,
                    got: 2,
                    ..
                }
            ),
            "{b}: {e}"
        );
        let mut w = WarmStart::new(case.x0.clone());
        w.hessian = Some(vec![1.0; 15]);
        let e = solve(b, &mut *case.problem, w).unwrap_err();
        assert!(
            matches!(
                e,
                OptimError::DimensionMismatch {
                    expected: 16,
                    got: 15,
                    ..
                }
            ),
            "{b}: {e}"
        );
    }
}

#[test]
fn empty_problem() {
    struct Empty;
    impl Domain for Empty {
        fn dim(&self) -> usize {
            0
        }
        fn bounds(&self) -> (&[f64], &[f64]) {
            (&[], &[])
        }
    }
    impl Cost for Empty {
        fn cost(&mut self, _: &[f64]) -> Result<f64, EvalError> {
            Ok(0.0)
        }
    }
    impl Constraints for Empty {}
    impl Problem for Empty {}
    for b in built() {
        let e = solve(b, &mut Empty, WarmStart::new(vec![])).unwrap_err();
        assert!(
            matches!(e, OptimError::DimensionMismatch { got: 0, .. }),
            "{b}: {e}"
        );
    }
}

#[test]
fn unknown_backend_lists_the_known_ones() {
    let e = create("newton-raphson", &SolverSettings::default())
        .err()
        .unwrap();
    match &e {
        OptimError::UnknownBackend { name, known } => {
            assert_eq!(name, "newton-raphson");
            assert_eq!(known.len(), backends().len());
            assert!(known.iter().any(|k| k == "cobyla"));
        }
        other => panic!("{other}"),
    }
    let msg = e.to_string();
    for n in backend_names() {
        assert!(msg.contains(n), "{msg}");
    }
}

#[test]
fn invalid_settings_are_rejected() {
    let mut s = SolverSettings::default();
    s.cobyla.rho_end = -1.0;
    assert!(matches!(
        create("cobyla", &s).err().unwrap(),
        OptimError::InvalidSetting {
            field: "rho_end",
            ..
        }
    ));
    let mut s = SolverSettings::default();
    s.cobyla.rho_end = 1.0;
    s.cobyla.rho_begin = 0.5;
    assert!(matches!(
        create("cobyla", &s).err().unwrap(),
        OptimError::InvalidSetting {
            field: "rho_end",
            ..
        }
    ));
    let mut s = SolverSettings::default();
    s.sqp.armijo = 0.7;
    assert!(matches!(
        create("sqp", &s).err().unwrap(),
        OptimError::InvalidSetting {
            field: "armijo",
            ..
        }
    ));
    let mut s = SolverSettings::default();
    s.sqp.max_time_s = Some(f64::NAN);
    assert!(matches!(
        create("sqp", &s).err().unwrap(),
        OptimError::InvalidSetting {
            field: "max_time_s",
            ..
        }
    ));
    let mut s = SolverSettings::default();
    s.auglag.penalty_growth = 1.0;
    assert!(matches!(
        create("argmin-auglag-lbfgs", &s).err().unwrap(),
        OptimError::InvalidSetting {
            field: "penalty_growth",
            ..
        }
    ));
    let mut s = SolverSettings::default();
    s.nlopt.xtol_rel = 0.0;
    s.nlopt.ftol_rel = 0.0;
    s.nlopt.fd_step = Some(2.0);
    assert!(s.nlopt.validate().is_err());
    assert!(SolverSettings::default().validate().is_ok());
}

#[test]
fn missing_hessian_capability() {
    let mut s = SolverSettings::default();
    s.sqp.hessian = HessianMode::GaussNewton;
    let mut case = test_problems::hs71();
    let e = create("sqp", &s)
        .unwrap()
        .solve(&mut *case.problem, &WarmStart::new(case.x0.clone()), None)
        .unwrap_err();
    assert_eq!(
        e,
        OptimError::MissingCapability {
            backend: "sqp",
            capability: "GaussNewtonHessian"
        }
    );
}

#[test]
fn equality_constraints_on_an_inequality_only_backend() {
    for b in backends().into_iter().filter(|b| b.built && !b.equality) {
        let mut case = test_problems::hs71();
        let e = solve(b.name, &mut *case.problem, WarmStart::new(case.x0.clone())).unwrap_err();
        assert!(
            matches!(e, OptimError::UnsupportedProblem { .. }),
            "{}: {e}",
            b.name
        );
    }
}

#[cfg(not(feature = "nlopt"))]
#[test]
fn nlopt_backends_are_listed_but_not_built() {
    for n in [
        "nlopt-cobyla",
        "nlopt-slsqp",
        "nlopt-ccsaq",
        "nlopt-mma",
        "nlopt-auglag",
    ] {
        let info = backend_info(n).unwrap();
        assert!(!info.built);
        assert_eq!(info.feature, Some("nlopt"));
        let e = create(n, &SolverSettings::default()).err().unwrap();
        assert!(matches!(e, OptimError::BackendNotBuilt { .. }), "{e}");
    }
}
