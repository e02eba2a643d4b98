//! The "how to add a robot model" example of docs/model.md, kept compiling and correct: a planar
//! double pendulum built by hand as a `Chain` gives the same dynamics as the URDF fixture.

mod common;

use softplan_model::algorithms::{forward_kinematics, mass_matrix, rnea};
use softplan_model::{Chain, Frame, Inertia, JointKind, JointLimits, Pose, RobotModel};

/// A two-link pendulum swinging about +y, links hanging along -z.
#[derive(Debug)]
struct Pendulum {
    chain: Chain,
    names: Vec<String>,
    limits: JointLimits,
}

impl Pendulum {
    fn new() -> Self {
        let link = |mass: f64, com_z: f64, iyy: f64, ixx: f64, izz: f64| Inertia {
            mass,
            com: [0.0, 0.0, com_z],
            inertia_com: [[ixx, 0.0, 0.0], [0.0, iyy, 0.0], [0.0, 0.0, izz]],
        };
        let at = |z: f64| Pose {
            r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            p: [0.0, 0.0, z],
        };
        // Link 2's inertial frame is turned by 0.3 rad about y in the URDF; express it in the link
        // frame with `Inertia::transformed`.
        let (s, c) = 0.3f64.sin_cos();
        let turned = Pose {
            r: [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
            p: [0.0, 0.0, -0.4],
        };
        let link2 = Inertia {
            com: [0.0; 3],
            ..link(0.9, 0.0, 0.045, 0.05, 0.008)
        }
        .transformed(&turned);
        let frames = vec![
            Frame {
                name: "link1".into(),
                placement: at(1.5),
                joint: JointKind::Revolute {
                    axis: [0.0, 1.0, 0.0],
                    coord: 0,
                },
                body: link(1.3, -0.35, 0.061, 0.07, 0.01),
            },
            Frame {
                name: "link2".into(),
                placement: at(-0.8),
                joint: JointKind::Revolute {
                    axis: [0.0, 1.0, 0.0],
                    coord: 1,
                },
                body: link2,
            },
        ];
        let chain = Chain::new(frames, 2, Pose::identity(), at(-0.9), [0.0, 0.0, -9.81]);
        Pendulum {
            chain,
            names: vec!["shoulder".into(), "elbow".into()],
            limits: JointLimits {
                lower: vec![f64::NEG_INFINITY, -2.5],
                upper: vec![f64::INFINITY, 2.5],
            },
        }
    }
}

impl RobotModel for Pendulum {
    fn name(&self) -> &str {
        "hand-built pendulum"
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
}

#[test]
fn hand_built_chain_equals_the_urdf() {
    let mine = Pendulum::new();
    let urdf = common::pendulum();
    let (mut a, mut b) = (mine.create_data(), urdf.create_data());
    let mut rng = common::rng(8);
    for _ in 0..20 {
        let q = common::sample(2, &mut rng, 3.0);
        let qd = common::sample(2, &mut rng, 3.0);
        let qdd = common::sample(2, &mut rng, 3.0);
        let ta = rnea(&mine, &mut a, &q, &qd, &qdd).unwrap().clone();
        let tb = rnea(&urdf, &mut b, &q, &qd, &qdd).unwrap().clone();
        assert!((&ta - &tb).amax() < 1e-13, "{ta} vs {tb}");
        let ma = mass_matrix(&mine, &mut a, &q).unwrap().clone();
        let mb = mass_matrix(&urdf, &mut b, &q).unwrap().clone();
        assert!((&ma - &mb).amax() < 1e-13);
        let pa = forward_kinematics(&mine, &mut a, &q).unwrap().position;
        let pb = forward_kinematics(&urdf, &mut b, &q).unwrap().position;
        assert!((pa - pb).norm() < 1e-14);
    }
}
