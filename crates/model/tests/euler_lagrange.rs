//! RNEA of the default soft arm against an independent Euler-Lagrange derivation from kinematics
//! alone.
//!
//! The reference builds the same disk-discretized model directly from the robot description and
//! model-spec §2.3: disk `k` of a soft joint (length `h`, angles `(u, v)`, `N` disks) sits at arc
//! fraction `sigma = (k + 1/2)/N`, its pose `cc_pose(sigma u, sigma v, sigma h)` composed onto the
//! joint's bottom plate, with mass `m/N` and thin-cylinder inertia
//! `diag(mu (3 r^2 + d^2)/12, same, mu r^2/2)`; rigid links sit on the previous top plate. Only
//! `cc_pose` and `Pose` are shared with the crate (not its chain, workspace or algorithms).
//!
//! From the kinetic energy `T(q, qd)` (body velocities as the dual part of the poses at
//! `q + eps qd`) and the potential `V(q)`, nested dual numbers give exactly
//! `M = d2T/dqd2`, `Mdot = sum_k dM/dq_k qd_k`, `dT/dq` and `dV/dq`, and
//! `tau = d/dt(dL/dqd) - dL/dq = M qdd + Mdot qd - dT/dq + dV/dq`.

use num_dual::{Dual, Dual64, HyperDual64};
use proptest::prelude::*;
use softplan_model::algorithms::{
    forward_kinematics, gravity, inverse_dynamics, mass_matrix, rnea,
};
use softplan_model::cc::cc_pose;
use softplan_model::{Placement, Segment};
use softplan_model::{Pose, RobotDescription, RobotModel, Scalar, SoftArm};
use softplan_model::{axis_angle, rpy};

/// One rigid body of the reference model: its inertia in its own frame.
struct Body {
    mass: f64,
    com: [f64; 3],
    inertia: [[f64; 3]; 3],
}

fn lift<S: Scalar>(p: &Pose<f64>) -> Pose<S> {
    Pose {
        r: p.r.map(|row| row.map(S::cst)),
        p: p.p.map(S::cst),
    }
}

fn placement(p: &Placement) -> Pose<f64> {
    let r = match (p.axis, p.angle, p.rpy) {
        (Some(a), Some(t), None) => axis_angle(&a, t),
        (None, None, Some(e)) => rpy(e[0], e[1], e[2]),
        _ => axis_angle(&[0.0, 0.0, 1.0], 0.0),
    };
    Pose {
        r,
        p: p.translation,
    }
}

/// World poses of every body at `q`, the bodies, and the tip pose.
fn bodies<S: Scalar>(d: &RobotDescription, q: &[S]) -> (Vec<Pose<S>>, Vec<Body>, Pose<S>) {
    let mut cur: Pose<S> = lift(&placement(&d.base));
    let mut poses = Vec::new();
    let mut out = Vec::new();
    let mut c = 0;
    for seg in &d.segments {
        match seg {
            Segment::SoftJoint(j) => {
                let (u, v) = (q[c], q[c + 1]);
                c += 2;
                let n = j.disks as usize;
                let mu = j.mass / n as f64;
                let dl = j.length / n as f64;
                let ixx = mu * (3.0 * j.radius * j.radius + dl * dl) / 12.0;
                let izz = mu * j.radius * j.radius / 2.0;
                for k in 0..n {
                    let sigma = (k as f64 + 0.5) / n as f64;
                    let s = S::cst(sigma);
                    let arc = cc_pose(u * s, v * s, S::cst(sigma * j.length));
                    poses.push(cur.compose(&arc));
                    out.push(Body {
                        mass: mu,
                        com: [0.0; 3],
                        inertia: [[ixx, 0.0, 0.0], [0.0, ixx, 0.0], [0.0, 0.0, izz]],
                    });
                }
                cur = cur.compose(&cc_pose(u, v, S::cst(j.length)));
            }
            Segment::RigidLink(l) => {
                let i = l.inertia;
                poses.push(cur);
                out.push(Body {
                    mass: l.mass,
                    com: l.com,
                    inertia: [[i[0], i[3], i[4]], [i[3], i[1], i[5]], [i[4], i[5], i[2]]],
                });
                cur = cur.compose(&lift(&placement(&l.placement)));
            }
        }
    }
    let tip = cur.compose(&lift(&placement(&d.tool)));
    (poses, out, tip)
}

/// Kinetic energy at `(q, qd)`: body velocities are the dual parts of the poses at `q + eps qd`.
fn kinetic<S: Scalar>(d: &RobotDescription, q: &[S], qd: &[S]) -> S {
    let qt: Vec<Dual<S>> = q.iter().zip(qd).map(|(&a, &b)| Dual::new(a, b)).collect();
    let (poses, bs, _) = bodies(d, &qt);
    let mut t = S::zero();
    for (pose, b) in poses.iter().zip(&bs) {
        // COM velocity in the world and body angular velocity [w]x = R^T Rdot.
        let x = pose.transform_point(&b.com.map(|c| Dual::from_re(S::cst(c))));
        let xd: Vec<S> = x.iter().map(|e| e.eps).collect();
        let r = pose.r.map(|row| row.map(|e| e.re));
        let rd = pose.r.map(|row| row.map(|e| e.eps));
        let rtrd =
            |i: usize, j: usize| r[0][i] * rd[0][j] + r[1][i] * rd[1][j] + r[2][i] * rd[2][j];
        let w = [rtrd(2, 1), rtrd(0, 2), rtrd(1, 0)];
        let mut rot = S::zero();
        for i in 0..3 {
            for j in 0..3 {
                rot += w[i] * w[j] * b.inertia[i][j];
            }
        }
        let lin = xd[0] * xd[0] + xd[1] * xd[1] + xd[2] * xd[2];
        t += (lin * b.mass + rot) * 0.5;
    }
    t
}

/// Gravitational potential `V(q) = -sum m g . x_com`.
fn potential<S: Scalar>(d: &RobotDescription, q: &[S]) -> S {
    let (poses, bs, _) = bodies(d, q);
    let mut v = S::zero();
    for (pose, b) in poses.iter().zip(&bs) {
        let x = pose.transform_point(&b.com.map(S::cst));
        for k in 0..3 {
            v -= x[k] * (b.mass * d.gravity[k]);
        }
    }
    v
}

struct Lagrange {
    m: Vec<Vec<f64>>,
    g: Vec<f64>,
    tau: Vec<f64>,
}

fn euler_lagrange(d: &RobotDescription, q: &[f64], qd: &[f64], qdd: &[f64]) -> Lagrange {
    let n = q.len();
    let mut m = vec![vec![0.0; n]; n];
    let mut mdot = vec![vec![0.0; n]; n];
    for a in 0..n {
        for b in a..n {
            // M_ab = d2 T / dqd_a dqd_b (T is quadratic in qd).
            let qh: Vec<HyperDual64> = q.iter().map(|&x| HyperDual64::from_re(x)).collect();
            let unit = |i: usize| {
                HyperDual64::new(
                    0.0,
                    if i == a { 1.0 } else { 0.0 },
                    if i == b { 1.0 } else { 0.0 },
                    0.0,
                )
            };
            let qdh: Vec<HyperDual64> = (0..n).map(unit).collect();
            let t = kinetic(d, &qh, &qdh);
            m[a][b] = t.eps1eps2;
            m[b][a] = t.eps1eps2;
            // Mdot_ab: the same, with q moving along qd.
            let qo: Vec<Dual<HyperDual64>> = (0..n)
                .map(|i| Dual::new(HyperDual64::from_re(q[i]), HyperDual64::from_re(qd[i])))
                .collect();
            let qdo: Vec<Dual<HyperDual64>> = (0..n).map(|i| Dual::from_re(unit(i))).collect();
            let t = kinetic(d, &qo, &qdo);
            mdot[a][b] = t.eps.eps1eps2;
            mdot[b][a] = t.eps.eps1eps2;
        }
    }
    let mut g = vec![0.0; n];
    let mut dtdq = vec![0.0; n];
    for k in 0..n {
        let qk: Vec<Dual64> = (0..n)
            .map(|i| Dual64::new(q[i], if i == k { 1.0 } else { 0.0 }))
            .collect();
        let qdk: Vec<Dual64> = qd.iter().map(|&x| Dual64::from_re(x)).collect();
        dtdq[k] = kinetic(d, &qk, &qdk).eps;
        g[k] = potential(d, &qk).eps;
    }
    let tau = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| m[i][j] * qdd[j] + mdot[i][j] * qd[j])
                .sum::<f64>()
                - dtdq[i]
                + g[i]
        })
        .collect();
    Lagrange { m, g, tau }
}

fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |s, x| s.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |e, (x, y)| e.max((x - y).abs()))
        / scale
}

/// One joint's `(u, v)` with `phi` exactly `scale`.
fn joint_angles() -> impl Strategy<Value = (f64, f64)> {
    (
        prop_oneof![
            Just(0.0),
            Just(1e-9),
            Just(1e-4),
            Just(0.05),
            Just(0.2),
            0.0..0.9f64
        ],
        0.0..std::f64::consts::TAU,
    )
        .prop_map(|(phi, dir)| (phi * dir.cos(), phi * dir.sin()))
}

fn state() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (
        prop::array::uniform3(joint_angles()),
        prop::collection::vec(-2.0..2.0f64, 6),
        prop::collection::vec(-5.0..5.0f64, 6),
    )
        .prop_map(|(j, qd, qdd)| {
            let q = j.iter().flat_map(|&(u, v)| [u, v]).collect();
            (q, qd, qdd)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// tau (M qdd + C qd + G), M, G, the full Eq. 1 right-hand side and the tip, each to 1e-9
    /// relative (the issue asks for 1e-6).
    #[test]
    fn rnea_equals_euler_lagrange((q, qd, qdd) in state()) {
        let arm = SoftArm::default_robot();
        let desc = arm.description().clone();
        let mut data = arm.create_data();
        let el = euler_lagrange(&desc, &q, &qd, &qdd);
        let tau = rnea(&arm, &mut data, &q, &qd, &qdd).unwrap().as_slice().to_vec();
        prop_assert!(rel(&tau, &el.tau) < 1e-9, "tau {:?} vs {:?}", tau, el.tau);
        let g = gravity(&arm, &mut data, &q).unwrap().as_slice().to_vec();
        prop_assert!(rel(&g, &el.g) < 1e-9, "G {:?} vs {:?}", g, el.g);
        let m = mass_matrix(&arm, &mut data, &q).unwrap().clone();
        for i in 0..6 {
            let row: Vec<f64> = (0..6).map(|j| m[(i, j)]).collect();
            prop_assert!(rel(&row, &el.m[i]) < 1e-9, "M row {}: {:?} vs {:?}", i, row, el.m[i]);
        }
        // Eq. 1 adds K q + D qd.
        let full = inverse_dynamics(&arm, &mut data, &q, &qd, &qdd).unwrap().as_slice().to_vec();
        let p = arm.passive().unwrap();
        let expected: Vec<f64> = (0..6)
            .map(|i| el.tau[i] + p.stiffness[i] * q[i] + p.damping[i] * qd[i])
            .collect();
        prop_assert!(rel(&full, &expected) < 1e-9);
        // The tip, by composing the arcs independently.
        let (_, _, tip) = bodies::<f64>(&desc, &q);
        let fk = forward_kinematics(&arm, &mut data, &q).unwrap();
        for i in 0..3 {
            prop_assert!((fk.position[i] - tip.p[i]).abs() < 1e-12);
            for j in 0..3 {
                prop_assert!((fk.rotation[(i, j)] - tip.r[i][j]).abs() < 1e-12);
            }
        }
    }
}

/// The reference is self-consistent: its `M` reproduces its kinetic energy, `T = qd^T M qd / 2`.
#[test]
fn reference_energy_is_quadratic_in_qd() {
    let arm = SoftArm::default_robot();
    let d = arm.description();
    let q = [0.3, -0.2, 0.1, 0.4, -0.5, 0.2];
    let qd = [0.7, -1.1, 0.4, 0.9, -0.3, 1.5];
    let el = euler_lagrange(d, &q, &qd, &[0.0; 6]);
    let t = kinetic::<f64>(d, &q, &qd);
    let quad: f64 = (0..6)
        .map(|i| {
            (0..6)
                .map(|j| 0.5 * qd[i] * el.m[i][j] * qd[j])
                .sum::<f64>()
        })
        .sum();
    assert!((t - quad).abs() < 1e-12 * t.abs(), "{t} vs {quad}");
}
