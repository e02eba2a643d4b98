//! `softplan experiment line | circle | --task FILE`: the paper's two experiments, or any task
//! file, end to end. The experiment itself (plan, the five runs, the replanner's rows, the
//! Monte-Carlo study, the statistics and the report) is `softplan_experiment`'s; this module
//! parses the arguments, draws the progress and the figures ([`plots`], [`monte_carlo`]), writes
//! the output directory and prints.

pub mod monte_carlo;
pub mod plots;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use softplan_experiment::{
    ClosedLoopSpec, Controller, ControllerOptions, Experiment, ExperimentSpec, MonteCarloSpec,
    layout,
};
use softplan_mpc::MpcSettings;
use softplan_planner::TaskFile;

use plots::{FigureData, Tracked};

use crate::progress::{PlanStyle, Reporter};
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

/// The replanner's settings of `--mpc-settings` (absent fields keep their defaults), or the
/// defaults; parsed here, validated once when the controller is chosen ([`mpc_controller`]).
pub fn read_mpc_settings(path: Option<&Path>) -> anyhow::Result<MpcSettings> {
    match path {
        None => Ok(MpcSettings::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("reading the mpc settings {}", p.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("parsing the mpc settings {}", p.display()))
        }
    }
}

/// The controller `name` of the registry with the replanner's settings of `--mpc-settings`:
/// read, then checked once (the error names the file).
pub fn controller(name: &str, mpc_settings: Option<&Path>) -> anyhow::Result<Controller> {
    let options = ControllerOptions {
        mpc: read_mpc_settings(mpc_settings)?,
    };
    Controller::new(name, options).with_context(|| match mpc_settings {
        Some(p) => format!("checking the mpc settings {}", p.display()),
        None => format!("choosing the controller `{name}`"),
    })
}

/// What the arguments ask for.
fn spec_of(a: &ExperimentArgs) -> anyhow::Result<ExperimentSpec> {
    let mut spec = match (a.which, &a.task) {
        (Some(Which::Line), _) => ExperimentSpec::paper(softplan_experiment::Which::Line)?,
        (Some(Which::Circle), _) => ExperimentSpec::paper(softplan_experiment::Which::Circle)?,
        (None, Some(path)) => ExperimentSpec::task(
            TaskFile::from_path(path)
                .with_context(|| format!("reading task file {}", path.display()))?,
        ),
        (None, None) => bail!("give `line`, `circle` or --task FILE"),
    };
    spec.solver = a.solver.clone();
    spec.quick = a.quick;
    spec.seed = a.seed;
    spec.closed_loop = (a.controller == "mpc")
        .then(|| controller("mpc", a.mpc_settings.as_deref()))
        .transpose()?
        .map(|controller| ClosedLoopSpec {
            controller,
            goal: a.mpc_goal,
        });
    spec.monte_carlo = a
        .seeds
        .map(|n| MonteCarloSpec::of_experiment(n as usize, spec.closed_loop.as_ref()));
    Ok(spec)
}

/// Run `softplan experiment`.
pub fn run(a: ExperimentArgs) -> anyhow::Result<()> {
    let wall = Instant::now();
    if (a.mpc_settings.is_some() || a.mpc_goal) && a.controller != "mpc" {
        bail!(
            "--mpc-settings and --mpc-goal configure the closed-loop replanner: add --controller mpc"
        );
    }
    let spec = spec_of(&a)?;
    let arm = robot::load(a.robot.as_deref(), None)?;
    let out_dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "out/experiment-{}",
            softplan_files::safe_component(&spec.name)
        ))
    });
    let _lock = softplan_files::OutputLock::acquire(&out_dir)?;

    let e = softplan_experiment::run(&arm, &spec, &Reporter::new(PlanStyle::Experiment))?;
    layout::write_experiment(&out_dir, &e)?;
    if let Some(mc) = &e.statistics.monte_carlo {
        monte_carlo::write_figure_of(&out_dir, mc)?;
    }
    let chambers = arm
        .actuation()
        .map(|a| a.chambers().to_vec())
        .unwrap_or_default();
    let plots = plots::write_plots(&out_dir, &figure_data(&e, &chambers))?;
    let report = softplan_experiment::markdown(
        &spec.name,
        &e.statistics,
        &e.executed,
        e.baseline,
        &plots,
        wall.elapsed().as_secs_f64(),
    );
    layout::write_text(&out_dir.join(layout::REPORT_MD), &report)?;

    if a.json {
        output::json(&e.statistics)?;
    } else {
        output::line(softplan_experiment::table(&e.statistics))?;
        output::line(format!(
            "report: {}",
            out_dir.join(layout::REPORT_MD).display()
        ))?;
    }
    Ok(())
}

/// What the figures are drawn from: the plan, the nominal and hardware-like runs, the step.
fn figure_data<'a>(e: &'a Experiment, chambers: &'a [softplan_model::Chamber]) -> FigureData<'a> {
    FigureData {
        plan: Some(e.planned.trajectory()),
        runs: e
            .executed
            .runs
            .iter()
            .take(layout::TRACKED_RUNS.len())
            .zip(layout::TRACKED_RUNS)
            .map(|(r, (_, label))| Tracked {
                label: label.into(),
                result: &r.result,
            })
            .collect(),
        step: Some(&e.executed.step.result),
        targets: &e.targets,
        chambers,
    }
}
