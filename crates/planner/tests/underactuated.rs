//! A robot whose joint 0 has no chambers: the torque the allocation would drop is a checker
//! violation, and the planner constrains it to zero with equality rows (or refuses a backend
//! that cannot take them).

use softplan_model::{RobotModel, SoftArm, description::Segment};
use softplan_planner::{
    BoundKind, CheckSettings, JointTrajectory, PlanError, Planner, StartState, Task,
    check_trajectory, preset,
};

/// The default arm with joint 0's chambers removed (coordinates 0 and 1 passive).
fn passive_base() -> SoftArm {
    let mut d = SoftArm::default_robot().description().clone();
    match &mut d.segments[0] {
        Segment::SoftJoint(j) => j.chambers.clear(),
        Segment::RigidLink(_) => panic!("the default arm starts with a soft joint"),
    }
    SoftArm::from_description(d, "<passive base>").unwrap()
}

#[test]
fn the_unactuated_directions_are_the_passive_coordinates() {
    let robot = passive_base();
    let dirs = robot.pressure_actuation().unwrap().unactuated_directions();
    assert_eq!(dirs.len(), 2);
    assert_eq!(dirs[0][0].abs(), 1.0);
    assert_eq!(dirs[1][1].abs(), 1.0);
    let full = SoftArm::default_robot();
    assert!(
        full.pressure_actuation()
            .unwrap()
            .unactuated_directions()
            .is_empty()
    );
}

#[test]
fn torque_no_chamber_makes_is_a_checker_violation() {
    let robot = passive_base();
    // Held bent at joint 0: the spring torque there has no chamber to balance it.
    let t = vec![0.0, 0.1];
    let q = vec![vec![0.3, 0.0, 0.2, 0.0, 0.1, 0.0]; 2];
    let jt = JointTrajectory {
        t: &t,
        q: &q,
        qd: None,
        qdd: None,
        p_initial: None,
    };
    let r = check_trajectory(&robot, &jt, &CheckSettings::default()).unwrap();
    assert!(!r.feasible);
    let v = r
        .violations
        .iter()
        .find(|v| v.kind == BoundKind::TorqueResidual)
        .expect("a torque residual violation");
    assert_eq!((v.index, v.name.as_str()), (0, "joint0.u"));
    assert!(v.to_string().contains("torque residual"), "{v}");
    // The default arm at the same configuration makes every torque.
    let full = SoftArm::default_robot();
    let r = check_trajectory(&full, &jt, &CheckSettings::default()).unwrap();
    assert!(
        !r.violations
            .iter()
            .any(|v| v.kind == BoundKind::TorqueResidual)
    );
}

#[test]
fn the_plan_of_a_passive_base_passes_the_checker_including_the_residual() {
    let robot = passive_base();
    let mut file = preset("paper-line").unwrap();
    file.planner.max_steps = 8;
    let (_, _, settings) = file.resolve(&SoftArm::default_robot()).unwrap();
    // At rest where the passive joint balances itself (static torque on joints 0 zero), found
    // by Newton's method on (u0, v0) with the other joints straight.
    let mut data = robot.create_data();
    let mut q = vec![0.0; 6];
    let z = [0.0; 6];
    let tau0 = |q: &[f64], data: &mut softplan_model::Data| {
        let t = softplan_model::algorithms::inverse_dynamics(&robot, data, q, &z, &z).unwrap();
        [t[0], t[1]]
    };
    for _ in 0..20 {
        let f = tau0(&q, &mut data);
        let mut jac = [[0.0; 2]; 2];
        for c in 0..2 {
            let mut qp = q.clone();
            qp[c] += 1e-7;
            let fp = tau0(&qp, &mut data);
            for r in 0..2 {
                jac[r][c] = (fp[r] - f[r]) / 1e-7;
            }
        }
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        q[0] -= (jac[1][1] * f[0] - jac[0][1] * f[1]) / det;
        q[1] -= (-jac[1][0] * f[0] + jac[0][0] * f[1]) / det;
    }
    let f = tau0(&q, &mut data);
    assert!(f[0].abs() + f[1].abs() < 1e-9, "{f:?}");
    let start = StartState::at_rest(&robot, &q).unwrap();
    let goal = [start.tip[0] + 0.1, start.tip[1], start.tip[2] - 0.05];
    let plan = Planner::new(&robot, settings)
        .unwrap()
        .plan(&start, &Task::Goal { goal }, None)
        .unwrap();
    let traj = &plan.trajectory;
    assert!(
        traj.t.len() > 3,
        "the plan made progress: {:?}",
        plan.outcome
    );
    let cs = CheckSettings::default();
    let r = traj.check(&robot, &cs).unwrap();
    assert!(r.feasible, "{:?}", r.violations.first());
    // The passive joint moved, by the dynamics alone.
    assert!(traj.q.iter().any(|q| q[0].abs() + q[1].abs() > 1e-4));
}

#[test]
fn a_backend_without_equality_rows_is_refused() {
    let robot = passive_base();
    let mut settings = preset("paper-line").unwrap().planner;
    settings.solver = "nlopt-mma".into();
    if softplan_optim::backend_info("nlopt-mma").is_none() {
        return;
    }
    match Planner::new(&robot, settings) {
        Err(PlanError::EqualityUnsupported {
            solver,
            directions,
            coordinates,
        }) => {
            assert_eq!((solver.as_str(), directions), ("nlopt-mma", 2));
            assert_eq!(coordinates, "joint0.u, joint0.v");
        }
        other => panic!("expected EqualityUnsupported, got {:?}", other.err()),
    }
}
