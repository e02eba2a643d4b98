//! The experiment's statistics (the JSON of `--json` and `statistics.json`), the Markdown report
//! and the summary table printed on stdout. Every table is the simulator's
//! [`ErrorTable`]; in the JSON it shows its `mean`, `median` and `max` rows only.

use std::path::PathBuf;

use serde::Serialize;
use serde::ser::{SerializeStruct, Serializer};
use softplan_planner::Plan;
use softplan_sim::{ErrorTable, SimulationResult};

use super::runs::{Baseline, Executed, Feasibility, Run, StepShape};
use crate::paper::{self, PaperExperiment};

/// An error table as the experiment's JSON holds it: its three rows, each `{x, y, z, total}`
/// (the window and sample count are not part of the report).
fn table_rows<S: Serializer>(t: &ErrorTable, s: S) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_struct("ErrorTable", 3)?;
    m.serialize_field("mean", &t.mean)?;
    m.serialize_field("median", &t.median)?;
    m.serialize_field("max", &t.max)?;
    m.end()
}

/// The paper's tables for the experiment.
#[derive(Serialize)]
pub struct PaperRows {
    #[serde(serialize_with = "table_rows")]
    simulation: ErrorTable,
    #[serde(serialize_with = "table_rows")]
    hardware: ErrorTable,
    planned_duration_s: f64,
}

/// The JSON printed by `--json` and written to `statistics.json`.
#[derive(Serialize)]
pub struct ExperimentStatistics {
    experiment: String,
    quick: bool,
    #[serde(serialize_with = "table_rows")]
    nominal: ErrorTable,
    #[serde(serialize_with = "table_rows")]
    hardware_like: ErrorTable,
    #[serde(serialize_with = "table_rows")]
    nominal_pid_only: ErrorTable,
    #[serde(serialize_with = "table_rows")]
    hardware_like_pid_only: ErrorTable,
    #[serde(serialize_with = "table_rows")]
    step_baseline: ErrorTable,
    /// The paper's numbers: `line` and `circle` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    paper: Option<PaperRows>,
    plan: softplan_planner::Summary,
    feasibility: Feasibility,
    commanded_pressure_range_pa: [f64; 2],
    /// The closed-loop replanner's rows (`--controller mpc` only).
    #[serde(skip_serializing_if = "Option::is_none", serialize_with = "opt_rows")]
    mpc_nominal: Option<ErrorTable>,
    /// The closed-loop replanner on the hardware-like plant.
    #[serde(skip_serializing_if = "Option::is_none", serialize_with = "opt_rows")]
    mpc_hardware_like: Option<ErrorTable>,
    /// Its solve-time figures, per run.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    mpc_realtime: Vec<super::mpc::RealTime>,
    /// The Monte-Carlo study (`--seeds N` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    monte_carlo: Option<super::seeds::MonteCarlo>,
}

fn opt_rows<S: Serializer>(t: &Option<ErrorTable>, s: S) -> Result<S::Ok, S::Error> {
    match t {
        Some(t) => table_rows(t, s),
        None => s.serialize_none(),
    }
}

/// Add the Monte-Carlo study (no-op without it).
pub fn add_monte_carlo(stats: &mut ExperimentStatistics, mc: Option<super::seeds::MonteCarlo>) {
    stats.monte_carlo = mc;
}

/// Add the closed-loop replanner's rows (no-op without them).
pub fn add_closed_loop(stats: &mut ExperimentStatistics, runs: &[super::mpc::MpcRun]) {
    for r in runs {
        let s = &r.result.statistics;
        let t = s.reference_span.as_ref().unwrap_or(&s.overall).clone();
        match r.key {
            "mpc_nominal" => stats.mpc_nominal = Some(t),
            _ => stats.mpc_hardware_like = Some(t),
        }
        if let Some(c) = &r.result.controller {
            stats.mpc_realtime.push(super::mpc::RealTime {
                run: r.key,
                mode: r.mode,
                final_distance_to_goal_m: r.final_distance_to_goal_m,
                realtime_factor: r.result.summary.timing.realtime_factor,
                controller: c.clone(),
            });
        }
    }
}

/// The statistics of one experiment.
pub fn statistics(
    name: &str,
    quick: bool,
    plan: &Plan,
    feasibility: Feasibility,
    executed: &Executed,
    paper_numbers: Option<&PaperExperiment>,
) -> ExperimentStatistics {
    let table = |r: &SimulationResult| -> ErrorTable {
        let s = &r.statistics;
        s.reference_span.as_ref().unwrap_or(&s.overall).clone()
    };
    let runs = &executed.runs;
    ExperimentStatistics {
        experiment: name.to_string(),
        quick,
        nominal: table(&runs[0].result),
        hardware_like: table(&runs[1].result),
        nominal_pid_only: table(&runs[2].result),
        hardware_like_pid_only: table(&runs[3].result),
        step_baseline: step_against_plan(&executed.step, &runs[0].result),
        paper: paper_numbers.map(|p| PaperRows {
            simulation: p.simulation.clone(),
            hardware: p.hardware.clone(),
            planned_duration_s: p.planned_duration_s,
        }),
        plan: plan.summary().clone(),
        feasibility,
        commanded_pressure_range_pa: commanded_range(runs),
        mpc_nominal: None,
        mpc_hardware_like: None,
        mpc_realtime: Vec::new(),
        monte_carlo: None,
    }
}

/// Statistics of the step run's tip against the planned reference tip (as recorded in the nominal
/// run) at the same sample times.
fn step_against_plan(step: &SimulationResult, nominal: &SimulationResult) -> ErrorTable {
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
    ErrorTable::from_tips(&t, &exe, &refr)
}

fn row3(rows: &softplan_sim::Rows, i: usize) -> [f64; 3] {
    let r = rows.row(i);
    [r[0], r[1], r[2]]
}

/// The range of the reference pressures the joint controller sent over all runs [Pa].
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

fn fmt_rows(label: &str, t: &ErrorTable) -> String {
    let mut s = String::new();
    for (n, a) in [("Mean", &t.mean), ("Median", &t.median), ("Max", &t.max)] {
        s.push_str(&format!(
            "| {label} {n} (m) | {:.3} | {:.3} | {:.3} | {:.3} |\n",
            a.x, a.y, a.z, a.total
        ));
    }
    s
}

/// The summary table printed on stdout: ours beside the paper's.
pub fn table(s: &ExperimentStatistics) -> String {
    let mut t = String::from(paper::TABLE_HEADER);
    t.push_str(&fmt_rows("Simulation (nominal)", &s.nominal));
    t.push_str(&fmt_rows("Hardware-like", &s.hardware_like));
    if let Some(m) = &s.mpc_nominal {
        t.push_str(&fmt_rows("MPC nominal", m));
    }
    if let Some(m) = &s.mpc_hardware_like {
        t.push_str(&fmt_rows("MPC hardware-like", m));
    }
    if let Some(p) = &s.paper {
        t.push_str(&fmt_rows("Paper simulation", &p.simulation));
        t.push_str(&fmt_rows("Paper hardware", &p.hardware));
    }
    // The replanner's solve-time figures, below the table.
    if !s.mpc_realtime.is_empty() {
        t.push('\n');
    }
    for rt in &s.mpc_realtime {
        t.push_str(&format!(
            "{}: solve time median {:.2} ms, p99 {:.2} ms, max {:.2} ms; {} of {} solves fell back; {:.2}x real time\n",
            rt.run,
            rt.controller.solve_time_median_s * 1e3,
            rt.controller.solve_time_p99_s * 1e3,
            rt.controller.solve_time_max_s * 1e3,
            rt.controller.fallbacks,
            rt.controller.solves,
            rt.realtime_factor
        ));
    }
    t
}

/// `report.md`: for the paper's experiments its Table I / II beside ours; for a task file the same
/// tables without the paper's numbers.
pub fn markdown(
    name: &str,
    s: &ExperimentStatistics,
    executed: &Executed,
    baseline: Baseline,
    plots: &[PathBuf],
    wall_s: f64,
) -> String {
    let runs = &executed.runs;
    let mut r = String::new();
    let table_title = match (&s.paper, name) {
        (Some(_), "line") => "Table I: tip error".to_string(),
        (Some(_), _) => "Table II: tip error".to_string(),
        (None, _) => "Tip error".to_string(),
    };
    r.push_str(&format!("# softplan experiment: {name}\n\n"));
    if s.quick {
        r.push_str("**Quick run** (shortened plan and settling, for smoke tests): numbers are not comparable with the paper.\n\n");
    }
    let paper_duration = s
        .paper
        .as_ref()
        .map(|p| format!(" (paper: {:.1} s)", p.planned_duration_s))
        .unwrap_or_default();
    r.push_str(&format!(
        "Plan: outcome **{}** after {} receding-horizon steps with `{}`; planned duration **{:.2} s**{paper_duration}; final distance to the goal {:.4} m.\n\n",
        s.plan.outcome.as_str(),
        s.plan.steps,
        s.plan.solver,
        s.plan.duration_s,
        s.plan.final_distance_m,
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
    r.push_str(&format!(
        "## {table_title} between the planned reference and the executed trajectory\n\n"
    ));
    r.push_str("Default controller (joint PID plus lag-compensated feedforward of the planned pressures). Errors are sampled at the 200 Hz joint-controller ticks over the reference's span, without time shift.\n\n");
    r.push_str(paper::TABLE_HEADER);
    r.push_str(&fmt_rows("Simulation", &s.nominal));
    r.push_str(&fmt_rows("Hardware-like", &s.hardware_like));
    if let Some(p) = &s.paper {
        r.push_str("\nThe paper's own numbers:\n\n");
        r.push_str(paper::TABLE_HEADER);
        r.push_str(&fmt_rows("Simulation", &p.simulation));
        r.push_str(&fmt_rows("Hardware", &p.hardware));
    } else {
        r.push_str(
            "\nThis task is not one of the paper's experiments; the paper has no numbers for it.\n",
        );
    }
    r.push_str("\n## The paper's PID-only cascade (`paper-pid`) and the step input\n\n");
    r.push_str(paper::TABLE_HEADER);
    r.push_str(&fmt_rows("PID only, nominal", &s.nominal_pid_only));
    r.push_str(&fmt_rows(
        "PID only, hardware-like",
        &s.hardware_like_pid_only,
    ));
    r.push_str(&fmt_rows("Step input vs plan", &s.step_baseline));
    r.push_str(&format!("\n{}\n", step_description(baseline, executed)));
    r.push_str("\n## Runs\n\n| run | final error (m) | saturated ticks |\n|---|---|---|\n");
    for run in runs {
        r.push_str(&format!(
            "| {} | {:.4} | {:.1} % |\n",
            run.label,
            run.result.statistics.final_error,
            100.0 * run.result.summary.saturated_fraction
        ));
    }
    if let Some(p) = runs.get(1)
        && !p.result.perturbations.is_empty()
    {
        r.push_str("\nHardware-like plant parameters (plant / model):\n\n| parameter | model | plant | factor |\n|---|---|---|---|\n");
        for q in &p.result.perturbations {
            r.push_str(&format!(
                "| {} | {:.5} | {:.5} | {:.3} |\n",
                q.parameter, q.nominal, q.actual, q.factor
            ));
        }
    }
    if s.mpc_nominal.is_some() || s.mpc_hardware_like.is_some() {
        r.push_str("\n## Closed-loop replanner (`--controller mpc`)\n\nThe horizon of Eq. 2 solved at every 200 Hz tick from the measured state (docs/closed-loop.md), tracking the plan above.\n\n");
        r.push_str(paper::TABLE_HEADER);
        if let Some(m) = &s.mpc_nominal {
            r.push_str(&fmt_rows("MPC nominal", m));
        }
        if let Some(m) = &s.mpc_hardware_like {
            r.push_str(&fmt_rows("MPC hardware-like", m));
        }
        r.push('\n');
        for rt in &s.mpc_realtime {
            if let Some(d) = rt.final_distance_to_goal_m {
                r.push_str(&format!(
                    "- {}: goal mode (the task's way points from the measured state, no offline plan; the errors above are against the plan): final distance to the goal {:.4} m.\n",
                    rt.run, d
                ));
            }
            r.push_str(&format!(
                "- {}: solve time median {:.2} ms, p99 {:.2} ms, max {:.2} ms; iterations median {:.0}, max {}; {} of {} solves fell back to the previous solution; closed-loop simulation {:.2}x real time.\n",
                rt.run,
                rt.controller.solve_time_median_s * 1e3,
                rt.controller.solve_time_p99_s * 1e3,
                rt.controller.solve_time_max_s * 1e3,
                rt.controller.iterations_median,
                rt.controller.iterations_max,
                rt.controller.fallbacks,
                rt.controller.solves,
                rt.realtime_factor
            ));
        }
    }
    if let Some(mc) = &s.monte_carlo {
        r.push_str(&format!(
            "\n## Monte Carlo ({} hardware-like draws, seeds {} to {})\n\nPer controller, the distribution across draws of each run's median and maximum tip error (reference span); figure `monte_carlo.png`.\n\n| controller | median of median [m] | p95 of median [m] | median of max [m] | p95 of max [m] |\n|---|---|---|---|---|\n",
            mc.draws,
            mc.first_seed,
            mc.first_seed + mc.draws as u64 - 1
        ));
        for c in &mc.controllers {
            r.push_str(&format!(
                "| {} | {:.4} | {:.4} | {:.4} | {:.4} |\n",
                c.controller,
                c.median_of_median_m,
                c.p95_of_median_m,
                c.median_of_max_m,
                c.p95_of_max_m
            ));
        }
        if let Some(t) = &mc.mpc_solve_times {
            r.push_str(&format!(
                "\nReplanner over all draws: {} of {} solves fell back; solve time median {:.2} ms (median of the runs' medians), largest p99 {:.2} ms, max {:.2} ms; slowest closed-loop simulation {:.2}x real time (draws run in parallel on all cores).\n",
                t.fallbacks,
                t.solves,
                t.solve_time_median_of_median_s * 1e3,
                t.solve_time_max_of_p99_s * 1e3,
                t.solve_time_max_s * 1e3,
                t.realtime_factor_min
            ));
        }
    }
    r.push_str("\n## Plots\n\nOne-column figures (3.5 in at 300 dpi); each also exists as `<name>_wide.png` (7 in) and as SVG.\n\n");
    for p in plots.iter().filter(|p| {
        p.extension().is_some_and(|e| e == "png") && !p.to_string_lossy().ends_with("_wide.png")
    }) {
        if let Some(f) = p.file_name() {
            let f = f.to_string_lossy();
            r.push_str(&format!("![{f}]({f})\n\n"));
        }
    }
    // Wall-clock figures last, in one section: the rest of the report is identical between
    // identical runs.
    r.push_str(&format!(
        "\n## Timing\n\nWall clock (differs from run to run). Planner: {:.2} s. Whole experiment: {wall_s:.1} s.\n\n| run | real-time factor |\n|---|---|\n",
        s.plan.timing.wall_time_s
    ));
    for run in runs {
        r.push_str(&format!(
            "| {} | {:.0}x |\n",
            run.label, run.result.summary.timing.realtime_factor
        ));
    }
    r
}

/// One sentence on what the step-input baseline was.
fn step_description(baseline: Baseline, executed: &Executed) -> String {
    let steps = match &executed.step_reference {
        StepShape::Single => "a single joint-angle step to the goal's IK configuration".to_string(),
        StepShape::Series(n) => format!(
            "a series of {n} joint-angle steps through the way points' {} configurations, evenly spaced over the planned duration",
            match baseline {
                Baseline::Ik => "IK",
                Baseline::StaticIk => "static (at rest, pressures within the limits)",
            }
        ),
    };
    format!(
        "The step input is {steps}, tracked by the PID-only gains in the nominal plant; its row compares its tip with the planned reference at the same times."
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use softplan_sim::Axes;

    #[derive(Serialize)]
    struct One {
        #[serde(serialize_with = "table_rows")]
        run: ErrorTable,
    }

    #[test]
    fn a_table_serializes_as_its_three_rows_in_the_old_layout() {
        let mut t = ErrorTable::from_rows(
            Axes::new(1.0, 2.0, 3.0, 4.0),
            Axes::new(0.5, 0.25, 0.125, 0.0625),
            Axes::new(9.0, 8.0, 7.0, 6.0),
        );
        t.samples = 17;
        t.t_end = 3.5;
        let v = serde_json::to_value(One { run: t }).unwrap();
        assert_eq!(
            v,
            serde_json::json!({"run": {
                "mean": {"x": 1.0, "y": 2.0, "z": 3.0, "total": 4.0},
                "median": {"x": 0.5, "y": 0.25, "z": 0.125, "total": 0.0625},
                "max": {"x": 9.0, "y": 8.0, "z": 7.0, "total": 6.0},
            }})
        );
    }

    #[test]
    fn the_paper_rows_print_in_the_report_layout() {
        let s = fmt_rows("Paper", &paper::LINE.simulation);
        assert!(s.starts_with("| Paper Mean (m) | 0.034 | 0.027 | 0.018 | 0.051 |\n"));
        assert!(s.ends_with("| Paper Max (m) | 0.279 | 0.167 | 0.079 | 0.320 |\n"));
    }
}
