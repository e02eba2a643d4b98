//! Regression tests of issue 15 ("Sound and hardened"), one per defect, named after it.

use softplan_model::SoftArm;
use softplan_planner::{CheckSettings, Planner, StartState, Task, preset};

/// A start moving at 3 rad/s: every plan step keeps the lag bound at 200 Hz, also right after
/// the first knots where the start's motion still drives the spline (the sub-step rate rows
/// differentiate the pressure to fourth order inside each interval; the second-order stencil
/// missed the curvature there by 5 kPa).
#[test]
fn issue15_moving_start_lag_bound() {
    let robot = SoftArm::default_robot();
    let q = [
        0.3709727216831285,
        -0.4823278104545044,
        0.39600446894701274,
        -0.013774137458482553,
        0.09793112267151725,
        0.012257434181417785,
    ];
    let goal = [-0.075, 0.769, 0.541];
    let mut file = preset("paper-line").unwrap();
    file.planner.max_steps = 3;
    let (_, _, settings) = file.resolve(&robot).unwrap();
    let planner = Planner::new(&robot, settings).unwrap();
    for qd in [
        [0.0, -3.0, 3.0, 0.0, 0.0, 0.0],
        [-3.0, 0.0, 3.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 3.0, 0.0, 0.0, 0.0],
    ] {
        let start = StartState::new(&robot, &q, &qd).unwrap();
        let plan = planner.plan(&start, &Task::Goal { goal }, None).unwrap();
        assert_eq!(plan.trajectory.len(), 4, "{qd:?}: {:?}", plan.outcome);
        let fine = plan.trajectory.resample(&robot, 200.0).unwrap();
        let report = fine.check(&robot, &CheckSettings::default()).unwrap();
        assert!(
            report.feasible,
            "{qd:?}: {:?} (margins {:?})",
            report.violations.first(),
            report.margins
        );
    }
}

/// A start whose torque no chamber can make (joint 0 of this arm has no chambers, and the start
/// holds it bent) is infeasible: `StartState::violations` names the torque residual, and the
/// planner refuses the start.
#[test]
fn issue15_start_violations_include_the_torque_residual() {
    use softplan_model::description::Segment;
    use softplan_planner::{BoundKind, PlanError};
    let mut d = SoftArm::default_robot().description().clone();
    match &mut d.segments[0] {
        Segment::SoftJoint(j) => j.chambers.clear(),
        Segment::RigidLink(_) => panic!("the default arm starts with a soft joint"),
    }
    let robot = SoftArm::from_description(d, "<passive base>").unwrap();
    let start = StartState::new(&robot, &[0.3, 0.0, 0.2, 0.0, 0.1, 0.0], &[0.0; 6]).unwrap();
    let v = start.violations(&robot);
    assert!(
        v.iter()
            .any(|x| x.kind == BoundKind::TorqueResidual && x.name == "joint0.u"),
        "{v:?}"
    );
    let mut file = preset("paper-line").unwrap();
    file.planner.max_steps = 1;
    let (_, _, settings) = file.resolve(&SoftArm::default_robot()).unwrap();
    let planner = Planner::new(&robot, settings).unwrap();
    let e = planner
        .plan(&start, &Task::Goal { goal: start.tip }, None)
        .unwrap_err();
    assert!(matches!(e, PlanError::InfeasibleStart { .. }), "{e}");
    // The same configuration on the fully actuated arm is a feasible start.
    let full = SoftArm::default_robot();
    let ok = StartState::new(&full, &[0.3, 0.0, 0.2, 0.0, 0.1, 0.0], &[0.0; 6]).unwrap();
    assert!(ok.violations(&full).is_empty());
}
