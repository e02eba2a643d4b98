//! Load-robust timings of the same operations as the criterion bench `model`: many short timing
//! blocks, reporting the fastest block (the one no other process interrupted), the 10th
//! percentile and the median, per call. On a shared 2-core machine criterion's means move with
//! the load; the fastest block is the better estimate of the uncontended cost.
//! Run: `cargo bench -p softplan-model --bench min_time`.
#![allow(clippy::print_stdout)]

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use softplan_model::algorithms::{
    forward_dynamics, forward_kinematics, inverse_dynamics, inverse_dynamics_derivatives,
    inverse_dynamics_derivatives_dual, mass_matrix, pressures_and_derivatives, rnea, tip_jacobian,
};
use softplan_model::{RobotModel, SoftArm, UrdfChain};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("data")
        .join(name)
}

/// The state of the criterion bench.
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

/// Per-call times [ns]: fastest block, 10th percentile, median.
fn time(calls: usize, mut f: impl FnMut()) -> [f64; 3] {
    let block = (calls / 2000).max(5);
    let mut v: Vec<f64> = (0..(calls / block).max(400))
        .map(|_| {
            let t = Instant::now();
            for _ in 0..block {
                f();
            }
            t.elapsed().as_secs_f64() * 1e9 / block as f64
        })
        .collect();
    v.sort_by(|a, b| a.total_cmp(b));
    [v[0], v[v.len() / 10], v[v.len() / 2]]
}

fn run(label: &str, m: &dyn RobotModel) {
    let mut d = m.create_data();
    let (q, qd, qdd) = state(m.nq());
    let tau = inverse_dynamics(m, &mut d, &q, &qd, &qdd).unwrap().clone();
    let n = 40_000;
    let mut rows: Vec<(&str, [f64; 3])> = vec![
        (
            "forward_kinematics",
            time(n, || {
                forward_kinematics(m, &mut d, black_box(&q)).unwrap();
            }),
        ),
        (
            "tip_jacobian",
            time(n, || {
                tip_jacobian(m, &mut d, black_box(&q)).unwrap();
            }),
        ),
        (
            "rnea",
            time(n, || {
                rnea(m, &mut d, black_box(&q), &qd, &qdd).unwrap();
            }),
        ),
        (
            "mass_matrix",
            time(n, || {
                mass_matrix(m, &mut d, black_box(&q)).unwrap();
            }),
        ),
        (
            "forward_dynamics",
            time(n, || {
                forward_dynamics(m, &mut d, black_box(&q), &qd, tau.as_slice()).unwrap();
            }),
        ),
        (
            "inverse_dynamics_derivatives",
            time(n / 20, || {
                inverse_dynamics_derivatives(m, &mut d, black_box(&q), &qd, &qdd).unwrap();
            }),
        ),
        (
            "inverse_dynamics_derivatives_dual",
            time(n / 40, || {
                inverse_dynamics_derivatives_dual(m, &mut d, black_box(&q), &qd, &qdd).unwrap();
            }),
        ),
    ];
    if let Some(act) = m.actuation() {
        let alloc = act.allocation_matrix().clone();
        rows.push((
            "pressures_and_derivatives",
            time(n / 20, || {
                pressures_and_derivatives(m, &mut d, black_box(&q), &qd, &qdd).unwrap();
            }),
        ));
        // What the planner needs per sample: the pressures, the derivatives and the three
        // pressure Jacobians `A dtau/dq`, `A dtau/dqd`, `A M`.
        rows.push((
            "pressure_jacobian",
            time(n / 20, || {
                pressures_and_derivatives(m, &mut d, black_box(&q), &qd, &qdd).unwrap();
                black_box((
                    &alloc * &d.dtau_dq,
                    &alloc * &d.dtau_dqd,
                    &alloc * &d.mass_matrix,
                ));
            }),
        ));
    }
    let fk = rows[0].1[0];
    let id = rows[2].1[0];
    for (name, [min, p10, med]) in rows {
        println!(
            "{label}/{name:34} fastest {:9.1} ns  p10 {:9.1} ns  median {:9.1} ns  ({:5.1} x FK, {:5.1} x RNEA)",
            min,
            p10,
            med,
            min / fk,
            min / id
        );
    }
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    run("bellows_arm", &SoftArm::default_robot());
    run(
        "ur5_like_6dof",
        &UrdfChain::from_path(&fixture("ur5_like.urdf"), Some("ee_link")).unwrap(),
    );
    run(
        "panda_like_7dof",
        &UrdfChain::from_path(&fixture("panda_like.urdf"), None).unwrap(),
    );
}
