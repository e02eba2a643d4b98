//! Simulated runs: a [`Job`] is one run (reference, settings, controller, aim), [`simulate_all`]
//! runs many on every core; [`execute`] is the experiment's five: the plan tracked by the
//! default controller and by the paper's PID-only cascade on the nominal and the hardware-like
//! plant, and the step-input baseline.

use std::sync::Arc;

use serde::Serialize;
use softplan_model::RobotModel;
use softplan_planner::{Task, Trajectory};
use softplan_sim::{PlantSettings, Reference, Simulation, SimulationResult, SimulationSettings};

use crate::baseline::{Baseline, StepShape, step_reference, step_settle_time};
use crate::bridge::reference;
use crate::controllers::{Aim, Controller, ControllerOptions};
use crate::error::{ExperimentError, Stage};
use crate::progress::SimulationCounter;

/// One independent simulated run.
#[derive(Clone, Debug)]
pub struct Job<'a> {
    /// Output subdirectory (`nominal`, `mpc_hardware_like`, ...).
    pub key: String,
    /// Label in the report, the progress and errors.
    pub label: String,
    /// What the run is, for errors (`simulation`, `step baseline`, ...).
    pub what: &'static str,
    /// The reference.
    pub reference: &'a Reference,
    /// The settings (`settings.controller`: the controller's, [`Controller::settings`]).
    pub settings: SimulationSettings,
    /// The outer controller.
    pub controller: Controller,
    /// What the controller aims at beyond the reference.
    pub aim: Aim<'a>,
}

impl Job<'_> {
    /// Run it.
    pub fn run(&self, model: &Arc<dyn RobotModel>) -> Result<SimulationResult, ExperimentError> {
        let sim =
            Simulation::new(Arc::clone(model), self.reference, &self.settings).stage(|| {
                format!(
                    "preparing the {} ({}) of robot `{}` with default settings",
                    self.what,
                    self.label,
                    model.name()
                )
            })?;
        let run = || -> Result<SimulationResult, ExperimentError> {
            let mut outer = self.controller.build(&sim, &self.aim)?;
            Ok(sim.run_with(outer.as_mut())?)
        };
        run().stage(|| format!("simulating {}", self.label))
    }
}

/// Run every job, on all cores (rayon) when `parallel`, else one after the other; the results
/// (in the jobs' order) are identical either way: each run is deterministic and shares nothing
/// mutable with the others. Each finished run is counted on `counter`.
pub(crate) fn simulate_all(
    model: &Arc<dyn RobotModel>,
    jobs: &[Job<'_>],
    parallel: bool,
    counter: &SimulationCounter<'_>,
) -> Result<Vec<SimulationResult>, ExperimentError> {
    simulate_each(model, jobs, parallel, counter, |_, r| r)
}

/// [`simulate_all`], each result handed to `keep` as soon as its run ends (a study of many draws
/// keeps a few numbers of each, not every recorded series).
pub(crate) fn simulate_each<T: Send>(
    model: &Arc<dyn RobotModel>,
    jobs: &[Job<'_>],
    parallel: bool,
    counter: &SimulationCounter<'_>,
    keep: impl Fn(&Job<'_>, SimulationResult) -> T + Sync,
) -> Result<Vec<T>, ExperimentError> {
    let one = |job: &Job<'_>| -> Result<T, ExperimentError> {
        let result = job.run(model)?;
        counter.finished(&job.label);
        Ok(keep(job, result))
    };
    if parallel {
        use rayon::prelude::*;
        jobs.par_iter().map(one).collect()
    } else {
        jobs.iter().map(one).collect()
    }
}

/// One simulated run of an experiment, with its output key and label.
#[derive(Clone, Debug, Serialize)]
pub struct Run {
    /// Output subdirectory and statistics key.
    pub key: String,
    /// The run's label in the report.
    pub label: String,
    /// What the simulator recorded.
    pub result: SimulationResult,
}

/// The executed runs: nominal, hardware-like, nominal PID only, hardware-like PID only (in this
/// order), and the step baseline.
#[derive(Clone, Debug, Serialize)]
pub struct Executed {
    /// The four runs of the planned trajectory.
    pub runs: Vec<Run>,
    /// The step-input baseline.
    pub step: Run,
    /// What the step baseline's reference was.
    pub step_reference: StepShape,
}

/// Number of runs [`execute`] simulates.
pub const EXECUTED_RUNS: usize = 5;

/// The hardware-like plant of draw `seed`.
pub fn hardware_like(seed: u64) -> PlantSettings {
    PlantSettings {
        seed,
        ..PlantSettings::hardware_like()
    }
}

fn controller(name: &str) -> Controller {
    Controller::new(name, ControllerOptions::default())
        .unwrap_or_else(|_| unreachable!("`{name}` is in the registry and takes no options"))
}

/// Execute the planned trajectory in the four configurations and the step baseline (all five in
/// parallel), each settling `settle` seconds after its reference; `seed` seeds the hardware-like
/// plant.
pub(crate) fn execute(
    model: &Arc<dyn RobotModel>,
    baseline: Baseline,
    task: &Task,
    traj: &Trajectory,
    seed: u64,
    settle: f64,
    counter: &SimulationCounter<'_>,
) -> Result<Executed, ExperimentError> {
    let planned = reference(traj);
    let configs = [
        (
            "nominal",
            "nominal plant, PID + feedforward",
            PlantSettings::nominal(),
            "pid",
        ),
        (
            "hardware_like",
            "hardware-like plant, PID + feedforward",
            hardware_like(seed),
            "pid",
        ),
        (
            "nominal_pid_only",
            "nominal plant, PID only (paper-pid)",
            PlantSettings::nominal(),
            "paper-pid",
        ),
        (
            "hardware_like_pid_only",
            "hardware-like plant, PID only",
            hardware_like(seed),
            "paper-pid",
        ),
    ];
    // Step baseline: the same PID gains, a step (line) or a series of steps (circle).
    let step_ref = step_reference(model.as_ref(), baseline, task, traj)?;
    let pid_only = controller("paper-pid");
    let mut jobs: Vec<Job<'_>> = configs
        .into_iter()
        .map(|(key, label, plant, name)| {
            let controller = controller(name);
            Job {
                key: key.into(),
                label: label.into(),
                what: "simulation",
                reference: &planned,
                settings: SimulationSettings {
                    plant,
                    controller: controller.settings(),
                    settle_time_s: settle,
                    ..SimulationSettings::default()
                },
                controller,
                aim: Aim::Reference,
            }
        })
        .collect();
    jobs.push(Job {
        key: "step_baseline".into(),
        label: "step baseline".into(),
        what: "step baseline",
        reference: &step_ref,
        settings: SimulationSettings {
            plant: PlantSettings::nominal(),
            controller: pid_only.settings(),
            settle_time_s: step_settle_time(&step_ref, traj.duration(), settle),
            ..SimulationSettings::default()
        },
        controller: pid_only,
        aim: Aim::Reference,
    });
    // The five runs are independent: on every core, each deterministic on its own.
    let mut results = simulate_all(model, &jobs, true, counter)?;
    let step_result = results.pop().ok_or_else(|| {
        ExperimentError::invalid("runs", "none", "the step baseline's result is missing")
    })?;
    let runs: Vec<Run> = jobs
        .iter()
        .zip(results)
        .map(|(job, result)| Run {
            key: job.key.clone(),
            label: job.label.clone(),
            result,
        })
        .collect();
    let step_job = &jobs[jobs.len() - 1];
    let step = Run {
        key: step_job.key.clone(),
        label: step_job.label.clone(),
        result: step_result,
    };
    Ok(Executed {
        runs,
        step,
        step_reference: StepShape::of(task),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Event;
    use softplan_model::SoftArm;
    use softplan_sim::ReferenceTrajectory;

    /// A short smooth move with the model's pressures (a stand-in for a plan).
    fn short_move(arm: &SoftArm) -> Reference {
        let q0 = [0.3, -0.3, 0.2, 0.0, 0.1, 0.0];
        let q1 = [0.2, -0.2, 0.3, 0.1, 0.0, 0.1];
        Reference::Trajectory(
            ReferenceTrajectory::minimum_jerk(&q0, &q1, 0.6, 0.1)
                .with_model_pressures(arm)
                .unwrap(),
        )
    }

    /// The experiment's four plant/controller combinations and a step.
    fn jobs<'a>(line: &'a Reference, step: &'a Reference) -> Vec<Job<'a>> {
        let mut jobs = Vec::new();
        for (key, plant, name) in [
            ("n", PlantSettings::nominal(), "pid"),
            ("h", hardware_like(7), "pid"),
            ("np", PlantSettings::nominal(), "paper-pid"),
            ("hp", hardware_like(7), "paper-pid"),
        ] {
            let c = controller(name);
            jobs.push(Job {
                key: key.into(),
                label: key.into(),
                what: "simulation",
                reference: line,
                settings: SimulationSettings {
                    plant,
                    controller: c.settings(),
                    settle_time_s: 0.2,
                    ..SimulationSettings::default()
                },
                controller: c,
                aim: Aim::Reference,
            });
        }
        let c = controller("paper-pid");
        jobs.push(Job {
            key: "s".into(),
            label: "s".into(),
            what: "step baseline",
            reference: step,
            settings: SimulationSettings {
                controller: c.settings(),
                settle_time_s: 0.5,
                ..SimulationSettings::default()
            },
            controller: c,
            aim: Aim::Reference,
        });
        jobs
    }

    /// The result without its wall-clock timing (the only field that may differ between runs).
    fn untimed(mut r: SimulationResult) -> SimulationResult {
        r.summary.timing = Default::default();
        r
    }

    #[test]
    fn parallel_runs_are_bit_identical_to_serial_runs_and_each_is_counted() {
        let arm = SoftArm::default_robot();
        let model: Arc<dyn RobotModel> = Arc::new(arm.clone());
        let line = short_move(&arm);
        let step = Reference::Step {
            from: vec![0.3, -0.3, 0.2, 0.0, 0.1, 0.0],
            to: vec![0.2, -0.2, 0.3, 0.1, 0.0, 0.1],
        };
        let jobs = jobs(&line, &step);
        let events = std::sync::Mutex::new(Vec::new());
        let record = |e: &Event<'_>| {
            if let Event::SimulationFinished { done, total, .. } = e {
                events.lock().unwrap().push((*done, *total));
            }
        };
        let counter = SimulationCounter::start(&record, 2 * jobs.len());
        let serial = simulate_all(&model, &jobs, false, &counter).unwrap();
        let parallel = simulate_all(&model, &jobs, true, &counter).unwrap();
        counter.finish();
        let mut seen = events.into_inner().unwrap();
        seen.sort();
        assert_eq!(seen, (1..=10).map(|d| (d, 10)).collect::<Vec<_>>());
        assert_eq!(serial.len(), jobs.len());
        for (k, (a, b)) in serial.into_iter().zip(parallel).enumerate() {
            let (a, b) = (untimed(a), untimed(b));
            // Every number: statistics, counters, every recorded sample.
            assert!(a == b, "job {k} differs between serial and parallel runs");
            assert!(a.series.t.len() > 10);
        }
    }

    #[test]
    fn the_registry_pid_is_the_simulators_own_default_loop() {
        let arm = SoftArm::default_robot();
        let model: Arc<dyn RobotModel> = Arc::new(arm.clone());
        let line = short_move(&arm);
        for name in ["pid", "paper-pid"] {
            let c = controller(name);
            let settings = SimulationSettings {
                plant: hardware_like(3),
                controller: c.settings(),
                settle_time_s: 0.2,
                ..SimulationSettings::default()
            };
            let own = Simulation::new(Arc::clone(&model), &line, &settings)
                .unwrap()
                .run()
                .unwrap();
            let via = c
                .simulate(&model, &line, &settings, &Aim::Reference)
                .unwrap();
            assert!(untimed(own) == untimed(via), "{name}");
        }
    }

    #[test]
    fn a_failing_job_is_reported_with_its_label() {
        let arm = SoftArm::default_robot();
        let model: Arc<dyn RobotModel> = Arc::new(arm.clone());
        let line = short_move(&arm);
        let step = line.clone();
        let mut jobs = jobs(&line, &step);
        jobs[2].settings.output_rate_hz = -1.0;
        let counter = SimulationCounter::start(&(), jobs.len());
        let err = simulate_all(&model, &jobs, true, &counter).unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("(np)") && msg.contains("output_rate_hz"),
            "{msg}"
        );
    }
}
