//! Trajectory inputs (bags included) and exports: a plan exported as a bag reads back as the same
//! joint trajectory; a simulation exports to NPZ and a bag but has no JointTrajectory; a plan is
//! exported only with its own robot.

use std::path::Path;

use softplan_experiment::{
    ExportFormat, ExportOptions, ExportSource, InputFormat, export, read_export_input,
    read_trajectory,
};
use softplan_model::{RobotModel, SoftArm};
use softplan_planner::{Planner, Trajectory};

fn short_plan(arm: &SoftArm) -> Trajectory {
    let mut tf = softplan_planner::preset("paper-line").unwrap();
    tf.planner.max_steps = 4;
    let (start, task, settings) = tf.resolve(arm).unwrap();
    Planner::new(arm, settings)
        .unwrap()
        .plan(&start, &task, None)
        .unwrap()
        .trajectory
}

#[test]
fn a_plan_exported_as_a_bag_reads_back_with_its_rate_limit() {
    let arm = SoftArm::default_robot();
    let plan = short_plan(&arm);
    let d = tempfile::tempdir().unwrap();
    let json = d.path().join("trajectory.json");
    std::fs::write(&json, plan.to_json().unwrap()).unwrap();
    let input = read_export_input(d.path()).unwrap();
    assert!(matches!(input.source, ExportSource::Plan(_)));
    let bag = d.path().join("rosbag");
    let options = ExportOptions {
        source: json.display().to_string(),
        ..ExportOptions::default()
    };
    let done = export(
        &input.source,
        ExportFormat::Rosbag,
        &bag,
        &options,
        Some(&arm),
    )
    .unwrap();
    assert!(
        done.description.starts_with("rosbag2 bag"),
        "{}",
        done.description
    );
    let back = read_trajectory(&bag, None, None, &arm).unwrap();
    assert_eq!(back.format, InputFormat::Rosbag);
    assert_eq!(back.rate_limit, plan.summary.as_ref().map(|s| s.rate_limit));
    assert_eq!(back.trajectory.t.len(), plan.t.len());
    for (a, b) in back.trajectory.q.iter().zip(&plan.q) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-12, "{x} vs {y}");
        }
    }
    // The planner's own readers through the same entry point.
    let again = read_trajectory(&json, None, None, &arm).unwrap();
    assert_eq!((again.format, again.rate_limit), (InputFormat::Plan, None));
    let e = read_trajectory(&json, None, Some("/joint_trajectory"), &arm).unwrap_err();
    assert!(e.to_string().contains("rosbag2"), "{e}");
    assert_eq!(
        "rosbag".parse::<InputFormat>().unwrap(),
        InputFormat::Rosbag
    );
    assert!("bag".parse::<InputFormat>().is_err());
}

#[test]
fn a_plan_is_exported_only_with_its_robot_and_a_simulation_has_no_joint_trajectory() {
    let arm = SoftArm::default_robot();
    let plan = short_plan(&arm);
    let d = tempfile::tempdir().unwrap();
    let source = ExportSource::Plan(Box::new(plan.clone()));
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/tri_chamber_arm.toml");
    let other = softplan_model::load_robot(&root, None).unwrap();
    let out = d.path().join("t.yaml");
    let e = export(
        &source,
        ExportFormat::Yaml,
        &out,
        &ExportOptions::default(),
        Some(other.as_ref()),
    )
    .unwrap_err();
    assert!(e.to_string().contains("was planned for robot"), "{e}");
    assert!(
        export(
            &source,
            ExportFormat::Yaml,
            &out,
            &ExportOptions::default(),
            None
        )
        .is_err()
    );
    let done = export(
        &source,
        ExportFormat::GoalYaml,
        &out,
        &ExportOptions::default(),
        Some(&arm),
    )
    .unwrap();
    assert!(
        std::fs::read_to_string(&done.path)
            .unwrap()
            .contains("trajectory:")
    );

    let reference = softplan_experiment::reference(&plan);
    let settings = softplan_sim::SimulationSettings {
        settle_time_s: 0.1,
        ..Default::default()
    };
    let model: std::sync::Arc<dyn RobotModel> = std::sync::Arc::new(arm);
    let r = softplan_sim::Simulation::new(model, &reference, &settings)
        .unwrap()
        .run()
        .unwrap();
    let sim = ExportSource::Simulation(Box::new(r));
    assert_eq!(ExportFormat::Npz.default_name(&sim), "simulation.npz");
    let npz = d.path().join("s.npz");
    let done = export(
        &sim,
        ExportFormat::Npz,
        &npz,
        &ExportOptions::default(),
        None,
    )
    .unwrap();
    assert_eq!(
        done.description.split(',').nth(1).map(str::trim),
        Some("11 arrays)")
    );
    assert!(std::fs::metadata(&npz).unwrap().len() > 1000);
    let e = export(
        &sim,
        ExportFormat::Yaml,
        &out,
        &ExportOptions::default(),
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("no planned JointTrajectory"), "{e}");
    let e = export(
        &sim,
        ExportFormat::Npz,
        &npz,
        &ExportOptions {
            rate_hz: Some(100.0),
            ..ExportOptions::default()
        },
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("rate_hz"), "{e}");
    assert_eq!(
        "goal-yaml".parse::<ExportFormat>().unwrap(),
        ExportFormat::GoalYaml
    );
}
