//! A closed-loop run: reference -> joint PID (+ feedforward) -> reference pressures -> pressure
//! loop -> valves -> plant, with recording and statistics.
//!
//! Timing: the pressure-controller period `1 / pressure_rate_hz` is the base tick and the plant's
//! step. At tick `k` (time `t_k`): if `k` is a joint tick, the joint controller measures the
//! angles (with noise in the hardware-like plant), samples the reference, and computes reference
//! pressures; if a transfer to the pressure controller is due (every tick, or at
//! `pressure_command_rate_hz`), the pressure controller's reference is updated; the pressure
//! controller measures the chamber pressures and computes the valve commands; the plant then
//! advances one period with those commands held.//!
//! The prepared run (the plant, the sampled reference, the bumpless start) is this file; the loop
//! itself, tick by tick, is `run.rs`.

mod run;

use std::sync::Arc;

use softplan_model::{PressureActuation, RobotModel, algorithms};

use crate::control::OuterController;
use crate::control::joint_pid::JointPidController;
use crate::control::presets::ControllerSettings;
use crate::error::{SimError, actuation_of};
use crate::perturb::Perturbation;
use crate::plant::{Plant, PlantState};
use crate::prepare::{Prepared, prepare};
use crate::reference::Reference;
use crate::result::SimulationResult;
use crate::settings::{MAX_JOINT_TICKS, MAX_SIMULATED_S, SimulationSettings};

/// What every model call of the simulation is doing when it fails.
const PREPARING: &str = "preparing the simulation";

/// A prepared run: the controller's model, the plant, and the resampled reference. [`Self::run`]
/// can be called any number of times and gives bit-identical results.
#[derive(Debug)]
pub struct Simulation {
    settings: SimulationSettings,
    model: Arc<dyn RobotModel>,
    plant: Plant,
    perturbations: Vec<Perturbation>,
    reference: Prepared,
    start: Vec<f64>,
    t0: f64,
    duration: f64,
    steps: usize,
    integral0: Vec<f64>,
    initial_state: PlantState,
}

impl Simulation {
    /// Prepare a run of `reference` on a plant derived from `model` (the controller's model) by
    /// `settings.plant`, with pressure dynamics `settings.valve`.
    ///
    /// Any pressure-actuated model works; perturbing the plant's parameters (a hardware-like
    /// plant) needs a model built from a soft-arm description (see [`PlantSettings::perturb`]).
    pub fn new(
        model: Arc<dyn RobotModel>,
        reference: &Reference,
        settings: &SimulationSettings,
    ) -> Result<Self, SimError> {
        settings.validate(model.nq())?;
        let (plant_model, perturbations) = settings.plant.perturb(&model)?;
        let pressure = settings
            .valve
            .build(plant_model.as_ref(), settings.plant.valve_deadband)?;
        let plant = Plant::new(plant_model, pressure, settings.integrator.clone())?;
        Self::with_plant(model, plant, perturbations, reference, settings)
    }

    /// Prepare a run with an explicit plant (any robot model and pressure dynamics; the plant's
    /// integrator settings are the plant's own, `settings.integrator`, `settings.valve` and the
    /// parameter perturbations of `settings.plant` are not used, its noise levels are).
    pub fn with_plant(
        model: Arc<dyn RobotModel>,
        plant: Plant,
        perturbations: Vec<Perturbation>,
        reference: &Reference,
        settings: &SimulationSettings,
    ) -> Result<Self, SimError> {
        let nq = model.nq();
        settings.validate(nq)?;
        let act = actuation_of(model.as_ref(), PREPARING)?;
        let nc = act.num_chambers();
        if plant.nq() != nq || plant.num_chambers() != nc {
            return Err(SimError::DimensionMismatch {
                what: "plant (coordinates + chambers)".into(),
                expected: nq + nc,
                got: plant.nq() + plant.num_chambers(),
            });
        }
        reference.validate(nq, nc)?;
        // Gains not given are derived from the controller's model at the reference's start.
        let mut settings = settings.clone();
        settings.controller.joint = settings
            .controller
            .joint
            .resolved(model.as_ref(), reference.start())?;
        let settings = &settings;
        let c = &settings.controller;
        let dt_j = 1.0 / c.joint_rate_hz;
        let div = c.joint_divider();
        let duration = reference.duration();
        // Bounded before anything is allocated per tick.
        let joint_steps = joint_steps(duration, settings)?;
        let steps = joint_steps * div;
        let lag_scale = c
            .feedforward
            .effective_lag_scale(plant.pressure_dynamics().command_kind(), c.pressure.kp);
        let prepared = prepare(
            model.as_ref(),
            reference,
            settings,
            joint_steps + 1,
            dt_j,
            lag_scale,
        )?;

        let start = reference.start().to_vec();
        let integral0 = bumpless_integral(model.as_ref(), act, &start, c)?;
        let mut pd = plant.create_data();
        let initial_state = plant.rest_state(&mut pd, &start)?;
        Ok(Simulation {
            settings: settings.clone(),
            model,
            plant,
            perturbations,
            reference: prepared,
            start,
            t0: reference.start_time(),
            duration,
            steps,
            integral0,
            initial_state,
        })
    }

    /// The plant.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }
    /// The settings.
    pub fn settings(&self) -> &SimulationSettings {
        &self.settings
    }
    /// The plant's initial state (at rest at the reference's start, holding it).
    pub fn initial_state(&self) -> &PlantState {
        &self.initial_state
    }
    /// Number of plant steps of a run.
    pub fn steps(&self) -> usize {
        self.steps
    }
    /// Simulated duration of a run \[s\].
    pub fn simulated_time(&self) -> f64 {
        self.steps as f64 / self.settings.controller.pressure_rate_hz
    }
    /// The configuration the run starts from.
    pub fn start(&self) -> &[f64] {
        &self.start
    }

    /// Run from the initial state.
    pub fn run(&self) -> Result<SimulationResult, SimError> {
        self.run_from(self.initial_state.clone())
    }

    /// Run from an explicit initial plant state.
    pub fn run_from(&self, state: PlantState) -> Result<SimulationResult, SimError> {
        let act = actuation_of(self.model.as_ref(), PREPARING)?;
        let mut joint = self.default_controller(act);
        self.run_from_with(state, &mut joint)
    }

    /// The default outer loop of these settings: the joint PID (gains resolved) with the
    /// planned-pressure feedforward when enabled, integrators preset for a bumpless start.
    pub fn default_controller<'a>(&self, act: &'a PressureActuation) -> JointPidController<'a> {
        let c = &self.settings.controller;
        JointPidController::new(&c.joint, act, 1.0 / c.joint_rate_hz, &self.integral0)
    }

    /// The controller's robot model.
    pub fn model(&self) -> &Arc<dyn RobotModel> {
        &self.model
    }

    /// Run from the initial state with another outer controller (see [`OuterController`]).
    pub fn run_with(
        &self,
        controller: &mut dyn OuterController,
    ) -> Result<SimulationResult, SimError> {
        self.run_from_with(self.initial_state.clone(), controller)
    }
}

/// Joint ticks of a run of a reference lasting `duration` \[s\] plus the settling time, or the
/// setting error when the simulated time or the number of ticks exceeds its size limit.
fn joint_steps(duration: f64, settings: &SimulationSettings) -> Result<usize, SimError> {
    let c = &settings.controller;
    let total = duration + settings.settle_time_s;
    if total.is_nan() || total > MAX_SIMULATED_S {
        return Err(SimError::invalid(
            "reference duration + settle_time_s",
            format!("{duration:e} s + {:e} s", settings.settle_time_s),
            format!("the simulated time must be at most {MAX_SIMULATED_S} s (the size limit)"),
        ));
    }
    if total * c.joint_rate_hz > MAX_JOINT_TICKS as f64 {
        return Err(SimError::invalid(
            "controller.joint_rate_hz",
            format!("{:e}", c.joint_rate_hz),
            format!(
                "gives {:e} joint ticks over {total:e} s; at most {MAX_JOINT_TICKS} (the size limit)",
                total * c.joint_rate_hz
            ),
        ));
    }
    let dt_j = 1.0 / c.joint_rate_hz;
    Ok(((total / dt_j) - 1e-9).ceil().max(0.0) as usize)
}

/// The joint PID's integrators for a bumpless start: the controller has been holding `start`,
/// so they hold the static torque minus what the holding pressures (the static ones with the
/// feedforward, the allocation's bias without, clamped to the limits) already make [N m].
fn bumpless_integral(
    model: &dyn RobotModel,
    act: &PressureActuation,
    start: &[f64],
    c: &ControllerSettings,
) -> Result<Vec<f64>, SimError> {
    let nq = model.nq();
    let z = vec![0.0; nq];
    let mut data = model.create_data();
    let mut p_hold = algorithms::static_pressures(model, &mut data, start)
        .map_err(SimError::model("computing the start's static torque"))?
        .as_slice()
        .to_vec();
    let tau_static = data.tau.clone();
    if !c.feedforward.enabled {
        act.allocate(&z, &mut p_hold);
    }
    for (x, ch) in p_hold.iter_mut().zip(act.chambers()) {
        *x = x.clamp(ch.p_min, ch.p_max);
    }
    let mut tau_hold = vec![0.0; nq];
    act.torque(&p_hold, &mut tau_hold);
    Ok((0..nq).map(|i| tau_static[i] - tau_hold[i]).collect())
}
