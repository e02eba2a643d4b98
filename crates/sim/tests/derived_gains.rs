//! Joint gains that follow the robot: the rule reproduces the tuned gains of the default arm
//! exactly, sizes itself to any robot, and a simulation with no gains given uses it.

mod common;

use std::sync::Arc;

use softplan_model::{RobotDescription, RobotModel, SoftArm};
use softplan_sim::{
    JointPidSettings, Reference, ReferenceTrajectory, Simulation, SimulationSettings,
    derive_joint_gains,
};

#[test]
fn the_rule_reproduces_the_tuned_gains_of_the_default_arm() {
    let arm = SoftArm::default_robot();
    let (q0, _) = common::paper_line_configurations(&arm);
    let g = derive_joint_gains(&arm, &q0).unwrap();
    // The step-response-tuned table of docs/simulation.md §3.2.
    assert_eq!(g.kp, [136.0, 136.0, 13.5, 13.5, 108.0, 108.0]);
    assert_eq!(g.ki, [272.0, 272.0, 27.0, 27.0, 54.0, 54.0]);
    assert_eq!(g.kd, [54.4, 54.4, 5.4, 5.4, 43.2, 43.2]);
    // ... and at rest straight up, too (the regimes have margin).
    let straight = derive_joint_gains(&arm, &[0.0; 6]).unwrap();
    assert_eq!(straight.kp, g.kp);
    // Given gains are kept, missing ones derived.
    let partial = JointPidSettings {
        kp: vec![1.0],
        ..JointPidSettings::default()
    }
    .resolved(&arm, &q0)
    .unwrap();
    assert_eq!(partial.kp, [1.0]);
    assert_eq!(partial.kd, g.kd);
}

/// The default arm cut after its second joint (4 coordinates).
fn four_dof() -> SoftArm {
    let mut d: RobotDescription = SoftArm::default_robot().description().clone();
    // joint0, link0, joint1, (link1, joint2 dropped)
    d.segments.truncate(3);
    d.name = "bellows_arm_2joints".into();
    SoftArm::from_description(d, "<4-dof test arm>").unwrap()
}

#[test]
fn a_four_dof_arm_simulates_with_no_settings_beyond_the_defaults() {
    let arm = four_dof();
    assert_eq!(arm.nq(), 4);
    let g = derive_joint_gains(&arm, &[0.0; 4]).unwrap();
    assert_eq!(g.kp.len(), 4);
    assert!(g.kp.iter().all(|&k| k > 0.0));
    let q0 = [0.0; 4];
    let q1 = [0.1, -0.1, 0.15, 0.05];
    let reference = Reference::Trajectory(ReferenceTrajectory::minimum_jerk(&q0, &q1, 1.5, 0.05));
    let settings = SimulationSettings {
        settle_time_s: 1.0,
        ..SimulationSettings::default()
    };
    let sim = Simulation::new(Arc::new(arm), &reference, &settings).unwrap();
    // The resolved gains are what the run reports.
    assert_eq!(sim.settings().controller.joint.kp, g.kp);
    let result = sim.run().unwrap();
    let overall = &result.statistics.overall;
    assert!(
        overall.median.total < 0.01 && overall.max.total < 0.05,
        "median {} m, max {} m",
        overall.median.total,
        overall.max.total
    );
}
