//! The acceptance scenario: a smooth joint-space reference between the IK configurations
//! of the paper's start and goal (a stand-in for the planned `paper-line` trajectory) runs in both
//! plant modes and with both valve models, and produces the statistics; the feedforward beats the
//! paper's PID-only cascade.

mod common;

use softplan_model::{SoftArm, algorithms};
use softplan_sim::{
    ControllerSettings, PlantSettings, Reference, Simulation, SimulationSettings, ValveSettings,
};

#[test]
fn the_paper_points_are_mirror_images_in_joint_space() {
    let arm = SoftArm::default_robot();
    let (a, b) = common::paper_line_configurations(&arm);
    for i in 0..6 {
        assert!((a[i] - b[i ^ 1]).abs() < 1e-6, "{a:?} {b:?}");
    }
    let mut d = softplan_model::RobotModel::create_data(&arm);
    let ta = algorithms::forward_kinematics(&arm, &mut d, &a)
        .unwrap()
        .position;
    let tb = algorithms::forward_kinematics(&arm, &mut d, &b)
        .unwrap()
        .position;
    let (start, goal) = common::paper_line_points();
    for k in 0..3 {
        assert!((ta[k] - start[k]).abs() < 1e-6);
        assert!((tb[k] - goal[k]).abs() < 1e-6);
    }
}

#[test]
fn paper_line_runs_in_every_plant_and_valve_combination() {
    let arm = SoftArm::default_robot();
    let reference = Reference::Trajectory(common::paper_line_reference(&arm, 4.3, 0.1));
    for valve in ["lag", "orifice"] {
        for plant in ["nominal", "hardware-like"] {
            let mut medians = Vec::new();
            for controller in ["paper-pid", "default"] {
                let settings = SimulationSettings {
                    valve: ValveSettings::preset(valve).unwrap(),
                    plant: PlantSettings::preset(plant).unwrap(),
                    controller: ControllerSettings::preset(controller).unwrap(),
                    ..SimulationSettings::default()
                };
                let res = Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &settings)
                    .unwrap()
                    .run()
                    .unwrap();
                assert!(res.first_non_finite().is_none());
                let span = res.statistics.reference_span.clone().unwrap();
                // The arm ends near the goal.
                assert!(
                    res.statistics.final_error < 0.03,
                    "{valve}/{plant}/{controller}: final error {}",
                    res.statistics.final_error
                );
                assert!(
                    span.max.total < 0.2,
                    "{valve}/{plant}/{controller}: {span:?}"
                );
                assert_eq!(res.perturbations.is_empty(), plant == "nominal");
                medians.push(span.median.total);
            }
            assert!(
                medians[1] < 0.5 * medians[0],
                "{valve}/{plant}: feedforward median {} vs PID only {}",
                medians[1],
                medians[0]
            );
        }
    }
}
