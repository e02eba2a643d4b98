//! One conformance suite over every robot model (the default soft arm, the URDF double pendulum,
//! the 7-DOF URDF arm): shapes, the dynamics identities, exact derivatives against central finite
//! differences, the tip Jacobian, determinism and input checks. A new model is one entry in
//! `common::all_models`.

mod common;

use nalgebra::{DMatrix, DVector, Matrix3};
use softplan_model::algorithms::{
    bias, forward_dynamics, forward_kinematics, frame_poses, gravity, inverse_dynamics,
    inverse_dynamics_derivatives, mass_matrix, rnea, tip_jacobian,
};
use softplan_model::{ModelError, RobotModel};

fn assert_send_sync<T: Send + Sync + ?Sized>() {}

/// States per model: near the straight configuration and well away from it.
fn states(model: &dyn RobotModel) -> Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let n = model.nq();
    let mut rng = common::rng(41);
    [0.0, 1e-9, 1e-4, 0.3, 0.9, 2.0, 3.0]
        .iter()
        .map(|&scale| {
            (
                common::sample_q(model, &mut rng, scale),
                common::sample(n, &mut rng, 2.0),
                common::sample(n, &mut rng, 4.0),
            )
        })
        .collect()
}

#[test]
fn shapes_and_metadata() {
    assert_send_sync::<dyn RobotModel>();
    for (name, model) in common::all_models() {
        let n = model.nq();
        assert_eq!(model.coordinate_names().len(), n, "{name}");
        let lim = model.limits();
        assert_eq!((lim.lower.len(), lim.upper.len()), (n, n), "{name}");
        assert!(
            lim.lower.iter().zip(&lim.upper).all(|(l, u)| l < u),
            "{name}"
        );
        let mut d = model.create_data();
        assert_eq!(d.mass_matrix.shape(), (n, n));
        assert_eq!(d.tip_jacobian.shape(), (6, n));
        forward_kinematics(model.as_ref(), &mut d, &vec![0.0; n]).unwrap();
        assert_eq!(
            frame_poses(&d).count(),
            model.chain().frames().len(),
            "{name}"
        );
        assert!(model.chain().total_mass() > 0.0);
        if let Some(p) = model.passive() {
            assert_eq!(p.stiffness.len(), n);
            assert_eq!(p.damping.len(), n);
        }
    }
}

#[test]
fn dynamics_identities() {
    for (name, model) in common::all_models() {
        let model = model.as_ref();
        let mut d = model.create_data();
        for (q, qd, qdd) in states(model) {
            let tau = rnea(model, &mut d, &q, &qd, &qdd).unwrap().clone();
            let h = bias(model, &mut d, &q, &qd).unwrap().clone();
            let g = gravity(model, &mut d, &q).unwrap().clone();
            let g2 = rnea(model, &mut d, &q, &vec![0.0; q.len()], &vec![0.0; q.len()])
                .unwrap()
                .clone();
            assert!((&g - &g2).amax() < 1e-12 * g.amax().max(1.0), "{name}: G");
            let m = mass_matrix(model, &mut d, &q).unwrap().clone();
            assert_eq!(m, m.transpose(), "{name}: M symmetric");
            assert!(
                m.clone().cholesky().is_some(),
                "{name}: M positive definite"
            );
            let pred = &m * DVector::from_column_slice(&qdd) + &h;
            assert!(
                (&pred - &tau).amax() < 1e-12 * tau.amax().max(1.0),
                "{name}: tau = M qdd + h"
            );
            // Forward dynamics inverts the full Eq. 1 right-hand side.
            let full = inverse_dynamics(model, &mut d, &q, &qd, &qdd)
                .unwrap()
                .clone();
            let acc = forward_dynamics(model, &mut d, &q, &qd, full.as_slice())
                .unwrap()
                .clone();
            for i in 0..q.len() {
                assert!(
                    (acc[i] - qdd[i]).abs() < 1e-8 * (1.0 + qdd[i].abs()),
                    "{name}: qdd"
                );
            }
            assert_eq!(
                d.mass_matrix, m,
                "{name}: forward dynamics leaves M in data"
            );
        }
    }
}

/// Central differences with step `h` of a vector function.
fn fd(x: &[f64], h: f64, mut f: impl FnMut(&[f64]) -> DVector<f64>) -> DMatrix<f64> {
    let n = x.len();
    let mut cols = Vec::with_capacity(n);
    for j in 0..n {
        let mut xp = x.to_vec();
        xp[j] += h;
        let fp = f(&xp);
        xp[j] -= 2.0 * h;
        let fm = f(&xp);
        cols.push((fp - fm) / (2.0 * h));
    }
    DMatrix::from_columns(&cols)
}

#[test]
fn derivatives_against_finite_differences() {
    for (name, model) in common::all_models() {
        let model = model.as_ref();
        let mut d = model.create_data();
        let mut fdd = model.create_data();
        for (k, (q, qd, qdd)) in states(model).into_iter().enumerate() {
            inverse_dynamics_derivatives(model, &mut d, &q, &qd, &qdd).unwrap();
            let mut id = |q: &[f64], qd: &[f64], qdd: &[f64]| {
                inverse_dynamics(model, &mut fdd, q, qd, qdd)
                    .unwrap()
                    .clone()
            };
            let h = 1e-6;
            let jq = fd(&q, h, |x| id(x, &qd, &qdd));
            let jqd = fd(&qd, h, |x| id(&q, x, &qdd));
            let jqdd = fd(&qdd, h, |x| id(&q, &qd, x));
            for (what, an, num) in [
                ("dtau/dq", &d.dtau_dq, &jq),
                ("dtau/dqd", &d.dtau_dqd, &jqd),
                ("M", &d.mass_matrix, &jqdd),
            ] {
                let e = common::rel_err(an, num);
                assert!(e < 1e-7, "{name} state {k}: {what} off by {e:e}");
            }
            // The exact tau agrees with the plain evaluation.
            let tau = inverse_dynamics(model, &mut fdd, &q, &qd, &qdd).unwrap();
            assert!((&d.tau - tau).amax() < 1e-12 * tau.amax().max(1.0));
        }
    }
}

/// The tip Jacobian's linear rows against differences of the tip position, its angular rows
/// against `vee(dR R^T)`.
#[test]
fn tip_jacobian_against_finite_differences() {
    for (name, model) in common::all_models() {
        let model = model.as_ref();
        let mut d = model.create_data();
        let mut fk = model.create_data();
        for (k, (q, _, _)) in states(model).into_iter().enumerate() {
            let tip = tip_jacobian(model, &mut d, &q).unwrap();
            let r0: Matrix3<f64> = tip.rotation;
            let lin = fd(&q, 1e-6, |x| {
                let p = forward_kinematics(model, &mut fk, x).unwrap().position;
                DVector::from_column_slice(p.as_slice())
            });
            let ang = fd(&q, 1e-6, |x| {
                let r = forward_kinematics(model, &mut fk, x).unwrap().rotation;
                let w = r * r0.transpose();
                // For small steps, (R(q+h) - R(q-h)) R0^T / 2h -> [omega]x; take the skew part.
                DVector::from_column_slice(&[
                    0.5 * (w[(2, 1)] - w[(1, 2)]),
                    0.5 * (w[(0, 2)] - w[(2, 0)]),
                    0.5 * (w[(1, 0)] - w[(0, 1)]),
                ])
            });
            let j = &d.tip_jacobian;
            let e_lin = common::rel_err(&j.rows(0, 3).into_owned(), &lin);
            let e_ang = common::rel_err(&j.rows(3, 3).into_owned(), &ang);
            assert!(
                e_lin < 1e-8 && e_ang < 1e-8,
                "{name} state {k}: {e_lin:e} {e_ang:e}"
            );
        }
    }
}

#[test]
fn determinism_and_data_reuse() {
    for (name, model) in common::all_models() {
        let model = model.as_ref();
        let mut reused = model.create_data();
        let all = states(model);
        let run = |d: &mut softplan_model::Data, (q, qd, qdd): &(Vec<f64>, Vec<f64>, Vec<f64>)| {
            let mut out = inverse_dynamics(model, d, q, qd, qdd)
                .unwrap()
                .as_slice()
                .to_vec();
            out.extend_from_slice(forward_dynamics(model, d, q, qd, qdd).unwrap().as_slice());
            out.extend_from_slice(tip_jacobian(model, d, q).unwrap().position.as_slice());
            out
        };
        let first: Vec<Vec<f64>> = all.iter().map(|s| run(&mut reused, s)).collect();
        // In reverse order, on the same data, and on fresh data: bit-identical.
        for (s, f) in all.iter().zip(&first).rev() {
            assert_eq!(&run(&mut reused, s), f, "{name}: reused data");
            assert_eq!(&run(&mut model.create_data(), s), f, "{name}: fresh data");
        }
        // Models are shareable across threads, each thread with its own data.
        std::thread::scope(|sc| {
            for (s, f) in all.iter().zip(&first) {
                sc.spawn(move || {
                    let mut d = model.create_data();
                    assert_eq!(&run(&mut d, s), f);
                });
            }
        });
    }
}

#[test]
fn wrong_lengths_and_bad_numbers_are_errors() {
    for (name, model) in common::all_models() {
        let model = model.as_ref();
        let n = model.nq();
        let mut d = model.create_data();
        let (ok, short) = (vec![0.1; n], vec![0.1; n - 1]);
        let cases: Vec<Result<(), ModelError>> = vec![
            forward_kinematics(model, &mut d, &short).map(|_| ()),
            tip_jacobian(model, &mut d, &short).map(|_| ()),
            rnea(model, &mut d, &ok, &short, &ok).map(|_| ()),
            rnea(model, &mut d, &ok, &ok, &short).map(|_| ()),
            bias(model, &mut d, &short, &ok).map(|_| ()),
            gravity(model, &mut d, &short).map(|_| ()),
            mass_matrix(model, &mut d, &short).map(|_| ()),
            inverse_dynamics(model, &mut d, &short, &ok, &ok).map(|_| ()),
            forward_dynamics(model, &mut d, &ok, &ok, &short).map(|_| ()),
            inverse_dynamics_derivatives(model, &mut d, &ok, &ok, &short),
        ];
        for (i, c) in cases.into_iter().enumerate() {
            match c {
                Err(ModelError::DimensionMismatch { expected, got, .. }) => {
                    assert_eq!((expected, got), (n, n - 1), "{name} case {i}");
                }
                other => panic!("{name} case {i}: {other:?}"),
            }
        }
        // Non-finite states never panic; forward dynamics reports the failed factorization.
        let nan = vec![f64::NAN; n];
        let _ = rnea(model, &mut d, &nan, &ok, &ok);
        let _ = inverse_dynamics_derivatives(model, &mut d, &nan, &ok, &ok);
        assert!(
            forward_dynamics(model, &mut d, &nan, &ok, &ok).is_err(),
            "{name}"
        );
    }
}

/// For the pressure-driven arm: `K_prs` times the allocated pressures is the torque, and the
/// pressure Jacobian `K_prs^+ dtau` matches finite differences of the allocated pressures.
#[test]
fn pressure_allocation_and_jacobian() {
    for (name, model) in common::all_models() {
        let model = model.as_ref();
        let Some(act) = model.actuation() else {
            continue;
        };
        let mut d = model.create_data();
        let nc = act.num_chambers();
        for (q, qd, qdd) in states(model) {
            let tau = inverse_dynamics(model, &mut d, &q, &qd, &qdd)
                .unwrap()
                .clone();
            let mut p = vec![0.0; nc];
            act.allocate(tau.as_slice(), &mut p);
            let mut back = vec![0.0; q.len()];
            act.torque(&p, &mut back);
            for i in 0..q.len() {
                assert!(
                    (back[i] - tau[i]).abs() < 1e-9 * tau.amax().max(1.0),
                    "{name}"
                );
            }
            inverse_dynamics_derivatives(model, &mut d, &q, &qd, &qdd).unwrap();
            let jp = act.allocation_matrix() * &d.dtau_dq;
            let mut fdd = model.create_data();
            let num = fd(&q, 1e-6, |x| {
                let t = inverse_dynamics(model, &mut fdd, x, &qd, &qdd)
                    .unwrap()
                    .clone();
                let mut p = vec![0.0; nc];
                act.allocate(t.as_slice(), &mut p);
                DVector::from_vec(p)
            });
            let e = common::rel_err(&jp, &num);
            assert!(e < 1e-7, "{name}: dp/dq off by {e:e}");
        }
    }
}

/// A `Data` belongs to its model (Pinocchio's `checkData`): every algorithm refuses one made by a
/// model with another chain (other sizes, or the same sizes with other joints) with a typed
/// error naming both sizes, and accepts one made by a model of the same structure.
#[test]
fn data_from_another_model_is_refused() {
    let models = common::all_models();
    for (name, model) in &models {
        let model = model.as_ref();
        let n = model.nq();
        let (q, z) = (vec![0.1; n], vec![0.0; n]);
        for (other_name, other) in &models {
            if other_name == name {
                continue;
            }
            let mut d = other.create_data();
            let cases: Vec<Result<(), ModelError>> = vec![
                softplan_model::algorithms::check_data(model, &d),
                forward_kinematics(model, &mut d, &q).map(|_| ()),
                tip_jacobian(model, &mut d, &q).map(|_| ()),
                rnea(model, &mut d, &q, &z, &z).map(|_| ()),
                bias(model, &mut d, &q, &z).map(|_| ()),
                gravity(model, &mut d, &q).map(|_| ()),
                mass_matrix(model, &mut d, &q).map(|_| ()),
                inverse_dynamics(model, &mut d, &q, &z, &z).map(|_| ()),
                forward_dynamics(model, &mut d, &q, &z, &z).map(|_| ()),
                inverse_dynamics_derivatives(model, &mut d, &q, &z, &z),
                softplan_model::algorithms::energy(model, &mut d, &q, &z).map(|_| ()),
            ];
            for (i, c) in cases.into_iter().enumerate() {
                match c {
                    Err(e @ ModelError::DataMismatch { model_nq, .. }) => {
                        assert_eq!(model_nq, n, "{name} with {other_name}'s data, case {i}");
                        let m = e.to_string();
                        assert!(m.contains("create_data()"), "{m}");
                    }
                    other => panic!("{name} with {other_name}'s data, case {i}: {other:?}"),
                }
            }
        }
    }
    // The same sizes with another joint (a prismatic elbow): refused, saying so.
    let text = std::fs::read_to_string(common::data("double_pendulum.urdf")).unwrap();
    let at = text.find("type=\"revolute\"").unwrap();
    let slid = format!("{}type=\"prismatic\"{}", &text[..at], &text[at + 15..]);
    let slider = softplan_model::UrdfChain::from_str(&slid, "<string>", None).unwrap();
    let pendulum = common::pendulum();
    assert_eq!(
        slider.chain().frames().len(),
        pendulum.chain().frames().len()
    );
    let e = gravity(&slider, &mut pendulum.create_data(), &[0.1, 0.2]).unwrap_err();
    assert!(e.to_string().contains("other joints"), "{e}");
    // The same structure (another mass, placement or inertia): the data serves both.
    let heavier = softplan_model::SoftArm::from_toml_str(
        &softplan_model::DEFAULT_ROBOT_TOML.replacen("mass = 2.653", "mass = 2.9", 1),
        "<string>",
    )
    .unwrap();
    let arm = softplan_model::SoftArm::default_robot();
    let q = [0.1, -0.2, 0.3, 0.0, 0.2, -0.1];
    let shared = rnea(&heavier, &mut arm.create_data(), &q, &q, &q)
        .unwrap()
        .clone();
    let own = rnea(&heavier, &mut heavier.create_data(), &q, &q, &q)
        .unwrap()
        .clone();
    assert_eq!(shared, own);
}
