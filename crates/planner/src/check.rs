//! The feasibility checker: given any joint trajectory (from the planner, resampled, or read
//! from a file), compute the chamber pressures by inverse dynamics (Eq. 1) and the allocation,
//! their rates, and report every violated bound with its time, joint or chamber, and amount.
//!
//! Pressures at sample `j`: `p_j = alloc(ID(q_j, qd_j, qdd_j))`. Velocities and accelerations are
//! the trajectory's own when it has them, else backward differences (`qd_0 = 0`, `qdd_0 = 0`).
//! Rates are backward differences `p_dot_j = (p_j - p_{j-1})/(t_j - t_{j-1})`, with
//! `p_{-1}` = [`JointTrajectory::p_initial`] (default `p_0`, so `p_dot_0 = 0`).
//! Bounds: joint limits, `p_min <= p <= p_max`, and the rate bound of [`RateLimit`]: for `lag`
//! the command `p + tau_p p_dot` within `[p_min, p_max]`, for `constant-box` `|p_dot| <= rate`.

use serde::{Deserialize, Serialize};
use softplan_model::{RobotModel, algorithms};

use crate::error::PlanError;
use crate::settings::RateLimit;
use crate::violation::{BoundKind, Margins, Violation};

/// Settings of [`check_trajectory`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CheckSettings {
    /// Rate bound to test.
    pub rate_limit: RateLimit,
    /// Tolerance on pressure and lag-command bounds [Pa].
    pub pressure_tol_pa: f64,
    /// Tolerance on the constant rate box [Pa/s].
    pub rate_tol_pa_s: f64,
    /// Tolerance on joint limits [rad].
    pub joint_tol_rad: f64,
}

impl Default for CheckSettings {
    fn default() -> Self {
        CheckSettings {
            rate_limit: RateLimit::Lag,
            pressure_tol_pa: 1.0,
            rate_tol_pa_s: 1.0,
            joint_tol_rad: 1e-9,
        }
    }
}

/// A joint trajectory to check: sample times and angles, optionally velocities and accelerations
/// (else backward differences), and the pressures before the first sample.
#[derive(Clone, Copy, Debug)]
pub struct JointTrajectory<'a> {
    /// Sample times, strictly increasing [s].
    pub t: &'a [f64],
    /// Joint angles per sample [rad].
    pub q: &'a [Vec<f64>],
    /// Joint velocities per sample [rad/s], if known.
    pub qd: Option<&'a [Vec<f64>]>,
    /// Joint accelerations per sample [rad/s^2], if known.
    pub qdd: Option<&'a [Vec<f64>]>,
    /// Pressures before the first sample, for its rate [Pa]; `None`: the first sample's own.
    pub p_initial: Option<&'a [f64]>,
}

/// The checker's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckReport {
    /// Number of samples checked.
    pub samples: usize,
    /// `true` when nothing is violated beyond the tolerances.
    pub feasible: bool,
    /// Every violated bound, in time order.
    pub violations: Vec<Violation>,
    /// The smallest slack of each bound family.
    pub margins: Margins,
    /// The computed pressures per sample [Pa].
    pub pressures: Vec<Vec<f64>>,
    /// The computed pressure rates per sample [Pa/s].
    pub p_dot: Vec<Vec<f64>>,
}

/// Check a joint trajectory against the robot's joint, pressure and pressure-rate limits.
pub fn check_trajectory(
    model: &dyn RobotModel,
    traj: &JointTrajectory<'_>,
    settings: &CheckSettings,
) -> Result<CheckReport, PlanError> {
    let nq = model.nq();
    let act = model.pressure_actuation()?;
    let nc = act.num_chambers();
    let ns = traj.t.len();
    let dim = |what: &str, got: usize, want: usize| {
        if got == want {
            Ok(())
        } else {
            Err(PlanError::task(what, got, &format!("needs {want} entries")))
        }
    };
    dim("q", traj.q.len(), ns)?;
    for (name, v) in [("qd", traj.qd), ("qdd", traj.qdd)] {
        if let Some(v) = v {
            dim(name, v.len(), ns)?;
            for row in v {
                dim(name, row.len(), nq)?;
            }
        }
    }
    for row in traj.q {
        dim("q", row.len(), nq)?;
    }
    if let Some(p) = traj.p_initial {
        dim("p_initial", p.len(), nc)?;
    }
    for w in traj.t.windows(2) {
        if w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) {
            return Err(PlanError::task(
                "t",
                w,
                "sample times must increase strictly",
            ));
        }
    }
    // Velocities and accelerations.
    let diff = |x: &[Vec<f64>]| -> Vec<Vec<f64>> {
        (0..ns)
            .map(|j| {
                if j == 0 {
                    vec![0.0; nq]
                } else {
                    let h = traj.t[j] - traj.t[j - 1];
                    (0..nq).map(|i| (x[j][i] - x[j - 1][i]) / h).collect()
                }
            })
            .collect()
    };
    let qd_owned;
    let qd = match traj.qd {
        Some(v) => v,
        None => {
            qd_owned = diff(traj.q);
            &qd_owned[..]
        }
    };
    let qdd_owned;
    let qdd = match traj.qdd {
        Some(v) => v,
        None => {
            qdd_owned = diff(qd);
            &qdd_owned[..]
        }
    };
    let mut data = model.create_data();
    let mut pressures = vec![vec![0.0; nc]; ns];
    for j in 0..ns {
        let p = algorithms::pressures(model, &mut data, &traj.q[j], &qd[j], &qdd[j])?;
        pressures[j].copy_from_slice(p.as_slice());
    }
    let p_dot: Vec<Vec<f64>> = (0..ns)
        .map(|j| {
            (0..nc)
                .map(|c| {
                    if j == 0 {
                        match traj.p_initial {
                            // The first sample's rate against the initial pressures, over the first
                            // spacing (or 1 s if there is only one sample).
                            Some(p0) => {
                                let h = if ns > 1 { traj.t[1] - traj.t[0] } else { 1.0 };
                                (pressures[0][c] - p0[c]) / h
                            }
                            None => 0.0,
                        }
                    } else {
                        (pressures[j][c] - pressures[j - 1][c]) / (traj.t[j] - traj.t[j - 1])
                    }
                })
                .collect()
        })
        .collect();

    let lim = model.limits();
    let names = model.coordinate_names();
    let chambers = act.chambers();
    let mut violations = Vec::new();
    let mut m = Margins::default();
    let mut push =
        |t: f64, sample, kind, index, name: &str, value: f64, bound: f64, slack: f64, tol: f64| {
            if slack < -tol {
                violations.push(Violation {
                    t,
                    sample,
                    kind,
                    index,
                    name: name.to_string(),
                    value,
                    bound,
                    amount: -slack,
                });
            }
        };
    for j in 0..ns {
        let t = traj.t[j];
        for i in 0..nq {
            let q = traj.q[j][i];
            let (lo, hi) = (q - lim.lower[i], lim.upper[i] - q);
            m.joint_rad = m.joint_rad.min(lo).min(hi);
            let tol = settings.joint_tol_rad;
            push(
                t,
                j,
                BoundKind::JointLower,
                i,
                &names[i],
                q,
                lim.lower[i],
                lo,
                tol,
            );
            push(
                t,
                j,
                BoundKind::JointUpper,
                i,
                &names[i],
                q,
                lim.upper[i],
                hi,
                tol,
            );
        }
        for (c, ch) in chambers.iter().enumerate() {
            let p = pressures[j][c];
            let pd = p_dot[j][c];
            let tol = settings.pressure_tol_pa;
            let (lo, hi) = (p - ch.p_min, ch.p_max - p);
            m.pressure_min_pa = m.pressure_min_pa.min(lo);
            m.pressure_max_pa = m.pressure_max_pa.min(hi);
            push(
                t,
                j,
                BoundKind::PressureMin,
                c,
                &ch.name,
                p,
                ch.p_min,
                lo,
                tol,
            );
            push(
                t,
                j,
                BoundKind::PressureMax,
                c,
                &ch.name,
                p,
                ch.p_max,
                hi,
                tol,
            );
            match settings.rate_limit {
                RateLimit::Lag => {
                    let u = p + ch.tau_p * pd;
                    let (lo, hi) = (u - ch.p_min, ch.p_max - u);
                    m.rate_lower = m.rate_lower.min(lo);
                    m.rate_upper = m.rate_upper.min(hi);
                    push(
                        t,
                        j,
                        BoundKind::CommandMin,
                        c,
                        &ch.name,
                        u,
                        ch.p_min,
                        lo,
                        tol,
                    );
                    push(
                        t,
                        j,
                        BoundKind::CommandMax,
                        c,
                        &ch.name,
                        u,
                        ch.p_max,
                        hi,
                        tol,
                    );
                }
                RateLimit::ConstantBox { rate_pa_s } => {
                    let r = rate_pa_s.unwrap_or((ch.p_max - ch.p_min) / ch.tau_p);
                    let (lo, hi) = (pd + r, r - pd);
                    m.rate_lower = m.rate_lower.min(lo);
                    m.rate_upper = m.rate_upper.min(hi);
                    let tol = settings.rate_tol_pa_s;
                    push(t, j, BoundKind::RateMin, c, &ch.name, pd, -r, lo, tol);
                    push(t, j, BoundKind::RateMax, c, &ch.name, pd, r, hi, tol);
                }
            }
        }
    }
    Ok(CheckReport {
        samples: ns,
        feasible: violations.is_empty(),
        violations,
        margins: m,
        pressures,
        p_dot,
    })
}
