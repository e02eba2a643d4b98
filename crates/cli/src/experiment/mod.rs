//! `softplan experiment line | circle`: the paper's two experiments end to end (plan, execute in
//! the nominal and hardware-like plants with and without the lag-compensated feedforward, execute
//! the step-input baseline), with the statistics, `report.md` and plots.
//!
//! [`run`] reads top to bottom; the planning and the simulated runs are in [`runs`], the
//! statistics, report and JSON in [`report`], the figures in [`plots`].

mod plots;
mod report;
mod runs;

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use clap::{Args, ValueEnum};
use softplan_planner::Task;

use crate::files::write_text;
use crate::paper::{self, PaperExperiment};
use crate::{output, robot};

/// Which of the paper's experiments.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Which {
    /// Experiment 1: a single way point (preset `paper-line`, Table I, Figs. 4-5).
    Line,
    /// Experiment 2: a circle of way points (preset `paper-circle`, Table II, Figs. 6-7).
    Circle,
}

/// Arguments of `softplan experiment`.
#[derive(Debug, Args)]
pub struct ExperimentArgs {
    /// The experiment.
    #[arg(value_enum)]
    which: Which,
    /// Robot description (`.toml`); default: the shipped robots/bellows_arm.toml.
    #[arg(long)]
    robot: Option<PathBuf>,
    /// Optimizer backend (see `softplan solvers`); default: the planner's default.
    #[arg(long)]
    solver: Option<String>,
    /// Output directory; default `out/experiment-<which>`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Seed of the hardware-like plant (parameter draws and noise).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// A shortened run for smoke tests (fewer planning steps, short settling).
    #[arg(long)]
    quick: bool,
    /// Print the statistics as JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Run `softplan experiment`.
pub fn run(a: ExperimentArgs) -> anyhow::Result<()> {
    let wall = Instant::now();
    let (name, preset, paper_numbers): (&'static str, &str, PaperExperiment) = match a.which {
        Which::Line => ("line", "paper-line", paper::LINE),
        Which::Circle => ("circle", "paper-circle", paper::CIRCLE),
    };
    let arm = robot::load(a.robot.as_deref(), None)?;
    let out_dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/experiment-{name}")));
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("creating output directory {}", out_dir.display()))?;

    // 1. Plan.
    let planned = runs::plan(arm.as_ref(), preset, a.solver.as_deref(), a.quick)?;
    let traj = &planned.plan.trajectory;
    write_text(&out_dir.join("trajectory.json"), &traj.to_json()?)?;
    write_text(&out_dir.join("trajectory.csv"), &traj.to_csv())?;

    // 2. Feasibility at the knots and at the controller rate.
    let feasibility = runs::feasibility(arm.as_ref(), traj, &planned.settings)?;

    // 3. Execute: the four controller/plant runs, then the step baseline.
    let settle = if a.quick { 0.5 } else { 2.0 };
    let executed = runs::execute(&arm, a.which, &planned.task, traj, a.seed, settle, &out_dir)?;

    // 4. Statistics.
    let stats = report::statistics(
        name,
        a.quick,
        &planned.plan,
        feasibility,
        &executed,
        &paper_numbers,
    );
    write_text(
        &out_dir.join("statistics.json"),
        &serde_json::to_string_pretty(&stats)?,
    )?;

    // 5. Plots and report.
    let waypoints: Vec<[f64; 3]> = match &planned.task {
        Task::Waypoints(w) => w.points.clone(),
        Task::Goal { goal } => vec![*goal],
    };
    let plots = plots::write_plots(
        &out_dir,
        name,
        traj,
        &executed,
        arm.as_ref(),
        &waypoints,
        paper_numbers.planned_duration_s,
    )?;
    let report = report::markdown(
        name,
        &stats,
        &executed.runs,
        &plots,
        wall.elapsed().as_secs_f64(),
    );
    write_text(&out_dir.join("report.md"), &report)?;

    if a.json {
        output::json(&stats)?;
    } else {
        output::line(report::table(&stats))?;
        output::line(format!("report: {}", out_dir.join("report.md").display()))?;
    }
    Ok(())
}
