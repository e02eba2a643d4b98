//! An undamped plant with zero input conserves the arm's energy (kinetic + gravitational +
//! spring, computed from the model's mass matrix and frame poses, independently of the
//! integrator) over 10 s; over a 60 s swing, the default `imex-guarded`, `rk4` and `imex-euler` never gain energy and the
//! unguarded `imex` (Verlet) keeps its bounded `O(h^2)` oscillation without drift. With
//! `--nocapture` it prints each swing's figures (quoted in docs/simulation.md).
#![allow(clippy::print_stdout)]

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
    let (worst, max_kinetic) = drift(IntegratorSettings::rk4());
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

/// Energy over a 60 s undamped, unactuated swing (valves at zero command, chambers at zero gauge
/// pressure), checked after every 1 ms step: (initial, largest value - initial, final) \[J\].
fn swing_60s(integrator: IntegratorSettings) -> (f64, f64, f64) {
    let arm = common::arm_with_damping(0.0);
    let plant = common::plant(arm, &ValveSettings::Lag, integrator);
    let mut pd = plant.create_data();
    let zero = vec![0.0; 12];
    let mut state = PlantState {
        q: vec![0.4, -0.3, 0.6, 0.2, -0.5, 0.4],
        qd: vec![0.0; 6],
        p: zero.clone(),
    };
    let e0 = plant.energy(&mut pd, &state).unwrap().total();
    let mut gain = f64::NEG_INFINITY;
    let mut e = e0;
    for k in 0..60_000 {
        plant
            .step(&mut pd, &mut state, &zero, k as f64 * 1e-3, 1e-3)
            .unwrap();
        e = plant.energy(&mut pd, &state).unwrap().total();
        gain = gain.max(e - e0);
    }
    assert!(state.p.iter().all(|&p| p == 0.0));
    (e0, gain, e)
}

#[test]
fn the_default_integrator_is_the_dissipative_one() {
    // The 60 s swing below proves `imex-guarded` never gains energy; the default is that preset.
    assert_eq!(
        IntegratorSettings::default(),
        IntegratorSettings::preset("imex-guarded").unwrap()
    );
}

#[test]
fn imex_guarded_imex_euler_and_rk4_never_gain_energy_in_a_60_s_undamped_swing() {
    let mut cases: Vec<(String, IntegratorSettings)> = ["imex-guarded", "imex-euler", "rk4"]
        .iter()
        .map(|p| (p.to_string(), IntegratorSettings::preset(p).unwrap()))
        .collect();
    // The guard's energy is exact whatever the mass-matrix schedule of the kick.
    for interval in [1, 3] {
        cases.push((
            format!("imex-guarded, mass matrix every {interval} steps"),
            IntegratorSettings {
                mass_matrix_interval: interval,
                ..IntegratorSettings::default()
            },
        ));
    }
    for (name, settings) in cases {
        let (e0, gain, end) = swing_60s(settings);
        println!("{name}: 60 s swing from {e0:.4} J, largest gain {gain:.3e} J, end {end:.4} J");
        assert!(e0 > 10.0, "{e0}");
        assert!(gain <= 1e-9 * e0.abs(), "{name}: gain {gain:e} J of {e0} J");
        assert!(end < e0, "{name}");
    }
}

#[test]
fn imex_energy_error_is_bounded_over_a_60_s_undamped_swing() {
    // Verlet-IMEX is second order but not strictly dissipative: the energy oscillates about its
    // start (at most 3.0e-4 of it above, at 1 ms, on this chaotic swing) and does not drift
    // upwards (it ends 8 % lower).
    let (e0, gain, end) = swing_60s(IntegratorSettings::preset("imex").unwrap());
    println!("imex: 60 s swing from {e0:.4} J, largest gain {gain:.3e} J, end {end:.4} J");
    assert!(gain < 5e-4 * e0, "gain {gain:e} J of {e0} J");
    assert!(end < e0, "final {end} J, initial {e0} J");
}
