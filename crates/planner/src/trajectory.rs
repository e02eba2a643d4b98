//! The planned trajectory: per-sample time, joint angles, velocities, accelerations, the 12
//! chamber pressures, their rates and the tip position, with a summary of how the plan went.
//! Serialized as JSON (versioned schema, [`SCHEMA_VERSION`]) and CSV; resampled to a controller
//! rate by quintic Hermite interpolation of `(q, qd, qdd)` between samples.
//!
//! See `docs/planner.md` ("Trajectory schema") for every key.

use std::path::Path;

use serde::{Deserialize, Serialize};
use softplan_model::{RobotModel, algorithms};
use softplan_optim::EvalCounts;

use crate::check::{CheckReport, CheckSettings, JointTrajectory, check_trajectory};
use crate::error::PlanError;
use crate::settings::{RateLimit, Scheme};
use crate::violation::Margins;

/// Size limit: samples of a resampled trajectory (duration times rate; 5000 s at 200 Hz).
pub const MAX_RESAMPLED_SAMPLES: usize = 1_000_000;

/// Version of the trajectory JSON schema written by this build. Version 2 gathers the
/// wall-clock fields into `summary.timing` ([`PlanTiming`]); files of version 1 (wall times in
/// `summary.wall_time_s`, `summary.totals.solver_time_s` and each `per_step[i].wall_time_s`) are
/// still read, their wall times moved into `timing`.
pub const SCHEMA_VERSION: u32 = 2;

/// The oldest trajectory schema this build reads.
pub const OLDEST_SCHEMA_VERSION: u32 = 1;

/// How the samples of a [`Trajectory`] were produced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Sampling {
    /// The planner's knots, one per receding-horizon step (`dt` apart), after the start sample.
    Knots,
    /// Resampled at a fixed rate by quintic Hermite interpolation of the knots' `(q, qd, qdd)`.
    QuinticHermite,
    /// Read from a plain joint trajectory (JSON or CSV, [`crate::import`]).
    Imported,
    /// Another trajectory's path under a new time law, sampled at the control rate
    /// ([`crate::retime()`]).
    Retimed,
}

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

/// A joint trajectory with its pressures (one row per sample).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// Schema version ([`SCHEMA_VERSION`]).
    pub schema_version: u32,
    /// Robot name.
    pub robot: String,
    /// Coordinate names, in `q` order.
    pub coordinates: Vec<String>,
    /// Chamber names, in pressure order.
    pub chambers: Vec<String>,
    /// How the samples were produced.
    pub sampling: Sampling,
    /// Sample times [s], starting at 0.
    pub t: Vec<f64>,
    /// Joint angles [rad].
    pub q: Vec<Vec<f64>>,
    /// Joint velocities [rad/s].
    pub qd: Vec<Vec<f64>>,
    /// Joint accelerations [rad/s^2].
    pub qdd: Vec<Vec<f64>>,
    /// Chamber pressures [Pa] (gauge).
    pub pressures: Vec<Vec<f64>>,
    /// Pressure rates, backward differences [Pa/s].
    pub p_dot: Vec<Vec<f64>>,
    /// Tip positions [m].
    #[serde(deserialize_with = "softplan_model::serde_util::vec_of_arrays")]
    pub tip: Vec<[f64; 3]>,
    /// How the plan went (absent for trajectories that were not planned).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub summary: Option<Summary>,
}

impl Trajectory {
    /// An empty trajectory for `model`.
    pub fn new(model: &dyn RobotModel, sampling: Sampling) -> Self {
        Trajectory {
            schema_version: SCHEMA_VERSION,
            robot: model.name().to_string(),
            coordinates: model.coordinate_names().to_vec(),
            chambers: model
                .actuation()
                .map(|a| a.chambers().iter().map(|c| c.name.clone()).collect())
                .unwrap_or_default(),
            sampling,
            t: Vec::new(),
            q: Vec::new(),
            qd: Vec::new(),
            qdd: Vec::new(),
            pressures: Vec::new(),
            p_dot: Vec::new(),
            tip: Vec::new(),
            summary: None,
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// `true` without samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Duration [s].
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0) - self.t.first().copied().unwrap_or(0.0)
    }

    /// Append one sample.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        t: f64,
        q: Vec<f64>,
        qd: Vec<f64>,
        qdd: Vec<f64>,
        p: Vec<f64>,
        p_dot: Vec<f64>,
        tip: [f64; 3],
    ) {
        self.t.push(t);
        self.q.push(q);
        self.qd.push(qd);
        self.qdd.push(qdd);
        self.pressures.push(p);
        self.p_dot.push(p_dot);
        self.tip.push(tip);
    }

    /// The joint trajectory (with its own velocities and accelerations) for the checker. The
    /// first sample's rate is zero (the plan starts from its own pressures).
    pub fn joint_trajectory(&self) -> JointTrajectory<'_> {
        JointTrajectory {
            t: &self.t,
            q: &self.q,
            qd: Some(&self.qd),
            qdd: Some(&self.qdd),
            p_initial: None,
        }
    }

    /// Run the feasibility checker on this trajectory.
    pub fn check(
        &self,
        model: &dyn RobotModel,
        settings: &CheckSettings,
    ) -> Result<CheckReport, PlanError> {
        check_trajectory(model, &self.joint_trajectory(), settings)
    }

    /// Resample at `rate_hz` by quintic Hermite interpolation: on each interval the unique
    /// quintic matching `q`, `qd`, `qdd` at both ends (C2, exact for the cubic B-spline plans
    /// of [`Scheme::Bspline`], whose motion is cubic between knots). Samples at `t = j / rate_hz`
    /// up to the last sample time, which is always included. Pressures come from inverse
    /// dynamics of the interpolated state, rates from backward differences, tips from forward
    /// kinematics. The summary is kept.
    pub fn resample(&self, model: &dyn RobotModel, rate_hz: f64) -> Result<Trajectory, PlanError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(PlanError::setting(
                "rate_hz",
                rate_hz,
                "must be finite and > 0",
            ));
        }
        let act = model.pressure_actuation()?;
        let nq = model.nq();
        let nc = act.num_chambers();
        let mut out = Trajectory::new(model, Sampling::QuinticHermite);
        out.summary = self.summary.clone();
        if self.is_empty() {
            return Ok(out);
        }
        let t0 = self.t[0];
        let t_end = *self.t.last().unwrap_or(&t0);
        let h = 1.0 / rate_hz;
        let count = (t_end - t0) * rate_hz;
        if count.is_nan() || count >= MAX_RESAMPLED_SAMPLES as f64 {
            return Err(PlanError::setting(
                "rate_hz",
                rate_hz,
                &format!(
                    "gives {count:e} samples over the {:e} s trajectory; at most {MAX_RESAMPLED_SAMPLES} (the size limit)",
                    t_end - t0
                ),
            ));
        }
        let mut times: Vec<f64> = Vec::new();
        let mut j = 0usize;
        loop {
            let t = t0 + j as f64 * h;
            if t > t_end - 1e-9 * h.max(1.0) {
                break;
            }
            times.push(t);
            j += 1;
        }
        times.push(t_end);
        let mut data = model.create_data();
        let mut seg = 0usize;
        let mut prev_p: Option<(f64, Vec<f64>)> = None;
        for &t in &times {
            while seg + 2 < self.len() && t > self.t[seg + 1] {
                seg += 1;
            }
            let (mut q, mut qd, mut qdd) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
            if self.len() == 1 {
                q.copy_from_slice(&self.q[0]);
                qd.copy_from_slice(&self.qd[0]);
                qdd.copy_from_slice(&self.qdd[0]);
            } else {
                let (ta, tb) = (self.t[seg], self.t[seg + 1]);
                let dt = tb - ta;
                let s = ((t - ta) / dt).clamp(0.0, 1.0);
                for i in 0..nq {
                    let (y, v, a) = quintic(
                        dt,
                        s,
                        [self.q[seg][i], self.qd[seg][i], self.qdd[seg][i]],
                        [
                            self.q[seg + 1][i],
                            self.qd[seg + 1][i],
                            self.qdd[seg + 1][i],
                        ],
                    );
                    q[i] = y;
                    qd[i] = v;
                    qdd[i] = a;
                }
            }
            let tip = algorithms::forward_kinematics(model, &mut data, &q)?.position;
            let p = algorithms::pressures(model, &mut data, &q, &qd, &qdd)?
                .as_slice()
                .to_vec();
            let p_dot = match &prev_p {
                Some((tp, pp)) => (0..nc).map(|c| (p[c] - pp[c]) / (t - tp)).collect(),
                None => vec![0.0; nc],
            };
            prev_p = Some((t, p.clone()));
            out.push(t, q, qd, qdd, p, p_dot, [tip[0], tip[1], tip[2]]);
        }
        Ok(out)
    }

    /// JSON text (pretty).
    pub fn to_json(&self) -> Result<String, PlanError> {
        serde_json::to_string_pretty(self).map_err(|e| PlanError::Parse {
            source_name: "<trajectory>".into(),
            message: e.to_string(),
        })
    }

    /// Parse JSON text; `source_name` names it in errors.
    pub fn from_json_str(text: &str, source_name: &str) -> Result<Self, PlanError> {
        #[derive(Deserialize)]
        struct Version {
            schema_version: u32,
        }
        let v: Version = serde_json::from_str(text).map_err(|e| PlanError::Parse {
            source_name: source_name.into(),
            message: softplan_model::serde_util::json_error_message(
                text,
                &e.to_string(),
                e.line(),
                e.column(),
            ),
        })?;
        if !(OLDEST_SCHEMA_VERSION..=SCHEMA_VERSION).contains(&v.schema_version) {
            return Err(PlanError::UnsupportedSchema {
                source_name: source_name.into(),
                found: v.schema_version,
                supported: SCHEMA_VERSION,
            });
        }
        if v.schema_version == 1 {
            return Self::from_schema_1(text, source_name);
        }
        serde_json::from_str(text).map_err(|e| PlanError::Parse {
            source_name: source_name.into(),
            message: softplan_model::serde_util::json_error_message(
                text,
                &e.to_string(),
                e.line(),
                e.column(),
            ),
        })
    }

    /// A file of schema version 1: its wall-clock fields moved into `summary.timing`, then read
    /// as version 2 (strictly: every other key must be one of version 2).
    fn from_schema_1(text: &str, source_name: &str) -> Result<Self, PlanError> {
        let parse = |message: String| PlanError::Parse {
            source_name: source_name.into(),
            message,
        };
        let mut v: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            parse(softplan_model::serde_util::json_error_message(
                text,
                &e.to_string(),
                e.line(),
                e.column(),
            ))
        })?;
        let Some(top) = v.as_object_mut() else {
            return Err(parse("a trajectory must be a JSON object".into()));
        };
        top.insert("schema_version".into(), SCHEMA_VERSION.into());
        if let Some(summary) = v.get_mut("summary").and_then(|s| s.as_object_mut()) {
            let num = |x: Option<serde_json::Value>| x.and_then(|x| x.as_f64()).unwrap_or(0.0);
            let wall = num(summary.remove("wall_time_s"));
            let solver = num(summary
                .get_mut("totals")
                .and_then(|t| t.as_object_mut())
                .and_then(|t| t.remove("solver_time_s")));
            let steps: Vec<f64> = summary
                .get_mut("per_step")
                .and_then(|p| p.as_array_mut())
                .map(|rows| {
                    rows.iter_mut()
                        .map(|r| num(r.as_object_mut().and_then(|r| r.remove("wall_time_s"))))
                        .collect()
                })
                .unwrap_or_default();
            summary.insert(
                "timing".into(),
                serde_json::json!({
                    "wall_time_s": wall,
                    "solver_time_s": solver,
                    "step_wall_time_s": steps,
                }),
            );
        }
        serde_json::from_value(v).map_err(|e| parse(format!("(schema version 1) {e}")))
    }

    /// Read a JSON file.
    pub fn read_json(path: &Path) -> Result<Self, PlanError> {
        let text = std::fs::read_to_string(path).map_err(|source| PlanError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_json_str(&text, &path.display().to_string())
    }

    /// CSV text: a header row, then one row per sample with the columns `t [s]`,
    /// `q.<coordinate> [rad]`..., `qd.<coordinate> [rad/s]`..., `qdd.<coordinate> [rad/s^2]`...,
    /// `p.<chamber> [Pa]`..., `p_dot.<chamber> [Pa/s]`..., `tip.x [m]`, `tip.y [m]`, `tip.z [m]`
    /// (each header names its unit in brackets; readers strip it).
    pub fn to_csv(&self) -> String {
        let mut header = vec!["t [s]".to_string()];
        for (pre, unit) in [("q", "rad"), ("qd", "rad/s"), ("qdd", "rad/s^2")] {
            header.extend(
                self.coordinates
                    .iter()
                    .map(|n| format!("{pre}.{n} [{unit}]")),
            );
        }
        for (pre, unit) in [("p", "Pa"), ("p_dot", "Pa/s")] {
            header.extend(self.chambers.iter().map(|n| format!("{pre}.{n} [{unit}]")));
        }
        header.extend(["tip.x [m]", "tip.y [m]", "tip.z [m]"].map(String::from));
        let mut w = csv::Writer::from_writer(Vec::new());
        let mut records = vec![header];
        for j in 0..self.len() {
            let mut row: Vec<String> = vec![format!("{}", self.t[j])];
            for v in [
                &self.q[j],
                &self.qd[j],
                &self.qdd[j],
                &self.pressures[j],
                &self.p_dot[j],
            ] {
                row.extend(v.iter().map(|x| format!("{x}")));
            }
            row.extend(self.tip[j].iter().map(|x| format!("{x}")));
            records.push(row);
        }
        for r in &records {
            if let Err(e) = w.write_record(r) {
                unreachable!("writing CSV into memory cannot fail: {e}");
            }
        }
        match w.into_inner().map(String::from_utf8) {
            Ok(Ok(s)) => s,
            Ok(Err(e)) => unreachable!("CSV of UTF-8 fields is UTF-8: {e}"),
            Err(e) => unreachable!("flushing CSV into memory cannot fail: {e}"),
        }
    }
}

/// Quintic Hermite on an interval of length `dt` at fraction `s`: value, first and second time
/// derivatives from `(y, v, a)` at both ends.
pub(crate) fn quintic(dt: f64, s: f64, l: [f64; 3], r: [f64; 3]) -> (f64, f64, f64) {
    let c0 = l[0];
    let c1 = l[1] * dt;
    let c2 = 0.5 * l[2] * dt * dt;
    let y = r[0] - (c0 + c1 + c2);
    let v = r[1] * dt - (c1 + 2.0 * c2);
    let a = r[2] * dt * dt - 2.0 * c2;
    let c3 = 10.0 * y - 4.0 * v + 0.5 * a;
    let c4 = -15.0 * y + 7.0 * v - a;
    let c5 = 6.0 * y - 3.0 * v + 0.5 * a;
    let val = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
    let d1 = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)));
    let d2 = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5));
    (val, d1 / dt, d2 / (dt * dt))
}

#[cfg(test)]
mod tests {
    use super::{Sampling, Trajectory, quintic};

    #[test]
    fn csv_quotes_names_and_keeps_the_column_order_and_numbers() {
        let traj = Trajectory {
            schema_version: super::SCHEMA_VERSION,
            robot: "r".into(),
            coordinates: vec!["a".into()],
            chambers: vec!["+u,x".into(), "say \"hi\"".into()],
            sampling: Sampling::Knots,
            t: vec![0.0, 0.25],
            q: vec![vec![0.1], vec![-2.5e-7]],
            qd: vec![vec![0.0], vec![1.0]],
            qdd: vec![vec![0.0], vec![3.0]],
            pressures: vec![vec![1000.0, 2.5], vec![0.0, 1.0]],
            p_dot: vec![vec![0.0, 0.0], vec![4.0, 5.0]],
            tip: vec![[0.0, 0.1, 0.2], [0.3, 0.4, 0.5]],
            summary: None,
        };
        let text = traj.to_csv();
        // Plain names and numbers are written as before (`{}` of f64, `\n` line ends).
        assert!(
            text.ends_with("\n0.25,-0.00000025,1,3,0,1,4,5,0.3,0.4,0.5\n"),
            "{text}"
        );
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(
            header,
            [
                "t [s]",
                "q.a [rad]",
                "qd.a [rad/s]",
                "qdd.a [rad/s^2]",
                "p.+u,x [Pa]",
                "p.say \"hi\" [Pa]",
                "p_dot.+u,x [Pa/s]",
                "p_dot.say \"hi\" [Pa/s]",
                "tip.x [m]",
                "tip.y [m]",
                "tip.z [m]"
            ]
        );
        let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 2);
        assert_eq!(&rows[0][0], "0");
        assert_eq!(&rows[0][4], "1000");
        assert!(rows.iter().all(|row| row.len() == header.len()));
    }

    #[test]
    fn quintic_matches_end_conditions_and_reproduces_cubics() {
        let dt = 0.1;
        // a cubic y = 1 + 2t - 3t^2 + 5t^3
        let f = |t: f64| {
            (
                1.0 + 2.0 * t - 3.0 * t * t + 5.0 * t.powi(3),
                2.0 - 6.0 * t + 15.0 * t * t,
                -6.0 + 30.0 * t,
            )
        };
        let (a, b) = (f(0.0), f(dt));
        for k in 0..=10 {
            let s = k as f64 / 10.0;
            let (y, v, acc) = quintic(dt, s, [a.0, a.1, a.2], [b.0, b.1, b.2]);
            let e = f(s * dt);
            assert!((y - e.0).abs() < 1e-12 && (v - e.1).abs() < 1e-10 && (acc - e.2).abs() < 1e-8);
        }
    }
}
