//! The step-input baseline of an experiment: the paper's comparison of a planned trajectory with
//! a step of joint angles to the goal (or a series of steps through the way points).

use serde::Serialize;
use softplan_model::{IkSettings, RobotModel, inverse_kinematics};
use softplan_planner::{StaticIkSettings, Task, Trajectory, static_ik};
use softplan_sim::{Reference, ReferenceTrajectory};

use crate::error::{ExperimentError, Stage};

/// How the step-input baseline finds the configuration of each target.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Baseline {
    /// Plain inverse kinematics from the previous configuration (the paper's `line` and
    /// `circle`, as they have always been run).
    Ik,
    /// A goal: plain IK as above; way points: static IK (`softplan_planner::static_ik`), the
    /// configuration at rest with the tip at the point and static pressures inside the limits.
    StaticIk,
}

/// The shape of the step baseline's reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StepShape {
    /// One step to the goal's configuration.
    Single,
    /// A series of steps through this many way points.
    Series(usize),
}

impl StepShape {
    /// The shape of `task`'s baseline.
    pub fn of(task: &Task) -> Self {
        match task {
            Task::Goal { .. } => StepShape::Single,
            Task::Waypoints(w) => StepShape::Series(w.points.len()),
        }
    }
}

/// Duration of one step's ramp \[s\], with zero velocity at both ends.
const RAMP_S: f64 = 0.005;

/// The step-input reference: a joint-angle step to the goal's IK configuration (a goal task), or
/// a series of steps through the way points' configurations (see [`Baseline`]), evenly spaced
/// over the planned duration, each a 5 ms ramp with zero velocity at both ends.
pub fn step_reference(
    model: &dyn RobotModel,
    baseline: Baseline,
    task: &Task,
    traj: &Trajectory,
) -> Result<Reference, ExperimentError> {
    let empty = || ExperimentError::invalid("trajectory", "empty", "the plan has no knots");
    let from = traj.q.first().cloned().ok_or_else(empty)?;
    let last = traj.q.last().cloned().ok_or_else(empty)?;
    let mut data = model.create_data();
    let ik = IkSettings {
        seeds: 4,
        ..IkSettings::default()
    };
    let mut solve = |p: [f64; 3], seed: &[f64]| {
        inverse_kinematics(model, &mut data, p, Some(seed), &ik)
            .stage(|| format!("step baseline: inverse kinematics of {p:?}"))
    };
    match task {
        Task::Goal { goal } => {
            let sol = solve(*goal, &last)?;
            if !sol.converged {
                return Err(ExperimentError::invalid(
                    "goal",
                    format!("{goal:?}"),
                    format!("has no IK solution (residual {:.3e} m)", sol.residual),
                ));
            }
            Ok(Reference::Step { from, to: sol.q })
        }
        Task::Waypoints(w) => {
            let pts = &w.points;
            let n = pts.len();
            let dur = traj.duration().max(n as f64 * 0.1);
            let mut t = vec![0.0];
            let mut q = vec![from.clone()];
            let mut prev = from.clone();
            for (k, p) in pts.iter().enumerate() {
                let qk = match baseline {
                    Baseline::Ik => solve(*p, &prev)?.q,
                    Baseline::StaticIk => static_ik(
                        model,
                        *p,
                        Some(&prev),
                        &StaticIkSettings::default(),
                    )
                    .stage(|| {
                        format!("step baseline: way point {k} at {p:?} has no static configuration")
                    })?
                    .q,
                };
                let tk = dur * k as f64 / n as f64;
                if k > 0 {
                    t.push(tk);
                    q.push(prev.clone());
                }
                t.push(tk + RAMP_S);
                q.push(qk.clone());
                prev = qk;
            }
            let qd = vec![vec![0.0; from.len()]; t.len()];
            Ok(Reference::Trajectory(ReferenceTrajectory {
                t,
                q,
                qd,
                qdd: None,
                pressures: None,
                p_dot: None,
                tip: None,
            }))
        }
    }
}

/// How long the step baseline settles after its reference: its hold after the last step up to
/// the planned duration, plus `settle` \[s\].
pub fn step_settle_time(step: &Reference, planned_duration: f64, settle: f64) -> f64 {
    match step {
        Reference::Step { .. } => planned_duration + settle,
        Reference::Trajectory(r) => {
            (planned_duration - r.t.last().copied().unwrap_or(0.0)).max(0.0) + settle
        }
    }
}
