//! The built-in task presets: the seed paper's two experiments with its horizon and weights.

use super::spec::{TaskFile, TaskSpec};
use super::start::StartSpec;
use crate::error::PlanError;
use crate::settings::{PlannerSettings, Weights};

/// Names of the built-in presets.
pub const PRESETS: &[&str] = &["paper-line", "paper-circle"];

/// The paper's horizon and weights (§IV-B): `T = 0.3 s`, `dt = 0.1 s`, `Q = diag(5,5,5)`,
/// `R = diag(10,...,10)`, `H = diag(5,5,5)`.
pub fn paper_settings() -> PlannerSettings {
    PlannerSettings {
        horizon_s: 0.3,
        dt_s: 0.1,
        weights: Weights {
            tip: [5.0; 3],
            r: vec![10.0],
            h: [5.0; 3],
        },
        ..PlannerSettings::default()
    }
}

impl TaskFile {
    /// A built-in preset by name (see [`PRESETS`]).
    ///
    /// - `paper-line`: the first experiment, from `c0 = [-0.769, 0.075, 0.541]` to
    ///   `c_e = [-0.075, 0.769, 0.541]`.
    /// - `paper-circle`: the second, as the paper states it: a circle of radius 0.15 m in the xy
    ///   plane (normal `z`), starting at its "top" `[-0.288, 0.288, 0.288]` (the largest `y`), so its
    ///   centre is `[-0.288, 0.138, 0.288]`. Our choices where the paper is silent: 16 way points,
    ///   counter-clockwise seen from above, back to the start; switching tolerance 0.02 m;
    ///   future-way-point weight 0.05 (the paper: "relatively small"); `epsilon_m` the planner's
    ///   default 0.01 m. Every way point holds statically within the pressure limits (see
    ///   [`crate::static_ik`] and `docs/planner.md` §6).
    pub fn preset(name: &str) -> Result<TaskFile, PlanError> {
        match name {
            "paper-line" => Ok(TaskFile {
                name: name.into(),
                description: "Seed paper, experiment 1: a single way point from c0 to c_e".into(),
                start: StartSpec {
                    position: Some([-0.769, 0.075, 0.541]),
                    ..StartSpec::default()
                },
                task: TaskSpec::Goal {
                    goal: [-0.075, 0.769, 0.541],
                },
                planner: paper_settings(),
            }),
            "paper-circle" => {
                let start = [-0.288, 0.288, 0.288];
                Ok(TaskFile {
                    name: name.into(),
                    description:
                        "Seed paper, experiment 2: a horizontal circle of radius 0.15 m from its top"
                            .into(),
                    start: StartSpec {
                        position: Some(start),
                        ..StartSpec::default()
                    },
                    task: TaskSpec::Circle {
                        // The start is the circle's top (largest y): the centre is 0.15 m below it in y.
                        centre: [-0.288, 0.138, 0.288],
                        radius_m: 0.15,
                        normal: [0.0, 0.0, 1.0],
                        count: 16,
                        start,
                        switch_tolerance_m: 0.02,
                        future_weight: 0.05,
                        lookahead: 1,
                    },
                    planner: paper_settings(),
                })
            }
            _ => Err(PlanError::UnknownPreset {
                name: name.into(),
                known: PRESETS.iter().map(|s| s.to_string()).collect(),
            }),
        }
    }
}

/// A built-in preset by name: the same as [`TaskFile::preset`] (named like the simulator's
/// `ValveSettings::preset`), kept as the short form `softplan_planner::preset(name)`.
pub fn preset(name: &str) -> Result<TaskFile, PlanError> {
    TaskFile::preset(name)
}
