//! The status a retiming reports about its solution: the active constraint of every grid
//! interval, the checker's verdict on the output, and the exported second-order problem.

use softplan_model::RobotModel;

use super::coefficients::Coefficients;
use super::limits::Limits;
use super::path::Path;
use super::result::{ActiveConstraint, RetimeCheck, SecondOrderProblem};
use super::rows::{Bound, Rows};
use super::settings::RetimeSettings;
use super::toppra::{self, Limit, Profile};
use super::velocity_caps;
use crate::check::CheckSettings;
use crate::error::PlanError;
use crate::settings::RateLimit;
use crate::trajectory::Trajectory;
use crate::violation::{BoundKind, Quantity};

/// A row counts as active below this slack, as a fraction of its chamber's range.
const ACTIVE_SLACK: f64 = 1e-3;
/// A joint-velocity cap counts as active within this fraction of `sd^2` (the barrier's interior
/// solution stays about a tolerance's worth below it).
const ACTIVE_CAP: f64 = 1e-2;

/// The active constraint of each interval of a TOPP-RA profile.
pub fn active_of_limits(p: &Profile, cap: &[f64]) -> Vec<ActiveConstraint> {
    p.limit
        .iter()
        .enumerate()
        .map(|(i, l)| match *l {
            Limit::Free => ActiveConstraint::None,
            Limit::PressureMax(c) => ActiveConstraint::PressureMax { chamber: c },
            Limit::PressureMin(c) => ActiveConstraint::PressureMin { chamber: c },
            Limit::Reachability => {
                if cap[i + 1].is_finite() && p.x[i + 1] >= cap[i + 1] * (1.0 - 1e-9) {
                    ActiveConstraint::VelocityLimit
                } else {
                    ActiveConstraint::Reachability
                }
            }
        })
        .collect()
}

/// The active constraint of each interval of a barrier solution: a joint-velocity cap within
/// [`ACTIVE_CAP`], else the row with the smallest slack when below [`ACTIVE_SLACK`] of its
/// chamber's range, else none.
pub fn active_of_rows(rows: &mut Rows<'_>, x: &[f64], cap: &[f64]) -> Vec<ActiveConstraint> {
    let n = x.len() - 1;
    let mut best: Vec<(f64, Option<(Bound, usize)>)> = vec![(ACTIVE_SLACK, None); n];
    rows.update(x);
    let ranges: Vec<f64> = (0..rows.chambers()).map(|c| rows.range(c)).collect();
    rows.for_each(|r| {
        let slack = -r.g / ranges[r.chamber];
        if slack < best[r.interval].0 {
            best[r.interval] = (slack, Some((r.bound, r.chamber)));
        }
    });
    best.iter()
        .enumerate()
        .map(|(i, (_, b))| {
            let capped =
                (i + 1 < n && near_cap(x[i + 1], cap[i + 1])) || (i > 0 && near_cap(x[i], cap[i]));
            match *b {
                _ if capped => ActiveConstraint::VelocityLimit,
                Some((bound, chamber)) => match bound {
                    Bound::PressureMax => ActiveConstraint::PressureMax { chamber },
                    Bound::PressureMin => ActiveConstraint::PressureMin { chamber },
                    Bound::CommandMax => ActiveConstraint::CommandMax { chamber },
                    Bound::CommandMin => ActiveConstraint::CommandMin { chamber },
                    Bound::RateMax => ActiveConstraint::RateMax { chamber },
                    Bound::RateMin => ActiveConstraint::RateMin { chamber },
                },
                None => ActiveConstraint::None,
            }
        })
        .collect()
}

/// `x` within [`ACTIVE_CAP`] of a finite `cap`.
fn near_cap(x: f64, cap: f64) -> bool {
    cap.is_finite() && x >= (1.0 - ACTIVE_CAP) * cap
}

/// The checker on the output, at its samples (the control rate), and the times of the samples
/// it refused. Without a rate bound, rate violations (against the lag bound) are not counted.
pub fn verify(
    model: &dyn RobotModel,
    traj: &Trajectory,
    rate: Option<RateLimit>,
) -> Result<(RetimeCheck, Vec<f64>), PlanError> {
    let cs = CheckSettings {
        rate_limit: rate.unwrap_or(RateLimit::Lag),
        ..CheckSettings::default()
    };
    let report = traj.check(model, &cs)?;
    let is_rate = |k: BoundKind| {
        matches!(
            k,
            BoundKind::CommandMin
                | BoundKind::CommandMax
                | BoundKind::RateMin
                | BoundKind::RateMax
                | BoundKind::NonFinite(Quantity::PressureRate | Quantity::Command)
        )
    };
    let times: Vec<f64> = report
        .violations
        .iter()
        .filter(|v| rate.is_some() || !is_rate(v.kind))
        .map(|v| v.t)
        .collect();
    let check = RetimeCheck {
        feasible: times.is_empty(),
        violations: times.len(),
        margins: report.margins,
    };
    Ok((check, times))
}

/// The second-order problem of the final grid, with its solution.
pub fn export(
    model: &dyn RobotModel,
    path: &Path,
    coef: &Coefficients,
    second: &Profile,
    (settings, limits): (&RetimeSettings, &Limits),
) -> SecondOrderProblem {
    let (nc, nq) = (coef.nc, coef.nq);
    let rows = |v: &[f64], w: usize| v.chunks(w).map(<[f64]>::to_vec).collect::<Vec<_>>();
    let (bl, cl) = toppra::linearized(coef, &second.x);
    let (mut q, mut dq, mut ddq) = (Vec::new(), Vec::new(), Vec::new());
    for &si in &coef.s {
        let (mut a, mut b, mut c) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        path.eval(si, &mut a, &mut b, &mut c);
        q.push(a);
        dq.push(b);
        ddq.push(c);
    }
    let caps = velocity_caps(coef, nq, settings);
    SecondOrderProblem {
        robot: model.name().to_string(),
        coordinates: model.coordinate_names().to_vec(),
        chambers: model
            .actuation()
            .map(|a| a.chambers().iter().map(|c| c.name.clone()).collect())
            .unwrap_or_default(),
        s: coef.s.clone(),
        a: rows(&coef.a, nc),
        b: rows(&coef.b, nc),
        c: rows(&coef.c, nc),
        d: rows(&coef.d, nc),
        b_linearized: rows(&bl, nc),
        c_linearized: rows(&cl, nc),
        p_lower: limits.lo.clone(),
        p_upper: limits.hi.clone(),
        x_cap: caps.iter().map(|&c| c.is_finite().then_some(c)).collect(),
        q,
        dq,
        ddq,
        sd: second.x.iter().map(|x| x.max(0.0).sqrt()).collect(),
        duration_s: second.duration(&coef.s),
    }
}
