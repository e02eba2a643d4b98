//! Tasks: what the tip should do (a goal or way points), checked against the robot's reach.
//! The file schema ([`TaskSpec`], [`TaskFile`]) is `spec.rs`, the start states `start.rs`, the
//! circle of way points `circle.rs` and the paper's presets `presets.rs`.
//!
//! A task file has the same fields as a preset:
//!
//! ```toml
//! name = "paper-line"
//! [start]                       # either `position` (solved by IK at rest) or `q`
//! position = [-0.769, 0.075, 0.541]
//! [task]
//! kind = "goal"                 # or "waypoints", "circle"
//! goal = [-0.075, 0.769, 0.541]
//! [planner]                     # any PlannerSettings field; omitted ones keep their defaults
//! horizon_s = 0.3
//! dt_s = 0.1
//! ```

pub(crate) mod circle;
pub(crate) mod presets;
pub(crate) mod spec;
pub(crate) mod start;

use serde::{Deserialize, Serialize};
use softplan_model::serde_util as strict;
use softplan_model::{RobotModel, algorithms};

use crate::error::PlanError;

/// What the tip should do.
#[derive(Clone, Debug, PartialEq)]
pub enum Task {
    /// Reach one goal.
    Goal {
        /// The goal `c_e` [m].
        goal: [f64; 3],
    },
    /// Visit way points in order; the last one is the goal.
    Waypoints(Waypoints),
}

/// A sequence of way points.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoints {
    /// The way points, in order [m].
    #[serde(deserialize_with = "strict::vec_of_arrays")]
    pub points: Vec<[f64; 3]>,
    /// Switch to the next way point when the predicted tip is within this of the current one [m].
    pub switch_tolerance_m: f64,
    /// Weight of the small cost on the distance to future way points, relative to `Q`.
    pub future_weight: f64,
    /// How many future way points carry that cost.
    pub lookahead: usize,
}

impl Task {
    /// The targets in order (one for a goal).
    pub fn points(&self) -> &[[f64; 3]] {
        match self {
            Task::Goal { goal } => std::slice::from_ref(goal),
            Task::Waypoints(w) => &w.points,
        }
    }
    /// The final goal.
    pub fn final_goal(&self) -> [f64; 3] {
        *self.points().last().unwrap_or(&[0.0; 3])
    }
    /// Switching tolerance (0 for a single goal).
    pub fn switch_tolerance(&self) -> f64 {
        match self {
            Task::Goal { .. } => 0.0,
            Task::Waypoints(w) => w.switch_tolerance_m,
        }
    }
    /// `(weight, lookahead)` of the future-way-point cost.
    pub fn future(&self) -> (f64, usize) {
        match self {
            Task::Goal { .. } => (0.0, 0),
            Task::Waypoints(w) => (w.future_weight, w.lookahead),
        }
    }

    /// Check the task against the robot: finite points, a non-empty list, tolerances >= 0, and
    /// every point within the robot's reach from its base.
    pub fn validate(&self, model: &dyn RobotModel) -> Result<(), PlanError> {
        let (field, pts): (&str, &[[f64; 3]]) = match self {
            Task::Goal { goal } => ("task.goal", std::slice::from_ref(goal)),
            Task::Waypoints(w) => {
                if w.points.is_empty() {
                    return Err(PlanError::task(
                        "task.points",
                        "[]",
                        "needs at least one way point",
                    ));
                }
                if w.points.len() > MAX_WAYPOINTS {
                    return Err(PlanError::task(
                        "task.points",
                        w.points.len(),
                        &format!("has more than {MAX_WAYPOINTS} way points (the size limit)"),
                    ));
                }
                if !(w.switch_tolerance_m.is_finite() && w.switch_tolerance_m > 0.0) {
                    return Err(PlanError::task(
                        "task.switch_tolerance_m",
                        w.switch_tolerance_m,
                        "must be finite and > 0",
                    ));
                }
                if !(w.future_weight.is_finite() && w.future_weight >= 0.0) {
                    return Err(PlanError::task(
                        "task.future_weight",
                        w.future_weight,
                        "must be finite and >= 0",
                    ));
                }
                ("task.points", &w.points)
            }
        };
        let (base, reach) = reach(model)?;
        for (i, p) in pts.iter().enumerate() {
            let f = if pts.len() == 1 && field == "task.goal" {
                field.to_string()
            } else {
                format!("{field}[{i}]")
            };
            check_point(&f, p, base, reach)?;
        }
        Ok(())
    }
}

fn check_point(field: &str, p: &[f64; 3], base: [f64; 3], reach: f64) -> Result<(), PlanError> {
    if p.iter().any(|x| !x.is_finite()) {
        return Err(PlanError::task(field, p, "must be finite"));
    }
    let d = dist(p, &base);
    if d > reach {
        return Err(PlanError::OutsideWorkspace {
            field: field.to_string(),
            point: *p,
            distance_m: d,
            reach_m: reach,
        });
    }
    Ok(())
}

/// The robot's base position and reach: the length of the chain (frame origins and tip) at
/// `q = 0`, where every soft joint is straight, so the polyline is the backbone length.
pub fn reach(model: &dyn RobotModel) -> Result<([f64; 3], f64), PlanError> {
    let mut data = model.create_data();
    let q = vec![0.0; model.nq()];
    let tip = algorithms::forward_kinematics(model, &mut data, &q)?;
    let b = model.chain().base().p;
    let mut prev = [b[0], b[1], b[2]];
    let mut len = 0.0;
    for (_, o) in algorithms::frame_poses(&data) {
        let o = [o[0], o[1], o[2]];
        len += dist(&o, &prev);
        prev = o;
    }
    len += dist(&[tip.position[0], tip.position[1], tip.position[2]], &prev);
    Ok(([b[0], b[1], b[2]], len))
}

pub(crate) fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Size limit: way points of a task (a circle's `count`, a list of `points`).
pub const MAX_WAYPOINTS: usize = 10_000;
