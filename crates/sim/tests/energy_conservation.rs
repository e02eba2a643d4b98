//! An undamped plant with zero input conserves the arm's energy (kinetic + gravitational +
//! spring, computed from the model's mass matrix and frame poses, independently of the
//! integrator) over 10 s.

mod common;

use softplan_sim::{IntegratorMethod, IntegratorSettings, PlantState, ValveSettings};

fn drift(integrator: IntegratorSettings) -> (f64, f64) {
    let arm = common::arm_with_damping(0.0);
    let plant = common::plant(arm, &ValveSettings::Lag, integrator);
    let mut pd = plant.create_data();
    let zero = vec![0.0; 12];
    let mut state = PlantState {
        q: vec![0.4, -0.3, 0.6, 0.2, -0.5, 0.4],
        qd: vec![0.0; 6],
        p: zero.clone(),
    };
    let e0 = plant.energy(&mut pd, &state).unwrap();
    let dt = 1e-3;
    let mut worst: f64 = 0.0;
    let mut max_kinetic: f64 = 0.0;
    for k in 0..10_000 {
        plant
            .step(&mut pd, &mut state, &zero, k as f64 * dt, dt)
            .unwrap();
        if k % 10 == 9 {
            let e = plant.energy(&mut pd, &state).unwrap();
            worst = worst.max((e.total() - e0.total()).abs());
            max_kinetic = max_kinetic.max(e.kinetic);
        }
    }
    (worst, max_kinetic)
}

#[test]
fn rk4_conserves_energy_over_ten_seconds() {
    let (worst, max_kinetic) = drift(IntegratorSettings::default());
    // The motion is substantial...
    assert!(max_kinetic > 1.0, "max kinetic energy {max_kinetic} J");
    // ... and the energy error stays below 1e-4 of it (RK4 at 1 ms).
    assert!(
        worst < 1e-4 * max_kinetic,
        "energy drift {worst:e} J vs max kinetic {max_kinetic} J"
    );
}

#[test]
fn semi_implicit_euler_energy_error_is_first_order() {
    // Semi-implicit Euler in velocity coordinates with a configuration-dependent mass matrix is
    // not symplectic: undamped, it gains energy at O(h). Check the order (a consistency test of
    // the scheme): halving the step halves the error.
    let err = |substeps| {
        drift(IntegratorSettings {
            method: IntegratorMethod::SemiImplicitEuler,
            substeps,
            mass_matrix_interval: 1,
        })
        .0
    };
    let (e2, e4) = (err(2), err(4));
    let ratio = e2 / e4;
    assert!(
        (1.6..2.8).contains(&ratio),
        "error ratio {ratio} ({e2} J / {e4} J)"
    );
}
