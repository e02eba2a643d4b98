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
    let mut runs = Vec::new();
    let total = configs.len() + 1;
    let mut sim_bar = progress::Bar::new("simulating", total);
    for (i, (key, label, plant, controller)) in configs.into_iter().enumerate() {
        sim_bar.set(i, label);
        let s = SimulationSettings {
            plant,
            controller,
            settle_time_s: settle,
            ..SimulationSettings::default()
        };
        let sim = Simulation::new(Arc::clone(model), &reference, &s).with_context(|| {
            format!(
                "preparing the simulation ({label}) of robot `{}` with default settings",
                arm.name()
            )
        })?;
        let result = sim.run().with_context(|| format!("simulating {label}"))?;
        result.write_files(&out_dir.join(key))?;
        runs.push(Run { label, result });
    }
    // Step baseline: the same PID gains, a step (line) or a series of steps (circle).
    sim_bar.set(total - 1, "step baseline");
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
    let step = Simulation::new(Arc::clone(model), &step_ref, &step_settings)
        .with_context(|| {
            format!(
                "preparing the step baseline of robot `{}` with default settings",
                arm.name()
            )
        })?
        .run()
        .context("simulating the step baseline")?;
    step.write_files(&out_dir.join("step_baseline"))?;
    sim_bar.finish(&format!("{} runs", total));
    Ok(Executed {
        runs,
        step,
        step_reference,
    })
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
