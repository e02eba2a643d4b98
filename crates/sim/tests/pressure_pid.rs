//! The pressure PID tracks a step of reference pressures through the PWM orifice valves, never
//! faster than the valves physically allow and with the duty within `[-1, 1]`.

mod common;

use softplan_model::{RobotModel, SoftArm};
use softplan_sim::{
    IntegratorSettings, PlantState, PressurePid, PressurePidSettings, ValveSettings,
};

fn step_response(valve: &ValveSettings, rise: f64) {
    let arm = SoftArm::default_robot();
    let act = arm.actuation().unwrap().clone();
    let plant = common::plant(arm, valve, IntegratorSettings::default());
    let mut pd = plant.create_data();
    // Start at rest at q = 0 holding it (for a falling step, with every chamber `|rise|`
    // higher: a common-mode shift, which holds q = 0 as well); then a common-mode step of every
    // chamber's reference by `rise`, which leaves the torques unchanged.
    let mut state: PlantState = plant.rest_state(&mut pd, &[0.0; 6]).unwrap();
    if rise < 0.0 {
        state.p.iter_mut().for_each(|p| *p -= rise);
    }
    let target: Vec<f64> = state.p.iter().map(|p| p + rise).collect();
    for (t, c) in target.iter().zip(act.chambers()) {
        assert!(*t > c.p_min && *t < c.p_max);
    }
    let dt = 1e-3;
    let mut pid = PressurePid::new(&PressurePidSettings::default(), &act, dt);
    let mut duty = vec![0.0; 12];
    let dyn_ = plant.pressure_dynamics();
    let mut reached = [f64::NAN; 12];
    let mut peak = [f64::MIN; 12];
    let mut trough = [f64::MAX; 12];
    for k in 0..3000 {
        let t = k as f64 * dt;
        pid.update(&target, &state.p, &mut duty);
        assert!(duty.iter().all(|d| (-1.0..=1.0).contains(d)));
        // The valves' physical limits at this state: fully open fill / vent.
        let fill: Vec<f64> = (0..12)
            .map(|i| dyn_.rate(i, state.p[i], 1.0, &state.q, &state.qd))
            .collect();
        let vent: Vec<f64> = (0..12)
            .map(|i| dyn_.rate(i, state.p[i], -1.0, &state.q, &state.qd))
            .collect();
        let before = state.p.clone();
        plant.step(&mut pd, &mut state, &duty, t, dt).unwrap();
        for i in 0..12 {
            let rate = (state.p[i] - before[i]) / dt;
            // Fill rate falls with the chamber pressure, so the start-of-step rate bounds the
            // step's mean (plus a margin for the volume change of the moving arm).
            let slack = 0.02 * fill[i].abs() + 2e3;
            assert!(
                rate <= fill[i] + slack && rate >= vent[i] - slack,
                "chamber {i} at t = {t}: rate {rate} outside [{}, {}]",
                vent[i],
                fill[i]
            );
            peak[i] = peak[i].max(state.p[i]);
            trough[i] = trough[i].min(state.p[i]);
            if reached[i].is_nan() && (state.p[i] - target[i]).abs() < 0.02 * rise.abs() {
                reached[i] = t;
            }
        }
    }
    for (i, c) in act.chambers().iter().enumerate() {
        // Reaches the step (2 % band) within one of the chamber's time constants...
        assert!(
            reached[i] <= c.tau_p,
            "chamber {i}: 2 % band reached at {} s (tau_p {} s)",
            reached[i],
            c.tau_p
        );
        // ... with little overshoot, and ends on it.
        let overshoot = if rise > 0.0 {
            peak[i] - target[i]
        } else {
            target[i] - trough[i]
        };
        assert!(
            overshoot < 0.05 * rise.abs(),
            "chamber {i}: overshoot {overshoot} Pa"
        );
        assert!(
            (state.p[i] - target[i]).abs() < 0.01 * rise.abs(),
            "chamber {i}: {}",
            state.p[i]
        );
    }
}

#[test]
fn pressure_pid_tracks_a_step_with_switched_pwm() {
    step_response(&ValveSettings::preset("orifice").unwrap(), 60e3);
}

#[test]
fn pressure_pid_tracks_a_step_with_averaged_pwm() {
    step_response(&ValveSettings::preset("orifice-averaged").unwrap(), 60e3);
}

#[test]
fn pressure_pid_tracks_a_falling_step() {
    step_response(&ValveSettings::preset("orifice").unwrap(), -60e3);
}
