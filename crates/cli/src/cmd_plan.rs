//! `softplan plan` (plan a preset or a task file, write the trajectory and a summary) and
//! `softplan check` (run the feasibility checker on a trajectory file).

use std::path::{Path, PathBuf};

use anyhow::bail;
use clap::Args;
use softplan_experiment::{InputFormat, layout};
use softplan_optim::Control;
use softplan_planner::{
    CheckReport, CheckSettings, OutcomeKind, Planner, RateLimit, StepRecord, Summary, TaskFile,
    nan_min,
};

use crate::output;
use crate::progress;
use crate::robot;

/// Arguments of `softplan plan`.
#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Robot description (default: the shipped robots/bellows_arm.toml).
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// A built-in preset: paper-line or paper-circle.
    #[arg(long, conflicts_with = "task", required_unless_present = "task")]
    pub preset: Option<String>,
    /// A task file (TOML, the same fields as the presets).
    #[arg(long)]
    pub task: Option<PathBuf>,
    /// Optimizer backend (see `softplan solvers`); default: the task's or the planner's default.
    #[arg(long)]
    pub solver: Option<String>,
    /// Output directory (default: out/plan-<name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
    /// Controller rate of the resampled trajectory [Hz].
    #[arg(long, default_value_t = 200.0)]
    pub rate_hz: f64,
    /// Then retime the plan: the fastest time law along its path within the planner's limits
    /// (`softplan retime`), written as trajectory_min_time.json / .csv.
    #[arg(long)]
    pub min_time: bool,
}

/// Arguments of `softplan check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Robot description (default: the shipped robots/bellows_arm.toml).
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Joint trajectory: the planner's JSON, a plain JSON `{"t": [..], "q": [[..], ..]}` (optional
    /// `qd`, `qdd`, `robot`, `dof`), CSV (`t,<coordinates..>` or `t,q0,q1,..`, optional
    /// `qd_*`, `qdd_*`) or a rosbag2 bag (directory or `.mcap`; a JointTrajectory or JointState
    /// topic). Pressures are always computed from the model, never read.
    #[arg(long)]
    pub trajectory: PathBuf,
    /// File format: `json` (plain, or the planner's when it has `schema_version`), `csv`,
    /// `plan` or `rosbag`; default from the path (a directory or `.mcap` is a bag, `.csv` CSV,
    /// else JSON).
    #[arg(long)]
    pub format: Option<InputFormat>,
    /// The bag topic to read (default: its only JointTrajectory topic, else its only JointState
    /// topic).
    #[arg(long)]
    pub topic: Option<String>,
    /// Check the constant rate box |p_dot| <= RATE [Pa/s] instead of the bound the trajectory was
    /// planned with (lag bound when it has no summary); 0 for each chamber's (p_max - p_min)/tau_p.
    #[arg(long)]
    pub constant_box: Option<f64>,
    /// Resample at this rate [Hz] before checking (quintic Hermite through each sample's `q`,
    /// `qd`, `qdd`, as `plan` checks its knots at 200 Hz): the bounds between the samples.
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(serde::Serialize)]
struct PlanReport<'a> {
    task: &'a str,
    robot: &'a str,
    summary: &'a Summary,
    check_knots: CheckBrief,
    check_resampled: CheckBrief,
    resampled_rate_hz: f64,
    files: Vec<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    min_time: Option<crate::cmd_retime::RetimeReport>,
}

#[derive(serde::Serialize)]
struct CheckBrief {
    samples: usize,
    feasible: bool,
    violations: usize,
    margins: softplan_planner::Margins,
}

impl From<&CheckReport> for CheckBrief {
    fn from(r: &CheckReport) -> Self {
        CheckBrief {
            samples: r.samples,
            feasible: r.feasible,
            violations: r.violations.len(),
            margins: r.margins,
        }
    }
}

fn write(path: &Path, text: &str) -> anyhow::Result<String> {
    layout::write_text(path, text)?;
    Ok(path.display().to_string())
}

/// Run `softplan plan`.
pub fn run_plan(a: PlanArgs) -> anyhow::Result<()> {
    let robot = robot::load(a.robot.as_deref(), None)?;
    let model = robot.as_ref();
    let mut file = match (&a.preset, &a.task) {
        (Some(p), _) => softplan_planner::preset(p)?,
        (None, Some(t)) => TaskFile::from_path(t)?,
        (None, None) => bail!("give --preset NAME or --task FILE"),
    };
    if let Some(s) = &a.solver {
        file.planner.solver = s.clone();
    }
    let (start, task, settings) = file.resolve(model)?;
    let planner = Planner::new(model, settings.clone())?;
    // The resampled trajectory's size, bounded before planning (the plan lasts at most
    // `max_duration_s` plus one knot).
    let samples = (settings.max_duration_s + settings.dt_s) * a.rate_hz;
    if !(a.rate_hz.is_finite() && a.rate_hz > 0.0) {
        bail!("--rate-hz {:e} must be finite and > 0", a.rate_hz);
    }
    if samples >= softplan_planner::MAX_RESAMPLED_SAMPLES as f64 {
        bail!(
            "--rate-hz {:e} would resample a plan of up to {:e} s (planner.max_duration_s) into {samples:e} samples; at most {} (the size limit)",
            a.rate_hz,
            settings.max_duration_s,
            softplan_planner::MAX_RESAMPLED_SAMPLES
        );
    }
    let out = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "out/plan-{}",
            softplan_files::safe_component(&file.name)
        ))
    });
    let _lock = softplan_files::OutputLock::acquire(&out)?;

    // How many steps a plan takes is not known before it ends (the step limit is only a bound):
    // a spinner with the step, the target and the distance left.
    let mut bar = progress::Bar::new(&format!("planning {}", file.name), 0);
    let mut observer = |r: &StepRecord<'_>| {
        bar.set(
            r.step,
            &format!(
                "t = {:5.2} s, target {}/{}, distance {:.3} m",
                r.t_s,
                r.target.0 + 1,
                r.target.1,
                r.distance_m
            ),
        );
        Control::Continue
    };
    let plan = planner.plan(&start, &task, Some(&mut observer))?;
    let s = plan.summary();
    bar.finish(&format!("{} after {} steps", s.outcome, s.steps));

    let cs = CheckSettings {
        rate_limit: settings.rate_limit,
        ..CheckSettings::default()
    };
    let traj = &plan.trajectory;
    let knots = traj.check(model, &cs)?;
    let fine_traj = traj.resample(model, a.rate_hz)?;
    let fine = fine_traj.check(model, &cs)?;
    let files = vec![
        write(&out.join("trajectory.json"), &traj.to_json()?)?,
        write(&out.join("trajectory.csv"), &traj.to_csv())?,
        write(
            &out.join("trajectory_resampled.json"),
            &fine_traj.to_json()?,
        )?,
        write(&out.join("trajectory_resampled.csv"), &fine_traj.to_csv())?,
    ];
    let min_time = match a.min_time {
        true => Some(crate::cmd_retime::min_time(
            model, traj, &settings, &out, a.rate_hz,
        )?),
        false => None,
    };
    let mut report = PlanReport {
        task: &file.name,
        robot: model.name(),
        summary: s,
        check_knots: (&knots).into(),
        check_resampled: (&fine).into(),
        resampled_rate_hz: a.rate_hz,
        files,
        min_time,
    };
    let summary_path = out.join("summary.json");
    report.files.push(summary_path.display().to_string());
    // In the file, paths are relative to the output directory (so two identical runs into two
    // directories write the same summary but for its wall-clock fields); stdout names them as
    // the user gave `--out`.
    let mut stored = serde_json::to_value(&report)?;
    stored["files"] = serde_json::json!(
        report
            .files
            .iter()
            .map(|f| Path::new(f)
                .file_name()
                .map_or(f.clone(), |n| n.to_string_lossy().into_owned()))
            .collect::<Vec<_>>()
    );
    write(&summary_path, &serde_json::to_string_pretty(&stored)?)?;
    if a.json {
        output::json(&report)?;
    } else {
        print_summary(&report)?;
    }
    if s.outcome != OutcomeKind::Reached {
        bail!("plan ended with outcome `{}`: {}", s.outcome, s.message);
    }
    if !knots.feasible || !fine.feasible {
        bail!(
            "the plan violates the limits ({} violations at the knots, {} at {} Hz)",
            knots.violations.len(),
            fine.violations.len(),
            a.rate_hz
        );
    }
    if let Some(m) = &report.min_time
        && !m.retime.check.feasible
    {
        bail!(
            "the retimed plan violates the limits ({} violations at its samples)",
            m.retime.check.violations
        );
    }
    Ok(())
}

fn print_summary(r: &PlanReport<'_>) -> anyhow::Result<()> {
    let s = r.summary;
    let per: Vec<f64> = s.timing.step_wall_time_s.clone();
    let mut sorted = per.clone();
    sorted.sort_by(|a, b| a.total_cmp(b));
    let median = sorted.get(sorted.len() / 2).copied().unwrap_or(0.0);
    let max = sorted.last().copied().unwrap_or(0.0);
    let steps = s.steps.max(1) as f64;
    let e = &s.totals.evaluations;
    let lines = [
        format!("task            {} on {}", r.task, r.robot),
        format!("outcome         {} ({})", s.outcome, s.message),
        format!(
            "planned         {:.2} s in {} steps of the receding horizon",
            s.duration_s, s.steps
        ),
        format!(
            "final distance  {:.4} m to the goal [{:.3}, {:.3}, {:.3}]",
            s.final_distance_m, s.goal[0], s.goal[1], s.goal[2]
        ),
        format!(
            "closest         {:.4} m left along the remaining way points at the closest approach{}",
            s.closest_distance_m,
            if s.per_step.iter().map(|p| p.target).max().unwrap_or(0) == 0 {
                " (single target: the smallest distance to it)"
            } else {
                ""
            }
        ),
        format!(
            "solver          {}: {:.3} s in total, per step median {:.2} ms, max {:.2} ms; wall {:.3} s",
            s.solver,
            s.timing.solver_time_s,
            1e3 * median,
            1e3 * max,
            s.timing.wall_time_s
        ),
        format!(
            "evaluations     {} iterations, {} cost, {} constraints, {} gradients, {} Jacobians, {} Hessians ({:.1} cost evaluations per step)",
            s.totals.iterations,
            e.cost,
            e.constraints,
            e.gradient,
            e.jacobian,
            e.hessian,
            e.cost as f64 / steps
        ),
        format!(
            "margins (knots) pressure {:.0} Pa above p_min, {:.0} Pa below p_max; rate bound {:.0} / {:.0}; joints {:.3} rad",
            s.margins.pressure_min_pa,
            s.margins.pressure_max_pa,
            s.margins.rate_lower,
            s.margins.rate_upper,
            s.margins.joint_rad
        ),
        format!(
            "check           knots: {} ({} violations); {} Hz: {} ({} violations, worst rate margin {:.0})",
            if r.check_knots.feasible {
                "feasible"
            } else {
                "INFEASIBLE"
            },
            r.check_knots.violations,
            r.resampled_rate_hz,
            if r.check_resampled.feasible {
                "feasible"
            } else {
                "INFEASIBLE"
            },
            r.check_resampled.violations,
            nan_min(
                r.check_resampled.margins.rate_lower,
                r.check_resampled.margins.rate_upper
            )
        ),
        format!("files           {}", r.files.join(", ")),
    ];
    for l in lines {
        output::line(l)?;
    }
    if let Some(m) = &r.min_time {
        for l in crate::cmd_retime::summary_lines(m) {
            output::line(l)?;
        }
        output::line(format!("files           {}", m.files.join(", ")))?;
    }
    for w in &s.warnings {
        output::line(format!("warning         {w}"))?;
    }
    Ok(())
}

fn source(s: softplan_planner::DerivativeSource) -> &'static str {
    match s {
        softplan_planner::DerivativeSource::File => "from the file",
        softplan_planner::DerivativeSource::CubicSpline => "from the cubic spline",
    }
}

/// Run `softplan check`.
pub fn run_check(a: CheckArgs) -> anyhow::Result<()> {
    let robot = robot::load(a.robot.as_deref(), None)?;
    let model = robot.as_ref();
    let imported =
        softplan_experiment::read_trajectory(&a.trajectory, a.format, a.topic.as_deref(), model)?;
    let resampled;
    let traj = match a.rate_hz {
        Some(r) => {
            resampled = imported.trajectory.resample(model, r)?;
            &resampled
        }
        None => &imported.trajectory,
    };
    let rate_limit = match a.constant_box {
        Some(r) if r.is_finite() && r > 0.0 => RateLimit::ConstantBox { rate_pa_s: Some(r) },
        Some(0.0) => RateLimit::ConstantBox { rate_pa_s: None },
        Some(r) => bail!(
            "--constant-box {r:e} must be a finite rate > 0 [Pa/s], or 0 for each chamber's (p_max - p_min)/tau_p"
        ),
        None => traj
            .summary
            .as_ref()
            .map(|s| s.rate_limit)
            .or(imported.rate_limit)
            .unwrap_or(RateLimit::Lag),
    };
    let cs = CheckSettings {
        rate_limit,
        ..CheckSettings::default()
    };
    let report = traj.check(model, &cs)?;
    if a.json {
        // The verdict, every violation and the margins (the per-sample pressures are omitted).
        output::json(&serde_json::json!({
            "trajectory": a.trajectory.display().to_string(),
            "format": imported.format,
            "qd": imported.qd,
            "qdd": imported.qdd,
            "ignored": imported.ignored,
            "rate_limit": rate_limit,
            "rate_hz": a.rate_hz,
            "samples": report.samples,
            "feasible": report.feasible,
            "violations": report.violations,
            "margins": report.margins,
        }))?;
    } else {
        output::line(format!(
            "{} ({}; qd {}, qdd {}): {} samples{} over {:.2} s, {} ({} violations)",
            a.trajectory.display(),
            imported.format,
            source(imported.qd),
            source(imported.qdd),
            report.samples,
            a.rate_hz
                .map(|r| format!(" (resampled at {r} Hz)"))
                .unwrap_or_default(),
            traj.duration(),
            if report.feasible {
                "feasible"
            } else {
                "INFEASIBLE"
            },
            report.violations.len()
        ))?;
        let m = report.margins;
        output::line(format!(
            "margins: pressure {:.0} Pa above p_min, {:.0} Pa below p_max; rate bound {:.0} / {:.0}; joints {:.3} rad",
            m.pressure_min_pa, m.pressure_max_pa, m.rate_lower, m.rate_upper, m.joint_rad
        ))?;
        // Torque no chamber makes (an unactuated direction): its own line, with the worst.
        let residual: Vec<_> = report
            .violations
            .iter()
            .filter(|v| v.kind == softplan_planner::BoundKind::TorqueResidual)
            .collect();
        if let Some(w) = residual
            .iter()
            .max_by(|x, y| x.value.abs().total_cmp(&y.value.abs()))
        {
            output::line(format!(
                "torque residual: {} violations (torque no chamber makes); worst {} N m on `{}` at t = {:.3} s",
                residual.len(),
                softplan_model::serde_util::number(w.value),
                w.name,
                w.t
            ))?;
        }
        for v in &report.violations {
            output::line(format!("  {v}"))?;
        }
    }
    if !report.feasible {
        bail!("{} violated bounds", report.violations.len());
    }
    Ok(())
}
