//! Criterion benchmarks of the model algorithms on the default soft arm (6 coordinates, 18 chain
//! frames at N = 5 disks), the 7-DOF Panda-like URDF arm and the 6-DOF UR5-like URDF arm of the
//! tests (tests/data). Figures and the machine are recorded in docs/model.md; the derivative
//! figures (analytic, dual reference, ratio to the same chain's RNEA) in docs/benchmarks.md.

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use softplan_model::algorithms::{
    forward_dynamics, forward_kinematics, inverse_dynamics, inverse_dynamics_derivatives,
    inverse_dynamics_derivatives_dual, mass_matrix, rnea, tip_jacobian,
};
use softplan_model::{RobotModel, SoftArm, UrdfChain};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("data")
        .join(name)
}

/// A fixed state away from the straight configuration (|q_i| <= 0.3 rad; the soft arm's sub-joints
/// carry `q/N` and `q/(2N)`, so they evaluate the series branch of the CC functions, as they do in
/// most of the workspace).
fn state(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = (0..n)
        .map(|i| 0.3 * ((i as f64) * 1.3 + 0.4).sin())
        .collect();
    let qd = (0..n)
        .map(|i| 0.8 * ((i as f64) * 0.7 + 1.1).cos())
        .collect();
    let qdd = (0..n)
        .map(|i| 1.5 * ((i as f64) * 2.1 + 0.3).sin())
        .collect();
    (q, qd, qdd)
}

fn bench_model(c: &mut Criterion, label: &str, model: &dyn RobotModel) {
    let n = model.nq();
    let mut d = model.create_data();
    let (q, qd, qdd) = state(n);
    let mut g = c.benchmark_group(label);
    g.bench_function("forward_kinematics", |b| {
        b.iter(|| forward_kinematics(model, &mut d, black_box(&q)).unwrap())
    });
    g.bench_function("tip_jacobian", |b| {
        b.iter(|| tip_jacobian(model, &mut d, black_box(&q)).unwrap())
    });
    g.bench_function("rnea", |b| {
        b.iter(|| {
            rnea(
                model,
                &mut d,
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
            )
            .unwrap();
        })
    });
    g.bench_function("mass_matrix", |b| {
        b.iter(|| {
            mass_matrix(model, &mut d, black_box(&q)).unwrap();
        })
    });
    let tau = inverse_dynamics(model, &mut d, &q, &qd, &qdd)
        .unwrap()
        .clone();
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            forward_dynamics(model, &mut d, black_box(&q), black_box(&qd), tau.as_slice()).unwrap();
        })
    });
    g.bench_function("inverse_dynamics_derivatives", |b| {
        b.iter(|| {
            inverse_dynamics_derivatives(model, &mut d, black_box(&q), &qd, &qdd).unwrap();
        })
    });
    g.bench_function("inverse_dynamics_derivatives_dual", |b| {
        b.iter(|| {
            inverse_dynamics_derivatives_dual(model, &mut d, black_box(&q), &qd, &qdd).unwrap();
        })
    });
    if let Some(act) = model.actuation() {
        // d p / d(q, qd, qdd) = K_prs^+ d tau / d(q, qd, qdd): the pressure Jacobian.
        let alloc = act.allocation_matrix().clone();
        g.bench_function("pressure_jacobian", |b| {
            b.iter(|| {
                inverse_dynamics_derivatives(model, &mut d, black_box(&q), &qd, &qdd).unwrap();
                let jq = &alloc * &d.dtau_dq;
                let jqd = &alloc * &d.dtau_dqd;
                let jqdd = &alloc * &d.mass_matrix;
                black_box((jq, jqd, jqdd));
            })
        });
    }
    g.finish();
}

fn benches(c: &mut Criterion) {
    let arm = SoftArm::default_robot();
    bench_model(c, "bellows_arm", &arm);
    let panda = UrdfChain::from_path(&fixture("panda_like.urdf"), None).unwrap();
    bench_model(c, "panda_like_7dof", &panda);
    let six = UrdfChain::from_path(&fixture("ur5_like.urdf"), Some("ee_link")).unwrap();
    bench_model(c, "ur5_like_6dof", &six);
}

criterion_group!(model, benches);
criterion_main!(model);
