//! The URDF double pendulum (tests/data/double_pendulum.urdf) against its closed-form M, C, G,
//! tip position and Jacobian.
//!
//! Both joints turn about +y and the links hang along -z, so with angles from the downward
//! vertical the point at distance `l` below joint 1 is at `x = -l sin q1`, `z = z0 - l cos q1`:
//! ```text
//! M11 = I1 + m1 lc1^2 + I2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 cos q2)
//! M12 = I2 + m2 (lc2^2 + l1 lc2 cos q2),   M22 = I2 + m2 lc2^2
//! C qd = m2 l1 lc2 sin q2 (-(2 qd1 qd2 + qd2^2), qd1^2)
//! G = g ((m1 lc1 + m2 l1) sin q1 + m2 lc2 sin(q1 + q2), m2 lc2 sin(q1 + q2))
//! ```

mod common;

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use softplan_model::RobotModel;
use softplan_model::algorithms::{
    bias, forward_dynamics, forward_kinematics, gravity, inverse_dynamics, mass_matrix, rnea,
    tip_jacobian,
};

const M1: f64 = 1.3;
const LC1: f64 = 0.35;
const I1: f64 = 0.061;
const L1: f64 = 0.8;
const M2: f64 = 0.9;
const LC2: f64 = 0.4;
const I2: f64 = 0.045;
const L_TIP: f64 = 0.9;
const Z0: f64 = 1.5;
const G: f64 = 9.81;

fn closed_form(q: &[f64], qd: &[f64]) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
    let (s1, s12) = (q[0].sin(), (q[0] + q[1]).sin());
    let (c2, s2) = (q[1].cos(), q[1].sin());
    let m11 = I1 + M1 * LC1 * LC1 + I2 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * c2);
    let m12 = I2 + M2 * (LC2 * LC2 + L1 * LC2 * c2);
    let m22 = I2 + M2 * LC2 * LC2;
    let m = DMatrix::from_row_slice(2, 2, &[m11, m12, m12, m22]);
    let hc = M2 * L1 * LC2 * s2;
    let cqd = DVector::from_column_slice(&[
        -hc * (2.0 * qd[0] * qd[1] + qd[1] * qd[1]),
        hc * qd[0] * qd[0],
    ]);
    let g = DVector::from_column_slice(&[
        G * ((M1 * LC1 + M2 * L1) * s1 + M2 * LC2 * s12),
        G * M2 * LC2 * s12,
    ]);
    (m, cqd, g)
}

#[test]
fn structure() {
    let p = common::pendulum();
    assert_eq!(p.nq(), 2);
    assert_eq!(p.tip_link(), "tip");
    assert_eq!(p.coordinate_names(), ["shoulder", "elbow"]);
    // Continuous joint: unlimited; revolute: its limits.
    assert_eq!(p.limits().lower, [f64::NEG_INFINITY, -2.5]);
    assert_eq!(p.limits().upper, [f64::INFINITY, 2.5]);
    // The base link is fixed to the world and does not move: only links 1 and 2 are carried.
    assert!((p.chain().total_mass() - (M1 + M2)).abs() < 1e-15);
    assert!(p.passive().is_none() && p.actuation().is_none());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    #[test]
    fn dynamics_match_closed_form(
        q in prop::array::uniform2(-3.0..3.0f64),
        qd in prop::array::uniform2(-4.0..4.0f64),
        qdd in prop::array::uniform2(-10.0..10.0f64),
    ) {
        let p = common::pendulum();
        let mut d = p.create_data();
        let (m, cqd, g) = closed_form(&q, &qd);
        let tau_cf = &m * DVector::from_column_slice(&qdd) + &cqd + &g;
        let tol = 1e-12;
        let mm = mass_matrix(&p, &mut d, &q).unwrap().clone();
        prop_assert!((&mm - &m).amax() < tol, "M {} vs {}", mm, m);
        let gg = gravity(&p, &mut d, &q).unwrap().clone();
        prop_assert!((&gg - &g).amax() < tol, "G {} vs {}", gg, g);
        let h = bias(&p, &mut d, &q, &qd).unwrap().clone();
        prop_assert!((&h - (&cqd + &g)).amax() < tol);
        let tau = rnea(&p, &mut d, &q, &qd, &qdd).unwrap().clone();
        prop_assert!((&tau - &tau_cf).amax() < tol, "tau {} vs {}", tau, tau_cf);
        // No passive elements: Eq. 1's right-hand side is the rigid-body tau.
        let full = inverse_dynamics(&p, &mut d, &q, &qd, &qdd).unwrap().clone();
        prop_assert_eq!(full, tau.clone());
        let acc = forward_dynamics(&p, &mut d, &q, &qd, tau.as_slice()).unwrap();
        for i in 0..2 {
            prop_assert!((acc[i] - qdd[i]).abs() < 1e-10);
        }
        // Tip point: x = -(l1 sin q1 + lt sin(q1 + q2)), z = z0 - (l1 cos q1 + lt cos(q1 + q2)).
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let tip = forward_kinematics(&p, &mut d, &q).unwrap();
        let x = -(L1 * s1 + L_TIP * s12);
        let z = Z0 - (L1 * c1 + L_TIP * c12);
        prop_assert!((tip.position[0] - x).abs() < 1e-14 && tip.position[1].abs() < 1e-14);
        prop_assert!((tip.position[2] - z).abs() < 1e-14);
        tip_jacobian(&p, &mut d, &q).unwrap();
        let j = &d.tip_jacobian;
        let expected = [
            [-(L1 * c1 + L_TIP * c12), -L_TIP * c12],
            [0.0, 0.0],
            [L1 * s1 + L_TIP * s12, L_TIP * s12],
            [0.0, 0.0],
            [1.0, 1.0],
            [0.0, 0.0],
        ];
        for r in 0..6 {
            for c in 0..2 {
                prop_assert!((j[(r, c)] - expected[r][c]).abs() < 1e-14, "J[{},{}]", r, c);
            }
        }
    }
}
