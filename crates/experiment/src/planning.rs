//! Planning an experiment's task and checking the plan: at the planner's knots and resampled at
//! the 200 Hz joint-controller rate.

use serde::{Deserialize, Serialize};
use softplan_model::RobotModel;
use softplan_optim::Control;
use softplan_planner::{
    CheckSettings, Plan, Planner, PlannerSettings, StepRecord, Task, TaskFile, Trajectory,
};

use crate::error::ExperimentError;
use crate::progress::{Event, Progress};

/// A task planned: the planner's result with the task and the settings it was planned for.
#[derive(Clone, Debug)]
pub struct PlannedTask {
    /// The planner's result (trajectory and summary).
    pub plan: Plan,
    /// The task (goal or way points).
    pub task: Task,
    /// The planner settings in force.
    pub settings: PlannerSettings,
}

impl PlannedTask {
    /// The planned trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.plan.trajectory
    }

    /// The task's targets: its goal, or its way points \[m\].
    pub fn targets(&self) -> Vec<[f64; 3]> {
        match &self.task {
            Task::Waypoints(w) => w.points.clone(),
            Task::Goal { goal } => vec![*goal],
        }
    }
}

/// How a task file is changed before planning.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PlanOptions {
    /// The optimizer backend instead of the task's own.
    pub solver: Option<String>,
    /// At most this many receding-horizon steps (`--quick`: 12).
    pub max_steps: Option<usize>,
}

/// Plan `task_file` on `model` with `options`, reporting each step to `progress` under `label`.
pub fn plan_task(
    model: &dyn RobotModel,
    mut task_file: TaskFile,
    options: &PlanOptions,
    label: &str,
    progress: &dyn Progress,
) -> Result<PlannedTask, ExperimentError> {
    if let Some(s) = &options.solver {
        task_file.planner.solver = s.clone();
    }
    if let Some(m) = options.max_steps {
        task_file.planner.max_steps = task_file.planner.max_steps.min(m);
    }
    let (start, task, settings) = task_file.resolve(model)?;
    let planner = Planner::new(model, settings.clone())?;
    progress.event(&Event::PlanStarted { label });
    let mut observer = |r: &StepRecord<'_>| {
        progress.event(&Event::PlanStep {
            label,
            step: r.step,
            t_s: r.t_s,
            distance_m: r.distance_m,
            target: r.target,
        });
        Control::Continue
    };
    let plan = planner.plan(&start, &task, Some(&mut observer))?;
    progress.event(&Event::PlanFinished {
        label,
        summary: plan.summary(),
    });
    Ok(PlannedTask {
        plan,
        task,
        settings,
    })
}

/// The feasibility checker's verdicts on the planned trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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

/// The feasibility checker on `traj` at its knots and resampled at the 200 Hz controller rate,
/// with the rate limit it was planned with.
pub fn feasibility(
    model: &dyn RobotModel,
    traj: &Trajectory,
    settings: &PlannerSettings,
) -> Result<Feasibility, ExperimentError> {
    let check_settings = CheckSettings {
        rate_limit: settings.rate_limit,
        ..CheckSettings::default()
    };
    let knots = traj.check(model, &check_settings)?;
    let resampled = traj.resample(model, 200.0)?;
    let fine = resampled.check(model, &check_settings)?;
    Ok(Feasibility {
        knots_feasible: knots.feasible,
        knots_violations: knots.violations.len(),
        resampled_200hz_feasible: fine.feasible,
        resampled_200hz_violations: fine.violations.len(),
    })
}
