//! An experiment end to end: plan the task, check the plan, execute it in the nominal and the
//! hardware-like plant with the default controller and with the paper's PID-only cascade, execute
//! the step-input baseline, optionally the closed-loop replanner's rows and a Monte-Carlo study,
//! and gather the statistics. [`run`] reads top to bottom; nothing is written (see
//! [`crate::layout`]) and nothing printed (see [`crate::progress`]).

use std::sync::Arc;

use serde::Serialize;
use softplan_model::RobotModel;
use softplan_planner::TaskFile;

use crate::baseline::Baseline;
use crate::closed_loop::{self, CLOSED_LOOP_RUNS, ClosedLoopRun, ClosedLoopSpec};
use crate::error::{ExperimentError, Stage};
use crate::monte_carlo::{self, MonteCarloSpec};
use crate::paper::{self, PaperExperiment};
use crate::planning::{PlanOptions, PlannedTask, feasibility, plan_task};
use crate::progress::{Progress, SimulationCounter};
use crate::runs::{EXECUTED_RUNS, Executed, execute};
use crate::statistics::ExperimentStatistics;

/// Which of the paper's experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Which {
    /// Experiment 1: a single way point (preset `paper-line`, Table I, Figs. 4-5).
    Line,
    /// Experiment 2: a circle of way points (preset `paper-circle`, Table II, Figs. 6-7).
    Circle,
}

/// What an experiment runs.
#[derive(Clone, Debug)]
pub struct ExperimentSpec {
    /// Its name (`line`, `circle`, or the task file's `name`).
    pub name: String,
    /// What the planning stage is called in the progress (the preset's or the task's name).
    pub label: String,
    /// The task file (a preset for the paper's experiments).
    pub task_file: TaskFile,
    /// The paper's reference numbers (the paper's two experiments only).
    pub paper: Option<PaperExperiment>,
    /// How the step-input baseline reaches its configurations.
    pub baseline: Baseline,
    /// The optimizer backend instead of the task's.
    pub solver: Option<String>,
    /// A shortened run for smoke tests: at most 12 planning steps, 0.5 s of settling.
    pub quick: bool,
    /// Seed of the hardware-like plant (parameter draws and noise); the first of a
    /// Monte-Carlo study.
    pub seed: u64,
    /// The closed-loop replanner's rows.
    pub closed_loop: Option<ClosedLoopSpec>,
    /// A Monte-Carlo study over hardware-like draws.
    pub monte_carlo: Option<MonteCarloSpec>,
}

impl ExperimentSpec {
    /// One of the paper's experiments with its preset, its published numbers and the plain-IK
    /// step baseline; seed 1, no closed loop, no study.
    pub fn paper(which: Which) -> Result<Self, ExperimentError> {
        let (name, preset, numbers) = match which {
            Which::Line => ("line", "paper-line", paper::LINE),
            Which::Circle => ("circle", "paper-circle", paper::CIRCLE),
        };
        Ok(ExperimentSpec {
            name: name.into(),
            label: preset.into(),
            paper: Some(numbers),
            baseline: Baseline::Ik,
            ..Self::task(softplan_planner::preset(preset)?)
        })
    }

    /// Any task file, named by its `name`, with the static-IK step baseline.
    pub fn task(task_file: TaskFile) -> Self {
        ExperimentSpec {
            name: task_file.name.clone(),
            label: task_file.name.clone(),
            task_file,
            paper: None,
            baseline: Baseline::StaticIk,
            solver: None,
            quick: false,
            seed: 1,
            closed_loop: None,
            monte_carlo: None,
        }
    }

    /// The hold after each reference \[s\].
    pub fn settle_s(&self) -> f64 {
        if self.quick { 0.5 } else { 2.0 }
    }

    /// Number of simulated runs: the five of every experiment, the closed-loop rows and the
    /// Monte-Carlo study.
    pub fn simulations(&self) -> usize {
        EXECUTED_RUNS
            + self.closed_loop.as_ref().map_or(0, |_| CLOSED_LOOP_RUNS)
            + self.monte_carlo.as_ref().map_or(0, MonteCarloSpec::runs)
    }
}

/// An experiment's results.
#[derive(Clone, Debug, Serialize)]
pub struct Experiment {
    /// The statistics (`softplan experiment --json`, `statistics.json`).
    pub statistics: ExperimentStatistics,
    /// The plan and its task.
    #[serde(serialize_with = "plan_of")]
    pub planned: PlannedTask,
    /// The task's targets (goal or way points) \[m\].
    pub targets: Vec<[f64; 3]>,
    /// The four runs of the plan and the step baseline.
    pub executed: Executed,
    /// The closed-loop replanner's runs (empty without it).
    pub closed_loop: Vec<ClosedLoopRun>,
    /// How the step baseline was built (for the report).
    pub baseline: Baseline,
}

/// A planned task as the planner's result: its outcome and its trajectory (with the summary).
fn plan_of<S: serde::Serializer>(p: &PlannedTask, s: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeStruct;
    let mut m = s.serialize_struct("Plan", 2)?;
    m.serialize_field("outcome", &p.plan.outcome)?;
    m.serialize_field("trajectory", &p.plan.trajectory)?;
    m.end()
}

/// Run the experiment of `spec` on `model`, reporting to `progress`.
pub fn run(
    model: &Arc<dyn RobotModel>,
    spec: &ExperimentSpec,
    progress: &dyn Progress,
) -> Result<Experiment, ExperimentError> {
    // 1. Plan.
    let options = PlanOptions {
        solver: spec.solver.clone(),
        max_steps: spec.quick.then_some(12),
    };
    let planned = plan_task(
        model.as_ref(),
        spec.task_file.clone(),
        &options,
        &spec.label,
        progress,
    )?;
    let traj = planned.trajectory();
    let targets = planned.targets();

    // 2. Feasibility at the knots and at the controller rate.
    let feasibility =
        feasibility(model.as_ref(), traj, &planned.settings).stage(|| "checking the plan")?;

    // 3. Execute: the four controller/plant runs and the step baseline, the closed-loop rows,
    //    the Monte-Carlo draws; one count for all of them.
    let settle = spec.settle_s();
    let counter = SimulationCounter::start(progress, spec.simulations());
    let executed = execute(
        model,
        spec.baseline,
        &planned.task,
        traj,
        spec.seed,
        settle,
        &counter,
    )?;
    let closed_loop = match &spec.closed_loop {
        Some(c) => closed_loop::execute(model, c, traj, &targets, spec.seed, settle, &counter)?,
        None => Vec::new(),
    };
    let monte_carlo = match &spec.monte_carlo {
        Some(m) => Some(monte_carlo::run(
            model, traj, m, spec.seed, settle, true, &counter,
        )?),
        None => None,
    };
    counter.finish();

    // 4. Statistics.
    let mut statistics = ExperimentStatistics::new(
        &spec.name,
        spec.quick,
        &planned.plan,
        feasibility,
        &executed,
        spec.paper.as_ref(),
    );
    statistics.add_closed_loop(&closed_loop);
    statistics.monte_carlo = monte_carlo;
    Ok(Experiment {
        statistics,
        targets,
        planned,
        executed,
        closed_loop,
        baseline: spec.baseline,
    })
}
