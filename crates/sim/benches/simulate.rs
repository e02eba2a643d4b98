//! Benchmarks: the model's forward dynamics (the plant's inner cost), one 1 ms plant step, and one
//! simulated second of the closed loop (joint PID 200 Hz, pressure loop and plant 1 kHz) for each
//! valve model and integrator preset. Simulated seconds per wall second (the real-time factor) =
//! 1 s / the time of a `simulated_second` iteration; ratios against `rk4` in the same run are in
//! docs/benchmarks.md.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use softplan_model::{RobotModel, SoftArm, algorithms};
use softplan_sim::{
    IntegratorSettings, Plant, Reference, ReferenceTrajectory, Simulation, SimulationSettings,
    ValveSettings,
};

fn model_costs(c: &mut Criterion) {
    let arm = SoftArm::default_robot();
    let mut d = arm.create_data();
    let q = [0.3, -0.4, 0.4, 0.1, 0.1, 0.05];
    let qd = [0.1; 6];
    let tau = [10.0; 6];
    let mut g = c.benchmark_group("model");
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            algorithms::forward_dynamics(&arm, &mut d, black_box(&q), &qd, &tau)
                .map(|a| a[0])
                .unwrap_or(0.0)
        })
    });
    g.bench_function("bias", |b| {
        b.iter(|| {
            algorithms::bias(&arm, &mut d, black_box(&q), &qd)
                .map(|a| a[0])
                .unwrap_or(0.0)
        })
    });
    g.bench_function("energy_at_last_configuration", |b| {
        // The energy guard's sweep after the step's bias pass (kinematics already at q).
        let _ = algorithms::bias(&arm, &mut d, &q, &qd);
        b.iter(|| {
            algorithms::energy_at_last_configuration(&arm, &d, black_box(&qd))
                .map(|e| e.total())
                .unwrap_or(0.0)
        })
    });
    g.bench_function("mass_matrix", |b| {
        b.iter(|| {
            algorithms::mass_matrix(&arm, &mut d, black_box(&q))
                .map(|m| m[(0, 0)])
                .unwrap_or(0.0)
        })
    });
    g.finish();
}

/// Valve model x integrator preset: the unguarded `imex`, the default `imex-guarded`, the former
/// default `rk4` (the baseline of the ratios in docs/benchmarks.md), the `rk4-fine` reference and
/// `fast`.
fn presets() -> [(&'static str, &'static str); 10] {
    [
        ("lag", "imex"),
        ("lag", "imex-guarded"),
        ("lag", "rk4"),
        ("lag", "rk4-fine"),
        ("lag", "fast"),
        ("orifice", "imex"),
        ("orifice", "imex-guarded"),
        ("orifice", "rk4"),
        ("orifice", "rk4-fine"),
        ("orifice", "fast"),
    ]
}

fn plant_step(c: &mut Criterion) {
    let arm = SoftArm::default_robot();
    let mut g = c.benchmark_group("plant_step_1ms");
    for (valve, integrator) in presets() {
        let v = ValveSettings::preset(valve).unwrap_or_default();
        let Ok(pressure) = v.build(&arm, 0.0) else {
            continue;
        };
        let integ = IntegratorSettings::preset(integrator).unwrap_or_default();
        let Ok(plant) = Plant::new(Arc::new(arm.clone()), pressure, integ) else {
            continue;
        };
        let mut pd = plant.create_data();
        let Ok(mut state) = plant.rest_state(&mut pd, &[0.3, -0.4, 0.4, 0.1, 0.1, 0.05]) else {
            continue;
        };
        let command: Vec<f64> = match plant.pressure_dynamics().command_kind() {
            softplan_sim::CommandKind::PressureCommand => state.p.clone(),
            softplan_sim::CommandKind::PwmDuty => vec![0.05; 12],
        };
        let start = state.clone();
        let mut k = 0u64;
        g.bench_function(format!("{valve}/{integrator}"), |b| {
            b.iter(|| {
                if k.is_multiple_of(1000) {
                    state = start.clone();
                }
                let t = (k % 1000) as f64 * 1e-3;
                k += 1;
                let _ = plant.step(&mut pd, &mut state, black_box(&command), t, 1e-3);
                state.q[0]
            })
        });
    }
    g.finish();
}

fn simulated_second(c: &mut Criterion) {
    let arm = SoftArm::default_robot();
    let q0 = [0.37, -0.48, 0.40, -0.01, 0.10, 0.01];
    let q1 = [0.10, -0.20, 0.30, 0.10, 0.05, 0.05];
    let reference = Reference::Trajectory(ReferenceTrajectory::minimum_jerk(&q0, &q1, 1.0, 0.1));
    let mut g = c.benchmark_group("simulated_second");
    g.sample_size(20);
    for (valve, integrator) in presets() {
        let s = SimulationSettings {
            valve: ValveSettings::preset(valve).unwrap_or_default(),
            integrator: IntegratorSettings::preset(integrator).unwrap_or_default(),
            settle_time_s: 0.0,
            ..SimulationSettings::default()
        };
        let Ok(sim) = Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &s) else {
            continue;
        };
        g.bench_function(format!("{valve}/{integrator}"), |b| {
            b.iter(|| sim.run().map(|r| r.statistics.final_error).unwrap_or(0.0))
        });
    }
    g.finish();
}

criterion_group!(benches, model_costs, plant_step, simulated_second);
criterion_main!(benches);
