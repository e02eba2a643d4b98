//! The loop of a run: per pressure tick a joint tick (measure, control, record), the pressure
//! tick (transfer of the reference pressures, valve commands), one plant step with the commands
//! held and the divergence test; then the statistics of the recorded tips.

use std::time::Instant;

use softplan_model::{ModelError, PressureActuation, algorithms};

use super::{PREPARING, Simulation};
use crate::control::pressure_pid::PressurePid;
use crate::control::{OuterController, TickInput};
use crate::error::{SimError, actuation_of};
use crate::output::TimeSeries;
use crate::plant::{PlantData, PlantState};
use crate::result::{RunSummary, RunTiming, SimulationResult};
use crate::settings::DivergenceSettings;
use crate::stats::{ErrorTable, TrackingStatistics};
use crate::valve::CommandKind;
use softplan_model::Rng;

impl Simulation {
    /// Run from an explicit initial plant state with `controller` as the outer loop.
    ///
    /// Per pressure tick `k`: on a joint tick the outer controller's tick (measure, control,
    /// record), then the transfer of its reference pressures and the pressure loop, then one
    /// plant step with the valve commands held and the divergence test.
    pub fn run_from_with(
        &self,
        mut state: PlantState,
        controller: &mut dyn OuterController,
    ) -> Result<SimulationResult, SimError> {
        let model = self.model.as_ref();
        let act = actuation_of(model, PREPARING)?;
        let (nq, nc) = (model.nq(), act.num_chambers());
        if state.q.len() != nq || state.qd.len() != nq || state.p.len() != nc {
            return Err(SimError::DimensionMismatch {
                what: "initial state (q + qd + p)".into(),
                expected: 2 * nq + nc,
                got: state.q.len() + state.qd.len() + state.p.len(),
            });
        }
        let c = &self.settings.controller;
        let dt_p = 1.0 / c.pressure_rate_hz;
        let div = c.joint_divider();
        let mut run = RunBuffers::new(self, act, &state);
        let wall = Instant::now();
        for k in 0..=self.steps {
            let t = k as f64 * dt_p;
            let joint_tick = k.is_multiple_of(div);
            let record = joint_tick && ((k / div).is_multiple_of(run.out_every) || k == self.steps);
            if joint_tick {
                self.joint_tick(&mut run, act, controller, &state, k, t, record)?;
            }
            self.pressure_tick(&mut run, &state, k, t)?;
            if record {
                run.series.reference_pressures.push(&run.p_ref);
                run.series.valve_commands.push(&run.command);
            }
            if k == self.steps {
                break;
            }
            self.plant_step(&mut run.pd, &mut state, &run.command, k, t, dt_p)?;
        }
        let wall_time = wall.elapsed().as_secs_f64();
        Ok(self.result(run, act, controller, wall_time))
    }

    /// One joint tick `j = k / div` at time `t` of the pressure clock: the measured angles and
    /// pressures (with their noise), the outer controller's reference pressures into
    /// `run.p_ref_joint`, the saturation count, and the tip (recorded with the state when
    /// `record`).
    #[allow(clippy::too_many_arguments)]
    fn joint_tick(
        &self,
        run: &mut RunBuffers,
        act: &PressureActuation,
        controller: &mut dyn OuterController,
        state: &PlantState,
        k: usize,
        t: f64,
        record: bool,
    ) -> Result<(), SimError> {
        let s = &self.settings;
        let c = &s.controller;
        let (nq, nc) = (state.q.len(), state.p.len());
        let j = k / c.joint_divider();
        let sig = s.plant.joint_noise;
        for i in 0..nq {
            run.q_meas[i] = state.q[i]
                + if sig > 0.0 {
                    sig * run.noise.normal()
                } else {
                    0.0
                };
        }
        let r = &self.reference;
        let p_ff = r.p_ff.as_ref().map(|v| &v[j * nc..(j + 1) * nc]);
        let sig_p = s.plant.pressure_noise;
        for i in 0..nc {
            run.p_meas_joint[i] = state.p[i]
                + if sig_p > 0.0 {
                    sig_p * run.p_noise.normal()
                } else {
                    0.0
                };
        }
        let input = TickInput {
            tick: j,
            t,
            dt: 1.0 / c.joint_rate_hz,
            q_meas: &run.q_meas,
            p_meas: &run.p_meas_joint,
            q_ref: &r.q[j * nq..(j + 1) * nq],
            qd_ref: &r.qd[j * nq..(j + 1) * nq],
            p_ff,
            tip_ref: r.tip[j],
        };
        controller.tick(&input, &mut run.p_ref_joint)?;
        if act
            .chambers()
            .iter()
            .zip(&run.p_ref_joint)
            .any(|(ch, &x)| x <= ch.p_min || x >= ch.p_max)
        {
            run.saturated_ticks += 1;
        }
        let tip = algorithms::forward_kinematics(
            self.plant.model().as_ref(),
            run.pd.model_data(),
            &state.q,
        )
        .map_err(|source| SimError::ModelAtStep {
            step: k,
            time: self.t0 + t,
            source,
        })?;
        let tip = [tip.position[0], tip.position[1], tip.position[2]];
        run.tips.push(tip);
        run.times.push(self.t0 + t);
        if record {
            let series = &mut run.series;
            series.t.push(self.t0 + t);
            series.q.push(&state.q);
            series.qd.push(&state.qd);
            series.reference_q.push(&r.q[j * nq..(j + 1) * nq]);
            series.pressures.push(&state.p);
            // The pressure loop's reference and command of this tick are pushed after it.
            series.tip.push(&tip);
            series.reference_tip.push(&r.tip[j]);
        }
        Ok(())
    }

    /// One pressure tick: the transfer of the joint controller's reference pressures (every
    /// tick, or at `pressure_command_rate_hz`), then the valve commands: the reference itself for
    /// pressure commands, the pressure PID on the measured pressures for PWM duties.
    fn pressure_tick(
        &self,
        run: &mut RunBuffers,
        state: &PlantState,
        k: usize,
        t: f64,
    ) -> Result<(), SimError> {
        let s = &self.settings;
        match s.controller.pressure_command_rate_hz {
            None => run.p_ref.copy_from_slice(&run.p_ref_joint),
            Some(rate) => {
                if t + 1e-12 >= run.next_transfer {
                    run.p_ref.copy_from_slice(&run.p_ref_joint);
                    run.next_transfer += 1.0 / rate;
                }
            }
        }
        match self.plant.pressure_dynamics().command_kind() {
            CommandKind::PressureCommand => run.command.copy_from_slice(&run.p_ref),
            CommandKind::PwmDuty => {
                let sig = s.plant.pressure_noise;
                for i in 0..state.p.len() {
                    run.p_meas[i] = state.p[i]
                        + if sig > 0.0 {
                            sig * run.noise.normal()
                        } else {
                            0.0
                        };
                }
                run.ppid.update(&run.p_ref, &run.p_meas, &mut run.command);
            }
        }
        if let Some((i, &x)) = run.command.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(SimError::NonFinite {
                step: k,
                time: self.t0 + t,
                quantity: "command",
                index: i,
                value: x,
            });
        }
        Ok(())
    }

    /// One plant period from `t` with `command` held, then the divergence test of the new state.
    fn plant_step(
        &self,
        pd: &mut PlantData,
        state: &mut PlantState,
        command: &[f64],
        k: usize,
        t: f64,
        dt_p: f64,
    ) -> Result<(), SimError> {
        self.plant
            .step(pd, state, command, t, dt_p)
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
        check_state(state, &self.settings.divergence, k, self.t0 + t + dt_p)
    }

    /// The result of a finished run: tracking statistics over the whole run and the reference's
    /// span, the recorded series and the run's summary.
    fn result(
        &self,
        run: RunBuffers,
        act: &PressureActuation,
        controller: &dyn OuterController,
        wall_time: f64,
    ) -> SimulationResult {
        let model = self.model.as_ref();
        let s = &self.settings;
        let RunBuffers {
            pd,
            series,
            tips,
            times,
            saturated_ticks,
            ..
        } = run;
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
        let dt_p = 1.0 / s.controller.pressure_rate_hz;
        let simulated_time = self.steps as f64 * dt_p;
        SimulationResult {
            robot: model.name().to_string(),
            coordinates: model.coordinate_names().to_vec(),
            chambers: act.chambers().iter().map(|c| c.name.clone()).collect(),
            valve_model: self.plant.pressure_dynamics().name().to_string(),
            command_kind: self.plant.pressure_dynamics().command_kind(),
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
        }
    }
}

/// The buffers and noise streams of one run, allocated before its loop (the loop allocates
/// only the recording).
struct RunBuffers {
    pd: PlantData,
    ppid: PressurePid,
    /// The joint angles' noise, and the pressure loop's readings of PWM valves.
    noise: Rng,
    /// The outer controller's pressure readings: a stream of their own.
    p_noise: Rng,
    q_meas: Vec<f64>,
    p_meas: Vec<f64>,
    p_meas_joint: Vec<f64>,
    /// The outer controller's reference pressures, and the pressure loop's copy of them.
    p_ref_joint: Vec<f64>,
    p_ref: Vec<f64>,
    command: Vec<f64>,
    /// Time of the next transfer of reference pressures \[s\].
    next_transfer: f64,
    saturated_ticks: usize,
    /// Joint ticks per recorded sample.
    out_every: usize,
    series: TimeSeries,
    tips: Vec<[f64; 3]>,
    times: Vec<f64>,
}

impl RunBuffers {
    fn new(sim: &Simulation, act: &PressureActuation, state: &PlantState) -> Self {
        let s = &sim.settings;
        let c = &s.controller;
        let (nq, nc) = (state.q.len(), state.p.len());
        let out_every = ((c.joint_rate_hz / s.output_rate_hz).round() as usize).max(1);
        let n_j = sim.reference.n;
        RunBuffers {
            pd: sim.plant.create_data(),
            ppid: PressurePid::new(&c.pressure, act, 1.0 / c.pressure_rate_hz),
            noise: Rng::new(s.plant.seed, 0x0015_e000_0002),
            p_noise: Rng::new(s.plant.seed, 0x0015_e000_0003),
            q_meas: vec![0.0; nq],
            p_meas: vec![0.0; nc],
            p_meas_joint: vec![0.0; nc],
            p_ref_joint: state.p.clone(),
            p_ref: state.p.clone(),
            command: vec![0.0; nc],
            next_transfer: 0.0,
            saturated_ticks: 0,
            out_every,
            series: TimeSeries::with_capacity(nq, nc, n_j / out_every + 2),
            tips: Vec::with_capacity(n_j),
            times: Vec::with_capacity(n_j),
        }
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
