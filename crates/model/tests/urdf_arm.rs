//! URDF arms: a 7-DOF arm with a gripper side branch (tests/data/panda_like.urdf) and a 6-DOF arm
//! (tests/data/ur5_like.urdf): values against Pinocchio, lumping against a hand-merged URDF, and
//! the dynamics identities.

mod common;

use common::{data, json_matrix, json_vec, panda, rel_err};
use nalgebra::{DMatrix, DVector};
use softplan_model::algorithms::{
    bias, forward_dynamics, forward_kinematics, gravity, inverse_dynamics_derivatives, mass_matrix,
    rnea, tip_jacobian,
};
use softplan_model::{RobotModel, UrdfChain};

fn reference(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(data(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

#[test]
fn structure_tip_and_lumped_links() {
    let arm = panda();
    assert_eq!(arm.nq(), 7);
    assert_eq!(arm.tip_link(), "panda_hand");
    assert_eq!(arm.root_link(), "panda_link0");
    let names: Vec<&str> = arm.coordinate_names().iter().map(|s| s.as_str()).collect();
    assert_eq!(
        names,
        (1..=7)
            .map(|i| format!("panda_joint{i}"))
            .collect::<Vec<_>>()
    );
    let lumped = arm.lumped_links();
    for l in [
        "panda_link4_cable_box",
        "panda_hand",
        "panda_leftfinger",
        "panda_rightfinger",
    ] {
        assert!(lumped.iter().any(|x| x == l), "{l} not lumped: {lumped:?}");
    }
    assert_eq!(arm.limits().lower[3], -3.0718);
    assert_eq!(arm.limits().upper[5], 3.7525);
    // Moving mass: links 1-7 + box + hand + fingers (the base link0 does not move).
    let m = arm.chain().total_mass();
    let expected = 4.970 + 0.646 + 3.228 + 3.587 + 0.21 + 1.225 + 1.666 + 0.735 + 0.73 + 0.03;
    assert!((m - expected).abs() < 1e-12, "{m} vs {expected}");
}

/// Every algorithm against Pinocchio 4.1.0 (reference data from tests/data/make_reference.py);
/// the issue asks for 1e-9, the agreement is about 1e-14.
#[test]
fn agrees_with_pinocchio_to_1e_9() {
    let panda = panda();
    let ur5 = UrdfChain::from_path(&data("ur5_like.urdf"), Some("ee_link")).unwrap();
    assert_eq!(ur5.nq(), 6);
    check_against_pinocchio(&panda, "panda_like_pinocchio.json");
    check_against_pinocchio(&ur5, "ur5_like_pinocchio.json");
}

/// Every joint type and both kinds of lumping, against Pinocchio with the camera joint locked.
#[test]
fn mixed_chain_agrees_with_pinocchio() {
    let chain = common::mixed();
    assert_eq!(chain.tip_link(), "tool");
    assert_eq!(
        chain.coordinate_names(),
        ["slide", "turn", "lift", "extend"]
    );
    assert_eq!(chain.limits().lower[1], f64::NEG_INFINITY);
    let mut lumped = chain.lumped_links().to_vec();
    lumped.sort();
    assert_eq!(lumped, ["bracket", "camera", "counterweight", "tool"]);
    check_against_pinocchio(&chain, "mixed_chain_pinocchio.json");
}

/// A tip in the middle of the arm: the links beyond it are a locked branch of its body, as
/// Pinocchio's reduced model with joints 5-7 and the fingers locked at zero.
#[test]
fn tip_in_the_middle_locks_the_rest() {
    let arm = UrdfChain::from_path(&data("panda_like.urdf"), Some("panda_link4")).unwrap();
    assert_eq!(arm.nq(), 4);
    check_against_pinocchio(&arm, "panda_like_tip_link4_pinocchio.json");
}

fn check_against_pinocchio(arm: &UrdfChain, reference_file: &str) {
    check_against(arm, &reference(reference_file));
}

fn check_against(arm: &UrdfChain, r: &serde_json::Value) {
    let mut d = arm.create_data();
    assert_eq!(r["tip_frame"].as_str(), Some(arm.tip_link()));
    let states = r["states"].as_array().unwrap();
    assert!(states.len() >= 6);
    for (k, s) in states.iter().enumerate() {
        let (q, qd, qdd) = (json_vec(&s["q"]), json_vec(&s["qd"]), json_vec(&s["qdd"]));
        let col = |v: &[f64]| DMatrix::from_column_slice(v.len(), 1, v);
        let tau = rnea(arm, &mut d, &q, &qd, &qdd).unwrap().clone();
        let e = rel_err(&col(tau.as_slice()), &col(&json_vec(&s["tau"])));
        assert!(e < 1e-12, "state {k}: rnea {e:e}");
        let g = gravity(arm, &mut d, &q).unwrap().clone();
        let e = rel_err(&col(g.as_slice()), &col(&json_vec(&s["gravity"])));
        assert!(e < 1e-12, "state {k}: gravity {e:e}");
        let h = bias(arm, &mut d, &q, &qd).unwrap().clone();
        let e = rel_err(&col(h.as_slice()), &col(&json_vec(&s["bias"])));
        assert!(e < 1e-12, "state {k}: bias {e:e}");
        let m = mass_matrix(arm, &mut d, &q).unwrap().clone();
        let e = rel_err(&m, &json_matrix(&s["mass_matrix"]));
        assert!(e < 1e-12, "state {k}: mass matrix {e:e}");
        let tip = tip_jacobian(arm, &mut d, &q).unwrap();
        let e = rel_err(
            &DMatrix::from_column_slice(3, 1, tip.position.as_slice()),
            &col(&json_vec(&s["tip_position"])),
        );
        assert!(e < 1e-12, "state {k}: tip position {e:e}");
        let rot = DMatrix::from_fn(3, 3, |i, j| tip.rotation[(i, j)]);
        let e = rel_err(&rot, &json_matrix(&s["tip_rotation"]));
        assert!(e < 1e-12, "state {k}: tip rotation {e:e}");
        let e = rel_err(&d.tip_jacobian, &json_matrix(&s["tip_jacobian"]));
        assert!(e < 1e-12, "state {k}: tip jacobian {e:e}");
        inverse_dynamics_derivatives(arm, &mut d, &q, &qd, &qdd).unwrap();
        let e = rel_err(&d.dtau_dq, &json_matrix(&s["dtau_dq"]));
        assert!(e < 1e-12, "state {k}: dtau/dq {e:e}");
        let e = rel_err(&d.dtau_dqd, &json_matrix(&s["dtau_dqd"]));
        assert!(e < 1e-12, "state {k}: dtau/dqd {e:e}");
        let qdd_fd = forward_dynamics(arm, &mut d, &q, &qd, tau.as_slice())
            .unwrap()
            .clone();
        let e = rel_err(&col(qdd_fd.as_slice()), &col(&json_vec(&s["aba_qdd"])));
        assert!(e < 1e-11, "state {k}: forward dynamics vs aba {e:e}");
    }
}

/// A named tip further out: the TCP, 0.1034 m along the hand's z axis.
#[test]
fn named_tip_is_the_tcp() {
    let arm = UrdfChain::from_path(&data("panda_like.urdf"), Some("panda_hand_tcp")).unwrap();
    assert_eq!(arm.tip_link(), "panda_hand_tcp");
    let mut d = arm.create_data();
    let r = reference("panda_like_pinocchio.json");
    assert_eq!(r["extra_frame"].as_str(), Some("panda_hand_tcp"));
    for s in r["states"].as_array().unwrap() {
        let q = json_vec(&s["q"]);
        let p = forward_kinematics(&arm, &mut d, &q).unwrap().position;
        let expected = json_vec(&s["extra_position"]);
        for i in 0..3 {
            assert!((p[i] - expected[i]).abs() < 1e-12);
        }
    }
}

/// The loader's lumping equals a URDF whose hand, fingers and cable box were merged into their
/// carrier links by hand (tests/data/panda_like_merged.urdf, computed with numpy).
#[test]
fn lumped_model_equals_hand_merged_urdf() {
    let arm = panda();
    let merged = UrdfChain::from_path(&data("panda_like_merged.urdf"), None).unwrap();
    assert_eq!(merged.tip_link(), "panda_hand");
    assert!(merged.lumped_links().is_empty());
    let (mut da, mut dm) = (arm.create_data(), merged.create_data());
    let mut rng = common::rng(3);
    for _ in 0..20 {
        let q = common::sample_q(&arm, &mut rng, 3.0);
        let qd = common::sample(7, &mut rng, 2.0);
        let qdd = common::sample(7, &mut rng, 5.0);
        let a = rnea(&arm, &mut da, &q, &qd, &qdd).unwrap().clone();
        let b = rnea(&merged, &mut dm, &q, &qd, &qdd).unwrap().clone();
        assert!((&a - &b).amax() < 1e-12 * b.amax().max(1.0), "{a} vs {b}");
        let ma = mass_matrix(&arm, &mut da, &q).unwrap().clone();
        let mb = mass_matrix(&merged, &mut dm, &q).unwrap().clone();
        assert!(rel_err(&ma, &mb) < 1e-12);
        let ta = forward_kinematics(&arm, &mut da, &q).unwrap();
        let tb = forward_kinematics(&merged, &mut dm, &q).unwrap();
        assert!((ta.position - tb.position).norm() < 1e-14);
        assert!((ta.rotation - tb.rotation).norm() < 1e-14);
    }
}

#[test]
fn mass_matrix_spd_and_tau_is_m_qdd_plus_bias() {
    let arm = panda();
    let mut d = arm.create_data();
    let mut rng = common::rng(17);
    for _ in 0..50 {
        let q = common::sample_q(&arm, &mut rng, 3.0);
        let qd = common::sample(7, &mut rng, 2.0);
        let qdd = common::sample(7, &mut rng, 5.0);
        let tau = rnea(&arm, &mut d, &q, &qd, &qdd).unwrap().clone();
        let h = bias(&arm, &mut d, &q, &qd).unwrap().clone();
        let m = mass_matrix(&arm, &mut d, &q).unwrap().clone();
        assert!((&m - m.transpose()).amax() < 1e-15);
        let eig = m.clone().symmetric_eigen().eigenvalues;
        assert!(eig.min() > 1e-4, "M not PD: {eig}");
        let pred = &m * DVector::from_column_slice(&qdd) + &h;
        assert!((pred - &tau).amax() < 1e-12 * tau.amax().max(1.0));
    }
}

/// Loading from a string, from a path and through `load_robot` gives the same model.
#[test]
fn string_path_and_load_robot_agree() {
    let path = data("panda_like.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    let a = UrdfChain::from_str(&text, "<string>", None).unwrap();
    let b = panda();
    let c = softplan_model::load_robot(&path, None).unwrap();
    assert_eq!(c.name(), "panda_like");
    let q = [0.1, -0.4, 0.3, -1.2, 0.5, 1.1, -0.2];
    let qd = [0.3; 7];
    let models: [&dyn RobotModel; 3] = [&a, &b, c.as_ref()];
    let outs: Vec<Vec<f64>> = models
        .iter()
        .map(|m| {
            let mut d = m.create_data();
            rnea(*m, &mut d, &q, &qd, &qd).unwrap().as_slice().to_vec()
        })
        .collect();
    assert_eq!(outs[0], outs[1]);
    assert_eq!(outs[1], outs[2]);
}

/// Opt-in: public arms (Panda, UR5, UR10, Unitree Z1, xArm7, Kinova Jaco2 from the
/// `example-robot-data` package) against Pinocchio, with references made by
/// `make_reference.py --public DIR` (nothing is copied into the repository). Runs only when
/// `SOFTPLAN_PUBLIC_REFERENCE_DIR` names that directory.
#[test]
fn public_urdf_arms_against_pinocchio() {
    let Ok(dir) = std::env::var("SOFTPLAN_PUBLIC_REFERENCE_DIR") else {
        return;
    };
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no references in {dir}");
    for f in files {
        let r: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&f).unwrap()).unwrap();
        let urdf = r["urdf_path"].as_str().unwrap();
        let arm = UrdfChain::from_path(urdf.as_ref(), r["tip_frame"].as_str()).unwrap();
        check_against(&arm, &r);
    }
}
