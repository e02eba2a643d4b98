//! Tasks (a goal, way points, a circle), start states, task files (TOML) and the paper's presets.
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

use std::path::Path;

use serde::{Deserialize, Serialize};
use softplan_model::serde_util as strict;
use softplan_model::{RobotModel, algorithms};

use crate::error::PlanError;
use crate::settings::{PlannerSettings, Weights};
use crate::statics::{StaticIkSettings, static_ik};
use crate::violation::{BoundKind, Violation};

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

/// A circle of way points: `count` points evenly spaced on the circle through `start`, going
/// counter-clockwise about `normal`, the last one back at `start`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Circle {
    /// Centre [m].
    #[serde(deserialize_with = "strict::array")]
    pub centre: [f64; 3],
    /// Radius [m].
    pub radius_m: f64,
    /// Normal of the circle's plane (need not be unit length).
    #[serde(deserialize_with = "strict::array")]
    pub normal: [f64; 3],
    /// Number of way points (>= 3).
    pub count: usize,
    /// The point where the tip starts, on the circle [m].
    #[serde(deserialize_with = "strict::array")]
    pub start: [f64; 3],
}

impl Circle {
    /// The way points (validated: radius > 0, count >= 3, a non-zero normal, `start` on the
    /// circle within 1 mm).
    pub fn points(&self) -> Result<Vec<[f64; 3]>, PlanError> {
        if !(self.radius_m.is_finite() && self.radius_m > 0.0) {
            return Err(PlanError::task(
                "task.radius_m",
                self.radius_m,
                "must be finite and > 0",
            ));
        }
        if self.count < 3 {
            return Err(PlanError::task(
                "task.count",
                self.count,
                "a circle needs at least 3 way points",
            ));
        }
        if self.count > MAX_WAYPOINTS {
            return Err(PlanError::task(
                "task.count",
                self.count,
                &format!("must be at most {MAX_WAYPOINTS} way points (the size limit)"),
            ));
        }
        let nn = self.normal.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(nn.is_finite() && nn > 1e-12) {
            return Err(PlanError::task(
                "task.normal",
                self.normal,
                "must be a finite, non-zero vector",
            ));
        }
        let n = self.normal.map(|x| x / nn);
        let d: Vec<f64> = (0..3).map(|i| self.start[i] - self.centre[i]).collect();
        let off = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
        let u = [d[0] - off * n[0], d[1] - off * n[1], d[2] - off * n[2]];
        let un = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        if off.abs() > 1e-3 || (un - self.radius_m).abs() > 1e-3 || !un.is_finite() {
            return Err(PlanError::task(
                "task.start",
                self.start,
                &format!(
                    "must lie on the circle (it is {:.4} m out of plane and {:.4} m from the centre; radius {:.4} m)",
                    off, un, self.radius_m
                ),
            ));
        }
        let e1 = u.map(|x| x / un);
        let e2 = [
            n[1] * e1[2] - n[2] * e1[1],
            n[2] * e1[0] - n[0] * e1[2],
            n[0] * e1[1] - n[1] * e1[0],
        ];
        Ok((1..=self.count)
            .map(|i| {
                let th = 2.0 * std::f64::consts::PI * i as f64 / self.count as f64;
                let (s, c) = th.sin_cos();
                let r = self.radius_m;
                [
                    self.centre[0] + r * (c * e1[0] + s * e2[0]),
                    self.centre[1] + r * (c * e1[1] + s * e2[1]),
                    self.centre[2] + r * (c * e1[2] + s * e2[2]),
                ]
            })
            .collect())
    }
}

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

/// Where the plan starts: a joint configuration (with an optional velocity) or a Cartesian tip
/// position, solved by inverse kinematics at rest.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// Joint configuration [rad].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<Vec<f64>>,
    /// Joint velocity [rad/s] (with `q` only; default rest).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qd: Option<Vec<f64>>,
    /// Tip position [m], solved by IK at rest.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "strict::option_array"
    )]
    pub position: Option<[f64; 3]>,
}

/// The resolved start: configuration, velocity, the pressures that hold it (`qdd = 0`) and the tip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StartState {
    /// Joint angles [rad].
    pub q: Vec<f64>,
    /// Joint velocities [rad/s].
    pub qd: Vec<f64>,
    /// Chamber pressures `alloc(ID(q, qd, 0))` [Pa].
    pub p: Vec<f64>,
    /// Tip position [m].
    pub tip: [f64; 3],
}

impl StartState {
    /// The state at `q` moving with `qd` (zero acceleration); not checked against the limits
    /// (see [`Self::violations`]).
    pub fn new(model: &dyn RobotModel, q: &[f64], qd: &[f64]) -> Result<Self, PlanError> {
        model.pressure_actuation()?;
        let nq = model.nq();
        if q.len() != nq {
            return Err(PlanError::task(
                "start.q",
                q.len(),
                &format!("needs {nq} entries"),
            ));
        }
        if qd.len() != nq {
            return Err(PlanError::task(
                "start.qd",
                qd.len(),
                &format!("needs {nq} entries"),
            ));
        }
        if q.iter().chain(qd).any(|x| !x.is_finite()) {
            return Err(PlanError::task("start.q", q, "must be finite"));
        }
        let mut data = model.create_data();
        let tip = algorithms::forward_kinematics(model, &mut data, q)?.position;
        let zero = vec![0.0; nq];
        let p = algorithms::pressures(model, &mut data, q, qd, &zero)?
            .as_slice()
            .to_vec();
        Ok(StartState {
            q: q.to_vec(),
            qd: qd.to_vec(),
            p,
            tip: [tip[0], tip[1], tip[2]],
        })
    }

    /// At rest at `q`.
    pub fn at_rest(model: &dyn RobotModel, q: &[f64]) -> Result<Self, PlanError> {
        Self::new(model, q, &vec![0.0; q.len()])
    }

    /// At rest with the tip at `position`, holding statically with pressures at least
    /// `pressure_margin` of each chamber's range inside its limits (the planner's margin): the
    /// first configuration [`static_ik`] verifies (a plain IK answer unchanged when it already
    /// holds, otherwise the constrained search). Error: [`PlanError::NoStaticConfiguration`]
    /// with the best tip residual and margin found.
    pub fn from_position(
        model: &dyn RobotModel,
        position: [f64; 3],
        pressure_margin: f64,
    ) -> Result<Self, PlanError> {
        let settings = StaticIkSettings {
            pressure_margin,
            ..StaticIkSettings::default()
        };
        let sol = static_ik(model, position, None, &settings)?;
        Self::at_rest(model, &sol.q)
    }

    /// Every joint or pressure limit the start violates (pressures to 1 Pa), every coordinate
    /// whose torque no chamber can make (the checker's torque residual, with its tolerances), and
    /// every non-finite value the checker computes at the start (a `qd` of 1e300 overflows the
    /// dynamics into NaN pressures).
    pub fn violations(&self, model: &dyn RobotModel) -> Vec<Violation> {
        let mut v = Vec::new();
        let lim = model.limits();
        let names = model.coordinate_names();
        for i in 0..self.q.len() {
            let q = self.q[i];
            if q < lim.lower[i] - 1e-9 {
                v.push(Violation {
                    t: 0.0,
                    sample: 0,
                    kind: BoundKind::JointLower,
                    index: i,
                    name: names[i].clone(),
                    value: q,
                    bound: lim.lower[i],
                    amount: lim.lower[i] - q,
                });
            }
            if q > lim.upper[i] + 1e-9 {
                v.push(Violation {
                    t: 0.0,
                    sample: 0,
                    kind: BoundKind::JointUpper,
                    index: i,
                    name: names[i].clone(),
                    value: q,
                    bound: lim.upper[i],
                    amount: q - lim.upper[i],
                });
            }
        }
        if let Some(act) = model.actuation() {
            for (c, ch) in act.chambers().iter().enumerate() {
                let p = self.p[c];
                if p < ch.p_min - 1.0 {
                    v.push(Violation {
                        t: 0.0,
                        sample: 0,
                        kind: BoundKind::PressureMin,
                        index: c,
                        name: ch.name.clone(),
                        value: p,
                        bound: ch.p_min,
                        amount: ch.p_min - p,
                    });
                }
                if p > ch.p_max + 1.0 {
                    v.push(Violation {
                        t: 0.0,
                        sample: 0,
                        kind: BoundKind::PressureMax,
                        index: c,
                        name: ch.name.clone(),
                        value: p,
                        bound: ch.p_max,
                        amount: p - ch.p_max,
                    });
                }
            }
            // Torque no chamber can make (the checker's residual, the same tolerances).
            let t = [0.0];
            let q = [self.q.clone()];
            let qd = [self.qd.clone()];
            let qdd = [vec![0.0; self.q.len()]];
            let jt = crate::check::JointTrajectory {
                t: &t,
                q: &q,
                qd: Some(&qd),
                qdd: Some(&qdd),
                p_initial: None,
            };
            if let Ok(r) = crate::check::check_trajectory(model, &jt, &Default::default()) {
                v.extend(r.violations.into_iter().filter(|x| {
                    matches!(x.kind, BoundKind::TorqueResidual | BoundKind::NonFinite(_))
                }));
            }
        }
        v
    }
}

impl StartSpec {
    /// Resolve to a start state; errors when the start is unreachable or violates the limits. A
    /// Cartesian start is held statically with pressures `pressure_margin` of each chamber's
    /// range inside the limits (see [`StartState::from_position`]).
    pub fn resolve(
        &self,
        model: &dyn RobotModel,
        pressure_margin: f64,
    ) -> Result<StartState, PlanError> {
        let s = match (&self.q, &self.position) {
            (Some(_), Some(_)) => {
                return Err(PlanError::task(
                    "start",
                    "q and position",
                    "give either `q` or `position`, not both",
                ));
            }
            (None, None) => {
                return Err(PlanError::task("start", "{}", "give `q` or `position`"));
            }
            (None, Some(p)) => {
                if self.qd.is_some() {
                    return Err(PlanError::task(
                        "start.qd",
                        &self.qd,
                        "a Cartesian start is at rest; `qd` needs `q`",
                    ));
                }
                if p.iter().any(|x| !x.is_finite()) {
                    return Err(PlanError::task("start.position", p, "must be finite"));
                }
                let (base, reach) = reach(model)?;
                check_point("start.position", p, base, reach)?;
                StartState::from_position(model, *p, pressure_margin)?
            }
            (Some(q), None) => {
                let qd = self.qd.clone().unwrap_or_else(|| vec![0.0; q.len()]);
                StartState::new(model, q, &qd)?
            }
        };
        let v = s.violations(model);
        if !v.is_empty() {
            return Err(PlanError::InfeasibleStart { violations: v });
        }
        Ok(s)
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
///   [`crate::statics::static_ik`] and `docs/planner.md` §6).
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
