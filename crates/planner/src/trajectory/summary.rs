//! How a plan went: its outcome, the solver statistics of each step and in total, and the
//! wall-clock timing (the only run-to-run difference of a trajectory file).

use serde::{Deserialize, Serialize};
use softplan_optim::EvalCounts;

use crate::settings::{RateLimit, Scheme};
use crate::violation::Margins;

/// How a plan ended (the summary's `outcome`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OutcomeKind {
    /// The predicted tip came within `epsilon_m` of the final goal.
    Reached,
    /// No progress within the stall window.
    Stalled,
    /// The step or planned-duration limit was reached.
    StepLimit,
    /// A horizon solve found no feasible point (after a cold retry).
    SolverFailure,
    /// The observer asked to stop.
    Stopped,
}

impl OutcomeKind {
    /// The kebab-case name used in JSON and printed summaries.
    pub fn as_str(self) -> &'static str {
        match self {
            OutcomeKind::Reached => "reached",
            OutcomeKind::Stalled => "stalled",
            OutcomeKind::StepLimit => "step-limit",
            OutcomeKind::SolverFailure => "solver-failure",
            OutcomeKind::Stopped => "stopped",
        }
    }
}

impl std::fmt::Display for OutcomeKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Solver statistics of one receding-horizon step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepStats {
    /// Step number, from 1.
    pub step: usize,
    /// Time of the accepted knot [s].
    pub t_s: f64,
    /// The backend's status of the accepted solve (written as its text, e.g. `"converged"`).
    #[serde(with = "softplan_optim::report::status_text")]
    pub status: softplan_optim::Status,
    /// Backend iterations.
    pub iterations: usize,
    /// Problem-function calls.
    pub evaluations: EvalCounts,
    /// Horizon cost at the accepted solution.
    pub cost: f64,
    /// Worst (scaled) constraint violation at the accepted solution.
    pub max_violation: f64,
    /// Distance from the predicted tip to the current target [m].
    pub distance_m: f64,
    /// Index of the current target way point.
    pub target: usize,
    /// Whether the warm-started solve failed and a cold start was used.
    pub cold_retry: bool,
}

/// Totals of solver work over a plan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SolverTotals {
    /// Backend iterations.
    pub iterations: usize,
    /// Problem-function calls.
    pub evaluations: EvalCounts,
}

/// The wall-clock measurements of a plan: the only values of a trajectory file (and of `plan`'s
/// `summary.json`) that differ between identical runs, gathered in one section (`timing`) so that
/// the rest of the file is byte-identical from run to run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanTiming {
    /// Wall time of the whole plan [s].
    pub wall_time_s: f64,
    /// Wall time inside the backend, summed over the steps [s].
    pub solver_time_s: f64,
    /// Wall time of the solve(s) of each step, in `per_step` order [s].
    pub step_wall_time_s: Vec<f64>,
}

/// How the plan went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// How the plan ended.
    pub outcome: OutcomeKind,
    /// Human-readable detail (closest approach, failing step, violations).
    pub message: String,
    /// The step at which the solver failed, for `solver-failure`.
    pub failure_step: Option<usize>,
    /// Planned duration in robot time [s].
    pub duration_s: f64,
    /// Distance from the final tip to the final goal [m].
    pub final_distance_m: f64,
    /// Closest approach: the smallest remaining distance along the targets over the plan (for a
    /// single goal, the smallest distance to it) [m].
    pub closest_distance_m: f64,
    /// The final goal [m].
    #[serde(deserialize_with = "softplan_model::serde_util::array")]
    pub goal: [f64; 3],
    /// Optimizer backend.
    pub solver: String,
    /// Knot scheme.
    pub scheme: Scheme,
    /// Pressure-rate bound planned with.
    pub rate_limit: RateLimit,
    /// Receding-horizon steps taken.
    pub steps: usize,
    /// Solver work in total.
    pub totals: SolverTotals,
    /// Worst constraint margins over the knots (negative: violated).
    pub margins: Margins,
    /// Per-step solver statistics.
    pub per_step: Vec<StepStats>,
    /// Warnings about the task's settings (e.g. a switching tolerance below the future term's
    /// equilibrium offset); absent from the JSON when there are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<crate::warning::PlanWarning>,
    /// Wall-clock measurements (the only run-to-run differences of the file).
    #[serde(default)]
    pub timing: PlanTiming,
}
