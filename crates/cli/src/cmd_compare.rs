//! `softplan compare`: every optimizer backend on one identical planning problem, with the
//! resulting tracking error in the nominal plant (`softplan_experiment::compare`); this command
//! writes `compare.md`, `compare.json` and the bar chart, and prints.

use std::path::PathBuf;

use clap::Args;
use softplan_experiment::layout;
use softplan_planner::TaskFile;

use crate::plot::write_bar_chart;
use crate::progress::{PlanStyle, Reporter};
use crate::{output, robot};

/// Arguments of `softplan compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// A planner preset (`paper-line`, `paper-circle`).
    #[arg(long, conflicts_with = "task", default_value = "paper-line")]
    preset: String,
    /// A task file (TOML) instead of a preset.
    #[arg(long)]
    task: Option<PathBuf>,
    /// Robot description (`.toml`); default: the shipped robots/bellows_arm.toml.
    #[arg(long)]
    robot: Option<PathBuf>,
    /// Comma-separated backends, in this order (default: every registered backend).
    #[arg(long, value_delimiter = ',')]
    solvers: Option<Vec<String>>,
    /// Limit every plan to this many receding-horizon steps.
    #[arg(long)]
    max_steps: Option<usize>,
    /// Skip the tracking simulation.
    #[arg(long)]
    no_simulate: bool,
    /// Output directory (compare.md, compare.json, bar charts); default `out/compare-<name>`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print JSON on stdout.
    #[arg(long)]
    json: bool,
}

/// Run `softplan compare`.
pub fn run(a: CompareArgs) -> anyhow::Result<()> {
    let arm = robot::load(a.robot.as_deref(), None)?;
    let mut file = match &a.task {
        Some(p) => TaskFile::from_path(p)?,
        None => softplan_planner::preset(&a.preset)?,
    };
    if let Some(m) = a.max_steps {
        file.planner.max_steps = m;
    }
    let out_dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "out/compare-{}",
            softplan_files::safe_component(&file.name)
        ))
    });
    // Every backend name is checked before anything is solved or the directory is locked (the
    // registry's error lists the known ones).
    for name in a.solvers.iter().flatten() {
        if !softplan_optim::backends()
            .iter()
            .any(|b| b.name == name.as_str())
        {
            softplan_optim::create(name, &Default::default())?;
        }
    }
    let _lock = softplan_files::OutputLock::acquire(&out_dir)?;
    let cmp = softplan_experiment::compare(
        &arm,
        &file,
        a.solvers.as_deref(),
        !a.no_simulate,
        &Reporter::new(PlanStyle::Compare),
    )?;
    let md = softplan_experiment::compare_markdown(&cmp);
    layout::write_text(&out_dir.join("compare.md"), &md)?;
    layout::write_text(
        &out_dir.join("compare.json"),
        &serde_json::to_string_pretty(&cmp)?,
    )?;
    let bars: Vec<(String, f64)> = cmp
        .timing
        .iter()
        .map(|e| (e.solver.clone(), e.wall_time_s))
        .collect();
    if !bars.is_empty() {
        write_bar_chart(
            &out_dir.join("compare_wall_time"),
            &format!("{}: planning wall time per backend", cmp.problem),
            "wall time [s]",
            &bars,
        )?;
    }
    if a.json {
        output::json(&cmp)
    } else {
        output::line(md)?;
        output::line(format!("written to {}", out_dir.display()))
    }
}
