//! The experiment's Markdown report (`report.md`) and the summary table printed beside the
//! paper's numbers: text built from the statistics and the runs, written by the caller.

use std::path::PathBuf;

use softplan_sim::ErrorTable;

use crate::baseline::{Baseline, StepShape};
use crate::paper;
use crate::runs::Executed;
use crate::statistics::ExperimentStatistics;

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
/// tables without the paper's numbers. `plots` are the figures written beside it (their PNGs
/// are shown), `wall_s` the whole experiment's wall-clock time \[s\].
pub fn markdown(
    name: &str,
    s: &ExperimentStatistics,
    executed: &Executed,
    baseline: Baseline,
    plots: &[PathBuf],
    wall_s: f64,
) -> String {
    let mut r = String::new();
    plan_section(&mut r, name, s);
    pid_section(&mut r, s, executed, baseline);
    runs_section(&mut r, executed);
    closed_loop_section(&mut r, s);
    monte_carlo_section(&mut r, s);
    plots_section(&mut r, plots);
    timing_section(&mut r, s, executed, wall_s);
    r
}

/// The title, the plan, the checker and the main table beside the paper's.
fn plan_section(r: &mut String, name: &str, s: &ExperimentStatistics) {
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
}

/// The paper's PID-only cascade and the step input.
fn pid_section(r: &mut String, s: &ExperimentStatistics, executed: &Executed, baseline: Baseline) {
    r.push_str("\n## The paper's PID-only cascade (`paper-pid`) and the step input\n\n");
    r.push_str(paper::TABLE_HEADER);
    r.push_str(&fmt_rows("PID only, nominal", &s.nominal_pid_only));
    r.push_str(&fmt_rows(
        "PID only, hardware-like",
        &s.hardware_like_pid_only,
    ));
    r.push_str(&fmt_rows("Step input vs plan", &s.step_baseline));
    r.push_str(&format!("\n{}\n", step_description(baseline, executed)));
}

/// Each run's final error and saturation, and the hardware-like plant's parameters.
fn runs_section(r: &mut String, executed: &Executed) {
    let runs = &executed.runs;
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
}

/// The closed-loop replanner's rows and solve times (`--controller mpc` only).
fn closed_loop_section(r: &mut String, s: &ExperimentStatistics) {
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
}

/// The Monte-Carlo study (`--seeds N` only).
fn monte_carlo_section(r: &mut String, s: &ExperimentStatistics) {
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
}

/// The one-column PNG figures.
fn plots_section(r: &mut String, plots: &[PathBuf]) {
    r.push_str("\n## Plots\n\nOne-column figures (3.5 in at 300 dpi); each also exists as `<name>_wide.png` (7 in) and as SVG.\n\n");
    for p in plots.iter().filter(|p| {
        p.extension().is_some_and(|e| e == "png") && !p.to_string_lossy().ends_with("_wide.png")
    }) {
        if let Some(f) = p.file_name() {
            let f = f.to_string_lossy();
            r.push_str(&format!("![{f}]({f})\n\n"));
        }
    }
}

/// Wall-clock figures last, in one section: the rest of the report is identical between
/// identical runs.
fn timing_section(r: &mut String, s: &ExperimentStatistics, executed: &Executed, wall_s: f64) {
    let runs = &executed.runs;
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

    #[test]
    fn the_paper_rows_print_in_the_report_layout() {
        let s = fmt_rows("Paper", &paper::LINE.simulation);
        assert!(s.starts_with("| Paper Mean (m) | 0.034 | 0.027 | 0.018 | 0.051 |\n"));
        assert!(s.ends_with("| Paper Max (m) | 0.279 | 0.167 | 0.079 | 0.320 |\n"));
    }
}
