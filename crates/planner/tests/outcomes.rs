//! Outcomes other than `reached`: an unreachable goal stalls with its closest approach, an
//! infeasible start is refused with a clear error, the observer can stop a plan, and the step
//! limit ends it.

use softplan_model::{IkSettings, RobotModel, SoftArm, inverse_kinematics};
use softplan_optim::Control;
use softplan_planner::{
    BoundKind, PlanError, PlanOutcome, Planner, StartSpec, StartState, StepRecord, Task, preset,
};

#[test]
fn an_unreachable_goal_stalls_with_the_closest_approach() {
    let robot = SoftArm::default_robot();
    // Low behind the base: inside the reach sphere, not reachable by the tip.
    let goal = [0.3, -0.3, 0.0];
    let mut data = robot.create_data();
    let ik = inverse_kinematics(&robot, &mut data, goal, None, &IkSettings::default()).unwrap();
    assert!(
        ik.residual > 0.05,
        "the test goal must be unreachable ({})",
        ik.residual
    );
    let mut file = preset("paper-line").unwrap();
    file.planner.stall_window = 10;
    let (start, _, settings) = file.resolve(&robot).unwrap();
    let plan = Planner::new(&robot, settings)
        .unwrap()
        .plan(&start, &Task::Goal { goal }, None)
        .unwrap();
    match plan.outcome {
        PlanOutcome::Stalled {
            closest_distance_m,
            closest_step,
            closest_tip,
        } => {
            assert!(closest_distance_m > 0.04);
            assert!(closest_step > 0);
            let d = ((closest_tip[0] - goal[0]).powi(2)
                + (closest_tip[1] - goal[1]).powi(2)
                + (closest_tip[2] - goal[2]).powi(2))
            .sqrt();
            assert!((d - closest_distance_m).abs() < 1e-12);
            assert!((plan.summary().closest_distance_m - closest_distance_m).abs() < 1e-12);
        }
        other => panic!("expected stalled, got {other:?}"),
    }
    assert!(
        plan.trajectory.len() > 1,
        "the trajectory so far is returned"
    );
}

#[test]
fn an_infeasible_start_is_refused_with_a_clear_error() {
    let robot = SoftArm::default_robot();
    // Bent hard at every joint: holding it needs more than p_max.
    let q = vec![0.87, 0.87, 1.55, 1.55, 1.55, 1.55];
    let spec = StartSpec {
        q: Some(q.clone()),
        ..StartSpec::default()
    };
    let err = spec.resolve(&robot, 0.01).unwrap_err();
    let msg = err.to_string();
    match &err {
        PlanError::InfeasibleStart { violations } => {
            assert!(!violations.is_empty());
            assert!(
                violations
                    .iter()
                    .any(|v| matches!(v.kind, BoundKind::PressureMax | BoundKind::PressureMin))
            );
            assert!(violations.iter().all(|v| v.amount > 0.0));
        }
        other => panic!("expected InfeasibleStart, got {other:?}"),
    }
    assert!(
        msg.contains("infeasible start") && msg.contains("Pa"),
        "{msg}"
    );
    // The planner refuses the same state with the same error (one representation).
    let state = StartState::at_rest(&robot, &q).unwrap();
    let refused = Planner::new(&robot, preset("paper-line").unwrap().planner)
        .unwrap()
        .plan(
            &state,
            &Task::Goal {
                goal: [-0.075, 0.769, 0.541],
            },
            None,
        );
    match refused {
        Err(PlanError::InfeasibleStart { violations }) => assert!(!violations.is_empty()),
        other => panic!("expected InfeasibleStart, got {other:?}"),
    }
    // A Cartesian start that no configuration found holds statically (straight above the base:
    // the arm must fold back on itself).
    let cart = StartSpec {
        position: Some([0.0, 0.0, 0.3]),
        ..StartSpec::default()
    };
    match cart.resolve(&robot, 0.01) {
        Err(PlanError::NoStaticConfiguration {
            margin_pa: Some(m), ..
        }) => assert!(m < 0.0),
        other => panic!("expected a refused start, got {other:?}"),
    }
    // The paper circle's lowest point, whose plain IK answer needs 50 kPa below p_min, holds.
    let low = StartSpec {
        position: Some([-0.288, -0.012, 0.288]),
        ..StartSpec::default()
    };
    assert!(low.resolve(&robot, 0.01).is_ok());
}

#[test]
fn the_observer_can_stop_and_the_step_limit_ends_a_plan() {
    let robot = SoftArm::default_robot();
    let file = preset("paper-line").unwrap();
    let (start, task, mut settings) = file.resolve(&robot).unwrap();
    let planner = Planner::new(&robot, settings.clone()).unwrap();
    let mut seen = 0;
    let mut stop_after_3 = |r: &StepRecord<'_>| {
        seen = r.step;
        if r.step == 3 {
            Control::Stop
        } else {
            Control::Continue
        }
    };
    let plan = planner
        .plan(&start, &task, Some(&mut stop_after_3))
        .unwrap();
    assert_eq!(plan.outcome, PlanOutcome::Stopped { step: 3 });
    assert_eq!(seen, 3);
    assert_eq!(plan.trajectory.len(), 4);
    settings.max_duration_s = 0.5;
    let plan = Planner::new(&robot, settings)
        .unwrap()
        .plan(&start, &task, None)
        .unwrap();
    assert_eq!(plan.outcome, PlanOutcome::StepLimit { steps: 5 });
    assert_eq!(plan.summary().steps, 5);
}
