//! The default arm against model-spec §4 and basic dynamics identities.

use softplan_model::algorithms::{
    bias, forward_dynamics, forward_kinematics, gravity, inverse_dynamics,
    inverse_dynamics_derivatives, mass_matrix, tip_jacobian,
};
use softplan_model::{IkSettings, Rng, RobotModel, SoftArm, inverse_kinematics};

fn deg(x: &[f64]) -> Vec<f64> {
    x.iter().map(|v| v.to_degrees()).collect()
}

#[test]
fn tip_at_zero_matches_the_spec() {
    let arm = SoftArm::default_robot();
    let mut d = arm.create_data();
    let t = forward_kinematics(&arm, &mut d, &[0.0; 6]).unwrap();
    let p = t.position;
    assert!(
        (p[0] + 0.433).abs() < 2e-3 && (p[1] - 0.433).abs() < 2e-3 && (p[2] - 0.651).abs() < 2e-3,
        "{p:?}"
    );
    // Ends horizontal, pointing along (-1, 1, 0)/sqrt(2).
    let z = t.rotation.column(2);
    assert!(
        (z[0] + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9 && z[2].abs() < 1e-9,
        "{z:?}"
    );
    assert_eq!(arm.nq(), 6);
    let m = arm.chain().total_mass();
    assert!((m - 12.66).abs() < 0.01, "moving mass {m}");
}

#[test]
fn ik_of_the_paper_points_and_mirror_symmetry() {
    let arm = SoftArm::default_robot();
    let mut d = arm.create_data();
    let s = IkSettings {
        seeds: 1,
        ..IkSettings::default()
    };
    let c0 = inverse_kinematics(&arm, &mut d, [-0.769, 0.075, 0.541], None, &s).unwrap();
    let goal = inverse_kinematics(&arm, &mut d, [-0.075, 0.769, 0.541], None, &s).unwrap();
    assert!(c0.converged && goal.converged, "{c0:?} {goal:?}");
    assert!(deg(&c0.q).iter().all(|x| x.abs() < 50.0));
    for j in 0..3 {
        assert!(
            (c0.q[2 * j] - goal.q[2 * j + 1]).abs() < 1e-6,
            "u{j} vs v{j}"
        );
        assert!(
            (c0.q[2 * j + 1] - goal.q[2 * j]).abs() < 1e-6,
            "v{j} vs u{j}"
        );
    }
    // Static pressures stay well within the limits.
    inverse_dynamics(&arm, &mut d, &c0.q, &[0.0; 6], &[0.0; 6]).unwrap();
    let act = arm.actuation().unwrap();
    let f = act.check(d.tau.as_slice());
    assert!(f.feasible, "{f:?}");
}

/// A uniform sample in [-1, 1) from the model's seeded generator.
fn symmetric(rng: &mut Rng) -> f64 {
    rng.uniform_in(-1.0, 1.0)
}

#[test]
fn tau_is_m_qdd_plus_bias_and_m_is_spd() {
    let arm = SoftArm::default_robot();
    let mut d = arm.create_data();
    let mut rng = Rng::new(7, 0);
    for _ in 0..20 {
        let q: Vec<f64> = (0..6).map(|_| 0.9 * symmetric(&mut rng)).collect();
        let qd: Vec<f64> = (0..6).map(|_| 2.0 * symmetric(&mut rng)).collect();
        let qdd: Vec<f64> = (0..6).map(|_| 5.0 * symmetric(&mut rng)).collect();
        let tau = softplan_model::algorithms::rnea(&arm, &mut d, &q, &qd, &qdd)
            .unwrap()
            .clone();
        let h = bias(&arm, &mut d, &q, &qd).unwrap().clone();
        let m = mass_matrix(&arm, &mut d, &q).unwrap().clone();
        let pred = &m * nalgebra::DVector::from_column_slice(&qdd) + &h;
        assert!((pred - &tau).norm() < 1e-9 * tau.norm().max(1.0));
        assert!((&m - m.transpose()).norm() < 1e-12);
        assert!(m.clone().cholesky().is_some());
        // forward dynamics inverts inverse dynamics
        let full = inverse_dynamics(&arm, &mut d, &q, &qd, &qdd)
            .unwrap()
            .clone();
        let qdd2 = forward_dynamics(&arm, &mut d, &q, &qd, full.as_slice()).unwrap();
        for i in 0..6 {
            assert!((qdd2[i] - qdd[i]).abs() < 1e-8, "{i}");
        }
        let g = gravity(&arm, &mut d, &q).unwrap();
        assert!(g.norm() > 1.0);
    }
}

#[test]
fn derivatives_against_finite_differences() {
    let arm = SoftArm::default_robot();
    let mut d = arm.create_data();
    let mut rng = Rng::new(11, 0);
    for case in 0..6 {
        let scale = [0.9, 1e-9, 1e-4, 0.0, 0.5, 0.2][case];
        let q: Vec<f64> = (0..6).map(|_| scale * symmetric(&mut rng)).collect();
        let qd: Vec<f64> = (0..6).map(|_| 2.0 * symmetric(&mut rng)).collect();
        let qdd: Vec<f64> = (0..6).map(|_| 3.0 * symmetric(&mut rng)).collect();
        inverse_dynamics_derivatives(&arm, &mut d, &q, &qd, &qdd).unwrap();
        let (dq, dqd, m) = (d.dtau_dq.clone(), d.dtau_dqd.clone(), d.mass_matrix.clone());
        let h = 1e-6;
        for j in 0..6 {
            for (which, an) in [(0, &dq), (1, &dqd), (2, &m)] {
                let mut args = [q.clone(), qd.clone(), qdd.clone()];
                args[which][j] += h;
                let tp = inverse_dynamics(&arm, &mut d, &args[0], &args[1], &args[2])
                    .unwrap()
                    .clone();
                args[which][j] -= 2.0 * h;
                let tm = inverse_dynamics(&arm, &mut d, &args[0], &args[1], &args[2])
                    .unwrap()
                    .clone();
                for i in 0..6 {
                    let fd = (tp[i] - tm[i]) / (2.0 * h);
                    assert!(
                        (an[(i, j)] - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                        "case {case} arg {which} ({i},{j}): {} vs {fd}",
                        an[(i, j)]
                    );
                }
            }
        }
        // tip Jacobian
        tip_jacobian(&arm, &mut d, &q).unwrap();
        let jac = d.tip_jacobian.clone();
        for j in 0..6 {
            let mut qp = q.clone();
            qp[j] += h;
            let pp = forward_kinematics(&arm, &mut d, &qp).unwrap().position;
            qp[j] -= 2.0 * h;
            let pm = forward_kinematics(&arm, &mut d, &qp).unwrap().position;
            for i in 0..3 {
                let fd = (pp[i] - pm[i]) / (2.0 * h);
                assert!((jac[(i, j)] - fd).abs() < 1e-7, "J ({i},{j})");
            }
        }
    }
}
