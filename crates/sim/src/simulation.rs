//! A closed-loop run: reference -> joint PID (+ feedforward) -> reference pressures -> pressure
//! loop -> valves -> plant, with recording and statistics.
//!
//! Timing: the pressure-controller period `1 / pressure_rate_hz` is the base tick and the plant's
//! step. At tick `k` (time `t_k`): if `k` is a joint tick, the joint controller measures the
//! angles (with noise in the hardware-like plant), samples the reference, and computes reference
//! pressures; if a transfer to the pressure controller is due (every tick, or at
//! `pressure_command_rate_hz`), the pressure controller's reference is updated; the pressure
//! controller measures the chamber pressures and computes the valve commands; the plant then
//! advances one period with those commands held.

use std::sync::Arc;
use std::time::Instant;

use softplan_model::{ModelError, PressureActuation, RobotModel, algorithms};

use crate::control::{JointPidController, OuterController, PressurePid, TickInput};
use crate::error::SimError;
use crate::output::TimeSeries;
use crate::perturb::Perturbation;
use crate::plant::{Plant, PlantState};
use crate::prepare::{Prepared, prepare};
use crate::reference::Reference;
pub use crate::result::{RunSummary, RunTiming, SimulationResult};
pub use crate::settings::{DivergenceSettings, SimulationSettings};
use crate::stats::{ErrorTable, TrackingStatistics};
use crate::valve::CommandKind;
use softplan_model::Rng;

/// Size limit: simulated time, the reference's duration plus `settle_time_s` \[s\] (one hour).
pub const MAX_SIMULATED_S: f64 = 3600.0;
/// Size limit: joint-controller ticks of a run (simulated time times `joint_rate_hz`; one hour at
/// 1 kHz).
pub const MAX_JOINT_TICKS: usize = 3_600_000;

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

fn actuation_of(model: &dyn RobotModel) -> Result<&PressureActuation, SimError> {
    model
        .pressure_actuation()
        .map_err(SimError::model("preparing the simulation"))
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
        let act = actuation_of(model.as_ref())?;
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
        let total = duration + settings.settle_time_s;
        // Bounded before anything is allocated per tick.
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
        let joint_steps = ((total / dt_j) - 1e-9).ceil().max(0.0) as usize;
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

        // Bumpless start: the controller has been holding the start configuration.
        let start = reference.start().to_vec();
        let z = vec![0.0; nq];
        let mut data = model.create_data();
        let mut p_hold = algorithms::static_pressures(model.as_ref(), &mut data, &start)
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
        let integral0: Vec<f64> = (0..nq).map(|i| tau_static[i] - tau_hold[i]).collect();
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
        let act = actuation_of(self.model.as_ref())?;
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

    /// Run from an explicit initial plant state with `controller` as the outer loop.
    pub fn run_from_with(
        &self,
        mut state: PlantState,
        controller: &mut dyn OuterController,
    ) -> Result<SimulationResult, SimError> {
        let s = &self.settings;
        let c = &s.controller;
        let model = self.model.as_ref();
        let act = actuation_of(model)?;
        let (nq, nc) = (model.nq(), act.num_chambers());
        if state.q.len() != nq || state.qd.len() != nq || state.p.len() != nc {
            return Err(SimError::DimensionMismatch {
                what: "initial state (q + qd + p)".into(),
                expected: 2 * nq + nc,
                got: state.q.len() + state.qd.len() + state.p.len(),
            });
        }
        let dt_p = 1.0 / c.pressure_rate_hz;
        let dt_j = 1.0 / c.joint_rate_hz;
        let div = c.joint_divider();
        let out_every = ((c.joint_rate_hz / s.output_rate_hz).round() as usize).max(1);
        let pressure_kind = self.plant.pressure_dynamics().command_kind();
        let plant_model = self.plant.model().clone();

        let mut pd = self.plant.create_data();
        let mut ppid = PressurePid::new(&c.pressure, act, dt_p);
        let mut noise = Rng::new(s.plant.seed, 0x0015_e000_0002);
        // The outer controller's pressure readings: a stream of their own.
        let mut p_noise = Rng::new(s.plant.seed, 0x0015_e000_0003);
        let mut p_meas_joint = vec![0.0; nc];
        let n_j = self.reference.n;
        let n_out = n_j / out_every + 2;
        let mut series = TimeSeries::with_capacity(nq, nc, n_out);
        let mut tips: Vec<[f64; 3]> = Vec::with_capacity(n_j);
        let mut times: Vec<f64> = Vec::with_capacity(n_j);

        let mut q_meas = vec![0.0; nq];
        let mut p_meas = vec![0.0; nc];
        let mut p_ref_joint = state.p.clone();
        let mut p_ref = state.p.clone();
        let mut command = vec![0.0; nc];
        let mut next_transfer = 0.0;
        let mut saturated_ticks = 0usize;

        let wall = Instant::now();
        for k in 0..=self.steps {
            let t = k as f64 * dt_p;
            if k.is_multiple_of(div) {
                let j = k / div;
                let sig = s.plant.joint_noise;
                for i in 0..nq {
                    q_meas[i] = state.q[i] + if sig > 0.0 { sig * noise.normal() } else { 0.0 };
                }
                let r = &self.reference;
                let p_ff = r.p_ff.as_ref().map(|v| &v[j * nc..(j + 1) * nc]);
                let sig_p = s.plant.pressure_noise;
                for i in 0..nc {
                    p_meas_joint[i] = state.p[i]
                        + if sig_p > 0.0 {
                            sig_p * p_noise.normal()
                        } else {
                            0.0
                        };
                }
                let input = TickInput {
                    tick: j,
                    t,
                    dt: dt_j,
                    q_meas: &q_meas,
                    p_meas: &p_meas_joint,
                    q_ref: &r.q[j * nq..(j + 1) * nq],
                    qd_ref: &r.qd[j * nq..(j + 1) * nq],
                    p_ff,
                    tip_ref: r.tip[j],
                };
                controller.tick(&input, &mut p_ref_joint)?;
                if act
                    .chambers()
                    .iter()
                    .zip(&p_ref_joint)
                    .any(|(ch, &x)| x <= ch.p_min || x >= ch.p_max)
                {
                    saturated_ticks += 1;
                }
                let tip =
                    algorithms::forward_kinematics(plant_model.as_ref(), pd.model_data(), &state.q)
                        .map_err(|source| SimError::ModelAtStep {
                            step: k,
                            time: self.t0 + t,
                            source,
                        })?;
                let tip = [tip.position[0], tip.position[1], tip.position[2]];
                tips.push(tip);
                times.push(self.t0 + t);
                if j.is_multiple_of(out_every) || k == self.steps {
                    series.t.push(self.t0 + t);
                    series.q.push(&state.q);
                    series.qd.push(&state.qd);
                    series.reference_q.push(&r.q[j * nq..(j + 1) * nq]);
                    series.pressures.push(&state.p);
                    // The pressure loop's reference and command of this tick are pushed below.
                    series.tip.push(&tip);
                    series.reference_tip.push(&r.tip[j]);
                }
            }
            // Transfer of reference pressures to the pressure controller.
            match c.pressure_command_rate_hz {
                None => p_ref.copy_from_slice(&p_ref_joint),
                Some(rate) => {
                    if t + 1e-12 >= next_transfer {
                        p_ref.copy_from_slice(&p_ref_joint);
                        next_transfer += 1.0 / rate;
                    }
                }
            }
            // Pressure loop.
            match pressure_kind {
                CommandKind::PressureCommand => command.copy_from_slice(&p_ref),
                CommandKind::PwmDuty => {
                    let sig = s.plant.pressure_noise;
                    for i in 0..nc {
                        p_meas[i] = state.p[i] + if sig > 0.0 { sig * noise.normal() } else { 0.0 };
                    }
                    ppid.update(&p_ref, &p_meas, &mut command);
                }
            }
            if let Some((i, &x)) = command.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(SimError::NonFinite {
                    step: k,
                    time: self.t0 + t,
                    quantity: "command",
                    index: i,
                    value: x,
                });
            }
            if k.is_multiple_of(div) && ((k / div).is_multiple_of(out_every) || k == self.steps) {
                series.reference_pressures.push(&p_ref);
                series.valve_commands.push(&command);
            }
            if k == self.steps {
                break;
            }
            self.plant
                .step(&mut pd, &mut state, &command, t, dt_p)
                .map_err(|source| match source {
                    ModelError::NonFinite { what, index, value } => SimError::NonFinite {
                        step: k,
                        time: self.t0 + t + dt_p,
                        quantity: what,
                        index,
                        value,
                    },
                    source => SimError::ModelAtStep {
                        step: k,
                        time: self.t0 + t,
                        source,
                    },
                })?;
            check_state(&state, &s.divergence, k, self.t0 + t + dt_p)?;
        }
        let wall_time = wall.elapsed().as_secs_f64();

        let r = &self.reference;
        let overall = ErrorTable::from_tips(&times, &tips, &r.tip);
        let reference_span = (self.duration > 0.0).then(|| {
            let m = (r.span_end + 1).min(tips.len());
            ErrorTable::from_tips(&times[..m], &tips[..m], &r.tip[..m])
        });
        let final_error = match (tips.last(), r.tip.get(tips.len().wrapping_sub(1))) {
            (Some(a), Some(b)) => {
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            }
            _ => 0.0,
        };
        let simulated_time = self.steps as f64 * dt_p;
        Ok(SimulationResult {
            robot: model.name().to_string(),
            coordinates: model.coordinate_names().to_vec(),
            chambers: act.chambers().iter().map(|c| c.name.clone()).collect(),
            valve_model: self.plant.pressure_dynamics().name().to_string(),
            command_kind: pressure_kind,
            settings: s.clone(),
            perturbations: self.perturbations.clone(),
            valve_parameters: self.plant.pressure_dynamics().parameters(),
            statistics: TrackingStatistics {
                overall,
                reference_span,
                final_error,
            },
            summary: RunSummary {
                steps: self.steps,
                joint_ticks: tips.len(),
                simulated_time,
                mass_matrix_evaluations: pd.mass_matrix_evaluations,
                bias_evaluations: pd.bias_evaluations,
                saturated_fraction: saturated_ticks as f64 / tips.len().max(1) as f64,
                timing: RunTiming {
                    wall_time_s: wall_time,
                    // Finite even for a run too short for the clock.
                    realtime_factor: simulated_time / wall_time.max(1e-9),
                },
            },
            series,
            controller: controller.summary(),
        })
    }
}

fn check_state(
    state: &PlantState,
    d: &DivergenceSettings,
    step: usize,
    time: f64,
) -> Result<(), SimError> {
    for (quantity, v, limit) in [
        ("q", &state.q, d.max_angle_rad),
        ("qd", &state.qd, d.max_velocity_rad_s),
        ("p", &state.p, d.max_pressure_pa),
    ] {
        for (index, &value) in v.iter().enumerate() {
            if !value.is_finite() {
                return Err(SimError::NonFinite {
                    step,
                    time,
                    quantity,
                    index,
                    value,
                });
            }
            if value.abs() > limit {
                return Err(SimError::Diverged {
                    step,
                    time,
                    quantity,
                    index,
                    value: value.abs(),
                    limit,
                });
            }
        }
    }
    Ok(())
}
