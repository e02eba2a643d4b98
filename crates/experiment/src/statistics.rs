//! The experiment's statistics: the JSON of `softplan experiment --json` and `statistics.json`.
//! Every table is the simulator's [`ErrorTable`] over the reference's span; in the JSON it shows
//! its `mean`, `median` and `max` rows only.

use serde::Serialize;
use serde::ser::{SerializeStruct, Serializer};
use softplan_planner::Plan;
use softplan_sim::{ErrorTable, SimulationResult};

use crate::closed_loop::{ClosedLoopRun, RealTime};
use crate::monte_carlo::MonteCarlo;
use crate::paper::PaperExperiment;
use crate::planning::Feasibility;
use crate::runs::{Executed, Run};

/// An error table as the experiment's JSON holds it: its three rows, each `{x, y, z, total}`
/// (the window and sample count are not part of the report).
fn table_rows<S: Serializer>(t: &ErrorTable, s: S) -> Result<S::Ok, S::Error> {
    let mut m = s.serialize_struct("ErrorTable", 3)?;
    m.serialize_field("mean", &t.mean)?;
    m.serialize_field("median", &t.median)?;
    m.serialize_field("max", &t.max)?;
    m.end()
}

fn opt_rows<S: Serializer>(t: &Option<ErrorTable>, s: S) -> Result<S::Ok, S::Error> {
    match t {
        Some(t) => table_rows(t, s),
        None => s.serialize_none(),
    }
}

/// The paper's tables for the experiment.
#[derive(Clone, Debug, Serialize)]
pub struct PaperRows {
    /// Its "Simulation" rows \[m\].
    #[serde(serialize_with = "table_rows")]
    pub simulation: ErrorTable,
    /// Its "Hardware" rows \[m\].
    #[serde(serialize_with = "table_rows")]
    pub hardware: ErrorTable,
    /// Its planned duration \[s\].
    pub planned_duration_s: f64,
}

/// The statistics of one experiment.
#[derive(Clone, Debug, Serialize)]
pub struct ExperimentStatistics {
    /// The experiment's name.
    pub experiment: String,
    /// Whether it was a shortened run.
    pub quick: bool,
    /// Nominal plant, default controller.
    #[serde(serialize_with = "table_rows")]
    pub nominal: ErrorTable,
    /// Hardware-like plant, default controller.
    #[serde(serialize_with = "table_rows")]
    pub hardware_like: ErrorTable,
    /// Nominal plant, PID only.
    #[serde(serialize_with = "table_rows")]
    pub nominal_pid_only: ErrorTable,
    /// Hardware-like plant, PID only.
    #[serde(serialize_with = "table_rows")]
    pub hardware_like_pid_only: ErrorTable,
    /// The step input's tip against the planned tip at the same times.
    #[serde(serialize_with = "table_rows")]
    pub step_baseline: ErrorTable,
    /// The paper's numbers: `line` and `circle` only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub paper: Option<PaperRows>,
    /// The plan's summary.
    pub plan: softplan_planner::Summary,
    /// The checker's verdicts on the plan.
    pub feasibility: Feasibility,
    /// The range of the reference pressures the joint controller sent over the four runs \[Pa\].
    pub commanded_pressure_range_pa: [f64; 2],
    /// The closed-loop replanner's rows (`--controller mpc` only).
    #[serde(skip_serializing_if = "Option::is_none", serialize_with = "opt_rows")]
    pub mpc_nominal: Option<ErrorTable>,
    /// The closed-loop replanner on the hardware-like plant.
    #[serde(skip_serializing_if = "Option::is_none", serialize_with = "opt_rows")]
    pub mpc_hardware_like: Option<ErrorTable>,
    /// Its solve-time figures, per run.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub mpc_realtime: Vec<RealTime>,
    /// The Monte-Carlo study (`--seeds N` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<MonteCarlo>,
}

/// The table of a run: over the reference's span, else the whole run.
pub fn table_of(r: &SimulationResult) -> ErrorTable {
    let s = &r.statistics;
    s.reference_span.as_ref().unwrap_or(&s.overall).clone()
}

impl ExperimentStatistics {
    /// The statistics of the executed runs of a plan.
    pub fn new(
        name: &str,
        quick: bool,
        plan: &Plan,
        feasibility: Feasibility,
        executed: &Executed,
        paper: Option<&PaperExperiment>,
    ) -> Self {
        let runs = &executed.runs;
        ExperimentStatistics {
            experiment: name.to_string(),
            quick,
            nominal: table_of(&runs[0].result),
            hardware_like: table_of(&runs[1].result),
            nominal_pid_only: table_of(&runs[2].result),
            hardware_like_pid_only: table_of(&runs[3].result),
            step_baseline: step_against_plan(&executed.step.result, &runs[0].result),
            paper: paper.map(|p| PaperRows {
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

    /// Add the closed-loop replanner's rows.
    pub fn add_closed_loop(&mut self, runs: &[ClosedLoopRun]) {
        for r in runs {
            let t = table_of(&r.result);
            match r.key {
                "mpc_nominal" => self.mpc_nominal = Some(t),
                _ => self.mpc_hardware_like = Some(t),
            }
            if let Some(c) = &r.result.controller {
                self.mpc_realtime.push(RealTime {
                    run: r.key,
                    mode: r.mode,
                    final_distance_to_goal_m: r.final_distance_to_goal_m,
                    realtime_factor: r.result.summary.timing.realtime_factor,
                    controller: c.clone(),
                });
            }
        }
    }
}

/// Statistics of the step run's tip against the planned reference tip (as recorded in the nominal
/// run) at the same sample times.
pub fn step_against_plan(step: &SimulationResult, nominal: &SimulationResult) -> ErrorTable {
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
        exe.push(a.tip.row3(i));
        refr.push(b.reference_tip.row3(i));
    }
    ErrorTable::from_tips(&t, &exe, &refr)
}

/// The range of the reference pressures the joint controller sent over all runs \[Pa\].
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
}
