//! `softplan plot DIR`: draw the figures of an existing plan, simulation or experiment directory
//! (what `softplan plan`, `simulate` and `experiment` write) next to its data, or into `--out`.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::Args;
use serde::Serialize;
use softplan_model::RobotModel;
use softplan_planner::Trajectory;
use softplan_sim::SimulationResult;

use softplan_experiment::layout::{
    SIMULATION_JSON, STEP_RUN, TARGETS_FILE, TRACKED_RUNS, TRAJECTORY_CSV, TRAJECTORY_JSON,
};

use crate::experiment::plots::{FigureData, Tracked, write_plots};
use crate::{output, robot};

/// Arguments of `softplan plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A directory written by `softplan plan --out`, `softplan simulate --out` or `softplan
    /// experiment --out`.
    pub dir: PathBuf,
    /// Where to write the figures; default: `DIR` itself.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Robot description the data was made with (for the chambers' names and limits); default:
    /// the shipped robots/bellows_arm.toml.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Print the kind of directory and the files written as JSON.
    #[arg(long)]
    pub json: bool,
}

/// What a directory holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
enum Kind {
    /// `softplan plan`: `trajectory.json` (or `trajectory.csv`).
    Plan,
    /// `softplan simulate`: `simulation.json`.
    Simulation,
    /// `softplan experiment`: `trajectory.json` and the runs' `*/simulation.json`.
    Experiment,
}

#[derive(Serialize)]
struct PlotReport {
    dir: String,
    kind: Kind,
    files: Vec<String>,
}

fn kind_of(dir: &Path) -> anyhow::Result<Kind> {
    if !dir.is_dir() {
        bail!("{} is not a directory", dir.display());
    }
    if dir.join(TRACKED_RUNS[0].0).join(SIMULATION_JSON).is_file()
        && dir.join(TRAJECTORY_JSON).is_file()
    {
        return Ok(Kind::Experiment);
    }
    if dir.join(SIMULATION_JSON).is_file() {
        return Ok(Kind::Simulation);
    }
    if dir.join(TRAJECTORY_JSON).is_file() || dir.join(TRAJECTORY_CSV).is_file() {
        return Ok(Kind::Plan);
    }
    bail!(
        "{} holds none of trajectory.json, trajectory.csv, simulation.json (the files `softplan plan`, `simulate` or `experiment` write)",
        dir.display()
    )
}

fn read_plan(dir: &Path, arm: &dyn RobotModel) -> anyhow::Result<Trajectory> {
    let json = dir.join(TRAJECTORY_JSON);
    let traj = if json.is_file() {
        Trajectory::read_json(&json).with_context(|| format!("reading {}", json.display()))?
    } else {
        let csv = dir.join(TRAJECTORY_CSV);
        softplan_planner::read_trajectory(&csv, None, arm)
            .with_context(|| format!("reading {}", csv.display()))?
            .trajectory
    };
    if traj.robot != arm.name() {
        bail!(
            "{} was planned for robot `{}`, but --robot is `{}`; pass the robot file it was made with",
            dir.display(),
            traj.robot,
            arm.name()
        );
    }
    Ok(traj)
}

fn read_simulation(path: &Path, arm: &dyn RobotModel) -> anyhow::Result<SimulationResult> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let result: SimulationResult =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    if result.robot != arm.name() {
        bail!(
            "{} was simulated with robot `{}`, but --robot is `{}`; pass the robot file it was made with",
            path.display(),
            result.robot,
            arm.name()
        );
    }
    Ok(result)
}

fn read_targets(dir: &Path, plan: Option<&Trajectory>) -> anyhow::Result<Vec<[f64; 3]>> {
    let path = dir.join(TARGETS_FILE);
    if path.is_file() {
        #[derive(serde::Deserialize)]
        struct Targets {
            #[serde(deserialize_with = "softplan_model::serde_util::vec_of_arrays")]
            targets: Vec<[f64; 3]>,
        }
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let t: Targets = serde_json::from_str(&text).with_context(|| {
            format!(
                "parsing {} (expected {{\"targets\": [[x, y, z], ..]}})",
                path.display()
            )
        })?;
        return Ok(t.targets);
    }
    Ok(plan
        .and_then(|p| p.summary.as_ref())
        .map(|s| vec![s.goal])
        .unwrap_or_default())
}

/// Run `softplan plot`.
pub fn run(a: PlotArgs) -> anyhow::Result<()> {
    let kind = kind_of(&a.dir)?;
    let arm = robot::load(a.robot.as_deref(), None)?;
    let chambers = arm.pressure_actuation()?.chambers().to_vec();
    let plan = match kind {
        Kind::Plan | Kind::Experiment => Some(read_plan(&a.dir, arm.as_ref())?),
        Kind::Simulation => None,
    };
    if let Some(p) = &plan
        && p.pressures
            .first()
            .is_some_and(|r| r.len() != chambers.len())
    {
        bail!(
            "{} has {} pressures per knot; robot `{}` has {} chambers",
            a.dir.display(),
            p.pressures[0].len(),
            arm.name(),
            chambers.len()
        );
    }
    let mut results = Vec::new();
    let mut step = None;
    match kind {
        Kind::Plan => {}
        Kind::Simulation => results.push((
            "tracked".to_string(),
            read_simulation(&a.dir.join(SIMULATION_JSON), arm.as_ref())?,
        )),
        Kind::Experiment => {
            for (sub, label) in TRACKED_RUNS {
                let p = a.dir.join(sub).join(SIMULATION_JSON);
                if p.is_file() {
                    results.push((label.to_string(), read_simulation(&p, arm.as_ref())?));
                }
            }
            let p = a.dir.join(STEP_RUN).join(SIMULATION_JSON);
            if p.is_file() {
                step = Some(read_simulation(&p, arm.as_ref())?);
            }
        }
    }
    for (_, r) in &results {
        if r.chambers.len() != chambers.len() {
            bail!(
                "{} has {} chambers; robot `{}` has {}",
                a.dir.display(),
                r.chambers.len(),
                arm.name(),
                chambers.len()
            );
        }
    }
    let targets = read_targets(&a.dir, plan.as_ref())?;
    let out = a.out.clone().unwrap_or_else(|| a.dir.clone());
    let _lock = softplan_files::OutputLock::acquire(&out)?;
    let data = FigureData {
        plan: plan.as_ref(),
        runs: results
            .iter()
            .map(|(label, r)| Tracked {
                label: label.clone(),
                result: r,
            })
            .collect(),
        step: step.as_ref(),
        targets: &targets,
        chambers: &chambers,
    };
    let files: Vec<String> = write_plots(&out, &data)?
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    if a.json {
        return output::json(&PlotReport {
            dir: a.dir.display().to_string(),
            kind,
            files,
        });
    }
    output::line(format!(
        "{} ({} directory): wrote {} figures",
        a.dir.display(),
        match kind {
            Kind::Plan => "plan",
            Kind::Simulation => "simulation",
            Kind::Experiment => "experiment",
        },
        files.len()
    ))?;
    for f in &files {
        output::line(format!("  {f}"))?;
    }
    Ok(())
}
