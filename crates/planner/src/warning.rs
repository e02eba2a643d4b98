//! Warnings about a task and settings that plan, but not as the user may expect: data in the
//! plan summary ([`crate::Summary::warnings`]), printed by the CLI (libraries do not print).

use serde::{Deserialize, Serialize};

use crate::settings::PlannerSettings;
use crate::switching::equilibrium_offsets;
use crate::task::Task;

/// One warning about a task's settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
#[non_exhaustive]
pub enum PlanWarning {
    /// The future-way-point term holds the cost's minimum `offset_m` from way point `point`,
    /// farther than the switching tolerance: the tip never comes within the tolerance by
    /// settling, and the way point is passed by the capture rule (within
    /// `switch_tolerance_m + offset_m`, once the approach stops) instead.
    SwitchToleranceBelowFutureOffset {
        /// Index of the way point.
        point: usize,
        /// The switching tolerance [m].
        switch_tolerance_m: f64,
        /// The equilibrium offset of the future term at that way point [m].
        offset_m: f64,
    },
    /// `epsilon_m` is smaller than `stall_tolerance_m`: the last `stall_tolerance_m` of the
    /// approach to the goal counts as no progress, so it must be covered within one stall window
    /// or the plan ends `stalled`.
    EpsilonBelowStallTolerance {
        /// The goal tolerance [m].
        epsilon_m: f64,
        /// The stall test's progress tolerance [m].
        stall_tolerance_m: f64,
    },
}

impl std::fmt::Display for PlanWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanWarning::SwitchToleranceBelowFutureOffset {
                point,
                switch_tolerance_m,
                offset_m,
            } => write!(
                f,
                "way point {point}: the future-way-point term holds the optimum {offset_m:.4} m from it, beyond switch_tolerance_m = {switch_tolerance_m}; it is passed by the capture rule (within {:.4} m once the approach stops); raise switch_tolerance_m or lower future_weight to pass it within the tolerance",
                switch_tolerance_m + offset_m
            ),
            PlanWarning::EpsilonBelowStallTolerance {
                epsilon_m,
                stall_tolerance_m,
            } => write!(
                f,
                "epsilon_m = {epsilon_m} is below stall_tolerance_m = {stall_tolerance_m}: the final approach must finish within one stall window or the plan stalls"
            ),
        }
    }
}

/// Every warning for planning `task` with `settings`.
pub fn plan_warnings(task: &Task, settings: &PlannerSettings) -> Vec<PlanWarning> {
    let mut out = Vec::new();
    if let Task::Waypoints(w) = task {
        let s = w.switch_tolerance_m;
        let offsets = equilibrium_offsets(&w.points, w.future_weight, w.lookahead);
        for (i, &offset_m) in offsets.iter().enumerate() {
            if offset_m > s {
                out.push(PlanWarning::SwitchToleranceBelowFutureOffset {
                    point: i,
                    switch_tolerance_m: s,
                    offset_m,
                });
            }
        }
    }
    if settings.epsilon_m < settings.stall_tolerance_m {
        out.push(PlanWarning::EpsilonBelowStallTolerance {
            epsilon_m: settings.epsilon_m,
            stall_tolerance_m: settings.stall_tolerance_m,
        });
    }
    out
}
