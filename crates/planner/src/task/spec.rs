//! The file schema of a task: the `[task]` table ([`TaskSpec`], read through a flat raw form so
//! errors name their key) and the whole task file ([`TaskFile`]: name, start, task, planner
//! settings) with its TOML I/O.

use std::path::Path;

use serde::{Deserialize, Serialize};
use softplan_model::RobotModel;
use softplan_model::serde_util as strict;

use super::circle::Circle;
use super::start::{StartSpec, StartState};
use super::{Task, Waypoints};
use crate::error::PlanError;
use crate::settings::PlannerSettings;

/// The task section of a task file.
///
/// Read through a flat table ([`RawTaskSpec`]) rather than serde's internally tagged enum, which
/// buffers the table and loses the position of a bad value: an error then names its key
/// (`task.radius_m`), not the `[task]` header.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    rename_all = "kebab-case",
    tag = "kind",
    deny_unknown_fields,
    try_from = "RawTaskSpec"
)]
pub enum TaskSpec {
    /// One goal.
    Goal {
        /// The goal [m].
        goal: [f64; 3],
    },
    /// Way points.
    Waypoints {
        /// The way points [m].
        points: Vec<[f64; 3]>,
        /// Switching tolerance [m].
        #[serde(default = "default_switch")]
        switch_tolerance_m: f64,
        /// Relative weight of the future-way-point cost.
        #[serde(default)]
        future_weight: f64,
        /// Future way points that carry it.
        #[serde(default = "default_lookahead")]
        lookahead: usize,
    },
    /// A circle of way points.
    Circle {
        /// Centre [m].
        centre: [f64; 3],
        /// Radius [m].
        radius_m: f64,
        /// Normal of the circle's plane.
        #[serde(default = "default_normal")]
        normal: [f64; 3],
        /// Number of way points.
        count: usize,
        /// Start point, on the circle [m].
        start: [f64; 3],
        /// Switching tolerance [m].
        #[serde(default = "default_switch")]
        switch_tolerance_m: f64,
        /// Relative weight of the future-way-point cost.
        #[serde(default)]
        future_weight: f64,
        /// Future way points that carry it.
        #[serde(default = "default_lookahead")]
        lookahead: usize,
    },
}

/// The kind of a task (`kind = "goal"`, `"waypoints"`, `"circle"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum TaskKind {
    Goal,
    Waypoints,
    Circle,
}

/// A `[task]` table as written: every key of every kind, sorted out by [`TaskSpec`]'s `TryFrom`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTaskSpec {
    kind: TaskKind,
    #[serde(default, deserialize_with = "strict::option_array")]
    goal: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "strict::option_vec_of_arrays")]
    points: Option<Vec<[f64; 3]>>,
    switch_tolerance_m: Option<f64>,
    future_weight: Option<f64>,
    lookahead: Option<usize>,
    #[serde(default, deserialize_with = "strict::option_array")]
    centre: Option<[f64; 3]>,
    radius_m: Option<f64>,
    #[serde(default, deserialize_with = "strict::option_array")]
    normal: Option<[f64; 3]>,
    count: Option<usize>,
    #[serde(default, deserialize_with = "strict::option_array")]
    start: Option<[f64; 3]>,
}

impl TryFrom<RawTaskSpec> for TaskSpec {
    type Error = String;

    fn try_from(r: RawTaskSpec) -> Result<Self, String> {
        fn need<T>(x: Option<T>, key: &str, kind: &str) -> Result<T, String> {
            x.ok_or_else(|| format!("missing field `{key}` (a task of kind `{kind}` needs it)"))
        }
        let refuse = |present: &[(&str, bool)], kind: &str, expected: &str| match present
            .iter()
            .find(|(_, p)| *p)
        {
            Some((key, _)) => Err(format!(
                "unknown field `{key}` for a task of kind `{kind}`, expected one of {expected}"
            )),
            None => Ok(()),
        };
        match r.kind {
            TaskKind::Goal => {
                refuse(
                    &[
                        ("points", r.points.is_some()),
                        ("switch_tolerance_m", r.switch_tolerance_m.is_some()),
                        ("future_weight", r.future_weight.is_some()),
                        ("lookahead", r.lookahead.is_some()),
                        ("centre", r.centre.is_some()),
                        ("radius_m", r.radius_m.is_some()),
                        ("normal", r.normal.is_some()),
                        ("count", r.count.is_some()),
                        ("start", r.start.is_some()),
                    ],
                    "goal",
                    "`kind`, `goal`",
                )?;
                Ok(TaskSpec::Goal {
                    goal: need(r.goal, "goal", "goal")?,
                })
            }
            TaskKind::Waypoints => {
                refuse(
                    &[
                        ("goal", r.goal.is_some()),
                        ("centre", r.centre.is_some()),
                        ("radius_m", r.radius_m.is_some()),
                        ("normal", r.normal.is_some()),
                        ("count", r.count.is_some()),
                        ("start", r.start.is_some()),
                    ],
                    "waypoints",
                    "`kind`, `points`, `switch_tolerance_m`, `future_weight`, `lookahead`",
                )?;
                Ok(TaskSpec::Waypoints {
                    points: need(r.points, "points", "waypoints")?,
                    switch_tolerance_m: r.switch_tolerance_m.unwrap_or_else(default_switch),
                    future_weight: r.future_weight.unwrap_or_default(),
                    lookahead: r.lookahead.unwrap_or_else(default_lookahead),
                })
            }
            TaskKind::Circle => {
                refuse(
                    &[("goal", r.goal.is_some()), ("points", r.points.is_some())],
                    "circle",
                    "`kind`, `centre`, `radius_m`, `normal`, `count`, `start`, \
                     `switch_tolerance_m`, `future_weight`, `lookahead`",
                )?;
                Ok(TaskSpec::Circle {
                    centre: need(r.centre, "centre", "circle")?,
                    radius_m: need(r.radius_m, "radius_m", "circle")?,
                    normal: r.normal.unwrap_or_else(default_normal),
                    count: need(r.count, "count", "circle")?,
                    start: need(r.start, "start", "circle")?,
                    switch_tolerance_m: r.switch_tolerance_m.unwrap_or_else(default_switch),
                    future_weight: r.future_weight.unwrap_or_default(),
                    lookahead: r.lookahead.unwrap_or_else(default_lookahead),
                })
            }
        }
    }
}

fn default_switch() -> f64 {
    0.02
}
fn default_lookahead() -> usize {
    1
}
fn default_normal() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

impl TaskSpec {
    /// The task (circles expanded to way points), validated against `model`.
    pub fn build(&self, model: &dyn RobotModel) -> Result<Task, PlanError> {
        let task = match self {
            TaskSpec::Goal { goal } => Task::Goal { goal: *goal },
            TaskSpec::Waypoints {
                points,
                switch_tolerance_m,
                future_weight,
                lookahead,
            } => Task::Waypoints(Waypoints {
                points: points.clone(),
                switch_tolerance_m: *switch_tolerance_m,
                future_weight: *future_weight,
                lookahead: *lookahead,
            }),
            TaskSpec::Circle {
                centre,
                radius_m,
                normal,
                count,
                start,
                switch_tolerance_m,
                future_weight,
                lookahead,
            } => Task::Waypoints(Waypoints {
                points: Circle {
                    centre: *centre,
                    radius_m: *radius_m,
                    normal: *normal,
                    count: *count,
                    start: *start,
                }
                .points()?,
                switch_tolerance_m: *switch_tolerance_m,
                future_weight: *future_weight,
                lookahead: *lookahead,
            }),
        };
        task.validate(model)?;
        Ok(task)
    }
}

/// A task file (and a preset): a name, the start, the task and the planner settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskFile {
    /// Name.
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub description: String,
    /// Where the plan starts.
    pub start: StartSpec,
    /// What the tip should do.
    pub task: TaskSpec,
    /// Planner settings (omitted fields keep their defaults).
    #[serde(default)]
    pub planner: PlannerSettings,
}

impl TaskFile {
    /// Parse TOML text; `source_name` names it in errors.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, PlanError> {
        toml::from_str(text).map_err(|e| PlanError::Parse {
            source_name: source_name.into(),
            message: strict::toml_error_message(text, &e),
        })
    }

    /// Read a TOML file.
    pub fn from_path(path: &Path) -> Result<Self, PlanError> {
        let text = std::fs::read_to_string(path).map_err(|source| PlanError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// TOML text.
    pub fn to_toml(&self) -> Result<String, PlanError> {
        toml::to_string_pretty(self).map_err(|e| PlanError::Parse {
            source_name: self.name.clone(),
            message: e.to_string(),
        })
    }

    /// The built task, the resolved start and the validated settings for `model`.
    pub fn resolve(
        &self,
        model: &dyn RobotModel,
    ) -> Result<(StartState, Task, PlannerSettings), PlanError> {
        self.planner.validate(model.nq())?;
        let task = self.task.build(model)?;
        let start = self.start.resolve(model, self.planner.pressure_margin)?;
        Ok((start, task, self.planner.clone()))
    }
}
