//! Test fixtures of the paper's line experiment: its start and goal are the planner preset's
//! (`softplan_planner::preset("paper-line")`, the one place they are written), solved by IK,
//! and a smooth stand-in for the planned line between them. Shared by the integration tests
//! (`mod common;`), the benches and the tools (`#[path]`).
#![allow(dead_code)]

use softplan_model::{IkSettings, RobotModel, inverse_kinematics};
use softplan_planner::{StartSpec, TaskSpec};
use softplan_sim::ReferenceTrajectory;

/// The paper's start point `c_0` and goal `c_e` of the line experiment \[m\], from the preset.
pub fn paper_line_points() -> ([f64; 3], [f64; 3]) {
    let tf = softplan_planner::preset("paper-line").expect("the paper-line preset");
    let start = match tf.start {
        StartSpec {
            position: Some(p), ..
        } => p,
        _ => panic!("paper-line starts at a tip position"),
    };
    let goal = match tf.task {
        TaskSpec::Goal { goal } => goal,
        _ => panic!("paper-line has one goal"),
    };
    (start, goal)
}

/// Joint configurations of the paper's line: inverse kinematics of its start and goal within
/// the limits (the goal seeded with the start's mirror image, model-spec §4.3). Panics when the
/// robot cannot reach them (a fixture, not library code).
pub fn paper_line_configurations(model: &dyn RobotModel) -> (Vec<f64>, Vec<f64>) {
    let (start, goal) = paper_line_points();
    let mut data = model.create_data();
    let s = IkSettings::default();
    let a = inverse_kinematics(model, &mut data, start, None, &s).unwrap();
    // Mirror u <-> v per joint as the goal's seed.
    let mirror: Vec<f64> = (0..a.q.len()).map(|i| a.q[i ^ 1]).collect();
    let b = inverse_kinematics(model, &mut data, goal, Some(&mirror), &s).unwrap();
    assert!(
        a.converged && b.converged,
        "the paper's points are reachable"
    );
    (a.q, b.q)
}

/// A smooth joint-space stand-in for the paper's planned line: a minimum-jerk blend between the
/// IK configurations of its start and goal over `duration` \[s\] (the paper's plan took 4.3 s),
/// sampled every `dt` \[s\], with the model's pressures filled in.
pub fn paper_line_reference(model: &dyn RobotModel, duration: f64, dt: f64) -> ReferenceTrajectory {
    let (a, b) = paper_line_configurations(model);
    ReferenceTrajectory::minimum_jerk(&a, &b, duration, dt)
        .with_model_pressures(model)
        .unwrap()
}
