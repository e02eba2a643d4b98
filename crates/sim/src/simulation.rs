//! A closed-loop run: reference -> joint PID (+ feedforward) -> reference pressures -> pressure
//! loop -> valves -> plant, with recording and statistics.
//!
//! Timing: the pressure-controller period `1 / pressure_rate` is the base tick and the plant's
//! step. At tick `k` (time `t_k`): if `k` is a joint tick, the joint controller measures the
//! angles (with noise in the hardware-like plant), samples the reference, and computes reference
//! pressures; if a transfer to the pressure controller is due (every tick, or at
//! `pressure_command_rate`), the pressure controller's reference is updated; the pressure
//! controller measures the chamber pressures and computes the valve commands; the plant then
//! advances one period with those commands held.

use std::sync::Arc;
use std::time::Instant;

use serde::{Deserialize, Serialize};
use softplan_model::{ModelError, PressureActuation, RobotModel, algorithms};

use crate::control::{ControllerSettings, JointPid, PressurePid};
use crate::error::{SimError, check};
use crate::integrator::IntegratorSettings;
use crate::output::{TimeSeries, write_atomic};
use crate::perturb::{Perturbation, PlantSettings};
use crate::plant::{Plant, PlantState};
use crate::reference::{Reference, hermite};
use crate::rng::Rng;
use crate::stats::{ErrorTable, TrackingStatistics};
use crate::valve::{CommandKind, ValveParameter, ValveSettings};

/// Bounds beyond which a run is declared diverged (the run stops with [`SimError::Diverged`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DivergenceSettings {
    /// Largest `|q_i|` \[rad\] (constant-curvature angles are only meaningful below pi).
    pub max_angle: f64,
    /// Largest `|qd_i|` [rad/s].
    pub max_velocity: f64,
    /// Largest `|p_i|` \[Pa\].
    pub max_pressure: f64,
}

impl Default for DivergenceSettings {
    fn default() -> Self {
        DivergenceSettings {
            max_angle: 3.0,
            max_velocity: 1e3,
            max_pressure: 5e6,
        }
    }
}

/// Everything that defines a run besides the robot and the reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationSettings {
    /// Plant integration.
    pub integrator: IntegratorSettings,
    /// Pressure dynamics of the plant.
    pub valve: ValveSettings,
    /// Plant deviations from the controller's model (nominal, hardware-like, ...).
    pub plant: PlantSettings,
    /// The control cascade.
    pub controller: ControllerSettings,
    /// Hold at the reference's final point after it ends \[s\].
    pub settle_time: f64,
    /// Rate of the recorded time series \[Hz\]; rounded to a whole number of joint ticks
    /// (at most the joint rate).
    pub output_rate: f64,
    /// Divergence bounds.
    pub divergence: DivergenceSettings,
}

impl Default for SimulationSettings {
    fn default() -> Self {
        SimulationSettings {
            integrator: IntegratorSettings::default(),
            valve: ValveSettings::default(),
            plant: PlantSettings::default(),
            controller: ControllerSettings::default(),
            settle_time: 2.0,
            output_rate: 100.0,
            divergence: DivergenceSettings::default(),
        }
    }
}

impl SimulationSettings {
    /// Check every field for a robot with `nq` coordinates.
    pub fn validate(&self, nq: usize) -> Result<(), SimError> {
        self.integrator.validate()?;
        self.valve.validate()?;
        self.plant.validate()?;
        self.controller.validate(nq)?;
        check::non_negative("settle_time", self.settle_time)?;
        check::positive("output_rate", self.output_rate)?;
        check::positive("divergence.max_angle", self.divergence.max_angle)?;
        check::positive("divergence.max_velocity", self.divergence.max_velocity)?;
        check::positive("divergence.max_pressure", self.divergence.max_pressure)?;
        Ok(())
    }
    /// Parse JSON settings.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<Self, SimError> {
        serde_json::from_str(text).map_err(|e| SimError::Parse {
            source_name: source_name.to_string(),
            message: e.to_string(),
        })
    }
}

/// Counters and timing of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Plant steps (pressure-controller ticks).
    pub steps: usize,
    /// Joint-controller ticks (= statistics samples).
    pub joint_ticks: usize,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Wall-clock time of the loop \[s\].
    pub wall_time: f64,
    /// Simulated seconds per wall-clock second.
    pub realtime_factor: f64,
    /// Full forward-dynamics evaluations (with the mass matrix).
    pub mass_matrix_evaluations: u64,
    /// Bias-only evaluations (mass matrix held).
    pub bias_evaluations: u64,
    /// Fraction of joint ticks at which some reference pressure was clamped to its limits.
    pub saturated_fraction: f64,
}

/// The result of a run: what was run, the statistics, and the recorded time series.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulationResult {
    /// The controller model's name.
    pub robot: String,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Chamber names.
    pub chambers: Vec<String>,
    /// Pressure model of the plant (`lag`, `orifice`).
    pub valve_model: String,
    /// Meaning of `series.valve_commands`.
    pub command_kind: CommandKind,
    /// The settings of the run.
    pub settings: SimulationSettings,
    /// Every plant parameter that differs from the controller's model.
    pub perturbations: Vec<Perturbation>,
    /// The pressure model's parameters.
    pub valve_parameters: Vec<ValveParameter>,
    /// Tip tracking statistics (paper Tables I/II layout).
    pub statistics: TrackingStatistics,
    /// Counters and timing.
    pub summary: RunSummary,
    /// The recorded time series.
    pub series: TimeSeries,
}

impl SimulationResult {
    /// The first non-finite number in the result, named.
    pub fn first_non_finite(&self) -> Option<String> {
        if let Some(f) = self.series.first_non_finite() {
            return Some(format!("series.{f}"));
        }
        let s = &self.statistics;
        let mut tables = vec![("overall", &s.overall)];
        if let Some(r) = &s.reference_span {
            tables.push(("reference_span", r));
        }
        for (n, t) in tables {
            for (row, a) in [("mean", &t.mean), ("median", &t.median), ("max", &t.max)] {
                if ![a.x, a.y, a.z, a.total].iter().all(|x| x.is_finite()) {
                    return Some(format!("statistics.{n}.{row}"));
                }
            }
        }
        if !s.final_error.is_finite() {
            return Some("statistics.final_error".into());
        }
        None
    }

    /// The whole result as JSON.
    pub fn to_json(&self) -> Result<String, SimError> {
        serde_json::to_string_pretty(self).map_err(|e| SimError::Parse {
            source_name: "simulation result".into(),
            message: e.to_string(),
        })
    }

    /// Write `simulation.json` (everything), `statistics.json`, `statistics.csv` and
    /// `timeseries.csv` into `dir` (created if missing), each atomically; refuses (writing
    /// nothing) if any number is non-finite. Returns the paths written.
    pub fn write_files(&self, dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, SimError> {
        if let Some(field) = self.first_non_finite() {
            return Err(SimError::NonFiniteOutput {
                path: dir.to_path_buf(),
                field,
            });
        }
        std::fs::create_dir_all(dir).map_err(|e| SimError::Io {
            action: "create directory",
            path: dir.to_path_buf(),
            source: e,
        })?;
        let stats =
            serde_json::to_string_pretty(&self.statistics).map_err(|e| SimError::Parse {
                source_name: "statistics".into(),
                message: e.to_string(),
            })?;
        let files = [
            ("simulation.json", self.to_json()?),
            ("statistics.json", stats),
            ("statistics.csv", self.statistics.to_csv()),
            (
                "timeseries.csv",
                self.series.to_csv(&self.coordinates, &self.chambers),
            ),
        ];
        let mut out = Vec::new();
        for (name, text) in files {
            let p = dir.join(name);
            write_atomic(&p, text.as_bytes())?;
            out.push(p);
        }
        Ok(out)
    }
}

/// The reference sampled at every joint tick.
#[derive(Clone, Debug)]
struct Prepared {
    n: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    p_ff: Option<Vec<f64>>,
    tip: Vec<[f64; 3]>,
    span_end: usize,
}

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
        let c = &settings.controller;
        let dt_j = 1.0 / c.joint_rate;
        let div = c.joint_divider();
        let duration = reference.duration();
        let total = duration + settings.settle_time;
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
        self.steps as f64 / self.settings.controller.pressure_rate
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
    pub fn run_from(&self, mut state: PlantState) -> Result<SimulationResult, SimError> {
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
        let dt_p = 1.0 / c.pressure_rate;
        let dt_j = 1.0 / c.joint_rate;
        let div = c.joint_divider();
        let out_every = ((c.joint_rate / s.output_rate).round() as usize).max(1);
        let pressure_kind = self.plant.pressure_dynamics().command_kind();
        let plant_model = self.plant.model().clone();

        let mut pd = self.plant.create_data();
        let mut joint = JointPid::new(&c.joint, act, nq, dt_j, &self.integral0);
        let mut ppid = PressurePid::new(&c.pressure, act, dt_p);
        let mut noise = Rng::new(s.plant.seed, 0x0015_e000_0002);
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
                joint.update(
                    act,
                    &q_meas,
                    &r.q[j * nq..(j + 1) * nq],
                    &r.qd[j * nq..(j + 1) * nq],
                    p_ff,
                    &mut p_ref_joint,
                );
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
            match c.pressure_command_rate {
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
                wall_time,
                // Finite even for a run too short for the clock.
                realtime_factor: simulated_time / wall_time.max(1e-9),
                mass_matrix_evaluations: pd.mass_matrix_evaluations,
                bias_evaluations: pd.bias_evaluations,
                saturated_fraction: saturated_ticks as f64 / tips.len().max(1) as f64,
            },
            series,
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
        ("q", &state.q, d.max_angle),
        ("qd", &state.qd, d.max_velocity),
        ("p", &state.p, d.max_pressure),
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

/// Sample the reference at `n` joint ticks `t = j dt` (relative to its start), with the
/// feedforward pressures and the reference tip.
fn prepare(
    model: &dyn RobotModel,
    reference: &Reference,
    settings: &SimulationSettings,
    n: usize,
    dt: f64,
    lag_scale: f64,
) -> Result<Prepared, SimError> {
    let act = actuation_of(model)?;
    let (nq, nc) = (model.nq(), act.num_chambers());
    let ff = &settings.controller.feedforward;
    let mut data = model.create_data();
    let mut q = vec![0.0; n * nq];
    let mut qd = vec![0.0; n * nq];
    let mut qdd = vec![0.0; n * nq];
    // Planned pressures and rates at the ticks (when the reference carries them).
    let mut p_plan: Option<(Vec<f64>, Vec<f64>)> = None;
    let end = reference.end().to_vec();
    let mut span_end = 0;
    match reference {
        Reference::Step { to, .. } => {
            for j in 0..n {
                q[j * nq..(j + 1) * nq].copy_from_slice(to);
            }
        }
        Reference::Trajectory(r) => {
            let t0 = r.t[0];
            let acc = r.accelerations();
            let planned = r.planned_pressures();
            let rates = r.planned_p_dot();
            let mut pp = planned.map(|_| (vec![0.0; n * nc], vec![0.0; n * nc]));
            let mut k = 0; // interval [t_k, t_{k+1}]
            let last = r.len() - 1;
            for j in 0..n {
                let t = t0 + j as f64 * dt;
                let row = j * nq..(j + 1) * nq;
                if t >= r.t[last] - 1e-12 || last == 0 {
                    q[row.clone()].copy_from_slice(&end);
                    if t <= r.t[last] + 1e-9 {
                        span_end = j;
                        qd[row.clone()].copy_from_slice(&r.qd[last]);
                        if let Some(a) = acc {
                            qdd[row].copy_from_slice(&a[last]);
                        }
                        if let (Some(pp), Some(p)) = (pp.as_mut(), planned) {
                            pp.0[j * nc..(j + 1) * nc].copy_from_slice(&p[last]);
                            if let Some(rt) = rates {
                                pp.1[j * nc..(j + 1) * nc].copy_from_slice(&rt[last]);
                            } else if last > 0 {
                                let h = r.t[last] - r.t[last - 1];
                                for i in 0..nc {
                                    pp.1[j * nc + i] = (p[last][i] - p[last - 1][i]) / h;
                                }
                            }
                        }
                    } else if let Some(pp) = pp.as_mut() {
                        // Hold: flagged by NaN, replaced by the static pressures below.
                        pp.0[j * nc] = f64::NAN;
                    }
                    continue;
                }
                span_end = j;
                while k + 1 < last && t >= r.t[k + 1] {
                    k += 1;
                }
                let h = r.t[k + 1] - r.t[k];
                let s = ((t - r.t[k]) / h).clamp(0.0, 1.0);
                for i in 0..nq {
                    let (a, b, c) =
                        hermite(r.q[k][i], r.qd[k][i], r.q[k + 1][i], r.qd[k + 1][i], h, s);
                    q[j * nq + i] = a;
                    qd[j * nq + i] = b;
                    qdd[j * nq + i] = match acc {
                        Some(ac) => ac[k][i] + s * (ac[k + 1][i] - ac[k][i]),
                        None => c,
                    };
                }
                if let (Some(pp), Some(p)) = (pp.as_mut(), planned) {
                    // Rate on (t_k, t_{k+1}] is knot k+1's backward difference; at t_k exactly
                    // it is knot k's.
                    let on_knot = s <= 1e-12;
                    for i in 0..nc {
                        pp.0[j * nc + i] = p[k][i] + s * (p[k + 1][i] - p[k][i]);
                        pp.1[j * nc + i] = match (rates, on_knot) {
                            (Some(rt), true) => rt[k][i],
                            (Some(rt), false) => rt[k + 1][i],
                            (None, _) => (p[k + 1][i] - p[k][i]) / h,
                        };
                    }
                }
            }
            p_plan = pp;
        }
    }

    // Static pressures at the final point (hold and step feedforward).
    let p_end = algorithms::static_pressures(model, &mut data, &end)
        .map_err(SimError::model(
            "computing the final point's static pressures",
        ))?
        .as_slice()
        .to_vec();

    let p_ff = if ff.enabled {
        let mut out = vec![0.0; n * nc];
        let mut rate = vec![0.0; n * nc];
        match (&p_plan, reference) {
            (Some((p, pdot)), _) => {
                out.copy_from_slice(p);
                rate.copy_from_slice(pdot);
                for j in 0..n {
                    if out[j * nc].is_nan() {
                        out[j * nc..(j + 1) * nc].copy_from_slice(&p_end);
                        rate[j * nc..(j + 1) * nc].iter_mut().for_each(|x| *x = 0.0);
                    }
                }
            }
            (None, Reference::Step { .. }) => {
                for j in 0..n {
                    out[j * nc..(j + 1) * nc].copy_from_slice(&p_end);
                }
            }
            (None, Reference::Trajectory(_)) => {
                // The controller model's inverse dynamics of the resampled reference.
                for j in 0..n {
                    let row = j * nq..(j + 1) * nq;
                    let p = algorithms::pressures(
                        model,
                        &mut data,
                        &q[row.clone()],
                        &qd[row.clone()],
                        &qdd[row],
                    )
                    .map_err(SimError::model(format!("feedforward at joint tick {j}")))?;
                    out[j * nc..(j + 1) * nc].copy_from_slice(p.as_slice());
                }
                // Central differences (one-sided at the ends).
                for j in 0..n {
                    let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
                    if b > a {
                        for i in 0..nc {
                            rate[j * nc + i] =
                                (out[b * nc + i] - out[a * nc + i]) / ((b - a) as f64 * dt);
                        }
                    }
                }
                for j in (span_end + 1)..n {
                    rate[j * nc..(j + 1) * nc].iter_mut().for_each(|x| *x = 0.0);
                }
            }
        }
        for j in 0..n {
            for (i, ch) in act.chambers().iter().enumerate() {
                let x = &mut out[j * nc + i];
                if ff.lag_compensation {
                    *x += lag_scale * ch.tau_p * rate[j * nc + i];
                }
                *x = x.clamp(ch.p_min, ch.p_max);
            }
        }
        Some(out)
    } else {
        None
    };

    let mut tip = Vec::with_capacity(n);
    for j in 0..n {
        let t = algorithms::forward_kinematics(model, &mut data, &q[j * nq..(j + 1) * nq])
            .map_err(SimError::model(format!("reference tip at joint tick {j}")))?;
        tip.push([t.position[0], t.position[1], t.position[2]]);
    }
    Ok(Prepared {
        n,
        q,
        qd,
        p_ff,
        tip,
        span_end,
    })
}
