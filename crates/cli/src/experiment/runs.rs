//! Planning the experiment's trajectory, checking it, and executing it in the simulator: the four
//! controller/plant configurations and the step-input baseline.

use std::path::Path;
use std::sync::Arc;

use anyhow::{Context, bail};
use serde::Serialize;
use softplan_model::{IkSettings, RobotModel, inverse_kinematics};
use softplan_optim::Control;
use softplan_planner::{
    CheckSettings, Plan, Planner, PlannerSettings, StaticIkSettings, StepRecord, Task, TaskFile,
    Trajectory, static_ik,
};
use softplan_sim::{
    ControllerSettings, PlantSettings, Reference, ReferenceTrajectory, Simulation,
    SimulationResult, SimulationSettings,
};

use crate::progress;
use crate::reference::reference_of;

/// The feasibility checker's verdicts on the planned trajectory.
#[derive(Serialize)]
pub struct Feasibility {
    /// At the planner's knots.
    pub knots_feasible: bool,
    /// Number of violations at the knots.
    pub knots_violations: usize,
    /// Resampled at 200 Hz.
    pub resampled_200hz_feasible: bool,
    /// Number of violations at 200 Hz.
    pub resampled_200hz_violations: usize,
}

/// The plan and what it was planned for.
pub struct Planned {
    /// The plan (trajectory and summary).
    pub plan: Plan,
    /// The task (goal or way points).
    pub task: Task,
    /// The planner settings in force.
    pub settings: PlannerSettings,
}

/// One simulated run of the planned trajectory.
pub struct Run {
    /// The run's label in the report.
    pub label: &'static str,
    /// What the simulator recorded.
    pub result: SimulationResult,
}

/// The executed runs: nominal, hardware-like, nominal PID only, hardware-like PID only (in this
/// order), and the step baseline.
pub struct Executed {
    /// The four runs of the planned trajectory.
    pub runs: Vec<Run>,
    /// The step-input baseline.
    pub step: SimulationResult,
    /// What the step baseline's reference was.
    pub step_reference: StepShape,
}

/// The shape of the step baseline's reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepShape {
    /// One step to the goal's configuration.
    Single,
    /// A series of steps through this many way points.
    Series(usize),
}

/// How the step-input baseline finds the configuration of each target.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Baseline {
    /// Plain inverse kinematics from the previous configuration (the paper's `line` and
    /// `circle`, as they have always been run).
    Ik,
    /// A goal: plain IK as above; way points: static IK (`softplan_planner::static_ik`), the
    /// configuration at rest with the tip at the point and static pressures inside the limits.
    StaticIk,
}

/// Plan the task file (with `solver` instead of its own, and at most 12 steps when `quick`);
/// `label` names the planning stage in the progress output.
pub fn plan(
    arm: &dyn RobotModel,
    mut task_file: TaskFile,
    label: &str,
    solver: Option<&str>,
    quick: bool,
) -> anyhow::Result<Planned> {
    if let Some(s) = solver {
        task_file.planner.solver = s.to_string();
    }
    if quick {
        task_file.planner.max_steps = task_file.planner.max_steps.min(12);
    }
    let (start, task, settings) = task_file.resolve(arm)?;
    let planner = Planner::new(arm, settings.clone())?;
    // The step count is known only when the plan ends: a spinner with the distance left.
    let mut bar = progress::Bar::new(&format!("planning {label}"), 0);
    let mut observer = |r: &StepRecord<'_>| {
        bar.set(
            r.step,
            &format!("t = {:5.2} s, distance {:.3} m", r.t_s, r.distance_m),
        );
        Control::Continue
    };
    let plan: Plan = planner.plan(&start, &task, Some(&mut observer))?;
    bar.finish(&format!(
        "{} after {} steps, {:.2} s planned, final distance {:.4} m",
        plan.summary().outcome.as_str(),
        plan.summary().steps,
        plan.summary().duration_s,
        plan.summary().final_distance_m
    ));
    Ok(Planned {
        plan,
        task,
        settings,
    })
}

/// The feasibility checker at the knots and resampled at the 200 Hz controller rate.
pub fn feasibility(
    arm: &dyn RobotModel,
    traj: &Trajectory,
    settings: &PlannerSettings,
) -> anyhow::Result<Feasibility> {
    let check_settings = CheckSettings {
        rate_limit: settings.rate_limit,
        ..CheckSettings::default()
    };
    let knots = traj.check(arm, &check_settings)?;
    let resampled = traj.resample(arm, 200.0)?;
    let fine = resampled.check(arm, &check_settings)?;
    Ok(Feasibility {
        knots_feasible: knots.feasible,
        knots_violations: knots.violations.len(),
        resampled_200hz_feasible: fine.feasible,
        resampled_200hz_violations: fine.violations.len(),
    })
}

/// Execute the planned trajectory in the four configurations and the step baseline, each settling
/// `settle` seconds after its reference, writing each run's files under `out_dir/<key>`.
pub fn execute(
    model: &Arc<dyn RobotModel>,
    baseline: Baseline,
    task: &Task,
    traj: &Trajectory,
    seed: u64,
    settle: f64,
    out_dir: &Path,
) -> anyhow::Result<Executed> {
    let arm: &dyn RobotModel = model.as_ref();
    let reference = Reference::Trajectory(reference_of(traj));
    let hardware = PlantSettings {
        seed,
        ..PlantSettings::hardware_like()
    };
    let default_ctl = ControllerSettings::default();
    let pid_only = ControllerSettings::paper_pid();
    let configs: [(
        &'static str,
        &'static str,
        PlantSettings,
        ControllerSettings,
    ); 4] = [
        (
            "nominal",
            "nominal plant, PID + feedforward",
            PlantSettings::nominal(),
            default_ctl.clone(),
        ),
        (
            "hardware_like",
            "hardware-like plant, PID + feedforward",
            hardware.clone(),
            default_ctl,
        ),
        (
            "nominal_pid_only",
            "nominal plant, PID only (paper-pid)",
            PlantSettings::nominal(),
            pid_only.clone(),
        ),
        (
            "hardware_like_pid_only",
            "hardware-like plant, PID only",
            hardware,
            pid_only.clone(),
        ),
    ];
    // Step baseline: the same PID gains, a step (line) or a series of steps (circle).
    let step_ref = step_reference(arm, baseline, task, traj)?;
    let step_reference = match task {
        Task::Goal { .. } => StepShape::Single,
        Task::Waypoints(w) => StepShape::Series(w.points.len()),
    };
    let duration = traj.duration();
    let step_settings = SimulationSettings {
        plant: PlantSettings::nominal(),
        controller: pid_only,
        settle_time_s: match &step_ref {
            Reference::Step { .. } => duration + settle,
            Reference::Trajectory(r) => {
                (duration - r.t.last().copied().unwrap_or(0.0)).max(0.0) + settle
            }
        },
        ..SimulationSettings::default()
    };
    let mut jobs: Vec<Job> = configs
        .into_iter()
        .map(|(key, label, plant, controller)| Job {
            key,
            label,
            what: "simulation",
            reference: reference.clone(),
            settings: SimulationSettings {
                plant,
                controller,
                settle_time_s: settle,
                ..SimulationSettings::default()
            },
        })
        .collect();
    jobs.push(Job {
        key: "step_baseline",
        label: "step baseline",
        what: "step baseline",
        reference: step_ref,
        settings: step_settings,
    });
    // The five runs are independent: on every core (rayon), each deterministic on its own.
    let total = jobs.len();
    let sim_bar = std::sync::Mutex::new(progress::Bar::new("simulating", total));
    let done = std::sync::atomic::AtomicUsize::new(0);
    let mut results = simulate_all(model, &jobs, true, |label| {
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        if let Ok(mut bar) = sim_bar.lock() {
            bar.set(n, label);
        }
    })?;
    for (job, result) in jobs.iter().zip(&results) {
        result.write_files(&out_dir.join(job.key))?;
    }
    if let Ok(mut bar) = sim_bar.lock() {
        bar.finish(&format!("{total} runs"));
    }
    let step = results.pop().context("the step baseline's result")?;
    let runs = jobs
        .iter()
        .zip(results)
        .map(|(job, result)| Run {
            label: job.label,
            result,
        })
        .collect();
    Ok(Executed {
        runs,
        step,
        step_reference,
    })
}

/// One independent simulated run of an experiment.
pub struct Job {
    /// Output subdirectory.
    pub key: &'static str,
    /// Label in the report and the progress output.
    pub label: &'static str,
    /// What the run is, for error messages (`simulation`, `step baseline`).
    pub what: &'static str,
    /// The reference.
    pub reference: Reference,
    /// The settings.
    pub settings: SimulationSettings,
}

/// Run every job, on all cores (rayon) when `parallel`, else one after the other; the results
/// (in the jobs' order) are identical either way: each run is deterministic and shares nothing
/// mutable with the others. `finished` is called with each job's label as it completes.
pub fn simulate_all(
    model: &Arc<dyn RobotModel>,
    jobs: &[Job],
    parallel: bool,
    finished: impl Fn(&str) + Sync,
) -> anyhow::Result<Vec<SimulationResult>> {
    let one = |job: &Job| -> anyhow::Result<SimulationResult> {
        let sim = Simulation::new(Arc::clone(model), &job.reference, &job.settings).with_context(
            || {
                format!(
                    "preparing the {} ({}) of robot `{}` with default settings",
                    job.what,
                    job.label,
                    model.name()
                )
            },
        )?;
        let result = sim
            .run()
            .with_context(|| format!("simulating {}", job.label))?;
        finished(job.label);
        Ok(result)
    };
    if parallel {
        use rayon::prelude::*;
        jobs.par_iter().map(one).collect()
    } else {
        jobs.iter().map(one).collect()
    }
}

/// The step-input baseline: a joint-angle step to the goal's IK configuration (a goal task), or a
/// series of steps through the way points' configurations (plain IK for the paper's circle, static
/// IK for a task file, see [`Baseline`]), evenly spaced over the planned duration, each a 5 ms
/// ramp with zero velocity at both ends.
fn step_reference(
    arm: &dyn RobotModel,
    baseline: Baseline,
    task: &Task,
    traj: &Trajectory,
) -> anyhow::Result<Reference> {
    let from = traj.q.first().cloned().context("empty trajectory")?;
    let last = traj.q.last().cloned().context("empty trajectory")?;
    let mut data = arm.create_data();
    let ik = IkSettings {
        seeds: 4,
        ..IkSettings::default()
    };
    let solve = |data: &mut softplan_model::Data, p: [f64; 3], seed: &[f64]| {
        inverse_kinematics(arm, data, p, Some(seed), &ik)
    };
    match task {
        Task::Goal { goal } => {
            let sol = solve(&mut data, *goal, &last)?;
            if !sol.converged {
                bail!(
                    "goal {goal:?} has no IK solution (residual {:.3e} m)",
                    sol.residual
                );
            }
            Ok(Reference::Step { from, to: sol.q })
        }
        Task::Waypoints(w) => {
            let pts = &w.points;
            let n = pts.len();
            let dur = traj.duration().max(n as f64 * 0.1);
            let ramp = 0.005;
            let mut t = vec![0.0];
            let mut q = vec![from.clone()];
            let mut prev = from.clone();
            for (k, p) in pts.iter().enumerate() {
                let qk = match baseline {
                    Baseline::Ik => solve(&mut data, *p, &prev)?.q,
                    Baseline::StaticIk => static_ik(
                        arm,
                        *p,
                        Some(&prev),
                        &StaticIkSettings::default(),
                    )
                    .with_context(|| {
                        format!("step baseline: way point {k} at {p:?} has no static configuration")
                    })?
                    .q,
                };
                let tk = dur * k as f64 / n as f64;
                if k > 0 {
                    t.push(tk);
                    q.push(prev.clone());
                }
                t.push(tk + ramp);
                q.push(qk.clone());
                prev = qk;
            }
            let qd = vec![vec![0.0; from.len()]; t.len()];
            Ok(Reference::Trajectory(ReferenceTrajectory {
                t,
                q,
                qd,
                qdd: None,
                pressures: None,
                p_dot: None,
                tip: None,
            }))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use softplan_model::SoftArm;
    use softplan_sim::paper_line_reference;

    /// The experiment's four plant/controller runs and a step, on a short line.
    fn jobs(arm: &SoftArm) -> Vec<Job> {
        let line = Reference::Trajectory(paper_line_reference(arm, 0.6, 0.1).unwrap());
        let (a, b) = softplan_sim::paper_line_configurations(arm).unwrap();
        let hardware = PlantSettings {
            seed: 7,
            ..PlantSettings::hardware_like()
        };
        let mut jobs = Vec::new();
        for (key, plant, controller) in [
            ("n", PlantSettings::nominal(), ControllerSettings::default()),
            ("h", hardware.clone(), ControllerSettings::default()),
            (
                "np",
                PlantSettings::nominal(),
                ControllerSettings::paper_pid(),
            ),
            ("hp", hardware.clone(), ControllerSettings::paper_pid()),
        ] {
            jobs.push(Job {
                key,
                label: key,
                what: "simulation",
                reference: line.clone(),
                settings: SimulationSettings {
                    plant,
                    controller,
                    settle_time_s: 0.2,
                    ..SimulationSettings::default()
                },
            });
        }
        jobs.push(Job {
            key: "s",
            label: "s",
            what: "step baseline",
            reference: Reference::Step { from: a, to: b },
            settings: SimulationSettings {
                controller: ControllerSettings::paper_pid(),
                settle_time_s: 0.5,
                ..SimulationSettings::default()
            },
        });
        jobs
    }

    /// The result without its wall-clock timing (the only field that may differ between runs).
    fn untimed(mut r: SimulationResult) -> SimulationResult {
        r.summary.timing = Default::default();
        r
    }

    #[test]
    fn parallel_runs_are_bit_identical_to_serial_runs() {
        let arm = SoftArm::default_robot();
        let model: Arc<dyn RobotModel> = Arc::new(arm.clone());
        let jobs = jobs(&arm);
        let serial = simulate_all(&model, &jobs, false, |_| ()).unwrap();
        let parallel = simulate_all(&model, &jobs, true, |_| ()).unwrap();
        assert_eq!(serial.len(), jobs.len());
        for (k, (a, b)) in serial.into_iter().zip(parallel).enumerate() {
            let (a, b) = (untimed(a), untimed(b));
            // Every number: statistics, counters, every recorded sample.
            assert!(a == b, "job {k} differs between serial and parallel runs");
            assert_eq!(
                serde_json::to_string(&a).unwrap(),
                serde_json::to_string(&b).unwrap()
            );
            assert!(a.series.t.len() > 10);
        }
    }

    #[test]
    fn a_failing_job_is_reported_with_its_label() {
        let arm = SoftArm::default_robot();
        let model: Arc<dyn RobotModel> = Arc::new(arm.clone());
        let mut jobs = jobs(&arm);
        jobs[2].settings.output_rate_hz = -1.0;
        let err = simulate_all(&model, &jobs, true, |_| ()).unwrap_err();
        let msg = format!("{err:#}");
        assert!(msg.contains("(np)"), "{msg}");
    }
}
