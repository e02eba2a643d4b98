//! Every optimizer backend (or those named) on one identical planning problem, with the resulting
//! tracking error in the nominal plant: the data of `softplan compare` and its Markdown table.

use std::sync::Arc;

use serde::Serialize;
use softplan_model::RobotModel;
use softplan_optim::Control;
use softplan_planner::{CheckSettings, Planner, StepRecord, TaskFile};
use softplan_sim::SimulationSettings;

use crate::bridge::reference;
use crate::controllers::{Aim, Controller, ControllerOptions};
use crate::error::{ExperimentError, Stage};
use crate::progress::{Event, Progress};
use crate::statistics::table_of;

/// One backend's result.
#[derive(Clone, Debug, Serialize)]
pub struct Entry {
    /// The backend.
    pub solver: String,
    /// Whether it is in this build.
    pub built: bool,
    /// How the plan ended (`reached`, ...), `not-built` or `error`.
    pub outcome: String,
    /// The plan's message, or why there is none.
    pub message: String,
    /// Planned duration \[s\].
    pub duration_s: Option<f64>,
    /// Final distance to the goal \[m\].
    pub final_distance_m: Option<f64>,
    /// The smallest of the plan's pressure and rate margins \[Pa, Pa/s\].
    pub worst_margin_pa: Option<f64>,
    /// The checker's verdict at the knots.
    pub feasible: Option<bool>,
    /// Receding-horizon steps.
    pub steps: Option<usize>,
    /// Backend iterations.
    pub iterations: Option<usize>,
    /// Cost evaluations.
    pub cost_evaluations: Option<usize>,
    /// Constraint evaluations.
    pub constraint_evaluations: Option<usize>,
    /// Gradient evaluations.
    pub gradient_evaluations: Option<usize>,
    /// Jacobian evaluations.
    pub jacobian_evaluations: Option<usize>,
    /// Median tip error tracking the plan in the nominal plant \[m\].
    pub tracking_median_m: Option<f64>,
    /// Maximum tip error tracking the plan in the nominal plant \[m\].
    pub tracking_max_m: Option<f64>,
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

/// The wall-clock figures of one backend's plan.
#[derive(Clone, Debug, Serialize)]
pub struct EntryTiming {
    /// The backend.
    pub solver: String,
    /// Wall time of the plan \[s\].
    pub wall_time_s: f64,
    /// Wall time per receding-horizon step \[ms\].
    pub wall_time_per_step_ms: f64,
}

/// The comparison: one entry per backend, in the order asked.
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// The task's name.
    pub problem: String,
    /// Per backend.
    pub entries: Vec<Entry>,
    /// Wall-clock figures, one per backend that planned: the only part that differs between
    /// identical runs.
    pub timing: Vec<EntryTiming>,
}

/// Plan `task_file` on `model` with each backend of `solvers` (every registered one when
/// `None`; every name is checked before anything is solved) and, when `simulate`, track each
/// plan with the default controller in the nominal plant. A backend that is not built is an entry
/// `not-built`, a plan that fails an entry `error`.
pub fn compare(
    model: &Arc<dyn RobotModel>,
    task_file: &TaskFile,
    solvers: Option<&[String]>,
    simulate: bool,
    progress: &dyn Progress,
) -> Result<Comparison, ExperimentError> {
    let registry = softplan_optim::backends();
    let names: Vec<String> = match solvers {
        Some(v) => v.to_vec(),
        None => registry.iter().map(|b| b.name.to_string()).collect(),
    };
    // Unknown names get the registry's own error, which lists the known ones.
    for name in &names {
        if !registry.iter().any(|b| b.name == name.as_str()) {
            softplan_optim::create(name, &Default::default())?;
        }
    }
    let tracker = Controller::new("pid", ControllerOptions::default())?;
    let mut entries = Vec::new();
    let mut timing = Vec::new();
    for name in &names {
        let Some(info) = registry.iter().find(|b| b.name == name.as_str()) else {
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
        let (entry, wall) = plan_and_track(
            model,
            task_file,
            name,
            simulate.then_some(&tracker),
            progress,
        )?;
        entries.push(entry);
        timing.extend(wall);
    }
    Ok(Comparison {
        problem: task_file.name.clone(),
        entries,
        timing,
    })
}

/// One built backend's plan of `task_file`, checked, and tracked by `tracker` in the nominal
/// plant when given; a plan that fails is an `error` entry (and no timing).
fn plan_and_track(
    model: &Arc<dyn RobotModel>,
    task_file: &TaskFile,
    name: &str,
    tracker: Option<&Controller>,
    progress: &dyn Progress,
) -> Result<(Entry, Option<EntryTiming>), ExperimentError> {
    let mut f = task_file.clone();
    f.planner.solver = name.to_string();
    let (start, task, settings) = f.resolve(model.as_ref())?;
    let planner = Planner::new(model.as_ref(), settings.clone())?;
    progress.event(&Event::PlanStarted { label: name });
    let mut obs = |r: &StepRecord<'_>| {
        progress.event(&Event::PlanStep {
            label: name,
            step: r.step,
            t_s: r.t_s,
            distance_m: r.distance_m,
            target: r.target,
        });
        Control::Continue
    };
    let plan = match planner.plan(&start, &task, Some(&mut obs)) {
        Ok(p) => p,
        Err(e) => {
            let error = e.to_string();
            progress.event(&Event::PlanFailed {
                label: name,
                error: &error,
            });
            return Ok((Entry::empty(name, true, "error", error), None));
        }
    };
    let s = plan.summary().clone();
    progress.event(&Event::PlanFinished {
        label: name,
        summary: &s,
    });
    let check = plan.trajectory.check(
        model.as_ref(),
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
    if let Some(tracker) = tracker
        && plan.trajectory.len() > 1
    {
        let r = tracker
            .simulate(
                model,
                &reference(&plan.trajectory),
                &SimulationSettings::default(),
                &Aim::Reference,
            )
            .stage(|| format!("simulating the {name} plan"))?;
        let t = table_of(&r);
        med = Some(t.median.total);
        max = Some(t.max.total);
    }
    let steps = s.steps.max(1);
    let wall = EntryTiming {
        solver: name.to_string(),
        wall_time_s: s.timing.wall_time_s,
        wall_time_per_step_ms: 1e3 * s.timing.wall_time_s / steps as f64,
    };
    let entry = Entry {
        solver: name.to_string(),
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
    };
    Ok((entry, Some(wall)))
}

fn opt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |v| format!("{v:.digits$}"))
}

/// The comparison as a Markdown table (`compare.md`), its wall-clock figures last.
pub fn markdown(c: &Comparison) -> String {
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
