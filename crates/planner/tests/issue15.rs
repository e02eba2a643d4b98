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
