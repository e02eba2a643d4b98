//! Property tests over random states within the limits, for every shipped robot
//! (`robots/*.toml`) and the URDF fixtures: every computed value is finite (tip pose, tip
//! Jacobian, RNEA, gravity, bias, mass matrix, forward dynamics, inverse-dynamics derivatives,
//! and, for pressure-actuated robots, the allocated and static pressures), the mass matrix is
//! symmetric positive definite, and forward dynamics inverts inverse dynamics.

mod common;

use std::f64::consts::PI;
use std::path::PathBuf;

use nalgebra::DMatrix;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use softplan_model::{RobotModel, SoftArm, algorithms};

/// Every robot description shipped in `robots/`, and the URDF fixtures.
fn models() -> Vec<(String, Box<dyn RobotModel>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 3, "robots/ lists {files:?}");
    let mut out: Vec<(String, Box<dyn RobotModel>)> = files
        .iter()
        .map(|p| {
            let arm = SoftArm::from_path(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (
                p.display().to_string(),
                Box::new(arm) as Box<dyn RobotModel>,
            )
        })
        .collect();
    for (name, m) in common::all_models() {
        if name != "bellows_arm" {
            out.push((name.to_string(), m));
        }
    }
    out
}

fn all_finite(what: &str, robot: &str, v: &[f64]) -> Result<(), TestCaseError> {
    prop_assert!(
        v.iter().all(|x| x.is_finite()),
        "{robot}: {what} not finite: {v:?}"
    );
    Ok(())
}

/// A state: `q` uniform within the limits (angles of unlimited joints within +-pi), `qd` in
/// +-3 rad/s, `qdd` in +-20 rad/s^2, and chamber pressures within their limits (fractions).
fn state(nq: usize, nc: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>)> {
    (
        proptest::collection::vec(0.0..=1.0f64, nq),
        proptest::collection::vec(-3.0..3.0f64, nq),
        proptest::collection::vec(-20.0..20.0f64, nq),
        proptest::collection::vec(0.0..=1.0f64, nc),
    )
}

fn check_model(
    robot: &str,
    model: &dyn RobotModel,
    s: &[Vec<f64>; 4],
) -> Result<(), TestCaseError> {
    let [u, qd, qdd, pf] = s;
    let nq = model.nq();
    let limits = model.limits();
    let q: Vec<f64> = (0..nq)
        .map(|i| {
            let (lo, hi) = (limits.lower[i].max(-PI), limits.upper[i].min(PI));
            lo + u[i] * (hi - lo)
        })
        .collect();
    let mut data = model.create_data();

    let tip = algorithms::forward_kinematics(model, &mut data, &q).unwrap();
    all_finite("tip position", robot, tip.position.as_slice())?;
    all_finite("tip rotation", robot, tip.rotation.as_slice())?;
    algorithms::tip_jacobian(model, &mut data, &q).unwrap();
    all_finite("tip Jacobian", robot, data.tip_jacobian.as_slice())?;

    let tau = algorithms::rnea(model, &mut data, &q, qd, qdd)
        .unwrap()
        .clone();
    all_finite("rnea", robot, tau.as_slice())?;
    let g = algorithms::gravity(model, &mut data, &q).unwrap().clone();
    all_finite("gravity", robot, g.as_slice())?;
    let b = algorithms::bias(model, &mut data, &q, qd).unwrap().clone();
    all_finite("bias", robot, b.as_slice())?;

    // M symmetric positive definite, and M qdd + bias = rnea.
    let m: DMatrix<f64> = algorithms::mass_matrix(model, &mut data, &q)
        .unwrap()
        .clone();
    all_finite("mass matrix", robot, m.as_slice())?;
    let scale = m.amax().max(1e-12);
    for i in 0..nq {
        for j in 0..nq {
            prop_assert!(
                (m[(i, j)] - m[(j, i)]).abs() <= 1e-12 * scale,
                "{robot}: M not symmetric at ({i},{j}): {} vs {}",
                m[(i, j)],
                m[(j, i)]
            );
        }
    }
    let eig = m.clone().symmetric_eigen();
    let min_eig = eig.eigenvalues.min();
    prop_assert!(
        min_eig > 1e-12 * scale,
        "{robot}: M not positive definite (smallest eigenvalue {min_eig:e}) at q = {q:?}"
    );
    let mqdd = &m * nalgebra::DVector::from_column_slice(qdd) + &b;
    for i in 0..nq {
        prop_assert!(
            (mqdd[i] - tau[i]).abs() <= 1e-8 * (1.0 + tau.amax()),
            "{robot}: M qdd + bias != rnea at {i}: {} vs {}",
            mqdd[i],
            tau[i]
        );
    }

    // Forward dynamics with the passive elements and an actuation torque, then inverse
    // dynamics at its acceleration gives that torque back.
    let mut tau_act = vec![0.0; nq];
    if let Some(act) = model.actuation() {
        let p: Vec<f64> = act
            .chambers()
            .iter()
            .zip(pf)
            .map(|(c, f)| c.p_min + f * (c.p_max - c.p_min))
            .collect();
        act.torque(&p, &mut tau_act);
        all_finite("actuation torque", robot, &tau_act)?;
    }
    let acc = algorithms::forward_dynamics(model, &mut data, &q, qd, &tau_act)
        .unwrap()
        .clone();
    all_finite("forward dynamics", robot, acc.as_slice())?;
    let id = algorithms::inverse_dynamics(model, &mut data, &q, qd, acc.as_slice())
        .unwrap()
        .clone();
    all_finite("inverse dynamics", robot, id.as_slice())?;
    for i in 0..nq {
        prop_assert!(
            (id[i] - tau_act[i]).abs()
                <= 1e-7 * (1.0 + id.amax() + tau_act.iter().fold(0.0f64, |a, x| a.max(x.abs()))),
            "{robot}: ID(FD(tau)) != tau at {i}: {} vs {}",
            id[i],
            tau_act[i]
        );
    }

    algorithms::inverse_dynamics_derivatives(model, &mut data, &q, qd, qdd).unwrap();
    all_finite("dtau/dq", robot, data.dtau_dq.as_slice())?;
    all_finite("dtau/dqd", robot, data.dtau_dqd.as_slice())?;

    if model.actuation().is_some() {
        let p = algorithms::pressures(model, &mut data, &q, qd, qdd)
            .unwrap()
            .clone();
        all_finite("pressures", robot, p.as_slice())?;
        let ps = algorithms::static_pressures(model, &mut data, &q)
            .unwrap()
            .clone();
        all_finite("static pressures", robot, ps.as_slice())?;
    }
    Ok(())
}

#[test]
fn every_computed_value_is_finite_and_m_is_spd_within_the_limits() {
    for (robot, model) in models() {
        let nc = model.actuation().map_or(0, |a| a.num_chambers());
        let mut runner = TestRunner::new_with_rng(
            Config {
                cases: 256,
                failure_persistence: None,
                ..Config::default()
            },
            TestRng::deterministic_rng(RngAlgorithm::ChaCha),
        );
        let result = runner.run(&state(model.nq(), nc), |(u, qd, qdd, pf)| {
            check_model(&robot, model.as_ref(), &[u, qd, qdd, pf])
        });
        if let Err(e) = result {
            panic!("{robot}: {e}");
        }
    }
}
