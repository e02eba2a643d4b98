//! The horizon's evaluation cache: while every new point's values are followed by its
//! derivatives, a value request makes the derivative pass at once (one model pass per point, not
//! two); its values equal the value pass's to rounding, its derivatives are the same; a point
//! whose derivatives are not asked for turns that off again.

use softplan_model::{RobotModel, SoftArm};
use softplan_optim::{Constraints, Domain, Problem};
use softplan_planner::{HorizonProblem, PlannerSettings, StartState};

fn point(hp: &HorizonProblem<'_>, q0: &[f64], shift: f64) -> Vec<f64> {
    let nq = q0.len();
    (0..hp.dim())
        .map(|j| q0[j % nq] + shift * ((j * 7 + 3) % 5) as f64 - 0.5 * shift)
        .collect()
}

#[test]
fn values_after_a_differentiated_point_come_from_one_pass_and_match_the_value_pass() {
    let robot = SoftArm::default_robot();
    let s = PlannerSettings {
        merge_two_sided: Some(false),
        ..PlannerSettings::default()
    };
    let q = [0.30, -0.40, 0.35, 0.05, 0.10, -0.05];
    let start = StartState::new(&robot, &q, &[0.0; 6]).unwrap();
    let state = softplan_planner::CarriedState {
        x: [q.to_vec(), q.to_vec(), q.to_vec()],
        q: q.to_vec(),
        p: start.p.clone(),
        tip: start.tip,
    };
    let mk = || {
        let mut hp = HorizonProblem::new(&robot, &s, state.clone()).unwrap();
        hp.set_target([-0.1, 0.7, 0.5], &[]);
        hp
    };
    let (mut a, mut b) = (mk(), mk());
    let (n, mi, me) = (a.dim(), a.num_ineq(), a.num_eq());
    let x1 = point(&a, &q, 0.01);
    let x2 = point(&a, &q, 0.02);
    let (mut g, mut h) = (vec![0.0; mi], vec![0.0; me]);
    let (mut grad, mut jg, mut jh) = (vec![0.0; n], vec![0.0; mi * n], vec![0.0; me * n]);

    // x1: a value pass, then a derivative pass.
    a.evaluate(&x1, &mut g, &mut h).unwrap();
    a.evaluate_derivatives(&x1, &mut grad, &mut jg, &mut jh)
        .unwrap();
    assert_eq!(a.model_evaluations(), 2);
    // x2: one pass gives both.
    let fa = a.evaluate(&x2, &mut g, &mut h).unwrap();
    assert_eq!(a.model_evaluations(), 3);
    a.evaluate_derivatives(&x2, &mut grad, &mut jg, &mut jh)
        .unwrap();
    assert_eq!(a.model_evaluations(), 3, "the derivatives at x2 are cached");

    // The same point on a fresh problem by the value pass and then the derivative pass.
    let (mut gb, mut hb) = (vec![0.0; mi], vec![0.0; me]);
    let fb = b.evaluate(&x2, &mut gb, &mut hb).unwrap();
    assert_eq!(b.model_evaluations(), 1);
    assert!((fa - fb).abs() <= 1e-12 * fb.abs().max(1.0), "{fa} vs {fb}");
    for (i, (u, v)) in g.iter().zip(&gb).enumerate() {
        assert!((u - v).abs() <= 1e-10, "row {i}: {u} vs {v}");
    }
    let (mut gradb, mut jgb, mut jhb) = (vec![0.0; n], vec![0.0; mi * n], vec![0.0; me * n]);
    b.evaluate_derivatives(&x2, &mut gradb, &mut jgb, &mut jhb)
        .unwrap();
    assert_eq!(grad, gradb);
    assert_eq!(jg, jgb);
    assert_eq!(jh, jhb);

    // x3's derivatives are made but never asked for: x4 and x5 get value passes again.
    let x3 = point(&a, &q, 0.03);
    let x4 = point(&a, &q, 0.04);
    let x5 = point(&a, &q, 0.05);
    a.evaluate(&x3, &mut g, &mut h).unwrap();
    a.evaluate(&x4, &mut g, &mut h).unwrap();
    a.evaluate(&x5, &mut g, &mut h).unwrap();
    assert_eq!(a.model_evaluations(), 6);
    // Still exact at x5 when its derivatives are asked for after the value pass.
    a.evaluate_derivatives(&x5, &mut grad, &mut jg, &mut jh)
        .unwrap();
    assert_eq!(a.model_evaluations(), 7);
    assert!(grad.iter().all(|v| v.is_finite()));
    assert_eq!(robot.nq(), 6);
}
