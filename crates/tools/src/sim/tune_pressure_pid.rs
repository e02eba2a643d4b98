//! How the default pressure-PID gains were tuned: a +60 kPa common-mode step of every chamber's
//! reference from the pressures that hold `q = 0`, through the switched-PWM orifice valves
//! (default settings, nominal plant), over a grid of `(kp, ki)`; printed: the worst overshoot
//! and the worst 2 % settling time over the 12 chambers.
//!
//! `cargo run --release -p softplan-tools --bin tune_pressure_pid`
#![allow(clippy::print_stdout, missing_docs)]
use std::sync::Arc;

use softplan_model::{RobotModel, SoftArm};
use softplan_sim::*;

fn main() {
    let arm = SoftArm::default_robot();
    let act = arm.actuation().unwrap().clone();
    let valve = ValveSettings::preset("orifice").unwrap();
    let plant = Plant::new(
        Arc::new(arm.clone()),
        valve.build(&arm, 0.0).unwrap(),
        IntegratorSettings::default(),
    )
    .unwrap();
    for kp in [2.0, 4.0, 8.0, 12.0, 16.0] {
        for ki in [0.0, 1.0, 2.0, 5.0, 10.0, 20.0] {
            let mut pd = plant.create_data();
            let mut state = plant.rest_state(&mut pd, &[0.0; 6]).unwrap();
            let rise = 60e3;
            let target: Vec<f64> = state.p.iter().map(|p| p + rise).collect();
            let dt = 1e-3;
            let g = PressurePidSettings { kp, ki, kd: 0.0 };
            let mut pid = PressurePid::new(&g, &act, dt);
            let mut duty = vec![0.0; 12];
            let mut last_out = [0.0f64; 12];
            let mut peak = [f64::MIN; 12];
            for k in 0..4000 {
                let t = k as f64 * dt;
                pid.update(&target, &state.p, &mut duty);
                plant.step(&mut pd, &mut state, &duty, t, dt).unwrap();
                for i in 0..12 {
                    peak[i] = peak[i].max(state.p[i]);
                    if (state.p[i] - target[i]).abs() > 0.02 * rise {
                        last_out[i] = t + dt;
                    }
                }
            }
            let os = (0..12)
                .map(|i| (peak[i] - target[i]) / rise)
                .fold(0.0, f64::max);
            let ts = last_out.iter().copied().fold(0.0, f64::max);
            let ts_rel = (0..12)
                .map(|i| last_out[i] / act.chambers()[i].tau_p)
                .fold(0.0, f64::max);
            println!(
                "kp {kp:5} ki {ki:5}: worst overshoot {:5.1} %, worst 2 % settling {ts:.3} s ({ts_rel:.2} tau_p)",
                os * 100.0
            );
        }
    }
}
