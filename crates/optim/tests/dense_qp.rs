//! The dense dual active-set QP solver (`softplan_optim::qp`): random QPs with known optima
//! (KKT check and the known minimizer), degenerate and infeasible cases, warm starts, status
//! data and input errors.

use proptest::prelude::*;
use softplan_optim::OptimError;
use softplan_optim::qp::{DenseQp, DenseQpSettings, QpData, QpStatus};
use softplan_optim_testproblems::{ConvexQp, KnownQp, Shape};

fn data(p: &KnownQp) -> QpData<'_> {
    QpData {
        hessian: &p.g,
        linear: &p.c,
        eq_matrix: &p.e,
        eq_rhs: &p.e_rhs,
        ineq_matrix: &p.a,
        ineq_rhs: &p.b,
        lower: &p.lower,
        upper: &p.upper,
    }
}

fn solver(p: &KnownQp) -> DenseQp {
    DenseQp::new(p.n, p.me, p.mi, DenseQpSettings::default())
}

/// Solves `p`, checks the KKT conditions and the known minimizer; returns the solver.
fn check_known(p: &KnownQp, warm: &[usize]) -> DenseQp {
    let mut s = solver(p);
    let st = s.solve(&data(p), warm).unwrap();
    assert_eq!(st, QpStatus::Solved);
    let [stat, viol, compl, neg] = p.kkt(
        s.x(),
        s.multipliers_eq(),
        s.multipliers_ineq(),
        s.multipliers_bounds(),
    );
    assert!(stat < 1e-9, "stationarity {stat}");
    assert!(viol < 1e-9, "violation {viol}");
    assert!(compl < 1e-9, "complementarity {compl}");
    assert!(neg >= 0.0, "negative multiplier {neg}");
    for (a, b) in s.x().iter().zip(&p.x_star) {
        assert!((a - b).abs() < 1e-7 * (1.0 + b.abs()), "{a} vs {b}");
    }
    assert!((p.value(s.x()) - p.f_star).abs() < 1e-9 * (1.0 + p.f_star.abs()));
    s
}

#[test]
fn regular_random_qps_reach_the_known_optimum_and_multipliers() {
    for seed in 0..40 {
        let (n, me, mi) = (
            4 + (seed as usize % 20),
            seed as usize % 3,
            10 + 7 * seed as usize,
        );
        let p = KnownQp::random(n, me, mi, seed, Shape::Regular);
        let s = check_known(&p, &[]);
        // regular: the multipliers are unique
        for (a, b) in s.multipliers_ineq().iter().zip(&p.lambda_star) {
            assert!((a - b).abs() < 1e-7 * (1.0 + b.abs()), "lambda {a} vs {b}");
        }
        for (a, b) in s.multipliers_eq().iter().zip(&p.mu_star) {
            assert!((a - b).abs() < 1e-7 * (1.0 + b.abs()), "mu {a} vs {b}");
        }
        for (a, b) in s.multipliers_bounds().iter().zip(&p.z_star) {
            assert!((a - b).abs() < 1e-7 * (1.0 + b.abs()), "z {a} vs {b}");
        }
    }
}

#[test]
fn degenerate_random_qps_reach_the_known_optimum() {
    for seed in 100..140 {
        let (n, me, mi) = (
            3 + (seed as usize % 15),
            seed as usize % 2,
            5 + 3 * (seed as usize % 30),
        );
        let p = KnownQp::random(n, me, mi, seed, Shape::Degenerate);
        check_known(&p, &[]);
    }
}

#[test]
fn planner_sized_qps_match_clarabel() {
    // 18 variables, 200 rows (the horizon subproblem's shape), reference from clarabel
    for seed in 0..10 {
        let q = ConvexQp::random(18, 200, seed);
        let (x_ref, f_ref) = q.solve_with_clarabel();
        let (lo, up) = (vec![f64::NEG_INFINITY; 18], vec![f64::INFINITY; 18]);
        let d = QpData {
            hessian: &q.q_mat,
            linear: &q.q,
            eq_matrix: &[],
            eq_rhs: &[],
            ineq_matrix: &q.a,
            ineq_rhs: &q.b,
            lower: &lo,
            upper: &up,
        };
        let mut s = DenseQp::new(18, 0, 200, DenseQpSettings::default());
        assert_eq!(s.solve(&d, &[]).unwrap(), QpStatus::Solved);
        for (a, b) in s.x().iter().zip(&x_ref) {
            assert!((a - b).abs() < 1e-6, "{a} vs clarabel {b}");
        }
        let mut f = 0.0;
        for i in 0..18 {
            let gx: f64 = (0..18).map(|j| q.q_mat[i * 18 + j] * s.x()[j]).sum();
            f += s.x()[i] * (0.5 * gx + q.q[i]);
        }
        assert!(
            f <= f_ref + 1e-8 * (1.0 + f_ref.abs()),
            "{f} vs clarabel {f_ref}"
        );
    }
}

#[test]
fn warm_start_from_the_optimal_active_set_takes_one_step_per_constraint() {
    for seed in 0..20 {
        let p = KnownQp::random(18, 0, 120, seed, Shape::Regular);
        let cold = check_known(&p, &[]);
        let active = cold.active_set().to_vec();
        let warm = check_known(&p, &active);
        assert_eq!(warm.iterations(), active.len(), "seed {seed}");
        assert!(warm.iterations() <= cold.iterations());
        for (a, b) in warm.x().iter().zip(cold.x()) {
            assert!((a - b).abs() < 1e-10 * (1.0 + b.abs()));
        }
    }
}

#[test]
fn a_wrong_warm_start_still_reaches_the_optimum() {
    for seed in 0..20 {
        let p = KnownQp::random(12, 1, 60, seed, Shape::Regular);
        let cold = check_known(&p, &[]);
        // every constraint the optimum does not use, plus every bound
        let wrong: Vec<usize> = (0..p.mi + 2 * p.n)
            .filter(|c| !cold.active_set().contains(c))
            .collect();
        check_known(&p, &wrong);
    }
}

#[test]
fn the_solver_is_reusable_across_problems_of_its_size() {
    let mut s = DenseQp::new(10, 1, 30, DenseQpSettings::default());
    for seed in 0..10 {
        let p = KnownQp::random(10, 1, 30, seed, Shape::Regular);
        assert_eq!(s.solve(&data(&p), &[]).unwrap(), QpStatus::Solved);
        for (a, b) in s.x().iter().zip(&p.x_star) {
            assert!((a - b).abs() < 1e-7 * (1.0 + b.abs()));
        }
    }
}

/// `min ½|x|² s.t. rows`, 2 variables, no bounds.
fn two_d(a: &[f64], b: &[f64], e: &[f64], e_rhs: &[f64]) -> (QpStatus, Vec<f64>) {
    let g = [1.0, 0.0, 0.0, 1.0];
    let c = [0.0, 0.0];
    let inf = [f64::INFINITY; 2];
    let ninf = [f64::NEG_INFINITY; 2];
    let d = QpData {
        hessian: &g,
        linear: &c,
        eq_matrix: e,
        eq_rhs: e_rhs,
        ineq_matrix: a,
        ineq_rhs: b,
        lower: &ninf,
        upper: &inf,
    };
    let mut s = DenseQp::new(2, e_rhs.len(), b.len(), DenseQpSettings::default());
    let st = s.solve(&d, &[]).unwrap();
    (st, s.x().to_vec())
}

#[test]
fn inconsistent_inequalities_are_infeasible() {
    // x0 >= 1 and x0 <= -1
    let (st, _) = two_d(&[-1.0, 0.0, 1.0, 0.0], &[-1.0, -1.0], &[], &[]);
    assert_eq!(st, QpStatus::Infeasible);
    // a triangle with no interior: x0 >= 1, x1 >= 1, x0 + x1 <= 1
    let (st, _) = two_d(
        &[-1.0, 0.0, 0.0, -1.0, 1.0, 1.0],
        &[-1.0, -1.0, 1.0],
        &[],
        &[],
    );
    assert_eq!(st, QpStatus::Infeasible);
}

#[test]
fn inconsistent_equalities_are_infeasible_and_redundant_ones_are_solved() {
    // x0 + x1 = 1 twice with different right-hand sides
    let (st, _) = two_d(&[], &[], &[1.0, 1.0, 1.0, 1.0], &[1.0, 2.0]);
    assert_eq!(st, QpStatus::Infeasible);
    // the same equality twice: min ½|x|² on x0 + x1 = 1 is (½, ½)
    let (st, x) = two_d(&[], &[], &[1.0, 1.0, 2.0, 2.0], &[1.0, 2.0]);
    assert_eq!(st, QpStatus::Solved);
    assert!((x[0] - 0.5).abs() < 1e-12 && (x[1] - 0.5).abs() < 1e-12);
    // an equality against an inequality: x0 = 2, x0 <= 1
    let (st, _) = two_d(&[1.0, 0.0], &[1.0], &[1.0, 0.0], &[2.0]);
    assert_eq!(st, QpStatus::Infeasible);
}

#[test]
fn bounds_against_rows_and_crossed_bounds_are_infeasible() {
    let g = [1.0];
    let d = QpData {
        hessian: &g,
        linear: &[0.0],
        eq_matrix: &[],
        eq_rhs: &[],
        ineq_matrix: &[1.0],
        ineq_rhs: &[-1.0], // x <= -1
        lower: &[0.0],
        upper: &[1.0],
    };
    let mut s = DenseQp::new(1, 0, 1, DenseQpSettings::default());
    assert_eq!(s.solve(&d, &[]).unwrap(), QpStatus::Infeasible);
    let d2 = QpData {
        ineq_matrix: &[],
        ineq_rhs: &[],
        lower: &[1.0],
        upper: &[0.5],
        ..d
    };
    let mut s = DenseQp::new(1, 0, 0, DenseQpSettings::default());
    assert_eq!(s.solve(&d2, &[]).unwrap(), QpStatus::Infeasible);
}

#[test]
fn a_vertex_with_more_active_rows_than_variables_is_solved() {
    // min ½|x - (2,2)|²: x0 <= 1, x1 <= 1, x0 + x1 <= 2, 2x0 + x1 <= 3 (all through (1,1))
    let g = [1.0, 0.0, 0.0, 1.0];
    let a = [1.0, 0.0, 0.0, 1.0, 1.0, 1.0, 2.0, 1.0];
    let b = [1.0, 1.0, 2.0, 3.0];
    let inf = [f64::INFINITY; 2];
    let ninf = [f64::NEG_INFINITY; 2];
    let d = QpData {
        hessian: &g,
        linear: &[-2.0, -2.0],
        eq_matrix: &[],
        eq_rhs: &[],
        ineq_matrix: &a,
        ineq_rhs: &b,
        lower: &ninf,
        upper: &inf,
    };
    let mut s = DenseQp::new(2, 0, 4, DenseQpSettings::default());
    assert_eq!(s.solve(&d, &[]).unwrap(), QpStatus::Solved);
    assert!((s.x()[0] - 1.0).abs() < 1e-12 && (s.x()[1] - 1.0).abs() < 1e-12);
    // stationarity with the multipliers
    let l = s.multipliers_ineq();
    assert!(l.iter().all(|&v| v >= 0.0));
    let r0 = s.x()[0] - 2.0 + l[0] + l[2] + 2.0 * l[3];
    let r1 = s.x()[1] - 2.0 + l[1] + l[2] + l[3];
    assert!(r0.abs() < 1e-12 && r1.abs() < 1e-12);
}

#[test]
fn a_hessian_that_is_not_positive_definite_is_reported() {
    let ninf = [f64::NEG_INFINITY; 2];
    let inf = [f64::INFINITY; 2];
    for g in [[1.0, 0.0, 0.0, -1.0], [0.0; 4], [1.0, 2.0, 2.0, 1.0]] {
        // g = 0: the LP min -x0 is unbounded
        let d = QpData {
            hessian: &g,
            linear: &[-1.0, 0.0],
            eq_matrix: &[],
            eq_rhs: &[],
            ineq_matrix: &[],
            ineq_rhs: &[],
            lower: &ninf,
            upper: &inf,
        };
        let mut s = DenseQp::new(2, 0, 0, DenseQpSettings::default());
        assert_eq!(s.solve(&d, &[]).unwrap(), QpStatus::NotConvex);
    }
}

#[test]
fn the_iteration_limit_is_status_data() {
    let p = KnownQp::random(10, 0, 40, 7, Shape::Regular);
    let mut s = DenseQp::new(
        10,
        0,
        40,
        DenseQpSettings {
            max_iterations: 1,
            ..DenseQpSettings::default()
        },
    );
    let cold = check_known(&p, &[]);
    assert!(cold.iterations() > 1);
    assert_eq!(s.solve(&data(&p), &[]).unwrap(), QpStatus::MaxIterations);
}

#[test]
fn bad_input_is_a_named_error() {
    let p = KnownQp::random(4, 1, 5, 1, Shape::Regular);
    let mut s = solver(&p);
    let short = vec![0.0; 3];
    let e = s
        .solve(
            &QpData {
                linear: &short,
                ..data(&p)
            },
            &[],
        )
        .unwrap_err();
    assert!(matches!(
        e,
        OptimError::DimensionMismatch {
            what: "QP linear term",
            expected: 4,
            got: 3
        }
    ));
    let mut b = p.b.clone();
    b[2] = f64::NAN;
    let e = s
        .solve(
            &QpData {
                ineq_rhs: &b,
                ..data(&p)
            },
            &[],
        )
        .unwrap_err();
    assert!(matches!(e, OptimError::NonFinite { index: 2, .. }), "{e}");
    let e = s.solve(&data(&p), &[5 + 8]).unwrap_err();
    assert!(matches!(e, OptimError::DimensionMismatch { .. }), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn random_shapes_reach_the_known_optimum(
        n in 2usize..24, me in 0usize..3, mi in 0usize..150, seed in 0u64..1_000_000,
        degenerate in any::<bool>(),
    ) {
        let me = me.min(n - 1);
        let shape = if degenerate { Shape::Degenerate } else { Shape::Regular };
        let p = KnownQp::random(n, me, mi, seed, shape);
        let s = check_known(&p, &[]);
        // warm start from the result
        let active = s.active_set().to_vec();
        check_known(&p, &active);
    }
}
