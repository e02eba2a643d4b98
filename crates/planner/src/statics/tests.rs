//! Static IK: the constraint Jacobians against central differences, and the rows as the static
//! pressures against the margin-shrunk limits.

use super::*;
use softplan_model::{RobotModel, SoftArm};

/// Every row of the constraint Jacobians against central differences, at a bent state.
#[test]
fn derivatives_match_central_differences() {
    let robot = SoftArm::default_robot();
    let q = [0.3, -0.2, 0.4, 0.1, -0.5, 0.2];
    let q_ref = [0.1; 6];
    let mut pb = StaticProblem::new(&robot, [-0.3, 0.3, 0.3], &q_ref, 0.01).unwrap();
    let (n, mi, me) = (pb.dim(), pb.num_ineq(), pb.num_eq());
    let mut ji = vec![0.0; mi * n];
    let mut je = vec![0.0; me * n];
    let mut grad = vec![0.0; n];
    pb.evaluate_derivatives(&q, &mut grad, &mut ji, &mut je)
        .unwrap();
    let h = 1e-6;
    let (mut worst_i, mut worst_e, mut worst_g) = (0.0f64, 0.0f64, 0.0f64);
    for j in 0..n {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[j] += h;
        qm[j] -= h;
        let (mut gp, mut gm) = (vec![0.0; mi], vec![0.0; mi]);
        let (mut hp, mut hm) = (vec![0.0; me], vec![0.0; me]);
        let fp = pb.evaluate(&qp, &mut gp, &mut hp).unwrap();
        let fm = pb.evaluate(&qm, &mut gm, &mut hm).unwrap();
        worst_g = worst_g.max(((fp - fm) / (2.0 * h) - grad[j]).abs());
        for r in 0..mi {
            let fd = (gp[r] - gm[r]) / (2.0 * h);
            worst_i = worst_i.max((fd - ji[r * n + j]).abs() / (1.0 + fd.abs()));
        }
        for r in 0..me {
            let fd = (hp[r] - hm[r]) / (2.0 * h);
            worst_e = worst_e.max((fd - je[r * n + j]).abs() / (1.0 + fd.abs()));
        }
    }
    assert!(worst_g < 1e-6, "gradient {worst_g}");
    assert!(worst_i < 1e-6, "pressure rows {worst_i}");
    assert!(worst_e < 1e-6, "tip rows {worst_e}");
    // The rows are not trivially zero.
    assert!(ji.iter().any(|v| v.abs() > 1e-3));
    assert!(je.iter().any(|v| v.abs() > 1e-3));
}

#[test]
fn the_rows_are_the_static_pressures_against_the_moved_limits() {
    let robot = SoftArm::default_robot();
    let q = [0.3, -0.2, 0.4, 0.1, -0.5, 0.2];
    let mut pb = StaticProblem::new(&robot, [0.0; 3], &q, 0.01).unwrap();
    let mut g = vec![0.0; pb.num_ineq()];
    let mut h = vec![0.0; 3];
    let f = pb.evaluate(&q, &mut g, &mut h).unwrap();
    assert_eq!(f, 0.0);
    let mut data = robot.create_data();
    let m = StaticMargin::of(&robot, &mut data, &q).unwrap();
    let act = robot.pressure_actuation().unwrap();
    let nc = act.num_chambers();
    for (c, ch) in act.chambers().iter().enumerate() {
        let r = ch.p_max - ch.p_min;
        assert!((g[c] - (m.pressures[c] - ch.p_max + 0.01 * r) / r).abs() < 1e-12);
        assert!((g[nc + c] - (ch.p_min + 0.01 * r - m.pressures[c]) / r).abs() < 1e-12);
    }
    let tip = algorithms::forward_kinematics(&robot, &mut data, &q)
        .unwrap()
        .position;
    for i in 0..3 {
        assert!((h[i] - tip[i]).abs() < 1e-12);
    }
}
