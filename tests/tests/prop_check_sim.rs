//! Property test across the checker and the simulator: a random, feasible-looking joint
//! trajectory (two rest-to-rest minimum-jerk moves through random configurations within the
//! limits) that `check` declares feasible is tracked in the nominal plant (the planning model,
//! default lag valves and controller) with a small tip error. Every case that the checker
//! refuses is skipped, and the test asserts that enough cases were feasible for the property to
//! mean something.

use std::cell::Cell;
use std::path::PathBuf;
use std::sync::Arc;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use softplan_model::{RobotModel, SoftArm};
use softplan_planner::{CheckSettings, TrajectoryView, check_trajectory};
use softplan_sim::{Reference, ReferenceTrajectory, Simulation, SimulationSettings};

/// Largest tip error during the reference a feasible trajectory may show in the nominal plant [m].
const MAX_TIP_ERROR_M: f64 = 0.01;

/// Fractions of each joint's range (around its middle) for three configurations, and the two
/// move durations [s].
fn case(nq: usize) -> impl Strategy<Value = (Vec<f64>, Vec<f64>, Vec<f64>, f64, f64)> {
    let f = || proptest::collection::vec(-0.5..0.5f64, nq);
    (f(), f(), f(), 1.5..3.0f64, 1.5..3.0f64)
}

fn configuration(model: &dyn RobotModel, f: &[f64]) -> Vec<f64> {
    let l = model.limits();
    (0..model.nq())
        .map(|i| {
            let mid = 0.5 * (l.lower[i] + l.upper[i]);
            mid + f[i] * 0.5 * (l.upper[i] - l.lower[i])
        })
        .collect()
}

/// `a` then `b` (whose first knot, equal to `a`'s last, is dropped), `b` shifted in time.
fn concat(a: ReferenceTrajectory, b: ReferenceTrajectory) -> ReferenceTrajectory {
    let mut r = a;
    let t_end = *r.t.last().unwrap();
    let qdd_b = b.qdd.unwrap();
    for k in 1..b.t.len() {
        r.t.push(t_end + b.t[k]);
        r.q.push(b.q[k].clone());
        r.qd.push(b.qd[k].clone());
        r.qdd.as_mut().unwrap().push(qdd_b[k].clone());
    }
    r
}

fn run_robot(model: Arc<dyn RobotModel>, cases: u32, min_feasible: usize) {
    let feasible = Cell::new(0usize);
    let worst = Cell::new(0.0f64);
    let mut runner = TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    );
    let m = model.as_ref();
    let result = runner.run(&case(m.nq()), |(f0, f1, f2, d1, d2)| {
        let (q0, q1, q2) = (
            configuration(m, &f0),
            configuration(m, &f1),
            configuration(m, &f2),
        );
        let dt = 0.02;
        let r = concat(
            ReferenceTrajectory::minimum_jerk(&q0, &q1, d1, dt),
            ReferenceTrajectory::minimum_jerk(&q1, &q2, d2, dt),
        );
        let qdd = r.qdd.clone().unwrap();
        let report = check_trajectory(
            m,
            &TrajectoryView {
                t: &r.t,
                q: &r.q,
                qd: Some(&r.qd),
                qdd: Some(&qdd),
                p_initial: None,
            },
            &CheckSettings::default(),
        )
        .unwrap();
        if !report.feasible {
            return Ok(());
        }
        feasible.set(feasible.get() + 1);
        let reference = Reference::Trajectory(r.with_model_pressures(m).unwrap());
        let settings = SimulationSettings {
            settle_time_s: 0.5,
            ..SimulationSettings::default()
        };
        let result = Simulation::new(Arc::clone(&model), &reference, &settings)
            .unwrap()
            .run()
            .unwrap();
        let span = result.statistics.reference_span.as_ref().unwrap();
        worst.set(worst.get().max(span.max.total));
        prop_assert!(
            span.max.total < MAX_TIP_ERROR_M,
            "{}: a feasible trajectory {q0:?} -> {q1:?} -> {q2:?} ({d1:.2} s + {d2:.2} s) is \
             tracked with a max tip error of {} m",
            m.name(),
            span.max.total
        );
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    // Enough cases passed the checker for the property to mean something (the largest tip error
    // seen is in the message).
    assert!(
        feasible.get() >= min_feasible,
        "{}: only {} of {cases} random trajectories were feasible (largest tip error {} m)",
        m.name(),
        feasible.get(),
        worst.get()
    );
}

#[test]
fn feasible_trajectories_are_tracked_in_the_nominal_plant_default_robot() {
    run_robot(Arc::new(SoftArm::default_robot()), 16, 4);
}

#[test]
fn feasible_trajectories_are_tracked_in_the_nominal_plant_shipped_robots() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots");
    for name in ["tri_chamber_arm.toml", "four_joint_arm.toml"] {
        let arm = SoftArm::from_path(&dir.join(name)).unwrap();
        run_robot(Arc::new(arm), 8, 2);
    }
}
