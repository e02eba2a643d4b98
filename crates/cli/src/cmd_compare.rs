//! `softplan compare`: every optimizer backend on one identical planning problem, with the
//! resulting tracking error in the nominal plant.

use std::path::PathBuf;

use anyhow::Context;
use clap::Args;
use serde::Serialize;
use softplan_optim::Control;
use softplan_planner::{CheckSettings, Planner, StepRecord, TaskFile};
use softplan_sim::{Reference, Simulation, SimulationSettings};

use crate::files::write_text;
use crate::plot::write_bar_chart;
use crate::reference::reference_of;
use crate::{output, progress, robot};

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

#[derive(Debug, Serialize)]
struct Entry {
    solver: String,
    built: bool,
    outcome: String,
    message: String,
    duration_s: Option<f64>,
    final_distance_m: Option<f64>,
    worst_margin_pa: Option<f64>,
    feasible: Option<bool>,
    steps: Option<usize>,
    iterations: Option<usize>,
    cost_evaluations: Option<usize>,
    constraint_evaluations: Option<usize>,
    gradient_evaluations: Option<usize>,
    jacobian_evaluations: Option<usize>,
    tracking_median_m: Option<f64>,
    tracking_max_m: Option<f64>,
}

impl Entry {
    fn empty(solver: &str, built: bool, outcome: &str, message: String) -> Self {
        Entry {
            solver: solver.to_string(),
            built,
            outcome: outcome.to_string(),
            message,
            duration_s: None,
            final_distance_m: None,
            worst_margin_pa: None,
            feasible: None,
            steps: None,
            iterations: None,
            cost_evaluations: None,
            constraint_evaluations: None,
            gradient_evaluations: None,
            jacobian_evaluations: None,
            tracking_median_m: None,
            tracking_max_m: None,
        }
    }
}

#[derive(Serialize)]
struct Comparison {
    problem: String,
    entries: Vec<Entry>,
    /// Wall-clock figures, one per backend that planned: the only part of `compare.json` that
    /// differs between identical runs.
    timing: Vec<EntryTiming>,
}

/// The wall-clock figures of one backend's plan.
#[derive(Debug, Serialize)]
struct EntryTiming {
    solver: String,
    wall_time_s: f64,
    wall_time_per_step_ms: f64,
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
    let problem = file.name.clone();
    let names: Vec<String> = match &a.solvers {
        Some(v) => v.clone(),
        None => softplan_optim::backends()
            .iter()
            .map(|b| b.name.to_string())
            .collect(),
    };
    // Every name is checked before anything is solved (the registry's error lists the known ones).
    for name in &names {
        if !softplan_optim::backends()
            .iter()
            .any(|b| b.name == name.as_str())
        {
            softplan_optim::create(name, &Default::default())?;
        }
    }
    let out_dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(format!(
            "out/compare-{}",
            crate::files::safe_component(&problem)
        ))
    });
    let _lock = crate::files::OutputLock::acquire(&out_dir)?;
    let mut entries = Vec::new();
    let mut timing = Vec::new();
    for name in &names {
        let info = softplan_optim::backends()
            .into_iter()
            .find(|b| b.name == name.as_str());
        let Some(info) = info else {
            // Unknown names are reported by the registry's own error, which lists the known ones.
            softplan_optim::create(name, &Default::default())?;
            continue;
        };
        if !info.built {
            entries.push(Entry::empty(
                name,
                false,
                "not-built",
                format!(
                    "not in this build (enable with --features {})",
                    info.feature.unwrap_or("?")
                ),
            ));
            continue;
        }
        let mut f = file.clone();
        f.planner.solver = name.clone();
        let (start, task, settings) = f.resolve(&*arm)?;
        let planner = Planner::new(&*arm, settings.clone())?;
        let mut bar = progress::Bar::new(&format!("{name:<20}"), 0);
        let mut obs = |r: &StepRecord<'_>| {
            bar.set(r.step, &format!("distance {:.3} m", r.distance_m));
            Control::Continue
        };
        let plan = match planner.plan(&start, &task, Some(&mut obs)) {
            Ok(p) => p,
            Err(e) => {
                bar.finish(&format!("error: {e}"));
                entries.push(Entry::empty(name, true, "error", e.to_string()));
                continue;
            }
        };
        let s = plan.summary().clone();
        bar.finish(&format!(
            "{} in {:.2} s wall, {:.2} s planned",
            s.outcome.as_str(),
            s.timing.wall_time_s,
            s.duration_s
        ));
        let check = plan.trajectory.check(
            &*arm,
            &CheckSettings {
                rate_limit: settings.rate_limit,
                ..CheckSettings::default()
            },
        )?;
        let m = &s.margins;
        let worst = m
            .pressure_min_pa
            .min(m.pressure_max_pa)
            .min(m.rate_lower)
            .min(m.rate_upper);
        let (mut med, mut max) = (None, None);
        if !a.no_simulate && plan.trajectory.len() > 1 {
            let reference = Reference::Trajectory(reference_of(&plan.trajectory));
            let sim = Simulation::new(
                std::sync::Arc::clone(&arm),
                &reference,
                &SimulationSettings::default(),
            )?;
            let r = sim
                .run()
                .with_context(|| format!("simulating the {name} plan"))?;
            let t = r
                .statistics
                .reference_span
                .as_ref()
                .unwrap_or(&r.statistics.overall);
            med = Some(t.median.total);
            max = Some(t.max.total);
        }
        let steps = s.steps.max(1);
        timing.push(EntryTiming {
            solver: name.clone(),
            wall_time_s: s.timing.wall_time_s,
            wall_time_per_step_ms: 1e3 * s.timing.wall_time_s / steps as f64,
        });
        entries.push(Entry {
            solver: name.clone(),
            built: true,
            outcome: s.outcome.as_str().to_string(),
            message: s.message.clone(),
            duration_s: Some(s.duration_s),
            final_distance_m: Some(s.final_distance_m),
            worst_margin_pa: Some(worst),
            feasible: Some(check.feasible),
            steps: Some(s.steps),
            iterations: Some(s.totals.iterations),
            cost_evaluations: Some(s.totals.evaluations.cost),
            constraint_evaluations: Some(s.totals.evaluations.constraints),
            gradient_evaluations: Some(s.totals.evaluations.gradient),
            jacobian_evaluations: Some(s.totals.evaluations.jacobian),
            tracking_median_m: med,
            tracking_max_m: max,
        });
    }
    let cmp = Comparison {
        problem,
        entries,
        timing,
    };
    let md = markdown(&cmp);
    write_text(&out_dir.join("compare.md"), &md)?;
    write_text(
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

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{v:.digits$}"))
}

fn markdown(c: &Comparison) -> String {
    let mut s = format!(
        "# Solver comparison: {}\n\nSame start, task, horizon, weights and limits for every backend; run in this order.\n\n",
        c.problem
    );
    s.push_str("| solver | outcome | planned (s) | final dist (m) | worst margin (kPa) | checker | steps | iterations | cost / constr / grad / jac evals | tracking median / max (m) |\n");
    s.push_str("|---|---|---|---|---|---|---|---|---|---|\n");
    for e in &c.entries {
        let evals = match (
            e.cost_evaluations,
            e.constraint_evaluations,
            e.gradient_evaluations,
            e.jacobian_evaluations,
        ) {
            (Some(a), Some(b), Some(g), Some(j)) => format!("{a} / {b} / {g} / {j}"),
            _ => "-".into(),
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} |\n",
            e.solver,
            if e.built {
                e.outcome.clone()
            } else {
                format!("{} ({})", e.outcome, e.message)
            },
            opt(e.duration_s, 2),
            opt(e.final_distance_m, 4),
            opt(e.worst_margin_pa.map(|x| x / 1e3), 1),
            e.feasible.map_or("-".into(), |f| if f {
                "feasible".to_string()
            } else {
                "VIOLATED".to_string()
            }),
            e.steps.map_or("-".into(), |x| x.to_string()),
            e.iterations.map_or("-".into(), |x| x.to_string()),
            evals,
            opt(e.tracking_median_m, 4),
            opt(e.tracking_max_m, 4),
        ));
    }
    // Wall-clock figures last, in one section (the rest is identical between identical runs).
    if !c.timing.is_empty() {
        s.push_str("\n## Timing\n\nWall clock (differs from run to run; also `compare_wall_time.png`).\n\n| solver | wall (s) | per step (ms) |\n|---|---|---|\n");
        for t in &c.timing {
            s.push_str(&format!(
                "| {} | {:.3} | {:.2} |\n",
                t.solver, t.wall_time_s, t.wall_time_per_step_ms
            ));
        }
    }
    s
}
