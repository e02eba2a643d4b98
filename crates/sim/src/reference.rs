//! References for the joint controller: a planned trajectory (the planner's JSON shape, or any
//! samples of `t`, `q`, `qd` with optional `qdd`, `pressures`, `p_dot`), or a step of joint angles
//! (the paper's baseline), and generators for smooth test references (minimum-jerk blends).
//!
//! The simulator resamples a trajectory to the joint-controller rate: `q` and `qd` by cubic
//! Hermite interpolation of the knots' `(q, qd)`; pressures linearly, with the rate on each
//! interval `(t_{k-1}, t_k]` equal to the knot's `p_dot` (the planner's backward difference, which
//! is exactly the slope of the linear interpolation), or that slope when `p_dot` is absent. After
//! the last knot the reference holds the final `q` with `qd = 0`.

use std::path::Path;

use serde::{Deserialize, Serialize};
use softplan_model::{RobotModel, algorithms};

use crate::error::SimError;

/// A joint-space reference trajectory: one row per knot. Reads the planner's trajectory JSON
/// (arrays of arrays; keys other than these are ignored; empty optional arrays count as absent).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceTrajectory {
    /// Knot times \[s\], strictly increasing.
    pub t: Vec<f64>,
    /// Joint angles \[rad\], one row of nq per knot.
    pub q: Vec<Vec<f64>>,
    /// Joint velocities [rad/s].
    pub qd: Vec<Vec<f64>>,
    /// Joint accelerations [rad/s^2] (optional; used for the feedforward when `pressures` is
    /// absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub qdd: Option<Vec<Vec<f64>>>,
    /// Planned chamber pressures \[Pa\] (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressures: Option<Vec<Vec<f64>>>,
    /// Planned pressure rates [Pa/s] (optional; backward differences).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_dot: Option<Vec<Vec<f64>>>,
    /// Planned tip positions \[m\] (optional; informational, the simulator recomputes the reference
    /// tip from `q` with the controller's model).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "softplan_model::serde_util::option_vec_of_arrays"
    )]
    pub tip: Option<Vec<[f64; 3]>>,
}

/// What the joint controller follows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Reference {
    /// A sampled trajectory, started at its first knot.
    Trajectory(ReferenceTrajectory),
    /// Start at rest at `from`; at t = 0 the reference jumps to `to` and stays.
    Step {
        /// Start configuration \[rad\].
        from: Vec<f64>,
        /// Commanded configuration \[rad\].
        to: Vec<f64>,
    },
}

impl Reference {
    /// The configuration the run starts from.
    pub fn start(&self) -> &[f64] {
        match self {
            Reference::Trajectory(r) => &r.q[0],
            Reference::Step { from, .. } => from,
        }
    }
    /// The configuration the reference ends at.
    pub fn end(&self) -> &[f64] {
        match self {
            Reference::Trajectory(r) => &r.q[r.q.len() - 1],
            Reference::Step { to, .. } => to,
        }
    }
    /// Time of the first sample \[s\] (the run's clock starts here).
    pub fn start_time(&self) -> f64 {
        match self {
            Reference::Trajectory(r) => r.t[0],
            Reference::Step { .. } => 0.0,
        }
    }
    /// Duration of the moving part \[s\] (0 for a step).
    pub fn duration(&self) -> f64 {
        match self {
            Reference::Trajectory(r) => r.t[r.t.len() - 1] - r.t[0],
            Reference::Step { .. } => 0.0,
        }
    }
    /// Check sizes and values against a model with `nq` coordinates and `nc` chambers.
    pub fn validate(&self, nq: usize, nc: usize) -> Result<(), SimError> {
        match self {
            Reference::Trajectory(r) => r.validate(nq, nc),
            Reference::Step { from, to } => {
                for (what, v) in [("step.from", from), ("step.to", to)] {
                    if v.len() != nq {
                        return Err(SimError::DimensionMismatch {
                            what: what.into(),
                            expected: nq,
                            got: v.len(),
                        });
                    }
                    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                        return Err(SimError::InvalidReference {
                            reason: format!("{what}[{i}] is not finite"),
                        });
                    }
                }
                Ok(())
            }
        }
    }
}

fn rows_ok(what: &str, rows: &[Vec<f64>], n: usize, width: usize) -> Result<(), SimError> {
    if rows.len() != n {
        return Err(SimError::DimensionMismatch {
            what: format!("reference.{what}"),
            expected: n,
            got: rows.len(),
        });
    }
    for (k, r) in rows.iter().enumerate() {
        if r.len() != width {
            return Err(SimError::DimensionMismatch {
                what: format!("reference.{what}[{k}]"),
                expected: width,
                got: r.len(),
            });
        }
        if let Some(i) = r.iter().position(|x| !x.is_finite()) {
            return Err(SimError::InvalidReference {
                reason: format!("{what}[{k}][{i}] = {} is not finite", r[i]),
            });
        }
    }
    Ok(())
}

fn present(v: &Option<Vec<Vec<f64>>>) -> Option<&Vec<Vec<f64>>> {
    v.as_ref().filter(|x| !x.is_empty())
}

impl ReferenceTrajectory {
    /// Parse JSON text (the planner's trajectory file, or this type's own serialization).
    pub fn from_json_str(text: &str, source_name: &str) -> Result<Self, SimError> {
        serde_json::from_str(text).map_err(|e| SimError::Parse {
            source_name: source_name.to_string(),
            message: softplan_model::serde_util::json_error_message(
                text,
                &e.to_string(),
                e.line(),
                e.column(),
            ),
        })
    }
    /// Read a JSON file.
    pub fn from_path(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
            action: "read",
            path: path.to_path_buf(),
            source: e,
        })?;
        Self::from_json_str(&text, &path.display().to_string())
    }
    /// Serialize to JSON.
    pub fn to_json(&self) -> Result<String, SimError> {
        serde_json::to_string_pretty(self).map_err(|e| SimError::Parse {
            source_name: "reference".into(),
            message: e.to_string(),
        })
    }
    /// Number of knots.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// `true` without knots.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Planned pressures, if present and non-empty.
    pub fn planned_pressures(&self) -> Option<&Vec<Vec<f64>>> {
        present(&self.pressures)
    }
    /// Planned pressure rates, if present and non-empty.
    pub fn planned_p_dot(&self) -> Option<&Vec<Vec<f64>>> {
        present(&self.p_dot)
    }
    /// Accelerations, if present and non-empty.
    pub fn accelerations(&self) -> Option<&Vec<Vec<f64>>> {
        present(&self.qdd)
    }

    /// Check sizes, finiteness, and strictly increasing times.
    pub fn validate(&self, nq: usize, nc: usize) -> Result<(), SimError> {
        let n = self.t.len();
        if n == 0 {
            return Err(SimError::InvalidReference {
                reason: "no knots".into(),
            });
        }
        for k in 0..n {
            if !self.t[k].is_finite() {
                return Err(SimError::InvalidReference {
                    reason: format!("t[{k}] is not finite"),
                });
            }
            if k > 0 && self.t[k] <= self.t[k - 1] {
                return Err(SimError::InvalidReference {
                    reason: format!(
                        "times must increase strictly: t[{}] = {} then t[{k}] = {}",
                        k - 1,
                        self.t[k - 1],
                        self.t[k]
                    ),
                });
            }
        }
        rows_ok("q", &self.q, n, nq)?;
        rows_ok("qd", &self.qd, n, nq)?;
        if let Some(a) = self.accelerations() {
            rows_ok("qdd", a, n, nq)?;
        }
        if let Some(p) = self.planned_pressures() {
            rows_ok("pressures", p, n, nc)?;
        }
        if let Some(p) = self.planned_p_dot() {
            rows_ok("p_dot", p, n, nc)?;
            if self.planned_pressures().is_none() {
                return Err(SimError::InvalidReference {
                    reason: "p_dot given without pressures".into(),
                });
            }
        }
        Ok(())
    }

    /// A minimum-jerk blend from `q0` to `q1` at rest at both ends, `q(s) = q0 + (q1 - q0)
    /// (10 s^3 - 15 s^4 + 6 s^5)` with `s = t / duration`, sampled every `dt` (the last knot at
    /// `duration` exactly), with `qd` and `qdd`; no pressures.
    pub fn minimum_jerk(q0: &[f64], q1: &[f64], duration: f64, dt: f64) -> Self {
        let n = ((duration / dt).round() as usize).max(1);
        let mut r = ReferenceTrajectory {
            t: Vec::with_capacity(n + 1),
            q: Vec::with_capacity(n + 1),
            qd: Vec::with_capacity(n + 1),
            qdd: Some(Vec::with_capacity(n + 1)),
            pressures: None,
            p_dot: None,
            tip: None,
        };
        for k in 0..=n {
            let t = duration * k as f64 / n as f64;
            let s = t / duration;
            let b = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
            let bd = (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / duration;
            let bdd = (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (duration * duration);
            r.t.push(t);
            r.q.push(q0.iter().zip(q1).map(|(a, b1)| a + (b1 - a) * b).collect());
            r.qd.push(q0.iter().zip(q1).map(|(a, b1)| (b1 - a) * bd).collect());
            if let Some(a) = r.qdd.as_mut() {
                a.push(q0.iter().zip(q1).map(|(a, b1)| (b1 - a) * bdd).collect());
            }
        }
        r
    }

    /// Fill `pressures` (the model's inverse dynamics through its allocation, as a planner would
    /// report them, unclamped), `p_dot` (backward differences, the first zero) and `tip`.
    /// Needs `qdd`.
    pub fn with_model_pressures(mut self, model: &dyn RobotModel) -> Result<Self, SimError> {
        let act = model
            .pressure_actuation()
            .map_err(SimError::model("computing the reference's pressures"))?;
        let qdd = self
            .accelerations()
            .ok_or_else(|| SimError::InvalidReference {
                reason: "with_model_pressures needs qdd".into(),
            })?
            .clone();
        let mut data = model.create_data();
        let nc = act.num_chambers();
        let mut ps: Vec<Vec<f64>> = Vec::with_capacity(self.len());
        let mut tips = Vec::with_capacity(self.len());
        for k in 0..self.len() {
            let p = algorithms::pressures(model, &mut data, &self.q[k], &self.qd[k], &qdd[k])
                .map_err(SimError::model(format!("inverse dynamics at knot {k}")))?;
            ps.push(p.as_slice().to_vec());
            let tip = algorithms::forward_kinematics(model, &mut data, &self.q[k])
                .map_err(SimError::model(format!("forward kinematics at knot {k}")))?;
            tips.push([tip.position[0], tip.position[1], tip.position[2]]);
        }
        let mut pd = Vec::with_capacity(self.len());
        for k in 0..self.len() {
            if k == 0 {
                pd.push(vec![0.0; nc]);
            } else {
                let dt = self.t[k] - self.t[k - 1];
                pd.push((0..nc).map(|i| (ps[k][i] - ps[k - 1][i]) / dt).collect());
            }
        }
        self.pressures = Some(ps);
        self.p_dot = Some(pd);
        self.tip = Some(tips);
        Ok(self)
    }
}

/// Cubic Hermite interpolation on one interval: `(q, qd, qdd)` at fraction `s` of an interval of
/// length `h` between `(q0, v0)` and `(q1, v1)`.
#[inline]
pub(crate) fn hermite(q0: f64, v0: f64, q1: f64, v1: f64, h: f64, s: f64) -> (f64, f64, f64) {
    let s2 = s * s;
    let s3 = s2 * s;
    let q = (2.0 * s3 - 3.0 * s2 + 1.0) * q0
        + (s3 - 2.0 * s2 + s) * h * v0
        + (-2.0 * s3 + 3.0 * s2) * q1
        + (s3 - s2) * h * v1;
    let qd = (6.0 * s2 - 6.0 * s) / h * q0
        + (3.0 * s2 - 4.0 * s + 1.0) * v0
        + (-6.0 * s2 + 6.0 * s) / h * q1
        + (3.0 * s2 - 2.0 * s) * v1;
    let qdd = (12.0 * s - 6.0) / (h * h) * q0
        + (6.0 * s - 4.0) / h * v0
        + (-12.0 * s + 6.0) / (h * h) * q1
        + (6.0 * s - 2.0) / h * v1;
    (q, qd, qdd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_planner_shape_and_ignores_extra_keys() {
        let text = r#"{
            "schema_version": 1, "robot": "bellows_arm", "sampling": {"kind": "x"},
            "t": [0.0, 0.1], "q": [[0,0],[0.1,0.2]], "qd": [[0,0],[1,2]],
            "qdd": [[0,0],[0,0]], "pressures": [[1,2,3,4],[1,2,3,4]],
            "p_dot": [[0,0,0,0],[0,0,0,0]], "tip": [[0,0,0],[0,0,0]], "summary": {"steps": 3}
        }"#;
        let r = ReferenceTrajectory::from_json_str(text, "<test>").unwrap();
        r.validate(2, 4).unwrap();
        assert_eq!(r.len(), 2);
        assert!(r.planned_pressures().is_some());
        let minimal = r#"{"t": [0.0], "q": [[0,0]], "qd": [[0,0]], "pressures": []}"#;
        let m = ReferenceTrajectory::from_json_str(minimal, "<test>").unwrap();
        m.validate(2, 4).unwrap();
        assert!(m.planned_pressures().is_none());
        assert!(r.validate(3, 4).is_err());
    }

    #[test]
    fn rejects_non_increasing_times_and_nan() {
        let mut r = ReferenceTrajectory::minimum_jerk(&[0.0], &[1.0], 1.0, 0.5);
        r.validate(1, 0).unwrap();
        r.t[2] = r.t[1];
        assert!(matches!(
            r.validate(1, 0),
            Err(SimError::InvalidReference { .. })
        ));
        let mut r = ReferenceTrajectory::minimum_jerk(&[0.0], &[1.0], 1.0, 0.5);
        r.q[1][0] = f64::NAN;
        assert!(matches!(
            r.validate(1, 0),
            Err(SimError::InvalidReference { .. })
        ));
    }

    #[test]
    fn hermite_reproduces_a_cubic() {
        // q(t) = t^3 on [1, 2]: q, qd, qdd exact.
        let f = |t: f64| (t * t * t, 3.0 * t * t, 6.0 * t);
        let (a, b) = (f(1.0), f(2.0));
        for s in [0.0, 0.3, 0.5, 1.0] {
            let (q, qd, qdd) = hermite(a.0, a.1, b.0, b.1, 1.0, s);
            let e = f(1.0 + s);
            assert!(
                (q - e.0).abs() < 1e-12 && (qd - e.1).abs() < 1e-12 && (qdd - e.2).abs() < 1e-12
            );
        }
    }

    #[test]
    fn minimum_jerk_ends_at_rest() {
        let r = ReferenceTrajectory::minimum_jerk(&[0.0, 1.0], &[1.0, -1.0], 2.0, 0.01);
        assert_eq!(r.len(), 201);
        assert_eq!(r.q[200], vec![1.0, -1.0]);
        assert!(r.qd[200].iter().all(|v| v.abs() < 1e-12));
        assert!((r.qd[100][0] - 1.875 / 2.0).abs() < 1e-12);
    }
}
