//! `softplan experiment line | circle`: the paper's two experiments end to end (plan, execute in
//! the nominal and hardware-like plants with and without the lag-compensated feedforward, execute
//! the step-input baseline), with the statistics, `report.md` and plots.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use serde::Serialize;
use softplan_model::{IkSettings, RobotModel, SoftArm, inverse_kinematics};
use softplan_optim::Control;
use softplan_planner::{CheckSettings, Plan, Planner, StepRecord, Task, TaskFile, Trajectory};
use softplan_sim::{
    ControllerSettings, PlantSettings, Reference, ReferenceTrajectory, Simulation,
    SimulationResult, SimulationSettings,
};

use crate::paper::{self, PaperExperiment};
use crate::plot::{HLine, Panel, Series, Style, write_figure};
use crate::{output, progress};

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

/// Statistics rows per run, in the paper's layout [m].
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    mean: Axes,
    median: Axes,
    max: Axes,
}

#[derive(Clone, Copy, Debug, Serialize)]
struct Axes {
    x: f64,
    y: f64,
    z: f64,
    total: f64,
}

impl From<softplan_sim::Axes> for Axes {
    fn from(a: softplan_sim::Axes) -> Self {
        Axes {
            x: a.x,
            y: a.y,
            z: a.z,
            total: a.total,
        }
    }
}

impl From<&softplan_sim::ErrorTable> for Row {
    fn from(t: &softplan_sim::ErrorTable) -> Self {
        Row {
            mean: t.mean.into(),
            median: t.median.into(),
            max: t.max.into(),
        }
    }
}

#[derive(Serialize)]
struct PaperRows {
    simulation: Row,
    hardware: Row,
    planned_duration_s: f64,
}

fn paper_row(t: &paper::ErrorTable) -> Row {
    let a = |x: &paper::AxisErrors| Axes {
        x: x.x,
        y: x.y,
        z: x.z,
        total: x.total,
    };
    Row {
        mean: a(&t.mean),
        median: a(&t.median),
        max: a(&t.max),
    }
}

/// The JSON printed by `--json` and written to `statistics.json`.
#[derive(Serialize)]
struct ExperimentStatistics {
    experiment: &'static str,
    quick: bool,
    nominal: Row,
    hardware_like: Row,
    nominal_pid_only: Row,
    hardware_like_pid_only: Row,
    step_baseline: Row,
    paper: PaperRows,
    plan: softplan_planner::Summary,
    feasibility: Feasibility,
    commanded_pressure_range_pa: [f64; 2],
}

#[derive(Serialize)]
struct Feasibility {
    knots_feasible: bool,
    knots_violations: usize,
    resampled_200hz_feasible: bool,
    resampled_200hz_violations: usize,
}

struct Run {
    label: &'static str,
    result: SimulationResult,
}

/// Run `softplan experiment`.
pub fn run(a: ExperimentArgs) -> anyhow::Result<()> {
    let wall = Instant::now();
    let (name, preset, paper_numbers): (&'static str, &str, PaperExperiment) = match a.which {
        Which::Line => ("line", "paper-line", paper::LINE),
        Which::Circle => ("circle", "paper-circle", paper::CIRCLE),
    };
    let arm = match &a.robot {
        None => SoftArm::default_robot(),
        Some(p) => {
            SoftArm::from_path(p).with_context(|| format!("loading robot {}", p.display()))?
        }
    };
    let out_dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/experiment-{name}")));
    std::fs::create_dir_all(&out_dir)
        .with_context(|| format!("creating output directory {}", out_dir.display()))?;

    // 1. Plan.
    let mut task_file: TaskFile = softplan_planner::preset(preset)?;
    if let Some(s) = &a.solver {
        task_file.planner.solver = s.clone();
    }
    if a.quick {
        task_file.planner.max_steps = task_file.planner.max_steps.min(12);
    }
    let (start, task, settings) = task_file.resolve(&arm)?;
    let planner = Planner::new(&arm, settings.clone())?;
    let mut bar = progress::Bar::new(&format!("planning {preset}"), settings.max_steps);
    let mut observer = |r: &StepRecord<'_>| {
        bar.set(
            r.step,
            &format!("t = {:5.2} s, distance {:.3} m", r.t_s, r.distance_m),
        );
        Control::Continue
    };
    let plan: Plan = planner.plan(&start, &task, Some(&mut observer))?;
    bar.finish(&format!(
        "{} after {} steps, {:.2} s planned, final distance {:.4} m",
        plan.summary().outcome.as_str(),
        plan.summary().steps,
        plan.summary().duration_s,
        plan.summary().final_distance_m
    ));
    let traj = &plan.trajectory;
    write_text(&out_dir.join("trajectory.json"), &traj.to_json()?)?;
    write_text(&out_dir.join("trajectory.csv"), &traj.to_csv())?;

    // 2. Feasibility at the knots and at the controller rate.
    let check_settings = CheckSettings {
        rate_limit: settings.rate_limit,
        ..CheckSettings::default()
    };
    let knots = traj.check(&arm, &check_settings)?;
    let resampled = traj.resample(&arm, 200.0)?;
    let fine = resampled.check(&arm, &check_settings)?;
    let feasibility = Feasibility {
        knots_feasible: knots.feasible,
        knots_violations: knots.violations.len(),
        resampled_200hz_feasible: fine.feasible,
        resampled_200hz_violations: fine.violations.len(),
    };

    // 3. Execute.
    let reference = Reference::Trajectory(reference_of(traj));
    let settle = if a.quick { 0.5 } else { 2.0 };
    let hardware = PlantSettings {
        seed: a.seed,
        ..PlantSettings::hardware_like()
    };
    let default_ctl = ControllerSettings::default();
    let pid_only = ControllerSettings::paper_pid();
    let configs: [(
        &'static str,
        &'static str,
        PlantSettings,
        ControllerSettings,
    ); 4] = [
        (
            "nominal",
            "nominal plant, PID + feedforward",
            PlantSettings::nominal(),
            default_ctl.clone(),
        ),
        (
            "hardware_like",
            "hardware-like plant, PID + feedforward",
            hardware.clone(),
            default_ctl,
        ),
        (
            "nominal_pid_only",
            "nominal plant, PID only (paper-pid)",
            PlantSettings::nominal(),
            pid_only.clone(),
        ),
        (
            "hardware_like_pid_only",
            "hardware-like plant, PID only",
            hardware,
            pid_only.clone(),
        ),
    ];
    let mut runs = Vec::new();
    let total = configs.len() + 1;
    let mut sim_bar = progress::Bar::new("simulating", total);
    for (i, (key, label, plant, controller)) in configs.into_iter().enumerate() {
        sim_bar.set(i, label);
        let s = SimulationSettings {
            plant,
            controller,
            settle_time_s: settle,
            ..SimulationSettings::default()
        };
        let sim = Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &s)?;
        let result = sim.run().with_context(|| format!("simulating {label}"))?;
        result.write_files(&out_dir.join(key))?;
        runs.push(Run { label, result });
    }
    // Step baseline: the same PID gains, a step (line) or a series of steps (circle).
    sim_bar.set(total - 1, "step baseline");
    let step_ref = step_reference(&arm, a.which, &task, traj)?;
    let duration = traj.duration();
    let step_settings = SimulationSettings {
        plant: PlantSettings::nominal(),
        controller: pid_only,
        settle_time_s: match &step_ref {
            Reference::Step { .. } => duration + settle,
            Reference::Trajectory(r) => {
                (duration - r.t.last().copied().unwrap_or(0.0)).max(0.0) + settle
            }
        },
        ..SimulationSettings::default()
    };
    let step = Simulation::new(std::sync::Arc::new(arm.clone()), &step_ref, &step_settings)?
        .run()
        .context("simulating the step baseline")?;
    step.write_files(&out_dir.join("step_baseline"))?;
    sim_bar.finish(&format!("{} runs", total));

    // 4. Statistics.
    let row = |r: &SimulationResult| -> Row {
        let s = &r.statistics;
        Row::from(s.reference_span.as_ref().unwrap_or(&s.overall))
    };
    let nominal = &runs[0].result;
    let step_row = step_against_plan(&step, nominal);
    let commanded = commanded_range(&runs);
    let stats = ExperimentStatistics {
        experiment: name,
        quick: a.quick,
        nominal: row(&runs[0].result),
        hardware_like: row(&runs[1].result),
        nominal_pid_only: row(&runs[2].result),
        hardware_like_pid_only: row(&runs[3].result),
        step_baseline: step_row,
        paper: PaperRows {
            simulation: paper_row(&paper_numbers.simulation),
            hardware: paper_row(&paper_numbers.hardware),
            planned_duration_s: paper_numbers.planned_duration_s,
        },
        plan: plan.summary().clone(),
        feasibility,
        commanded_pressure_range_pa: commanded,
    };
    write_text(
        &out_dir.join("statistics.json"),
        &serde_json::to_string_pretty(&stats)?,
    )?;

    // 5. Plots and report.
    let waypoints: Vec<[f64; 3]> = match &task {
        Task::Waypoints(w) => w.points.clone(),
        Task::Goal { goal } => vec![*goal],
    };
    let plots = write_plots(
        &out_dir,
        name,
        traj,
        &runs,
        &step,
        &arm,
        &waypoints,
        paper_numbers.planned_duration_s,
    )?;
    let report = report_markdown(name, &stats, &runs, &plots, wall.elapsed().as_secs_f64());
    write_text(&out_dir.join("report.md"), &report)?;

    if a.json {
        output::json(&stats)?;
    } else {
        output::line(report_table(&stats))?;
        output::line(format!("report: {}", out_dir.join("report.md").display()))?;
    }
    Ok(())
}

/// The simulator's reference from a planned trajectory.
pub fn reference_of(traj: &Trajectory) -> ReferenceTrajectory {
    ReferenceTrajectory {
        t: traj.t.clone(),
        q: traj.q.clone(),
        qd: traj.qd.clone(),
        qdd: Some(traj.qdd.clone()),
        pressures: Some(traj.pressures.clone()),
        p_dot: Some(traj.p_dot.clone()),
        tip: Some(traj.tip.clone()),
    }
}

/// The step-input baseline: a joint-angle step to the goal's configuration (line), or a series of
/// steps through the way points' configurations, evenly spaced over the planned duration (circle),
/// each a 5 ms ramp with zero velocity at both ends.
fn step_reference(
    arm: &SoftArm,
    which: Which,
    task: &Task,
    traj: &Trajectory,
) -> anyhow::Result<Reference> {
    let from = traj.q.first().cloned().context("empty trajectory")?;
    let last = traj.q.last().cloned().context("empty trajectory")?;
    let mut data = arm.create_data();
    let ik = IkSettings {
        seeds: 4,
        ..IkSettings::default()
    };
    let solve = |data: &mut softplan_model::Data, p: [f64; 3], seed: &[f64]| {
        inverse_kinematics(arm, data, p, Some(seed), &ik)
    };
    match (which, task) {
        (Which::Line, Task::Goal { goal }) => {
            let sol = solve(&mut data, *goal, &last)?;
            if !sol.converged {
                bail!(
                    "goal {goal:?} has no IK solution (residual {:.3e} m)",
                    sol.residual
                );
            }
            Ok(Reference::Step { from, to: sol.q })
        }
        (_, Task::Waypoints(w)) => {
            let pts = &w.points;
            let n = pts.len();
            let dur = traj.duration().max(n as f64 * 0.1);
            let ramp = 0.005;
            let mut t = vec![0.0];
            let mut q = vec![from.clone()];
            let mut prev = from.clone();
            for (k, p) in pts.iter().enumerate() {
                let sol = solve(&mut data, *p, &prev)?;
                let tk = dur * k as f64 / n as f64;
                if k > 0 {
                    t.push(tk);
                    q.push(prev.clone());
                }
                t.push(tk + ramp);
                q.push(sol.q.clone());
                prev = sol.q;
            }
            let qd = vec![vec![0.0; from.len()]; t.len()];
            Ok(Reference::Trajectory(ReferenceTrajectory {
                t,
                q,
                qd,
                qdd: None,
                pressures: None,
                p_dot: None,
                tip: None,
            }))
        }
        (_, Task::Goal { goal }) => {
            let sol = solve(&mut data, *goal, &last)?;
            Ok(Reference::Step { from, to: sol.q })
        }
    }
}

/// Statistics of the step run's tip against the planned reference tip (as recorded in the nominal
/// run) at the same sample times.
fn step_against_plan(step: &SimulationResult, nominal: &SimulationResult) -> Row {
    let a = &step.series;
    let b = &nominal.series;
    let n = a.t.len().min(b.t.len());
    let mut t = Vec::with_capacity(n);
    let mut exe = Vec::with_capacity(n);
    let mut refr = Vec::with_capacity(n);
    for i in 0..n {
        if (a.t[i] - b.t[i]).abs() > 1e-9 {
            break;
        }
        t.push(a.t[i]);
        exe.push(row3(&a.tip, i));
        refr.push(row3(&b.reference_tip, i));
    }
    Row::from(&softplan_sim::ErrorTable::from_tips(&t, &exe, &refr))
}

fn row3(rows: &softplan_sim::Rows, i: usize) -> [f64; 3] {
    let r = rows.row(i);
    [r[0], r[1], r[2]]
}

fn commanded_range(runs: &[Run]) -> [f64; 2] {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for r in runs {
        for row in r.result.series.reference_pressures.iter() {
            for &p in row.iter() {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
    }
    [lo, hi]
}

/// Write a text file atomically (temporary file, then rename).
pub fn write_text(path: &Path, text: &str) -> anyhow::Result<()> {
    softplan_sim::write_atomic(path, text.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

#[allow(clippy::too_many_arguments)] // a private, single-call-site helper
fn write_plots(
    dir: &Path,
    name: &str,
    traj: &Trajectory,
    runs: &[Run],
    step: &SimulationResult,
    arm: &SoftArm,
    waypoints: &[[f64; 3]],
    paper_duration: f64,
) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let series_of = |r: &SimulationResult, axis: usize| -> Vec<(f64, f64)> {
        r.series
            .t
            .iter()
            .zip(r.series.tip.iter())
            .map(|(&t, p)| (t, p[axis]))
            .collect()
    };
    // Figs. 4 / 6: x, y, z against time.
    let mut panels = Vec::new();
    for (axis, an) in ["x", "y", "z"].iter().enumerate() {
        let planned: Vec<(f64, f64)> = traj
            .t
            .iter()
            .zip(&traj.tip)
            .map(|(&t, p)| (t, p[axis]))
            .collect();
        panels.push(Panel {
            title: format!(
                "{name}: tip {an} against time (planned {:.2} s; paper {:.1} s)",
                traj.duration(),
                paper_duration
            ),
            x_label: "t [s]".into(),
            y_label: format!("{an} [m]"),
            series: vec![
                Series {
                    label: "planned reference".into(),
                    points: planned,
                    color: 0,
                    style: Style::Dashed,
                },
                Series {
                    label: "tracked, nominal".into(),
                    points: series_of(&runs[0].result, axis),
                    color: 1,
                    style: Style::Solid,
                },
                Series {
                    label: "tracked, hardware-like".into(),
                    points: series_of(&runs[1].result, axis),
                    color: 2,
                    style: Style::Solid,
                },
                Series {
                    label: "step input".into(),
                    points: series_of(step, axis),
                    color: 3,
                    style: Style::Solid,
                },
            ],
            ..Panel::default()
        });
    }
    files.extend(write_figure(&dir.join("tip_vs_time"), &panels, 1000, 320)?);
    // Figs. 5 / 7: the path in the xy plane.
    let xy = |r: &SimulationResult| -> Vec<(f64, f64)> {
        r.series.tip.iter().map(|p| (p[0], p[1])).collect()
    };
    let planned_xy: Vec<(f64, f64)> = traj.tip.iter().map(|p| (p[0], p[1])).collect();
    let panel = Panel {
        title: format!("{name}: path in the xy plane (dot: start, triangle: end)"),
        x_label: "x [m]".into(),
        y_label: "y [m]".into(),
        series: vec![
            Series {
                label: "planned reference".into(),
                points: planned_xy,
                color: 0,
                style: Style::Dashed,
            },
            Series {
                label: "tracked, nominal".into(),
                points: xy(&runs[0].result),
                color: 1,
                style: Style::Solid,
            },
            Series {
                label: "tracked, hardware-like".into(),
                points: xy(&runs[1].result),
                color: 2,
                style: Style::Solid,
            },
            Series {
                label: "step input".into(),
                points: xy(step),
                color: 3,
                style: Style::Solid,
            },
            Series {
                label: "way points".into(),
                points: waypoints.iter().map(|p| (p[0], p[1])).collect(),
                color: 4,
                style: Style::Points,
            },
        ],
        start_end_markers: true,
        equal_axes: true,
        legend_lower_right: true,
        ..Panel::default()
    };
    files.extend(write_figure(&dir.join("path_xy"), &[panel], 800, 760)?);
    // Pressures and p_dot against time, with the limits.
    let act = arm
        .actuation()
        .context("the robot has no pressure actuation")?;
    let chambers = act.chambers();
    let p_max = chambers
        .iter()
        .map(|c| c.p_max)
        .fold(f64::NEG_INFINITY, f64::max);
    let p_min = chambers
        .iter()
        .map(|c| c.p_min)
        .fold(f64::INFINITY, f64::min);
    let mut pp = Vec::new();
    let mut pd = Vec::new();
    for j in 0..3 {
        let mut sp = Vec::new();
        let mut sd = Vec::new();
        for (ci, c) in chambers.iter().enumerate() {
            if c.coord / 2 != j {
                continue;
            }
            sp.push(Series {
                label: c.name.clone(),
                points: traj
                    .t
                    .iter()
                    .zip(&traj.pressures)
                    .map(|(&t, p)| (t, p[ci] / 1e3))
                    .collect(),
                color: ci % 4,
                style: Style::Solid,
            });
            sd.push(Series {
                label: c.name.clone(),
                points: traj
                    .t
                    .iter()
                    .zip(&traj.p_dot)
                    .map(|(&t, p)| (t, p[ci] / 1e3))
                    .collect(),
                color: ci % 4,
                style: Style::Solid,
            });
        }
        pp.push(Panel {
            title: format!("joint {j}: planned chamber pressures"),
            x_label: "t [s]".into(),
            y_label: "p [kPa]".into(),
            series: sp,
            hlines: vec![
                HLine {
                    label: "p_max".into(),
                    y: p_max / 1e3,
                },
                HLine {
                    label: "p_min".into(),
                    y: p_min / 1e3,
                },
            ],
            ..Panel::default()
        });
        let tau_p = chambers
            .iter()
            .filter(|c| c.coord / 2 == j)
            .map(|c| c.tau_p)
            .fold(f64::INFINITY, f64::min);
        pd.push(Panel {
            title: format!("joint {j}: planned pressure rates (lag bound |p_dot| <= (p_max - p_min)/tau_p envelope)"),
            x_label: "t [s]".into(),
            y_label: "p_dot [kPa/s]".into(),
            series: sd,
            hlines: vec![
                HLine { label: "envelope".into(), y: (p_max - p_min) / tau_p / 1e3 },
                HLine { label: "-envelope".into(), y: -(p_max - p_min) / tau_p / 1e3 },
            ],
            ..Panel::default()
        });
    }
    files.extend(write_figure(&dir.join("pressures"), &pp, 1000, 300)?);
    files.extend(write_figure(&dir.join("pressure_rates"), &pd, 1000, 300)?);
    Ok(files)
}

fn fmt_rows(label: &str, r: &Row) -> String {
    let mut s = String::new();
    for (n, a) in [("Mean", &r.mean), ("Median", &r.median), ("Max", &r.max)] {
        s.push_str(&format!(
            "| {label} {n} (m) | {:.3} | {:.3} | {:.3} | {:.3} |\n",
            a.x, a.y, a.z, a.total
        ));
    }
    s
}

fn report_table(s: &ExperimentStatistics) -> String {
    let mut t = String::from(paper::TABLE_HEADER);
    t.push_str(&fmt_rows("Simulation (nominal)", &s.nominal));
    t.push_str(&fmt_rows("Hardware-like", &s.hardware_like));
    t.push_str(&fmt_rows("Paper simulation", &s.paper.simulation));
    t.push_str(&fmt_rows("Paper hardware", &s.paper.hardware));
    t
}

fn report_markdown(
    name: &str,
    s: &ExperimentStatistics,
    runs: &[Run],
    plots: &[PathBuf],
    wall_s: f64,
) -> String {
    let mut r = String::new();
    let table_no = if name == "line" { "I" } else { "II" };
    r.push_str(&format!("# softplan experiment: {name}\n\n"));
    if s.quick {
        r.push_str("**Quick run** (shortened plan and settling, for smoke tests): numbers are not comparable with the paper.\n\n");
    }
    r.push_str(&format!(
        "Plan: outcome **{}** after {} receding-horizon steps with `{}`; planned duration **{:.2} s** (paper: {:.1} s); final distance to the goal {:.4} m; planner wall time {:.2} s.\n\n",
        s.plan.outcome.as_str(),
        s.plan.steps,
        s.plan.solver,
        s.plan.duration_s,
        s.paper.planned_duration_s,
        s.plan.final_distance_m,
        s.plan.wall_time_s,
    ));
    r.push_str(&format!(
        "Feasibility checker: knots {} ({} violations); resampled at 200 Hz {} ({} violations). Reference pressures sent by the joint controller stayed in [{:.1}, {:.1}] kPa.\n\n",
        if s.feasibility.knots_feasible { "feasible" } else { "INFEASIBLE" },
        s.feasibility.knots_violations,
        if s.feasibility.resampled_200hz_feasible { "feasible" } else { "INFEASIBLE" },
        s.feasibility.resampled_200hz_violations,
        s.commanded_pressure_range_pa[0] / 1e3,
        s.commanded_pressure_range_pa[1] / 1e3,
    ));
    r.push_str(&format!("## Table {table_no}: tip error between the planned reference and the executed trajectory\n\n"));
    r.push_str("Default controller (joint PID plus lag-compensated feedforward of the planned pressures). Errors are sampled at the 200 Hz joint-controller ticks over the reference's span, without time shift.\n\n");
    r.push_str(paper::TABLE_HEADER);
    r.push_str(&fmt_rows("Simulation", &s.nominal));
    r.push_str(&fmt_rows("Hardware-like", &s.hardware_like));
    r.push_str("\nThe paper's own numbers:\n\n");
    r.push_str(paper::TABLE_HEADER);
    r.push_str(&fmt_rows("Simulation", &s.paper.simulation));
    r.push_str(&fmt_rows("Hardware", &s.paper.hardware));
    r.push_str("\n## The paper's PID-only cascade (`paper-pid`) and the step input\n\n");
    r.push_str(paper::TABLE_HEADER);
    r.push_str(&fmt_rows("PID only, nominal", &s.nominal_pid_only));
    r.push_str(&fmt_rows(
        "PID only, hardware-like",
        &s.hardware_like_pid_only,
    ));
    r.push_str(&fmt_rows("Step input vs plan", &s.step_baseline));
    r.push_str("\n## Runs\n\n| run | final error (m) | real-time factor | saturated ticks |\n|---|---|---|---|\n");
    for run in runs {
        r.push_str(&format!(
            "| {} | {:.4} | {:.0}x | {:.1} % |\n",
            run.label,
            run.result.statistics.final_error,
            run.result.summary.realtime_factor,
            100.0 * run.result.summary.saturated_fraction
        ));
    }
    if let Some(p) = runs.get(1)
        && !p.result.perturbations.is_empty()
    {
        {
            r.push_str("\nHardware-like plant parameters (plant / model):\n\n| parameter | model | plant | factor |\n|---|---|---|---|\n");
            for q in &p.result.perturbations {
                r.push_str(&format!(
                    "| {} | {:.5} | {:.5} | {:.3} |\n",
                    q.parameter, q.nominal, q.actual, q.factor
                ));
            }
        }
    }
    r.push_str("\n## Plots\n\n");
    for p in plots
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
    {
        if let Some(f) = p.file_name() {
            let f = f.to_string_lossy();
            r.push_str(&format!("![{f}]({f})\n\n"));
        }
    }
    r.push_str(&format!(
        "\nWall time of the whole experiment: {wall_s:.1} s.\n"
    ));
    r
}
