//! Imported samples to a trajectory: the checks every reader shares (robot, times, row
//! shapes), spline derivatives where the file has none, and pressures, rates and tips from the
//! model.

use serde::{Deserialize, Serialize};
use softplan_model::{RobotModel, algorithms};

use super::format::TrajectoryFormat;
use super::raw::{Raw, bad};
use crate::error::PlanError;
use crate::spline::spline_derivatives;
use crate::trajectory::{Sampling, Trajectory};

/// Where a derivative of an imported trajectory came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DerivativeSource {
    /// Read from the file.
    File,
    /// From the not-a-knot cubic spline through the samples (`crate::import` documentation).
    CubicSpline,
}

/// A trajectory read from a file, with how it was read.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportedTrajectory {
    /// The trajectory; its pressures, rates and tips are computed from the model.
    pub trajectory: Trajectory,
    /// The format it was read as (`None` for samples read elsewhere, [`import_samples`](crate::import_samples)).
    pub format: Option<TrajectoryFormat>,
    /// Where the velocities came from.
    pub qd: DerivativeSource,
    /// Where the accelerations came from.
    pub qdd: DerivativeSource,
    /// Columns or keys of the file that were ignored (pressures, rates, tips: recomputed).
    pub ignored: Vec<String>,
}

/// Check the rows of `what` (`n` rows of `nq` finite values).
fn check_rows(
    source_name: &str,
    what: &str,
    rows: &[Vec<f64>],
    n: usize,
    nq: usize,
) -> Result<(), PlanError> {
    if rows.len() != n {
        return Err(bad(
            source_name,
            what,
            None,
            format!("{} rows", rows.len()),
            &format!("`t` has {n} samples"),
        ));
    }
    for (j, r) in rows.iter().enumerate() {
        if r.len() != nq {
            return Err(bad(
                source_name,
                what,
                Some(j),
                format!("{} values", r.len()),
                &format!("needs {nq} (one per coordinate)"),
            ));
        }
        if let Some(i) = r.iter().position(|v| !v.is_finite()) {
            return Err(bad(
                source_name,
                &format!("{what}[{i}]"),
                Some(j),
                r[i],
                "is not finite",
            ));
        }
    }
    Ok(())
}

/// The trajectory of `raw` for `model`: the robot, the times and the rows checked, the missing
/// derivatives from the spline, then pressures, rates and tips from the model.
pub(super) fn build(
    raw: Raw,
    source_name: &str,
    format: Option<TrajectoryFormat>,
    model: &dyn RobotModel,
) -> Result<ImportedTrajectory, PlanError> {
    check_robot(&raw, source_name, model)?;
    let Raw {
        t,
        q,
        qd,
        qdd,
        summary,
        sampling,
        ignored,
        ..
    } = raw;
    check_times(source_name, &t)?;
    let (n, nq) = (t.len(), model.nq());
    check_rows(source_name, "q", &q, n, nq)?;
    if let Some(v) = &qd {
        check_rows(source_name, "qd", v, n, nq)?;
    }
    if let Some(v) = &qdd {
        check_rows(source_name, "qdd", v, n, nq)?;
    }
    let (qd, qd_src, qdd, qdd_src) = derivatives(&t, &q, qd, qdd);
    let mut trajectory = with_model_pressures(
        model,
        sampling.unwrap_or(Sampling::Imported),
        &t,
        &q,
        &qd,
        &qdd,
    )?;
    trajectory.summary = summary;
    Ok(ImportedTrajectory {
        trajectory,
        format,
        qd: qd_src,
        qdd: qdd_src,
        ignored,
    })
}

/// The file's robot name, number of coordinates and (planner format) coordinate and chamber
/// names against `model`'s: [`PlanError::RobotMismatch`] naming both on a difference.
fn check_robot(raw: &Raw, source_name: &str, model: &dyn RobotModel) -> Result<(), PlanError> {
    let mismatch = |what: &str, in_file: String, robot_value: String| PlanError::RobotMismatch {
        source_name: source_name.into(),
        what: what.into(),
        in_file,
        robot: model.name().into(),
        robot_value,
    };
    if let Some(name) = &raw.robot
        && name != model.name()
    {
        return Err(mismatch(
            "robot",
            format!("`{name}`"),
            format!("`{}`", model.name()),
        ));
    }
    let nq = model.nq();
    let dof = raw.dof.or_else(|| raw.q.first().map(Vec::len));
    if let Some(d) = dof
        && d != nq
    {
        return Err(mismatch("dof", d.to_string(), nq.to_string()));
    }
    if let Some((coords, chambers)) = &raw.names {
        let want_chambers: Vec<String> = model
            .actuation()
            .map(|a| a.chambers().iter().map(|c| c.name.clone()).collect())
            .unwrap_or_default();
        for (what, in_file, want) in [
            ("coordinates", coords, model.coordinate_names().to_vec()),
            ("chambers", chambers, want_chambers),
        ] {
            if *in_file != want {
                return Err(mismatch(what, format!("{in_file:?}"), format!("{want:?}")));
            }
        }
    }
    Ok(())
}

/// At least one sample, every time finite, strictly increasing.
fn check_times(source_name: &str, t: &[f64]) -> Result<(), PlanError> {
    if t.is_empty() {
        return Err(bad(
            source_name,
            "t",
            None,
            "[]",
            "needs at least one sample",
        ));
    }
    for j in 0..t.len() {
        if !t[j].is_finite() {
            return Err(bad(source_name, "t", Some(j), t[j], "is not finite"));
        }
        if j > 0 && t[j].partial_cmp(&t[j - 1]) != Some(std::cmp::Ordering::Greater) {
            return Err(bad(
                source_name,
                "t",
                Some(j),
                t[j],
                &format!(
                    "sample times must increase strictly (sample {} is at {})",
                    j - 1,
                    t[j - 1]
                ),
            ));
        }
    }
    Ok(())
}

/// Velocities and accelerations with where they came from: the file's, else the not-a-knot
/// spline's (through `q` when the file has no `qd`, through `qd` when it has `qd` only).
#[allow(clippy::type_complexity)]
fn derivatives(
    t: &[f64],
    q: &[Vec<f64>],
    qd: Option<Vec<Vec<f64>>>,
    qdd: Option<Vec<Vec<f64>>>,
) -> (
    Vec<Vec<f64>>,
    DerivativeSource,
    Vec<Vec<f64>>,
    DerivativeSource,
) {
    let (qd, qd_src) = match qd {
        Some(v) => (v, DerivativeSource::File),
        None => (spline_derivatives(t, q).0, DerivativeSource::CubicSpline),
    };
    let (qdd, qdd_src) = match (qdd, qd_src) {
        (Some(v), _) => (v, DerivativeSource::File),
        (None, DerivativeSource::CubicSpline) => {
            (spline_derivatives(t, q).1, DerivativeSource::CubicSpline)
        }
        (None, DerivativeSource::File) => {
            (spline_derivatives(t, &qd).0, DerivativeSource::CubicSpline)
        }
    };
    (qd, qd_src, qdd, qdd_src)
}

/// The samples `(t, q, qd, qdd)` with the model's pressures `alloc(ID(q, qd, qdd))`, their
/// backward-difference rates (zero at the first sample) and the tips `fk(q)`.
fn with_model_pressures(
    model: &dyn RobotModel,
    sampling: Sampling,
    t: &[f64],
    q: &[Vec<f64>],
    qd: &[Vec<f64>],
    qdd: &[Vec<f64>],
) -> Result<Trajectory, PlanError> {
    let nc = model.pressure_actuation()?.num_chambers();
    let mut tr = Trajectory::new(model, sampling);
    let mut data = model.create_data();
    let mut prev: Option<Vec<f64>> = None;
    for j in 0..t.len() {
        let tip = algorithms::forward_kinematics(model, &mut data, &q[j])?.position;
        let p = algorithms::pressures(model, &mut data, &q[j], &qd[j], &qdd[j])?
            .as_slice()
            .to_vec();
        let p_dot = match &prev {
            Some(pp) => {
                let h = t[j] - t[j - 1];
                (0..nc).map(|c| (p[c] - pp[c]) / h).collect()
            }
            None => vec![0.0; nc],
        };
        prev = Some(p.clone());
        tr.push(
            t[j],
            q[j].clone(),
            qd[j].clone(),
            qdd[j].clone(),
            p,
            p_dot,
            [tip[0], tip[1], tip[2]],
        );
    }
    Ok(tr)
}
