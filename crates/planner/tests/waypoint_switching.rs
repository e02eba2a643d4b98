//! The way-point switching rule: a way point whose optimum the future-way-point term holds
//! outside the switching tolerance is still passed (regression: `examples/waypoints.toml`
//! stalled 0.032 m short of way point 1 with every solver), and the summary warns about it.

use std::path::PathBuf;

use softplan_model::SoftArm;
use softplan_planner::{
    OutcomeKind, PlanWarning, Planner, TaskFile, plan_warnings, preset, switching,
};

fn waypoints_example() -> TaskFile {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/waypoints.toml"
    ));
    TaskFile::from_path(&p).unwrap()
}

#[test]
fn the_waypoints_example_passes_way_point_1_by_the_capture_rule_and_reaches_its_goal() {
    let arm = SoftArm::default_robot();
    let (start, task, settings) = waypoints_example().resolve(&arm).unwrap();
    let tol = task.switch_tolerance();
    let (w, look) = task.future();
    let offsets = switching::equilibrium_offsets(task.points(), w, look);
    // The future term holds the optimum beyond the tolerance at way point 1 (0.0327 m > 0.03 m).
    assert!(offsets[1] > tol && offsets[1] < 0.034, "{offsets:?}");

    let plan = Planner::new(&arm, settings)
        .unwrap()
        .plan(&start, &task, None)
        .unwrap();
    let s = plan.summary();
    assert_eq!(s.outcome, OutcomeKind::Reached, "{}", s.message);
    assert!(s.final_distance_m <= 0.01);
    // Every way point was the target in turn, in order.
    let targets: Vec<usize> = s.per_step.iter().map(|r| r.target).collect();
    assert!(targets.windows(2).all(|w| w[1] == w[0] || w[1] == w[0] + 1));
    assert_eq!(*targets.last().unwrap(), task.points().len() - 1);
    // Way point 1 was left from outside the tolerance (what the old rule never did) and inside
    // the capture radius: the step after the last one aiming at it switched.
    let last_on_1 = s.per_step.iter().rposition(|r| r.target == 1).unwrap();
    let leaving = &plan.trajectory.tip[last_on_1 + 1];
    let d = dist(leaving, &task.points()[1]);
    assert!(
        d > tol && d <= tol + offsets[1],
        "left way point 1 at {d} m"
    );
    // And the summary says why.
    assert!(s.warnings.iter().any(|w| matches!(
        w,
        PlanWarning::SwitchToleranceBelowFutureOffset { point: 1, .. }
    )));
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

#[test]
fn the_paper_presets_plan_without_warnings() {
    let arm = SoftArm::default_robot();
    for name in ["paper-line", "paper-circle"] {
        let (_, task, settings) = preset(name).unwrap().resolve(&arm).unwrap();
        assert_eq!(plan_warnings(&task, &settings), vec![], "{name}");
    }
}

#[test]
fn an_epsilon_below_the_stall_tolerance_is_warned_about() {
    let arm = SoftArm::default_robot();
    let (_, task, mut settings) = preset("paper-line").unwrap().resolve(&arm).unwrap();
    settings.epsilon_m = 5e-4;
    let w = plan_warnings(&task, &settings);
    assert_eq!(
        w,
        vec![PlanWarning::EpsilonBelowStallTolerance {
            epsilon_m: 5e-4,
            stall_tolerance_m: 1e-3
        }]
    );
    assert!(w[0].to_string().contains("epsilon_m = 0.0005"), "{}", w[0]);
}

/// The stall was not a backend's: the derivative-free and the argmin backends stalled on the same
/// way point before the capture rule, and reach the goal with it.
#[test]
fn the_waypoints_example_reaches_its_goal_with_the_other_backends_too() {
    let arm = SoftArm::default_robot();
    for solver in ["cobyla", "argmin-auglag-lbfgs"] {
        let mut file = waypoints_example();
        file.planner.solver = solver.to_string();
        let (start, task, settings) = file.resolve(&arm).unwrap();
        let plan = Planner::new(&arm, settings)
            .unwrap()
            .plan(&start, &task, None)
            .unwrap();
        let s = plan.summary();
        assert_eq!(s.outcome, OutcomeKind::Reached, "{solver}: {}", s.message);
    }
}
