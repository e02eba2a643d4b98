//! The analytic inverse-dynamics derivatives (`inverse_dynamics_derivatives`) against the
//! dual-number reference (`inverse_dynamics_derivatives_dual`) at 1e-10 relative, and against
//! central finite differences of `inverse_dynamics` as an independent check: on every shipped
//! soft arm, every URDF fixture and a hand-built mixed rigid + constant-curvature chain, at the
//! straight configuration, at tiny bend angles (1e-9, 1e-5) and at general states.

mod common;

use std::path::PathBuf;

use nalgebra::DMatrix;
use proptest::prelude::*;
use softplan_model::algorithms::{
    inverse_dynamics, inverse_dynamics_derivatives, inverse_dynamics_derivatives_dual,
};
use softplan_model::{
    Chain, Frame, Inertia, JointKind, JointLimits, PassiveElements, Pose, Rng, RobotModel, SoftArm,
    UrdfChain,
};

fn robot_file(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots")
        .join(name)
}

/// A hand-built chain that mixes every joint kind: an oblique revolute joint, a three-sub-joint
/// CC joint with disks and an off-centre body, a prismatic joint, a two-sub-joint CC joint with
/// long sub-joints (so moderate angles reach the closed-form branch of the CC functions), a
/// fixed bracket and a final revolute joint; a tilted base, springs and dampers.
#[derive(Debug)]
struct Mixed {
    chain: Chain,
    names: Vec<String>,
    limits: JointLimits,
    passive: PassiveElements,
}

fn body(mass: f64, com: [f64; 3], d: [f64; 3], off: f64) -> Inertia {
    Inertia {
        mass,
        com,
        inertia_com: [
            [d[0], off, 0.0],
            [off, d[1], -0.5 * off],
            [0.0, -0.5 * off, d[2]],
        ],
    }
}

fn pose(rot: [[f64; 3]; 3], p: [f64; 3]) -> Pose<f64> {
    Pose { r: rot, p }
}

impl Mixed {
    fn new() -> Self {
        let eye = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        let tilt = softplan_model::rpy(0.2, -0.3, 0.4);
        let tilt2 = softplan_model::rpy(-0.1, 0.25, 0.7);
        let disk = body(0.3, [0.0; 3], [0.002, 0.002, 0.003], 0.0);
        let cc = |coord: usize, fraction: f64, length: f64| JointKind::ConstantCurvature {
            coord,
            fraction,
            length,
        };
        let ax = |a: [f64; 3]| {
            let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            [a[0] / n, a[1] / n, a[2] / n]
        };
        let frames = vec![
            Frame {
                name: "turret".into(),
                placement: pose(tilt, [0.0, 0.05, 0.1]),
                joint: JointKind::Revolute {
                    axis: ax([0.3, -0.2, 1.0]),
                    coord: 0,
                },
                body: body(1.2, [0.02, -0.01, 0.05], [0.01, 0.012, 0.008], 0.001),
            },
            Frame {
                name: "soft0/sub0".into(),
                placement: pose(eye, [0.0, 0.0, 0.08]),
                joint: cc(1, 0.25, 0.3),
                body: disk,
            },
            Frame {
                name: "soft0/sub1".into(),
                placement: Pose::identity(),
                joint: cc(1, 0.5, 0.3),
                body: body(0.5, [0.01, 0.0, -0.02], [0.003, 0.004, 0.002], 0.0005),
            },
            Frame {
                name: "soft0/sub2".into(),
                placement: Pose::identity(),
                joint: cc(1, 0.25, 0.3),
                body: Inertia::ZERO,
            },
            Frame {
                name: "slide".into(),
                placement: pose(tilt2, [0.03, 0.0, 0.05]),
                joint: JointKind::Prismatic {
                    axis: ax([1.0, 0.5, -0.2]),
                    coord: 3,
                },
                body: body(0.8, [0.0, 0.04, 0.02], [0.004, 0.005, 0.006], -0.0007),
            },
            Frame {
                name: "soft1/sub0".into(),
                placement: pose(eye, [0.0, 0.0, 0.04]),
                joint: cc(4, 0.5, 0.4),
                body: disk,
            },
            Frame {
                name: "soft1/sub1".into(),
                placement: Pose::identity(),
                joint: cc(4, 0.5, 0.4),
                body: disk,
            },
            Frame {
                name: "bracket".into(),
                placement: pose(tilt, [0.02, -0.03, 0.06]),
                joint: JointKind::Fixed,
                body: body(0.4, [0.01, 0.02, 0.03], [0.001, 0.002, 0.0015], 0.0002),
            },
            Frame {
                name: "wrist".into(),
                placement: pose(eye, [0.0, 0.0, 0.05]),
                joint: JointKind::Revolute {
                    axis: [0.0, 1.0, 0.0],
                    coord: 6,
                },
                body: body(0.6, [0.0, 0.0, 0.07], [0.002, 0.002, 0.001], 0.0),
            },
        ];
        let n = 7;
        let base = pose(softplan_model::rpy(0.1, 0.2, -0.3), [0.1, 0.0, 0.5]);
        let chain = Chain::new(
            frames,
            n,
            base,
            pose(eye, [0.0, 0.0, 0.1]),
            [0.0, 0.0, -9.81],
        );
        Mixed {
            chain,
            names: (0..n).map(|i| format!("q{i}")).collect(),
            limits: JointLimits {
                lower: vec![-3.0; n],
                upper: vec![3.0; n],
            },
            passive: PassiveElements {
                stiffness: vec![0.0, 3.0, 2.5, 10.0, 1.5, 1.0, 0.0],
                damping: vec![0.1, 0.2, 0.3, 0.0, 0.1, 0.15, 0.05],
                rest: vec![0.0; n],
            },
        }
    }
}

impl RobotModel for Mixed {
    fn name(&self) -> &str {
        "mixed rigid + CC chain"
    }
    fn chain(&self) -> &Chain {
        &self.chain
    }
    fn coordinate_names(&self) -> &[String] {
        &self.names
    }
    fn limits(&self) -> &JointLimits {
        &self.limits
    }
    fn passive(&self) -> Option<&PassiveElements> {
        Some(&self.passive)
    }
}

/// Every model of the comparison: the three shipped soft arms, each URDF fixture, the mixed chain.
fn models() -> Vec<(&'static str, Box<dyn RobotModel>)> {
    let arm = |f: &str| SoftArm::from_path(&robot_file(f)).unwrap();
    let urdf = |f: &str, tip: Option<&str>| UrdfChain::from_path(&common::data(f), tip).unwrap();
    vec![
        ("bellows_arm", Box::new(arm("bellows_arm.toml"))),
        ("tri_chamber_arm", Box::new(arm("tri_chamber_arm.toml"))),
        ("four_joint_arm", Box::new(arm("four_joint_arm.toml"))),
        ("ur5_like", Box::new(urdf("ur5_like.urdf", Some("ee_link")))),
        ("panda_like", Box::new(urdf("panda_like.urdf", None))),
        (
            "panda_like_merged",
            Box::new(urdf("panda_like_merged.urdf", None)),
        ),
        (
            "double_pendulum",
            Box::new(urdf("double_pendulum.urdf", None)),
        ),
        ("mixed_chain_urdf", Box::new(urdf("mixed_chain.urdf", None))),
        ("mixed_rigid_cc", Box::new(Mixed::new())),
    ]
}

/// `max |a - b| / max |b|` (0 when both vanish).
fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    let scale = b.amax();
    let diff = (a - b).amax();
    if scale == 0.0 { diff } else { diff / scale }
}

struct Results {
    tau: DMatrix<f64>,
    dq: DMatrix<f64>,
    dqd: DMatrix<f64>,
    m: DMatrix<f64>,
}

fn analytic(model: &dyn RobotModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> Results {
    let mut d = model.create_data();
    inverse_dynamics_derivatives(model, &mut d, q, qd, qdd).unwrap();
    Results {
        tau: DMatrix::from_column_slice(q.len(), 1, d.tau.as_slice()),
        dq: d.dtau_dq.clone(),
        dqd: d.dtau_dqd.clone(),
        m: d.mass_matrix.clone(),
    }
}

fn dual(model: &dyn RobotModel, q: &[f64], qd: &[f64], qdd: &[f64]) -> Results {
    let mut d = model.create_data();
    inverse_dynamics_derivatives_dual(model, &mut d, q, qd, qdd).unwrap();
    Results {
        tau: DMatrix::from_column_slice(q.len(), 1, d.tau.as_slice()),
        dq: d.dtau_dq.clone(),
        dqd: d.dtau_dqd.clone(),
        m: d.mass_matrix.clone(),
    }
}

/// Analytic and dual results agree at `tol` relative; returns the worst relative error.
fn compare(
    name: &str,
    model: &dyn RobotModel,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tol: f64,
) -> Result<f64, String> {
    let a = analytic(model, q, qd, qdd);
    let b = dual(model, q, qd, qdd);
    let mut worst: f64 = 0.0;
    for (what, x, y) in [
        ("dtau_dq", &a.dq, &b.dq),
        ("dtau_dqd", &a.dqd, &b.dqd),
        ("mass_matrix", &a.m, &b.m),
        ("tau", &a.tau, &b.tau),
    ] {
        let e = rel(x, y);
        worst = worst.max(e);
        if e.is_nan() || e > tol {
            return Err(format!(
                "{name}: {what} differs by {e:e} relative at q = {q:?}, qd = {qd:?}, qdd = {qdd:?}\nanalytic {x}\ndual {y}"
            ));
        }
    }
    Ok(worst)
}

fn sample(rng: &mut Rng, n: usize, scale: f64) -> Vec<f64> {
    common::sample(n, rng, scale)
}

/// The state families of the issue: straight (`q = 0` with non-zero rates), tiny bend angles
/// (1e-9, 1e-5), and general states (moderate and large angles).
fn states(model: &dyn RobotModel, rng: &mut Rng) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let n = model.nq();
    let mut out = Vec::new();
    for qscale in [0.0, 1e-9, 1e-5, 0.3, 0.9] {
        for _ in 0..3 {
            let q = if qscale >= 0.3 {
                common::sample_q(model, rng, qscale)
            } else {
                sample(rng, n, qscale)
            };
            out.push((q, sample(rng, n, 1.5), sample(rng, n, 3.0)));
        }
    }
    // Zero rates as well (the velocity-product terms vanish).
    out.push((
        common::sample_q(model, rng, 0.7),
        vec![0.0; n],
        vec![0.0; n],
    ));
    out
}

#[test]
fn analytic_equals_dual_on_every_model() {
    let mut rng = common::rng(42);
    for (name, model) in models() {
        for (q, qd, qdd) in states(model.as_ref(), &mut rng) {
            if let Err(msg) = compare(name, model.as_ref(), &q, &qd, &qdd, 1e-10) {
                panic!("{msg}");
            }
        }
    }
}

/// The soft arm bent far enough that its sub-joints (which carry `q/N` and `q/(2N)`) leave the
/// series branch of the CC functions for the closed forms.
#[test]
fn analytic_equals_dual_on_the_closed_form_branch() {
    let arm = SoftArm::default_robot();
    let n = arm.nq();
    let mut rng = common::rng(7);
    for _ in 0..5 {
        let q: Vec<f64> = (0..n)
            .map(|_| {
                let x = common::symmetric(&mut rng);
                (2.2 + 0.5 * x.abs()) * x.signum()
            })
            .collect();
        let qd = sample(&mut rng, n, 2.0);
        let qdd = sample(&mut rng, n, 3.0);
        compare(
            "bellows_arm (closed-form branch)",
            &arm,
            &q,
            &qd,
            &qdd,
            1e-10,
        )
        .unwrap();
    }
}

/// Central finite differences of the full inverse dynamics (passive terms included): an
/// independent check that needs neither dual numbers nor the derivative code.
#[test]
fn analytic_equals_finite_differences() {
    let mut rng = common::rng(3);
    for (name, model) in models() {
        let model = model.as_ref();
        let n = model.nq();
        let mut d = model.create_data();
        for qscale in [0.0, 1e-5, 0.8] {
            let q = if qscale > 0.0 {
                common::sample_q(model, &mut rng, qscale)
            } else {
                vec![0.0; n]
            };
            let qd = sample(&mut rng, n, 1.5);
            let qdd = sample(&mut rng, n, 3.0);
            let a = analytic(model, &q, &qd, &qdd);
            let h = 1e-6;
            let mut fq = DMatrix::zeros(n, n);
            let mut fqd = DMatrix::zeros(n, n);
            for j in 0..n {
                for (wrt, out) in [(0, &mut fq), (1, &mut fqd)] {
                    let mut x = if wrt == 0 { q.clone() } else { qd.clone() };
                    x[j] += h;
                    let (qp, qdp) = if wrt == 0 { (&x, &qd) } else { (&q, &x) };
                    let tp = inverse_dynamics(model, &mut d, qp, qdp, &qdd)
                        .unwrap()
                        .clone();
                    let mut x = if wrt == 0 { q.clone() } else { qd.clone() };
                    x[j] -= h;
                    let (qm, qdm) = if wrt == 0 { (&x, &qd) } else { (&q, &x) };
                    let tm = inverse_dynamics(model, &mut d, qm, qdm, &qdd)
                        .unwrap()
                        .clone();
                    for i in 0..n {
                        out[(i, j)] = (tp[i] - tm[i]) / (2.0 * h);
                    }
                }
            }
            for (what, x, y) in [("dtau_dq", &a.dq, &fq), ("dtau_dqd", &a.dqd, &fqd)] {
                let e = (x - y).amax() / y.amax().max(1.0);
                assert!(e < 1e-6, "{name} {what} vs FD: {e:e} at q = {q:?}");
            }
        }
    }
}

/// Results do not depend on what the Data held before (no stale scratch between calls, models
/// with a different sparsity pattern in the same process).
#[test]
fn repeated_calls_on_one_data_agree() {
    let arm = SoftArm::default_robot();
    let n = arm.nq();
    let mut d = arm.create_data();
    let mut rng = common::rng(11);
    let s1 = (
        common::sample_q(&arm, &mut rng, 0.8),
        sample(&mut rng, n, 1.0),
        sample(&mut rng, n, 1.0),
    );
    inverse_dynamics_derivatives(&arm, &mut d, &s1.0, &s1.1, &s1.2).unwrap();
    let first = (d.dtau_dq.clone(), d.dtau_dqd.clone());
    let s2 = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    inverse_dynamics_derivatives(&arm, &mut d, &s2.0, &s2.1, &s2.2).unwrap();
    inverse_dynamics_derivatives(&arm, &mut d, &s1.0, &s1.1, &s1.2).unwrap();
    assert_eq!(first.0, d.dtau_dq);
    assert_eq!(first.1, d.dtau_dqd);
}

#[test]
fn wrong_lengths_are_typed_errors() {
    let arm = SoftArm::default_robot();
    let mut d = arm.create_data();
    let z = vec![0.0; arm.nq()];
    let short = vec![0.0; arm.nq() - 1];
    let err = inverse_dynamics_derivatives(&arm, &mut d, &z, &short, &z).unwrap_err();
    assert!(err.to_string().contains("qd"), "{err}");
}

fn arm_state() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (
        prop::collection::vec(-1.2f64..1.2, 6),
        prop::collection::vec(-3.0f64..3.0, 6),
        prop::collection::vec(-5.0f64..5.0, 6),
    )
}

fn mixed_state() -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>)> {
    (
        prop::collection::vec(-2.0f64..2.0, 7),
        prop::collection::vec(-3.0f64..3.0, 7),
        prop::collection::vec(-5.0f64..5.0, 7),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn soft_arm_analytic_equals_dual((q, qd, qdd) in arm_state()) {
        let arm = SoftArm::default_robot();
        let r = compare("bellows_arm", &arm, &q, &qd, &qdd, 1e-10);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }

    #[test]
    fn mixed_chain_analytic_equals_dual((q, qd, qdd) in mixed_state()) {
        let m = Mixed::new();
        let r = compare("mixed_rigid_cc", &m, &q, &qd, &qdd, 1e-10);
        prop_assert!(r.is_ok(), "{}", r.unwrap_err());
    }
}
