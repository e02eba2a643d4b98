//! A run that produces a NaN or diverges stops with a typed error naming the step; a result with
//! a non-finite number is never written.

mod common;

use std::sync::Arc;

use softplan_model::SoftArm;
use softplan_sim::{
    CommandKind, ControllerSettings, FirstOrderLag, IntegratorSettings, Plant, PressureDynamics,
    Reference, SimError, Simulation, SimulationSettings, ValveParameter,
};

/// A lag whose first chamber's input turns NaN after `fail_after_substeps` sub-steps (counted in
/// calls of `valve_input`, one per chamber and sub-step).
#[derive(Debug)]
struct FailingLag {
    inner: FirstOrderLag,
    fail_after_substeps: u64,
    calls: std::sync::atomic::AtomicU64,
}

impl PressureDynamics for FailingLag {
    fn name(&self) -> &str {
        "failing-lag"
    }
    fn command_kind(&self) -> CommandKind {
        CommandKind::PressureCommand
    }
    fn num_chambers(&self) -> usize {
        self.inner.num_chambers()
    }
    fn valve_input(&self, chamber: usize, command: f64, _t: f64, _h: f64) -> f64 {
        if chamber == 0 {
            let n = self
                .calls
                .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            if n >= self.fail_after_substeps {
                return f64::NAN;
            }
        }
        command
    }
    fn rate(&self, chamber: usize, p: f64, input: f64, q: &[f64], qd: &[f64]) -> f64 {
        if input.is_nan() {
            return f64::NAN;
        }
        self.inner.rate(chamber, p, input, q, qd)
    }
    fn parameters(&self) -> Vec<ValveParameter> {
        self.inner.parameters()
    }
}

fn step_reference(arm: &SoftArm) -> Reference {
    let (a, b) = common::paper_line_configurations(arm);
    Reference::Step { from: a, to: b }
}

#[test]
fn nan_in_the_plant_stops_the_run_at_that_step() {
    let arm = SoftArm::default_robot();
    let pressure = FailingLag {
        inner: FirstOrderLag::new(&arm, 0.0).unwrap(),
        fail_after_substeps: 500,
        calls: 0.into(),
    };
    let plant = Plant::new(
        Arc::new(arm.clone()),
        Box::new(pressure),
        IntegratorSettings::default(),
    )
    .unwrap();
    let settings = SimulationSettings::default();
    let sim = Simulation::with_plant(
        Arc::new(arm.clone()),
        plant,
        vec![],
        &step_reference(&arm),
        &settings,
    )
    .unwrap();
    match sim.run() {
        Err(SimError::NonFinite {
            step,
            quantity,
            index,
            time,
            ..
        }) => {
            // The NaN enters in the sub-step of plant step 500 and is caught right after it.
            assert_eq!(step, 500);
            assert!((time - 0.501).abs() < 1e-9, "{time}");
            assert_eq!((quantity, index), ("p", 0));
            let msg = SimError::NonFinite {
                step,
                time,
                quantity,
                index,
                value: f64::NAN,
            }
            .to_string();
            assert!(msg.contains("step 500"), "{msg}");
        }
        other => panic!("expected a NonFinite error, got {other:?}"),
    }
}

#[test]
fn an_unstable_step_size_is_reported_as_divergence() {
    // RK4 at 10 ms: |lambda h| = 8.4 for the fastest mode (-840 1/s), beyond RK4's 2.78.
    let arm = SoftArm::default_robot();
    let settings = SimulationSettings {
        controller: ControllerSettings {
            joint_rate_hz: 100.0,
            pressure_rate_hz: 100.0,
            pressure_command_rate_hz: None,
            ..ControllerSettings::default()
        },
        // Explicit RK4 (the default Verlet-IMEX takes the damping implicitly and is stable here).
        integrator: IntegratorSettings::rk4(),
        ..SimulationSettings::default()
    };
    let sim = Simulation::new(
        std::sync::Arc::new(arm.clone()),
        &step_reference(&arm),
        &settings,
    )
    .unwrap();
    let total = sim.steps();
    match sim.run() {
        Err(SimError::Diverged { step, .. }) | Err(SimError::NonFinite { step, .. }) => {
            assert!(step < total, "step {step} of {total}");
        }
        Err(SimError::ModelAtStep { step, .. }) => assert!(step < total),
        other => panic!("expected a divergence error, got {other:?}"),
    }
}

#[test]
fn bad_settings_are_rejected_before_running() {
    let arm = SoftArm::default_robot();
    let reference = step_reference(&arm);
    let mut settings = SimulationSettings::default();
    settings.controller.pressure_rate_hz = 750.0; // not a multiple of 200 Hz
    assert!(matches!(
        Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &settings),
        Err(SimError::InvalidSetting { ref field, .. }) if field == "controller.pressure_rate_hz"
    ));
    let mut settings = SimulationSettings::default();
    settings.controller.joint.kp = vec![1.0; 4];
    assert!(matches!(
        Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &settings),
        Err(SimError::DimensionMismatch { .. })
    ));
    let bad = Reference::Step {
        from: vec![0.0; 6],
        to: vec![0.0, f64::NAN, 0.0, 0.0, 0.0, 0.0],
    };
    assert!(matches!(
        Simulation::new(
            std::sync::Arc::new(arm.clone()),
            &bad,
            &SimulationSettings::default()
        ),
        Err(SimError::InvalidReference { .. })
    ));
}
