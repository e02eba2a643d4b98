//! `softplan retime` (keep a trajectory's path, give it the fastest rest-to-rest time law within
//! the pressure limits and the pressure-rate bound; write it as `plan` writes a plan) and the
//! retiming step of `plan --min-time`.

use std::path::{Path, PathBuf};

use anyhow::bail;
use clap::{Args, ValueEnum};
use softplan_experiment::{InputFormat, layout};
use softplan_files::OutputLock;
use softplan_model::RobotModel;
use softplan_planner::{
    CheckReport, CheckSettings, PlannerSettings, RateLimit, RetimeSettings, RetimeSummary, Retimed,
    Trajectory,
};

use crate::output;
use crate::robot;

/// The pressure-rate bound a retiming honours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum RateChoice {
    /// The lag-implied bound `p_min <= p + tau_p p_dot <= p_max`.
    Lag,
    /// The constant box `|p_dot| <= rate` (`--box-rate`, default each chamber's
    /// `(p_max - p_min) / tau_p`).
    Box,
    /// None: the pressure limits only (the problem TOPP-RA solves).
    None,
}

/// Arguments of `softplan retime`.
#[derive(Debug, Args)]
pub struct RetimeArgs {
    /// The trajectory whose path is kept: the planner's JSON, a plain JSON or CSV of `t` and `q`
    /// (optional `qd`, `qdd`), or a rosbag2 bag, as `check` reads them.
    pub trajectory: PathBuf,
    /// Robot description (default: the shipped robots/bellows_arm.toml).
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// Output directory for trajectory.json, trajectory.csv and summary.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Fraction of the limit-optimal speed, in (0, 1]: the motion lasts the optimum divided by
    /// it (rounded up to whole control periods).
    #[arg(long, default_value_t = 1.0)]
    pub speed_factor: f64,
    /// Joint-velocity limit [rad/s]: one value for every coordinate, or one per coordinate
    /// (comma separated).
    #[arg(long, value_delimiter = ',')]
    pub joint_velocity_limit: Vec<f64>,
    /// The pressure-rate bound; default: the one the trajectory was planned with (lag for a
    /// trajectory without a plan summary).
    #[arg(long, value_enum)]
    pub rate_limit: Option<RateChoice>,
    /// The constant box's rate [Pa/s] with `--rate-limit box` (default each chamber's
    /// `(p_max - p_min) / tau_p`).
    #[arg(long)]
    pub box_rate: Option<f64>,
    /// Safety margin kept from every bound, as a fraction of each chamber's range (the
    /// planner's `pressure_margin`).
    #[arg(long, default_value_t = PlannerSettings::default().pressure_margin)]
    pub pressure_margin: f64,
    /// Intervals of the path grid (default: from the pressure-only duration).
    #[arg(long)]
    pub grid_intervals: Option<usize>,
    /// Control rate [Hz]: the output's sample rate, at which the checker differences pressures.
    #[arg(long, default_value_t = 200.0)]
    pub rate_hz: f64,
    /// File format of the input (as `check --format`).
    #[arg(long)]
    pub format: Option<InputFormat>,
    /// The bag topic to read (as `check --topic`).
    #[arg(long)]
    pub topic: Option<String>,
    /// Also write the second-order problem solved (grid, pressure coefficients `a, b, c, d` per
    /// point and chamber, bounds, path derivatives, the pressure-only solution) as JSON to this
    /// file: the input of an independent TOPP-RA (docs/planner.md, "Time-optimal retiming").
    #[arg(long)]
    pub export_constraints: Option<PathBuf>,
    /// Print the summary as JSON on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What `retime` and `plan --min-time` report: the library's summary, the checker at the
/// output's samples and after resampling at the control rate, and the files written.
#[derive(serde::Serialize)]
pub struct RetimeReport {
    /// The library's status.
    pub retime: RetimeSummary,
    /// The checker at the output's samples.
    pub check_samples: CheckBrief,
    /// The checker after resampling at `rate_hz`.
    pub check_resampled: CheckBrief,
    /// The resampling rate [Hz].
    pub rate_hz: f64,
    /// Files written.
    pub files: Vec<String>,
}

/// A checker verdict without the per-sample arrays.
#[derive(serde::Serialize)]
pub struct CheckBrief {
    samples: usize,
    feasible: bool,
    violations: usize,
    margins: softplan_planner::Margins,
}

impl CheckBrief {
    /// The verdict of `r` for a retiming that honoured `rate` (without one, the rate violations
    /// are not counted: only the pressures are bounded then).
    fn of(r: &CheckReport, rate: Option<RateLimit>) -> Self {
        use softplan_planner::{BoundKind, Quantity};
        let violations = r
            .violations
            .iter()
            .filter(|v| {
                rate.is_some()
                    || !matches!(
                        v.kind,
                        BoundKind::CommandMin
                            | BoundKind::CommandMax
                            | BoundKind::RateMin
                            | BoundKind::RateMax
                            | BoundKind::NonFinite(Quantity::PressureRate | Quantity::Command)
                    )
            })
            .count();
        CheckBrief {
            samples: r.samples,
            feasible: violations == 0,
            violations,
            margins: r.margins,
        }
    }
}

/// The settings of `retime` from its arguments and the input's recorded rate bound.
fn settings(a: &RetimeArgs, recorded: Option<RateLimit>) -> anyhow::Result<RetimeSettings> {
    if a.box_rate.is_some() && a.rate_limit != Some(RateChoice::Box) {
        bail!("--box-rate is the rate of `--rate-limit box`; give both");
    }
    let rate_limit = match a.rate_limit {
        Some(RateChoice::Lag) => Some(RateLimit::Lag),
        Some(RateChoice::Box) => Some(RateLimit::ConstantBox {
            rate_pa_s: a.box_rate,
        }),
        Some(RateChoice::None) => None,
        None => Some(recorded.unwrap_or(RateLimit::Lag)),
    };
    Ok(RetimeSettings {
        speed_factor: a.speed_factor,
        joint_velocity_limits: a.joint_velocity_limit.clone(),
        rate_limit,
        pressure_margin: a.pressure_margin,
        control_rate_hz: a.rate_hz,
        grid_intervals: a.grid_intervals,
        ..RetimeSettings::default()
    })
}

/// Retime `traj` and write `DIR/<stem>.json` and `.csv`; check the result at its samples and
/// at the control rate. Returns the result and the report.
pub fn retime_into(
    model: &dyn RobotModel,
    traj: &Trajectory,
    settings: &RetimeSettings,
    dir: &Path,
    stem: &str,
) -> anyhow::Result<(Retimed, RetimeReport)> {
    let r = softplan_planner::retime(model, traj, settings)?;
    let cs = CheckSettings {
        rate_limit: settings.rate_limit.unwrap_or(RateLimit::Lag),
        ..CheckSettings::default()
    };
    let knots = r.trajectory.check(model, &cs)?;
    let fine = r
        .trajectory
        .resample(model, settings.control_rate_hz)?
        .check(model, &cs)?;
    let mut files = Vec::new();
    for (ext, text) in [
        ("json", r.trajectory.to_json()?),
        ("csv", r.trajectory.to_csv()),
    ] {
        let path = dir.join(format!("{stem}.{ext}"));
        layout::write_text(&path, &text)?;
        files.push(path.display().to_string());
    }
    let report = RetimeReport {
        retime: r.summary.clone(),
        check_samples: CheckBrief::of(&knots, settings.rate_limit),
        check_resampled: CheckBrief::of(&fine, settings.rate_limit),
        rate_hz: settings.control_rate_hz,
        files,
    };
    Ok((r, report))
}

/// The retiming lines of the text output.
pub fn summary_lines(r: &RetimeReport) -> Vec<String> {
    let s = &r.retime;
    let verdict = |c: &CheckBrief| {
        if c.feasible {
            "feasible".to_string()
        } else {
            format!("{} violations", c.violations)
        }
    };
    let rate_note = if s.rate_limit == "none" {
        " (pressure limits only: the rates are not bounded, only the pressures count)"
    } else {
        ""
    };
    vec![
        format!(
            "retimed         {:.3} s -> {:.3} s (motion {:.3} s at speed factor 1; pressure-only optimum {:.3} s; rate bound {})",
            s.duration_before_s, s.duration_after_s, s.motion_s, s.pressure_only_s, s.rate_limit
        ),
        format!(
            "grid            {} intervals ({} refinements), damping iterations {}{}{}",
            s.grid_intervals,
            s.refinements,
            s.damping_iterations,
            s.rate
                .map(|p| format!(
                    ", rate part {} Newton steps ({})",
                    p.newton_steps,
                    if p.converged {
                        "converged"
                    } else {
                        "not converged"
                    }
                ))
                .unwrap_or_default(),
            if s.repair_factor < 1.0 {
                format!(", slowed by {:.2} to pass the checker", s.repair_factor)
            } else {
                String::new()
            }
        ),
        format!(
            "check           samples: {}; {} Hz: {}{}",
            if s.check.feasible {
                "feasible".to_string()
            } else {
                format!("{} violations", s.check.violations)
            },
            r.rate_hz,
            verdict(&r.check_resampled),
            rate_note
        ),
    ]
}

/// Run `softplan retime`.
pub fn run(a: RetimeArgs) -> anyhow::Result<()> {
    let robot = robot::load(a.robot.as_deref(), None)?;
    let model = robot.as_ref();
    let imported =
        softplan_experiment::read_trajectory(&a.trajectory, a.format, a.topic.as_deref(), model)?;
    let traj = &imported.trajectory;
    let recorded = traj
        .summary
        .as_ref()
        .map(|s| s.rate_limit)
        .or(imported.rate_limit);
    let settings = settings(&a, recorded)?;
    let _lock = OutputLock::acquire(&a.out)?;
    let (r, mut report) = retime_into(model, traj, &settings, &a.out, "trajectory")?;
    if let Some(path) = &a.export_constraints {
        layout::write_text(path, &serde_json::to_string(&r.problem)?)?;
        report.files.push(path.display().to_string());
    }
    let summary = a.out.join("summary.json");
    report.files.push(summary.display().to_string());
    layout::write_text(&summary, &serde_json::to_string_pretty(&report)?)?;
    if a.json {
        output::json(&report)?;
    } else {
        output::line(format!(
            "input           {} ({} samples over {:.3} s) on {}",
            a.trajectory.display(),
            traj.len(),
            traj.duration(),
            model.name()
        ))?;
        for l in summary_lines(&report) {
            output::line(l)?;
        }
        output::line(format!("files           {}", report.files.join(", ")))?;
    }
    if !r.summary.check.feasible {
        bail!(
            "the retimed trajectory violates the limits ({} violations at its samples)",
            r.summary.check.violations
        );
    }
    Ok(())
}

/// The retiming step of `plan --min-time`: the plan retimed with the planner's own bound and
/// margin, written as `trajectory_min_time.json` / `.csv` beside the plan.
pub fn min_time(
    model: &dyn RobotModel,
    plan: &Trajectory,
    planner: &PlannerSettings,
    out: &Path,
    rate_hz: f64,
) -> anyhow::Result<RetimeReport> {
    let settings = RetimeSettings {
        control_rate_hz: rate_hz,
        ..RetimeSettings::from_planner(planner)
    };
    let (_, report) = retime_into(model, plan, &settings, out, "trajectory_min_time")?;
    Ok(report)
}
