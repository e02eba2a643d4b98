//! Across crates: a plan from `softplan-planner` goes through its JSON schema into
//! `softplan-sim`, is executed in the nominal and a perturbed plant, and is tracked.

use softplan_model::SoftArm;
use softplan_planner::{CheckSettings, Planner, Trajectory, preset};
use softplan_sim::{PlantSettings, Reference, ReferenceTrajectory, Simulation, SimulationSettings};

fn short_line_plan(arm: &SoftArm) -> Trajectory {
    let mut file = preset("paper-line").unwrap();
    file.planner.max_steps = 15;
    let (start, task, settings) = file.resolve(arm).unwrap();
    let plan = Planner::new(arm, settings)
        .unwrap()
        .plan(&start, &task, None)
        .unwrap();
    plan.trajectory
}

#[test]
fn planner_json_is_the_simulators_reference_and_is_tracked() {
    let arm = SoftArm::default_robot();
    let traj = short_line_plan(&arm);
    assert!(
        traj.check(&arm, &CheckSettings::default())
            .unwrap()
            .feasible
    );

    // The planner's file format is what the simulator reads (extra keys such as `summary` ignored).
    let json = traj.to_json().unwrap();
    let reference = ReferenceTrajectory::from_json_str(&json, "trajectory.json").unwrap();
    assert_eq!(reference.t, traj.t);
    assert_eq!(reference.q, traj.q);
    assert_eq!(reference.qd, traj.qd);
    assert_eq!(reference.pressures.as_ref(), Some(&traj.pressures));
    assert_eq!(reference.p_dot.as_ref(), Some(&traj.p_dot));

    let reference = Reference::Trajectory(reference);
    let nominal = Simulation::new(
        std::sync::Arc::new(arm.clone()),
        &reference,
        &SimulationSettings::default(),
    )
    .unwrap()
    .run()
    .unwrap();
    let span = nominal.statistics.reference_span.as_ref().unwrap();
    // The nominal plant is the planning model: a feasible plan is tracked to millimetres.
    assert!(span.median.total < 0.01, "median {} m", span.median.total);
    assert!(nominal.perturbations.is_empty());

    // A perturbed plant: errors grow but stay bounded, and every perturbation is recorded.
    let hw = SimulationSettings {
        plant: PlantSettings::hardware_like(),
        ..SimulationSettings::default()
    };
    let perturbed = Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &hw)
        .unwrap()
        .run()
        .unwrap();
    let hspan = perturbed.statistics.reference_span.as_ref().unwrap();
    assert!(!perturbed.perturbations.is_empty());
    assert!(hspan.median.total < 0.05, "median {} m", hspan.median.total);
    assert!(hspan.median.total > span.median.total);
}

#[test]
fn the_simulators_start_is_the_plans_start_at_rest() {
    let arm = SoftArm::default_robot();
    let traj = short_line_plan(&arm);
    let reference = Reference::Trajectory(
        ReferenceTrajectory::from_json_str(&traj.to_json().unwrap(), "t.json").unwrap(),
    );
    let sim = Simulation::new(
        std::sync::Arc::new(arm.clone()),
        &reference,
        &SimulationSettings::default(),
    )
    .unwrap();
    assert_eq!(sim.start(), traj.q[0].as_slice());
    // The plan starts at rest at pressures that hold the start, so the plant does not move
    // before the reference does.
    let state = sim.initial_state();
    assert!(state.qd.iter().all(|&v| v == 0.0));
    for (p, planned) in state.p.iter().zip(&traj.pressures[0]) {
        assert!((p - planned).abs() < 1.0, "{p} vs {planned} Pa");
    }
}
