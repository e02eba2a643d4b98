//! The feasibility checker: given any joint trajectory (from the planner, resampled, or read
//! from a file), compute the chamber pressures by inverse dynamics (Eq. 1) and the allocation,
//! their rates, and report every violated bound with its time, joint or chamber, and amount.
//!
//! Pressures at sample `j`: `p_j = alloc(ID(q_j, qd_j, qdd_j))`. Velocities and accelerations are
//! the trajectory's own when it has them, else backward differences (`qd_0 = 0`, `qdd_0 = 0`).
//! Rates are backward differences `p_dot_j = (p_j - p_{j-1})/(t_j - t_{j-1})`, with
//! `p_{-1}` = [`TrajectoryView::p_initial`] (default `p_0`, so `p_dot_0 = 0`).
//! Bounds: joint limits, `p_min <= p <= p_max`, and the rate bound of [`RateLimit`]: for `lag`
//! the command `p + tau_p p_dot` within `[p_min, p_max]`, for `constant-box` `|p_dot| <= rate`;
//! and the torque residual `tau - K_prs p` of every coordinate within
//! [`CheckSettings::torque_tol_nm`] plus [`CheckSettings::torque_tol_rel`] times the largest
//! `|tau|` of the sample (torque the chambers cannot make, which the allocation drops).
//!
//! Every non-finite value of a computed quantity (`q`, `qd`, `qdd`, `tau`, `p`, `p_dot`, the lag
//! command) is a [`BoundKind::NonFinite`] violation naming the quantity, sample and coordinate or
//! chamber; the margins of its families are then NaN, never `+inf`. A trajectory without samples
//! is refused with [`PlanError::EmptyTrajectory`].

use serde::{Deserialize, Serialize};
use softplan_model::{Chamber, RobotModel, algorithms};

use crate::error::PlanError;
use crate::settings::RateLimit;
use crate::violation::{BoundKind, Margins, Quantity, Violation, nan_min};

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
    /// Absolute tolerance on the torque residual `|tau - K_prs p|` of each coordinate [N m].
    pub torque_tol_nm: f64,
    /// Relative tolerance on the torque residual, times the sample's largest `|tau_i|`.
    pub torque_tol_rel: f64,
}

impl Default for CheckSettings {
    fn default() -> Self {
        CheckSettings {
            rate_limit: RateLimit::Lag,
            pressure_tol_pa: 1.0,
            rate_tol_pa_s: 1.0,
            joint_tol_rad: 1e-9,
            torque_tol_nm: 1e-6,
            torque_tol_rel: 1e-9,
        }
    }
}

impl CheckSettings {
    /// The tolerance on the torque residual of a sample whose torques are `tau`:
    /// `torque_tol_nm + torque_tol_rel max_i |tau_i|` [N m].
    pub fn torque_tolerance(&self, tau: &[f64]) -> f64 {
        let scale = tau.iter().fold(0.0_f64, |a, t| a.max(t.abs()));
        self.torque_tol_nm + self.torque_tol_rel * scale
    }
}

/// The allocation at one state: pressures `p = alloc(ID(q, qd, qdd))` \[Pa\], the torque
/// `tau = ID(q, qd, qdd)` \[N m\] and the residual `tau - K_prs p` \[N m\] (the torque no
/// chamber makes, which the allocation drops).
pub(crate) struct Allocation {
    pub(crate) p: Vec<f64>,
    pub(crate) tau: Vec<f64>,
    pub(crate) residual: Vec<f64>,
}

/// [`Allocation`] at `(q, qd, qdd)`.
pub(crate) fn allocation_residual(
    model: &dyn RobotModel,
    data: &mut softplan_model::Data,
    k_prs: &nalgebra::DMatrix<f64>,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<Allocation, PlanError> {
    let p = algorithms::pressures(model, data, q, qd, qdd)?
        .as_slice()
        .to_vec();
    let tau = data.tau.as_slice().to_vec();
    let r: Vec<f64> = (0..tau.len())
        .map(|i| tau[i] - (0..p.len()).map(|c| k_prs[(i, c)] * p[c]).sum::<f64>())
        .collect();
    Ok(Allocation {
        p,
        tau,
        residual: r,
    })
}

/// The worst torque residual of the static state `q` (at rest, no acceleration) beyond the
/// checker's default tolerance: `Some((coordinate, residual [N m]))`, `None` when every
/// coordinate's static torque is made by the chambers.
pub(crate) fn static_residual(
    model: &dyn RobotModel,
    data: &mut softplan_model::Data,
    q: &[f64],
) -> Result<Option<(usize, f64)>, PlanError> {
    let act = model.pressure_actuation()?;
    let z = vec![0.0; q.len()];
    let a = allocation_residual(model, data, act.pressure_to_torque(), q, &z, &z)?;
    let tol = CheckSettings::default().torque_tolerance(&a.tau);
    Ok(a.residual
        .iter()
        .enumerate()
        .filter(|(_, x)| x.is_nan() || x.abs() > tol)
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
        .map(|(i, &x)| (i, x)))
}

/// The checker's borrowed view of a joint trajectory: sample times and angles, optionally velocities and accelerations
/// (else backward differences), and the pressures before the first sample.
#[derive(Clone, Copy, Debug)]
pub struct TrajectoryView<'a> {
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
    traj: &TrajectoryView<'_>,
    settings: &CheckSettings,
) -> Result<CheckReport, PlanError> {
    let act = model.pressure_actuation()?;
    check_shapes(traj, model.nq(), act.num_chambers())?;
    let ns = traj.t.len();
    if ns == 0 {
        return Err(PlanError::EmptyTrajectory);
    }
    // Velocities and accelerations: the trajectory's own, else backward differences.
    let qd_owned;
    let qd = match traj.qd {
        Some(v) => v,
        None => {
            qd_owned = backward_differences(traj.t, traj.q);
            &qd_owned[..]
        }
    };
    let qdd_owned;
    let qdd = match traj.qdd {
        Some(v) => v,
        None => {
            qdd_owned = backward_differences(traj.t, qd);
            &qdd_owned[..]
        }
    };
    // Pressures by inverse dynamics and the allocation, then their rates.
    let mut data = model.create_data();
    let mut pressures = Vec::with_capacity(ns);
    let mut torques = Vec::with_capacity(ns);
    let mut residuals = Vec::with_capacity(ns);
    let k_prs = act.pressure_to_torque();
    for j in 0..ns {
        let a = allocation_residual(model, &mut data, k_prs, &traj.q[j], &qd[j], &qdd[j])?;
        pressures.push(a.p);
        torques.push(a.tau);
        residuals.push(a.residual);
    }
    let p_dot = pressure_rates(traj, &pressures);

    // Every bound at every sample.
    let lim = model.limits();
    let names = model.coordinate_names();
    let mut bounds = Bounds::default();
    for j in 0..ns {
        bounds.at(traj.t[j], j);
        for (quantity, row) in [
            (Quantity::Q, &traj.q[j]),
            (Quantity::Qd, &qd[j]),
            (Quantity::Qdd, &qdd[j]),
            (Quantity::Torque, &torques[j]),
        ] {
            for (i, &v) in row.iter().enumerate() {
                bounds.finite(quantity, i, &names[i], v);
            }
        }
        let ttol = settings.torque_tolerance(&torques[j]);
        bounds.torque_residuals(&residuals[j], names, ttol);
        bounds.joint_limits(
            &traj.q[j],
            &lim.lower,
            &lim.upper,
            names,
            settings.joint_tol_rad,
        );
        for (c, ch) in act.chambers().iter().enumerate() {
            bounds.chamber(c, ch, pressures[j][c], p_dot[j][c], settings);
        }
    }
    let Bounds {
        violations,
        margins: m,
        ..
    } = bounds;
    Ok(CheckReport {
        samples: ns,
        feasible: violations.is_empty(),
        violations,
        margins: m,
        pressures,
        p_dot,
    })
}

/// The sizes of every field of `traj` against the robot's, and strictly increasing times.
fn check_shapes(traj: &TrajectoryView<'_>, nq: usize, nc: usize) -> Result<(), PlanError> {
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
    if let Some(t) = traj.t.iter().find(|t| !t.is_finite()) {
        return Err(PlanError::task("t", t, "sample times must be finite"));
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
    Ok(())
}

/// Backward differences of `x` over the times `t` (zero at the first sample).
fn backward_differences(t: &[f64], x: &[Vec<f64>]) -> Vec<Vec<f64>> {
    (0..t.len())
        .map(|j| {
            if j == 0 {
                vec![0.0; x[0].len()]
            } else {
                let h = t[j] - t[j - 1];
                x[j].iter()
                    .zip(&x[j - 1])
                    .map(|(a, b)| (a - b) / h)
                    .collect()
            }
        })
        .collect()
}

/// Backward differences of the pressures; the first sample's rate is taken against
/// [`TrajectoryView::p_initial`] over the first spacing (or 1 s if there is only one sample),
/// or zero without it.
fn pressure_rates(traj: &TrajectoryView<'_>, pressures: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let ns = pressures.len();
    (0..ns)
        .map(|j| {
            (0..pressures[j].len())
                .map(|c| {
                    if j == 0 {
                        match traj.p_initial {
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
        .collect()
}

/// The violations found so far, the margins, and the sample being tested.
#[derive(Default)]
struct Bounds {
    violations: Vec<Violation>,
    margins: Margins,
    t: f64,
    sample: usize,
}

impl Bounds {
    /// Torque the chambers cannot make: every finite residual of the allocation beyond `ttol`
    /// [N m].
    fn torque_residuals(&mut self, residuals: &[f64], names: &[String], ttol: f64) {
        for (i, &r) in residuals.iter().enumerate() {
            if r.is_finite() && r.abs() > ttol {
                self.violations.push(Violation {
                    t: self.t,
                    sample: self.sample,
                    kind: BoundKind::TorqueResidual,
                    index: i,
                    name: names[i].clone(),
                    value: r,
                    bound: ttol,
                    amount: r.abs() - ttol,
                });
            }
        }
    }

    /// The joint limits `lower <= q <= upper` within `tol` [rad].
    fn joint_limits(
        &mut self,
        q: &[f64],
        lower: &[f64],
        upper: &[f64],
        names: &[String],
        tol: f64,
    ) {
        for (i, &q) in q.iter().enumerate() {
            let name = &names[i];
            let lo = self.lower(BoundKind::JointLower, i, name, q, lower[i], tol);
            let hi = self.upper(BoundKind::JointUpper, i, name, q, upper[i], tol);
            self.margins.joint_rad = nan_min(nan_min(self.margins.joint_rad, lo), hi);
        }
    }

    /// Chamber `c` at pressure `p` [Pa] and rate `pd` [Pa/s]: both finite, the pressure limits,
    /// and the rate bound of the settings (the lag command `p + tau_p p_dot` within the limits,
    /// or `|p_dot|` within the constant box).
    fn chamber(&mut self, c: usize, ch: &Chamber, p: f64, pd: f64, settings: &CheckSettings) {
        let name = &ch.name;
        self.finite(Quantity::Pressure, c, name, p);
        self.finite(Quantity::PressureRate, c, name, pd);
        let tol = settings.pressure_tol_pa;
        let lo = self.lower(BoundKind::PressureMin, c, name, p, ch.p_min, tol);
        let hi = self.upper(BoundKind::PressureMax, c, name, p, ch.p_max, tol);
        self.margins.pressure_min_pa = nan_min(self.margins.pressure_min_pa, lo);
        self.margins.pressure_max_pa = nan_min(self.margins.pressure_max_pa, hi);
        let (lo, hi) = match settings.rate_limit {
            RateLimit::Lag => {
                let u = ch.lag_command_at_rate(p, pd);
                if p.is_finite() && pd.is_finite() {
                    self.finite(Quantity::Command, c, name, u);
                }
                (
                    self.lower(BoundKind::CommandMin, c, name, u, ch.p_min, tol),
                    self.upper(BoundKind::CommandMax, c, name, u, ch.p_max, tol),
                )
            }
            RateLimit::ConstantBox { rate_pa_s } => {
                let r = rate_pa_s.unwrap_or(ch.default_box_rate());
                let tol = settings.rate_tol_pa_s;
                (
                    self.lower(BoundKind::RateMin, c, name, pd, -r, tol),
                    self.upper(BoundKind::RateMax, c, name, pd, r, tol),
                )
            }
        };
        self.margins.rate_lower = nan_min(self.margins.rate_lower, lo);
        self.margins.rate_upper = nan_min(self.margins.rate_upper, hi);
    }

    /// Test the bounds of sample `sample` at time `t` next.
    fn at(&mut self, t: f64, sample: usize) {
        self.t = t;
        self.sample = sample;
    }

    /// Record a [`BoundKind::NonFinite`] violation when `value` is NaN or infinite.
    fn finite(&mut self, quantity: Quantity, index: usize, name: &str, value: f64) {
        if !value.is_finite() {
            self.violations.push(Violation {
                t: self.t,
                sample: self.sample,
                kind: BoundKind::NonFinite(quantity),
                index,
                name: name.to_string(),
                value,
                bound: f64::NAN,
                amount: f64::NAN,
            });
        }
    }

    /// `value >= bound` within `tol`; returns the slack `value - bound`.
    fn lower(
        &mut self,
        kind: BoundKind,
        index: usize,
        name: &str,
        value: f64,
        bound: f64,
        tol: f64,
    ) -> f64 {
        let slack = value - bound;
        self.record(kind, index, name, value, bound, slack, tol);
        slack
    }

    /// `value <= bound` within `tol`; returns the slack `bound - value`.
    fn upper(
        &mut self,
        kind: BoundKind,
        index: usize,
        name: &str,
        value: f64,
        bound: f64,
        tol: f64,
    ) -> f64 {
        let slack = bound - value;
        self.record(kind, index, name, value, bound, slack, tol);
        slack
    }

    #[allow(clippy::too_many_arguments)]
    fn record(
        &mut self,
        kind: BoundKind,
        index: usize,
        name: &str,
        value: f64,
        bound: f64,
        slack: f64,
        tol: f64,
    ) {
        if slack < -tol {
            self.violations.push(Violation {
                t: self.t,
                sample: self.sample,
                kind,
                index,
                name: name.to_string(),
                value,
                bound,
                amount: -slack,
            });
        }
    }
}
