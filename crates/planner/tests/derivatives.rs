//! The horizon problem's cost gradient and constraint Jacobian against central finite
//! differences, for both knot schemes and both rate bounds, away from rest.

use softplan_model::{RobotModel, SoftArm};
use softplan_optim::{Constraints, Cost, Domain, GaussNewtonHessian, Gradient, Jacobians};
use softplan_planner::{
    CarriedState, HorizonProblem, PlannerSettings, RateLimit, Scheme, StartState, Stencil,
};

fn moving_state(robot: &SoftArm, s: &PlannerSettings) -> CarriedState {
    let q = [0.30, -0.40, 0.35, 0.05, 0.10, -0.05];
    let qd = [0.2, 0.1, -0.3, 0.25, 0.4, -0.2];
    let qdd = [0.5, -0.3, 0.2, 0.1, -0.6, 0.3];
    let st = StartState::new(robot, &q, &qd).unwrap();
    CarriedState {
        x: Stencil::carried_from_state(s.scheme, s.dt_s, &q, &qd, &qdd),
        q: q.to_vec(),
        p: st.p,
        tip: st.tip,
    }
}

fn check(scheme: Scheme, substeps: usize, rate: RateLimit) {
    check_with(scheme, substeps, rate, Some(false));
}

fn check_with(scheme: Scheme, substeps: usize, rate: RateLimit, merge: Option<bool>) {
    let robot = SoftArm::default_robot();
    let s = PlannerSettings {
        scheme,
        substeps,
        rate_limit: rate,
        merge_two_sided: merge,
        pressure_margin: 0.02,
        ..PlannerSettings::default()
    };
    let state = moving_state(&robot, &s);
    let mut hp = HorizonProblem::new(&robot, &s, state.clone()).unwrap();
    hp.set_target(
        [-0.1, 0.7, 0.5],
        &[([-0.2, 0.6, 0.4], 0.1), ([0.0, 0.7, 0.6], 0.05)],
    );
    let n = hp.dim();
    let nq = robot.nq();
    let mut x = Vec::with_capacity(n);
    for k in 0..hp.knots() {
        for i in 0..nq {
            x.push(state.x[0][i] + 0.01 * (k as f64 + 1.0) * ((i * 7 + k * 3) % 5) as f64 - 0.02);
        }
    }
    let m = hp.num_ineq();
    let mut grad = vec![0.0; n];
    hp.gradient(&x, &mut grad).unwrap();
    let mut jac = vec![0.0; m * n];
    hp.ineq_jacobian(&x, &mut jac).unwrap();
    let h = 1e-6;
    let (mut gp, mut gm) = (vec![0.0; m], vec![0.0; m]);
    let mut worst_g: f64 = 0.0;
    let mut worst_j: f64 = 0.0;
    for j in 0..n {
        let mut xp = x.clone();
        let mut xm = x.clone();
        xp[j] += h;
        xm[j] -= h;
        let fd = (hp.cost(&xp).unwrap() - hp.cost(&xm).unwrap()) / (2.0 * h);
        worst_g = worst_g.max((fd - grad[j]).abs() / (1.0 + grad[j].abs()));
        hp.ineq(&xp, &mut gp).unwrap();
        hp.ineq(&xm, &mut gm).unwrap();
        for i in 0..m {
            let fd = (gp[i] - gm[i]) / (2.0 * h);
            let a = jac[i * n + j];
            worst_j = worst_j.max((fd - a).abs() / (1.0 + a.abs()));
        }
    }
    assert!(worst_g < 1e-6, "{scheme:?} gradient error {worst_g:e}");
    assert!(
        worst_j < 1e-5,
        "{scheme:?} {rate:?} jacobian error {worst_j:e}"
    );
    // The Gauss-Newton Hessian is symmetric positive semi-definite.
    let mut hess = vec![0.0; n * n];
    hp.gauss_newton_hessian(&x, &mut hess).unwrap();
    let hm = nalgebra::DMatrix::from_row_slice(n, n, &hess);
    assert!((&hm - hm.transpose()).abs().max() < 1e-9);
    let eig = hm.symmetric_eigen();
    assert!(eig.eigenvalues.min() > -1e-9, "GN Hessian not PSD");
    // Cost, constraints and derivatives at the same x reuse one model evaluation.
    let before = hp.model_evaluations();
    let _ = hp.cost(&x).unwrap();
    hp.ineq(&x, &mut gp).unwrap();
    hp.gradient(&x, &mut grad).unwrap();
    hp.ineq_jacobian(&x, &mut jac).unwrap();
    let after = hp.model_evaluations();
    assert!(
        after - before <= 1,
        "{} evaluations for one x",
        after - before
    );
}

#[test]
fn bspline_lag_bound_derivatives_match_finite_differences() {
    check(Scheme::Bspline, 4, RateLimit::Lag);
}

#[test]
fn merged_two_sided_rows_have_matching_derivatives() {
    check_with(Scheme::Bspline, 4, RateLimit::Lag, Some(true));
    check_with(
        Scheme::Bspline,
        3,
        RateLimit::ConstantBox { rate_pa_s: None },
        Some(true),
    );
}

#[test]
fn bspline_constant_box_derivatives_match_finite_differences() {
    check(
        Scheme::Bspline,
        2,
        RateLimit::ConstantBox { rate_pa_s: None },
    );
}

#[test]
fn backward_difference_derivatives_match_finite_differences() {
    check(Scheme::BackwardDifference, 1, RateLimit::Lag);
    check(
        Scheme::BackwardDifference,
        1,
        RateLimit::ConstantBox {
            rate_pa_s: Some(5e5),
        },
    );
}
