//! Energy conservation in undamped free swings: a fine RK4 of `forward_dynamics` keeps
//! `T + V_gravity + V_spring` constant.

mod common;

use nalgebra::DVector;
use softplan_model::Segment;
use softplan_model::algorithms::{forward_dynamics, forward_kinematics, frame_poses, mass_matrix};
use softplan_model::{RobotModel, SoftArm};

/// Total energy: kinetic `qd^T M qd / 2`, gravity `-sum m g . x_com`, springs `q^T K q / 2`.
fn energy(
    model: &dyn RobotModel,
    d: &mut softplan_model::Data,
    q: &[f64],
    qd: &[f64],
) -> (f64, f64) {
    let m = mass_matrix(model, d, q).unwrap().clone();
    let v = DVector::from_column_slice(qd);
    let kinetic = 0.5 * v.dot(&(&m * &v));
    forward_kinematics(model, d, q).unwrap();
    let g = model.chain().gravity();
    let mut pot = 0.0;
    for ((r, p), fr) in frame_poses(d).zip(model.chain().frames()) {
        let c = r * nalgebra::Vector3::from(fr.body.com) + p;
        pot -= fr.body.mass * (g[0] * c[0] + g[1] * c[1] + g[2] * c[2]);
    }
    if let Some(pe) = model.passive() {
        for i in 0..q.len() {
            pot += 0.5 * pe.stiffness[i] * (q[i] - pe.rest[i]).powi(2);
        }
    }
    (kinetic + pot, kinetic)
}

/// RK4 of the free motion (`tau_act = 0`); returns the largest energy deviation and the largest
/// kinetic energy seen.
fn swing(model: &dyn RobotModel, q0: &[f64], qd0: &[f64], dt: f64, t_end: f64) -> (f64, f64) {
    let n = model.nq();
    let mut d = model.create_data();
    let zero = vec![0.0; n];
    let (mut q, mut qd) = (q0.to_vec(), qd0.to_vec());
    let (e0, _) = energy(model, &mut d, &q, &qd);
    let (mut worst, mut t_max) = (0.0f64, 0.0f64);
    let acc = |q: &[f64], qd: &[f64], d: &mut softplan_model::Data| {
        forward_dynamics(model, d, q, qd, &zero)
            .unwrap()
            .as_slice()
            .to_vec()
    };
    let steps = (t_end / dt).round() as usize;
    for step in 0..steps {
        let k1v = qd.clone();
        let k1a = acc(&q, &qd, &mut d);
        let mid = |x: &[f64], k: &[f64], h: f64| -> Vec<f64> {
            x.iter().zip(k).map(|(a, b)| a + h * b).collect()
        };
        let (q2, qd2) = (mid(&q, &k1v, dt / 2.0), mid(&qd, &k1a, dt / 2.0));
        let k2a = acc(&q2, &qd2, &mut d);
        let (q3, qd3) = (mid(&q, &qd2, dt / 2.0), mid(&qd, &k2a, dt / 2.0));
        let k3a = acc(&q3, &qd3, &mut d);
        let (q4, qd4) = (mid(&q, &qd3, dt), mid(&qd, &k3a, dt));
        let k4a = acc(&q4, &qd4, &mut d);
        for i in 0..n {
            q[i] += dt / 6.0 * (k1v[i] + 2.0 * qd2[i] + 2.0 * qd3[i] + qd4[i]);
            qd[i] += dt / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
        }
        if step % 10 == 0 || step + 1 == steps {
            let (e, t) = energy(model, &mut d, &q, &qd);
            worst = worst.max((e - e0).abs());
            t_max = t_max.max(t);
        }
    }
    (worst, t_max)
}

/// The default arm without damping, released from a bent pose with some velocity, swings for 3 s
/// (RK4, dt = 0.2 ms): the energy stays within 1e-7 of the largest kinetic energy.
#[test]
fn undamped_soft_arm_conserves_energy() {
    let arm = SoftArm::default_robot();
    let mut desc = arm.description().clone();
    for s in desc.segments.iter_mut() {
        if let Segment::SoftJoint(j) = s {
            j.damping = [0.0, 0.0];
        }
    }
    let undamped = SoftArm::from_description(desc, "<undamped bellows_arm>").unwrap();
    let q0 = [0.5, -0.3, 0.8, 0.2, -0.6, 0.9];
    let qd0 = [0.5, 1.0, -1.0, 0.5, 2.0, -1.5];
    let (drift, t_max) = swing(&undamped, &q0, &qd0, 2e-4, 3.0);
    assert!(
        t_max > 1.0,
        "the arm should swing (max kinetic energy {t_max} J)"
    );
    assert!(
        drift < 1e-7 * t_max,
        "energy drift {drift:e} J, max kinetic {t_max} J"
    );
}

/// With the default damping the same swing loses energy (the test above is not vacuous).
#[test]
fn damped_soft_arm_dissipates() {
    let arm = SoftArm::default_robot();
    let q0 = [0.5, -0.3, 0.8, 0.2, -0.6, 0.9];
    let (drift, t_max) = swing(&arm, &q0, &[0.0; 6], 1e-3, 1.0);
    assert!(drift > 0.1 * t_max, "{drift} vs {t_max}");
}

/// The 7-DOF URDF arm (no springs, no damping) swinging under gravity for 2 s.
#[test]
fn urdf_arm_conserves_energy() {
    let arm = common::panda();
    let q0 = [0.3, -0.5, 0.4, -1.8, 0.6, 1.5, -0.4];
    let qd0 = [1.0, -0.5, 0.8, 0.3, -1.2, 0.7, 2.0];
    let (drift, t_max) = swing(&arm, &q0, &qd0, 2e-4, 2.0);
    assert!(t_max > 1.0, "max kinetic energy {t_max} J");
    assert!(
        drift < 1e-7 * t_max,
        "energy drift {drift:e} J, max kinetic {t_max} J"
    );
}
