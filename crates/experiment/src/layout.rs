//! Which files go where in an output directory, and the writers that put them there (each file
//! atomically, through `softplan-files`):
//!
//! ```text
//! <dir>/trajectory.json, trajectory.csv    the plan (knots)
//! <dir>/targets.json                       the task's goal or way points
//! <dir>/<run>/simulation.json              every simulated run: everything it recorded
//! <dir>/<run>/statistics.json, .csv        its tracking statistics
//! <dir>/<run>/timeseries.csv               its recorded time series
//! <dir>/statistics.json                    the experiment's statistics
//! <dir>/report.md                          the experiment's report
//! ```
//!
//! `<run>` is `nominal`, `hardware_like`, `nominal_pid_only`, `hardware_like_pid_only`,
//! `step_baseline` and, with the closed-loop replanner, `mpc_nominal`, `mpc_hardware_like`. The
//! figures (`*.svg`, `*.png`) are drawn by the CLI beside them.

use std::path::{Path, PathBuf};

use softplan_planner::Trajectory;
use softplan_sim::SimulationResult;

use crate::error::{ExperimentError, Stage, to_json};
use crate::experiment::Experiment;

/// The planned trajectory (the planner's JSON).
pub const TRAJECTORY_JSON: &str = "trajectory.json";
/// The planned trajectory as CSV.
pub const TRAJECTORY_CSV: &str = "trajectory.csv";
/// The experiment's targets (goal or way points), for redrawing the figures.
pub const TARGETS_FILE: &str = "targets.json";
/// A run's whole result; also the experiment's statistics (in the experiment directory).
pub const SIMULATION_JSON: &str = "simulation.json";
/// The statistics (a run's tracking statistics, or the experiment's).
pub const STATISTICS_JSON: &str = "statistics.json";
/// A run's statistics as CSV.
pub const STATISTICS_CSV: &str = "statistics.csv";
/// A run's recorded time series.
pub const TIMESERIES_CSV: &str = "timeseries.csv";
/// The experiment's report.
pub const REPORT_MD: &str = "report.md";

/// The run directories of an experiment whose figures show the plan tracked (nominal and
/// hardware-like) and the step baseline, with their legend labels.
pub const TRACKED_RUNS: [(&str, &str); 2] = [
    ("nominal", "tracked, nominal"),
    ("hardware_like", "tracked, hardware-like"),
];
/// The step baseline's run directory.
pub const STEP_RUN: &str = "step_baseline";

/// Create `dir` and its parents.
fn create_dir(dir: &Path, action: &'static str) -> Result<(), ExperimentError> {
    std::fs::create_dir_all(dir).map_err(|source| {
        ExperimentError::from(softplan_files::FileError::Io {
            action,
            path: dir.to_path_buf(),
            source,
        })
    })
}

/// Write `text` to `path` atomically (the directory must exist).
pub fn write_text(path: &Path, text: &str) -> Result<(), ExperimentError> {
    Ok(softplan_files::write_atomic(path, text.as_bytes())?)
}

/// Write a run's `simulation.json` (everything), `statistics.json`, `statistics.csv` and
/// `timeseries.csv` into `dir` (created if missing); refuses, writing nothing, when any number
/// is non-finite. Returns the paths written.
pub fn write_simulation(
    dir: &Path,
    result: &SimulationResult,
) -> Result<Vec<PathBuf>, ExperimentError> {
    if let Some(field) = result.first_non_finite() {
        return Err(ExperimentError::NonFiniteOutput {
            path: dir.to_path_buf(),
            field,
        });
    }
    create_dir(dir, "creating")?;
    let files = [
        (SIMULATION_JSON, result.to_json()?),
        (STATISTICS_JSON, to_json(&result.statistics, "statistics")?),
        (STATISTICS_CSV, result.statistics.to_csv()),
        (TIMESERIES_CSV, result.timeseries_csv()),
    ];
    let mut out = Vec::with_capacity(files.len());
    for (name, text) in files {
        let p = dir.join(name);
        write_text(&p, &text)?;
        out.push(p);
    }
    Ok(out)
}

/// Write a plan's `trajectory.json` and `trajectory.csv` into `dir` (which must exist).
pub fn write_plan(dir: &Path, traj: &Trajectory) -> Result<Vec<PathBuf>, ExperimentError> {
    let json = dir.join(TRAJECTORY_JSON);
    write_text(&json, &traj.to_json()?)?;
    let csv = dir.join(TRAJECTORY_CSV);
    write_text(&csv, &traj.to_csv())?;
    Ok(vec![json, csv])
}

/// Write `targets.json`: `{"targets": [[x, y, z], ...]}` \[m\].
pub fn write_targets(dir: &Path, targets: &[[f64; 3]]) -> Result<PathBuf, ExperimentError> {
    let p = dir.join(TARGETS_FILE);
    let text = to_json(&serde_json::json!({ "targets": targets }), "targets")?;
    write_text(&p, &text)?;
    Ok(p)
}

/// Write everything an experiment computed into `dir` (created if missing): the plan, the
/// targets, every run's directory and the statistics (the report and the figures are the
/// caller's, who knows which figures it drew). Returns the paths written.
pub fn write_experiment(dir: &Path, e: &Experiment) -> Result<Vec<PathBuf>, ExperimentError> {
    create_dir(dir, "creating output directory")?;
    let mut out = write_plan(dir, e.planned.trajectory())?;
    out.push(write_targets(dir, &e.targets)?);
    let runs = e
        .executed
        .runs
        .iter()
        .map(|r| (r.key.as_str(), &r.result))
        .chain(std::iter::once((
            e.executed.step.key.as_str(),
            &e.executed.step.result,
        )))
        .chain(e.closed_loop.iter().map(|r| (r.key, &r.result)));
    for (key, result) in runs {
        let files = write_simulation(&dir.join(key), result)
            .stage(|| format!("writing the run `{key}`"))?;
        out.extend(files);
    }
    let p = dir.join(STATISTICS_JSON);
    write_text(&p, &to_json(&e.statistics, "the experiment's statistics")?)?;
    out.push(p);
    Ok(out)
}
