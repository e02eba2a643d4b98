//! Where a plan starts: the start as written ([`StartSpec`]: a configuration or a Cartesian tip
//! position) and resolved ([`StartState`]: the configuration, its holding pressures and tip),
//! with every limit the start violates.

use serde::{Deserialize, Serialize};
use softplan_model::serde_util as strict;
use softplan_model::{RobotModel, algorithms};

use super::{check_point, reach};
use crate::check::{TrajectoryView, check_trajectory};
use crate::error::PlanError;
use crate::statics::{StaticIkSettings, static_ik};
use crate::violation::{BoundKind, Violation};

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
            let jt = TrajectoryView {
                t: &t,
                q: &q,
                qd: Some(&qd),
                qdd: Some(&qdd),
                p_initial: None,
            };
            if let Ok(r) = check_trajectory(model, &jt, &Default::default()) {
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
