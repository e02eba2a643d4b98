//! `softplan experiment line | circle | --task FILE`: the paper's two experiments, or any task
//! file, end to end (plan, execute in the nominal and hardware-like plants with and without the
//! lag-compensated feedforward, execute the step-input baseline), with the statistics,
//! `report.md` and plots. The paper's reference numbers appear for `line` and `circle` only.
//!
//! [`run`] reads top to bottom; the planning and the simulated runs are in [`runs`], the
//! statistics, report and JSON in [`report`], the figures in [`plots`].

pub mod mpc;
pub mod plots;
mod report;
mod runs;
pub mod seeds;

/// The experiment's targets (goal or way points), for `softplan plot` to redraw the figures.
pub const TARGETS_FILE: &str = "targets.json";

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use softplan_planner::{Task, TaskFile};

use plots::{FigureData, Tracked};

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
    /// The paper's experiment (`line` or `circle`); or give `--task FILE`.
    #[arg(value_enum, required_unless_present = "task", conflicts_with = "task")]
    which: Option<Which>,
    /// A task file (TOML, as `softplan plan --task` reads): goal, way points or circle.
    #[arg(long)]
    task: Option<PathBuf>,
    /// Robot description (`.toml`); default: the shipped robots/bellows_arm.toml.
    #[arg(long)]
    robot: Option<PathBuf>,
    /// Optimizer backend (see `softplan solvers`); default: the planner's default.
    #[arg(long)]
    solver: Option<String>,
    /// Output directory; default `out/experiment-<name>` (the task file's `name`).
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
    /// Outer controller rows: `default` (joint PID with and without feedforward), `mpc` (also
    /// the closed-loop replanner, nominal and hardware-like).
    #[arg(long, default_value = "default", value_parser = ["default", "mpc"])]
    controller: String,
    /// The replanner's settings block as JSON (`MpcSettings`, docs/closed-loop.md; absent
    /// fields keep their defaults); only with `--controller mpc`.
    #[arg(long)]
    mpc_settings: Option<PathBuf>,
    /// Goal mode for the replanner's rows: steer to the task's goal / way points from the
    /// measured state, with no offline plan (the paper's Algorithm 1 run online); the plan stays
    /// the statistics' reference. Only with `--controller mpc`.
    #[arg(long)]
    mpc_goal: bool,
    /// Monte Carlo: also run the plan on N hardware-like draws (seeds `--seed` .. `--seed + N
    /// - 1`) with every controller, on all cores; the distribution of the per-run median and
    /// maximum tip errors goes to `monte_carlo` in the statistics, the report and
    /// `monte_carlo.png`.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=10000))]
    seeds: Option<u64>,
}

/// What an experiment runs: its name, the task file, the paper's numbers (the paper's two
/// experiments only) and how the step baseline is built.
pub struct Setup {
    /// The experiment's name (`line`, `circle`, or the task file's `name`).
    pub name: String,
    /// The progress label of the planning stage.
    pub label: String,
    /// The task file (a preset for the paper's experiments).
    pub task_file: TaskFile,
    /// The paper's reference numbers, for `line` and `circle` only.
    pub paper: Option<PaperExperiment>,
    /// How the step-input baseline reaches its configurations.
    pub baseline: runs::Baseline,
}

impl Setup {
    fn of(a: &ExperimentArgs) -> anyhow::Result<Setup> {
        let paper = |name: &str, preset: &str, numbers, baseline| -> anyhow::Result<Setup> {
            Ok(Setup {
                name: name.into(),
                label: preset.into(),
                task_file: softplan_planner::preset(preset)?,
                paper: Some(numbers),
                baseline,
            })
        };
        match (a.which, &a.task) {
            (Some(Which::Line), _) => paper("line", "paper-line", paper::LINE, runs::Baseline::Ik),
            (Some(Which::Circle), _) => {
                paper("circle", "paper-circle", paper::CIRCLE, runs::Baseline::Ik)
            }
            (None, Some(path)) => {
                let task_file = TaskFile::from_path(path)
                    .with_context(|| format!("reading task file {}", path.display()))?;
                Ok(Setup {
                    name: task_file.name.clone(),
                    label: task_file.name.clone(),
                    task_file,
                    paper: None,
                    baseline: runs::Baseline::StaticIk,
                })
            }
            (None, None) => bail!("give `line`, `circle` or --task FILE"),
        }
    }
}

/// Run `softplan experiment`.
pub fn run(a: ExperimentArgs) -> anyhow::Result<()> {
    let wall = Instant::now();
    if (a.mpc_settings.is_some() || a.mpc_goal) && a.controller != "mpc" {
        bail!(
            "--mpc-settings and --mpc-goal configure the closed-loop replanner: add --controller mpc"
        );
    }
    let mpc_settings = mpc::load_settings(a.mpc_settings.as_deref())?;
    let setup = Setup::of(&a)?;
    let name = setup.name.as_str();
    let arm = robot::load(a.robot.as_deref(), None)?;
    let out_dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "out/experiment-{}",
            crate::files::safe_component(name)
        ))
    });
    let _lock = crate::files::OutputLock::acquire(&out_dir)?;

    // 1. Plan.
    let planned = runs::plan(
        arm.as_ref(),
        setup.task_file.clone(),
        &setup.label,
        a.solver.as_deref(),
        a.quick,
    )?;
    let traj = &planned.plan.trajectory;
    write_text(&out_dir.join("trajectory.json"), &traj.to_json()?)?;
    write_text(&out_dir.join("trajectory.csv"), &traj.to_csv())?;
    let targets: Vec<[f64; 3]> = match &planned.task {
        Task::Waypoints(w) => w.points.clone(),
        Task::Goal { goal } => vec![*goal],
    };
    write_text(
        &out_dir.join(TARGETS_FILE),
        &serde_json::to_string_pretty(&serde_json::json!({ "targets": targets }))?,
    )?;

    // 2. Feasibility at the knots and at the controller rate.
    let feasibility = runs::feasibility(arm.as_ref(), traj, &planned.settings)?;

    // 3. Execute: the four controller/plant runs, then the step baseline.
    let settle = if a.quick { 0.5 } else { 2.0 };
    let executed = runs::execute(
        &arm,
        setup.baseline,
        &planned.task,
        traj,
        a.seed,
        settle,
        &out_dir,
    )?;

    let closed_loop = if a.controller == "mpc" {
        let aim = if a.mpc_goal {
            mpc::Aim::Goal(targets.clone())
        } else {
            mpc::Aim::Track
        };
        mpc::execute(&arm, traj, a.seed, settle, &mpc_settings, &aim, &out_dir)?
    } else {
        Vec::new()
    };
    let monte_carlo = match a.seeds {
        Some(n) => {
            let mc = seeds::run(
                &arm,
                traj,
                a.seed,
                n as usize,
                settle,
                a.controller == "mpc",
                &mpc_settings,
                true,
            )?;
            seeds::write_figure_of(&out_dir, &mc)?;
            Some(mc)
        }
        None => None,
    };

    // 4. Statistics.
    let mut stats = report::statistics(
        name,
        a.quick,
        &planned.plan,
        feasibility,
        &executed,
        setup.paper.as_ref(),
    );
    report::add_closed_loop(&mut stats, &closed_loop);
    report::add_monte_carlo(&mut stats, monte_carlo);
    write_text(
        &out_dir.join("statistics.json"),
        &serde_json::to_string_pretty(&stats)?,
    )?;

    // 5. Plots and report.
    let chambers = arm
        .actuation()
        .map(|a| a.chambers().to_vec())
        .unwrap_or_default();
    let data = FigureData {
        plan: Some(traj),
        runs: executed
            .runs
            .iter()
            .take(2)
            .zip(["tracked, nominal", "tracked, hardware-like"])
            .map(|(r, label)| Tracked {
                label: label.into(),
                result: &r.result,
            })
            .collect(),
        step: Some(&executed.step),
        targets: &targets,
        chambers: &chambers,
    };
    let plots = plots::write_plots(&out_dir, &data)?;
    let report = report::markdown(
        name,
        &stats,
        &executed,
        setup.baseline,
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
