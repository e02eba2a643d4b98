//! The hardware-like plant is seeded: the same seed gives a bit-identical run (parameters,
//! noise, time series, statistics); another seed gives another plant; every perturbation is
//! recorded in the result.

use softplan_model::SoftArm;
use softplan_sim::{
    PlantSettings, Reference, ReferenceTrajectory, Simulation, SimulationSettings, ValveSettings,
};

fn run(seed: u64, valve: &str) -> softplan_sim::SimulationResult {
    let arm = SoftArm::default_robot();
    let q0 = [0.3, -0.3, 0.2, 0.0, 0.1, 0.0];
    let q1 = [0.1, -0.1, 0.4, 0.1, 0.2, -0.1];
    let reference = Reference::Trajectory(ReferenceTrajectory::minimum_jerk(&q0, &q1, 1.5, 0.05));
    let settings = SimulationSettings {
        plant: PlantSettings {
            seed,
            ..PlantSettings::hardware_like()
        },
        valve: ValveSettings::preset(valve).unwrap(),
        settle_time_s: 0.5,
        ..SimulationSettings::default()
    };
    Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &settings)
        .unwrap()
        .run()
        .unwrap()
}

fn bits(v: impl Iterator<Item = f64>) -> Vec<u64> {
    v.map(f64::to_bits).collect()
}

fn assert_bit_identical(a: &softplan_sim::SimulationResult, b: &softplan_sim::SimulationResult) {
    let (sa, sb) = (&a.series, &b.series);
    assert_eq!(bits(sa.t.iter().copied()), bits(sb.t.iter().copied()));
    for (x, y) in [
        (&sa.q, &sb.q),
        (&sa.qd, &sb.qd),
        (&sa.pressures, &sb.pressures),
        (&sa.reference_pressures, &sb.reference_pressures),
        (&sa.valve_commands, &sb.valve_commands),
        (&sa.tip, &sb.tip),
    ] {
        assert_eq!(
            bits(x.iter().flatten().copied()),
            bits(y.iter().flatten().copied())
        );
    }
    assert_eq!(a.perturbations, b.perturbations);
    assert_eq!(a.statistics, b.statistics);
}

#[test]
fn same_seed_is_bit_identical_with_the_lag() {
    assert_bit_identical(&run(7, "lag"), &run(7, "lag"));
}

#[test]
fn same_seed_is_bit_identical_with_valves() {
    assert_bit_identical(&run(7, "orifice"), &run(7, "orifice"));
}

#[test]
fn another_seed_is_another_plant_and_every_draw_is_recorded() {
    let (a, b) = (run(7, "lag"), run(8, "lag"));
    assert_ne!(a.perturbations, b.perturbations);
    assert_ne!(a.series.q, b.series.q);
    // 5 masses, 6 stiffnesses, 6 dampings, 12 gains, 12 time constants.
    assert_eq!(a.perturbations.len(), 41);
    for p in &a.perturbations {
        assert!((p.actual / p.nominal - p.factor).abs() < 1e-12, "{p:?}");
    }
    assert!(
        a.perturbations
            .iter()
            .any(|p| p.parameter == "segment[0].stiffness[1]")
    );
    assert!(
        a.perturbations
            .iter()
            .any(|p| p.parameter.ends_with("chamber[3].tau_p"))
    );
    // The noise and deadband are recorded with the settings.
    assert_eq!(
        a.settings.plant.joint_noise,
        PlantSettings::hardware_like().joint_noise
    );
}
