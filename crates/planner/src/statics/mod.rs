//! Statics: configurations that hold the tip at a point at rest within the actuation's limits.
//!
//! Plain inverse kinematics ([`softplan_model::inverse_kinematics`]) picks *one* configuration of
//! a redundant arm (6 angles for a 3-D point) without looking at the pressures that hold it, so a
//! point whose IK answer needs pressures outside the chambers' limits may still be held by another
//! configuration. [`static_ik`] searches for one: it solves
//!
//! ```text
//! minimize    |q - q_ref|^2                                   q in R^nq
//! subject to  tip(q) = target                                 (3 equations)
//!             p_min + m r <= alloc(ID(q, 0, 0)) <= p_max - m r (2 nc inequalities, r = p_max - p_min)
//!             q_min <= q <= q_max                             (variable bounds)
//! ```
//!
//! ([`StaticProblem`]) with the project's SQP (`softplan_optim`, backend `sqp`) and exact
//! derivatives: the tip Jacobian and `dp/dq = A dtau/dq` (`A` the allocation matrix, `dtau/dq`
//! from the model's dual-number inverse dynamics at `qd = qdd = 0`). Every answer is verified
//! independently by forward kinematics and [`algorithms::static_pressures`], whatever the
//! solver's status.

use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};
use softplan_model::{Data, IkSettings, RobotModel, algorithms, inverse_kinematics};
use softplan_optim::{
    Constraints, Cost, Domain, EvalError, Gradient, Jacobians, Problem, SolverSettings,
};

use crate::error::PlanError;

/// Settings of [`static_ik`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StaticIkSettings {
    /// Keep the static pressures this fraction of each chamber's range `p_max - p_min` inside
    /// its limits (the planner's `pressure_margin`; default 0.01).
    pub pressure_margin: f64,
    /// Largest accepted tip error `|target - tip(q)|` \[m\] (default 1e-6).
    pub tolerance_m: f64,
    /// Number of plain IK answers tried, from IK seeds `1..=ik_seeds` (default 8). Each is
    /// accepted unchanged when it already holds statically, and otherwise seeds the constrained
    /// search (as do `start` and `q = 0`).
    pub ik_seeds: usize,
    /// SQP iterations per constrained solve (default 200).
    pub max_iterations: usize,
}

impl Default for StaticIkSettings {
    fn default() -> Self {
        StaticIkSettings {
            pressure_margin: 0.01,
            tolerance_m: 1e-6,
            ik_seeds: 8,
            max_iterations: 200,
        }
    }
}

impl StaticIkSettings {
    /// Check every field (typed errors naming it).
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(0.0..0.5).contains(&self.pressure_margin) {
            return Err(PlanError::setting(
                "pressure_margin",
                self.pressure_margin,
                "must be in [0, 0.5)",
            ));
        }
        if !(self.tolerance_m.is_finite() && self.tolerance_m > 0.0) {
            return Err(PlanError::setting(
                "tolerance_m",
                self.tolerance_m,
                "must be finite and > 0",
            ));
        }
        if self.ik_seeds == 0 || self.ik_seeds > softplan_model::limits::MAX_IK_SEEDS {
            return Err(PlanError::setting(
                "ik_seeds",
                self.ik_seeds,
                &format!(
                    "must be in 1..={} (the size limit)",
                    softplan_model::limits::MAX_IK_SEEDS
                ),
            ));
        }
        if self.max_iterations > softplan_model::limits::MAX_IK_ITERATIONS {
            return Err(PlanError::setting(
                "max_iterations",
                self.max_iterations,
                &format!(
                    "must be at most {} (the size limit)",
                    softplan_model::limits::MAX_IK_ITERATIONS
                ),
            ));
        }
        if self.max_iterations == 0 {
            return Err(PlanError::setting(
                "max_iterations",
                self.max_iterations,
                "must be >= 1",
            ));
        }
        Ok(())
    }
}

/// Where a [`StaticSolution`] came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum StaticSource {
    /// The plain IK answer of this IK seed, unchanged (it already held statically).
    PlainIk {
        /// The IK seed (`IkSettings::seed`).
        seed: u64,
    },
    /// The constrained search, started from the plain IK answer of this IK seed.
    ConstrainedFromIk {
        /// The IK seed.
        seed: u64,
    },
    /// The constrained search, started from the caller's `start`.
    ConstrainedFromStart,
    /// The constrained search, started from `q = 0` (clamped into the limits).
    ConstrainedFromZero,
}

/// The static pressures of a configuration and their slack to the chamber limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StaticMargin {
    /// Static pressures `alloc(ID(q, 0, 0))` \[Pa\], one per chamber.
    pub pressures: Vec<f64>,
    /// Smallest slack `min_c min(p_c - p_min_c, p_max_c - p_c)` \[Pa\] (negative: outside).
    pub margin_pa: f64,
    /// Smallest slack as a fraction of the chamber's range,
    /// `min_c min(p_c - p_min_c, p_max_c - p_c) / (p_max_c - p_min_c)`.
    pub margin_fraction: f64,
}

impl StaticMargin {
    /// The static pressures of `q` ([`algorithms::static_pressures`]) and their margin. Fails with
    /// `NotPressureActuated` for a model without pressure actuation.
    pub fn of(model: &dyn RobotModel, data: &mut Data, q: &[f64]) -> Result<Self, PlanError> {
        let act = model.pressure_actuation()?;
        let p = algorithms::static_pressures(model, data, q)?
            .as_slice()
            .to_vec();
        let mut margin_pa = f64::INFINITY;
        let mut margin_fraction = f64::INFINITY;
        for (c, ch) in act.chambers().iter().enumerate() {
            let slack = (p[c] - ch.p_min).min(ch.p_max - p[c]);
            margin_pa = margin_pa.min(slack);
            margin_fraction = margin_fraction.min(slack / ch.range());
        }
        Ok(StaticMargin {
            pressures: p,
            margin_pa,
            margin_fraction,
        })
    }
}

/// A configuration that holds the tip at the target at rest within the limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StaticSolution {
    /// Joint angles \[rad\], within the joint limits.
    pub q: Vec<f64>,
    /// Tip error `|target - tip(q)|` \[m\].
    pub tip_residual_m: f64,
    /// Its static pressures and their margin to `[p_min, p_max]` (at least the requested
    /// `pressure_margin` of each range).
    pub margin: StaticMargin,
    /// How it was found.
    pub source: StaticSource,
}

/// Slack below the requested margin that still counts as inside it (a fraction of the range,
/// 1e-6: 0.3 Pa on 310 kPa), for the solver's feasibility tolerance.
const MARGIN_TOLERANCE: f64 = 1e-6;

/// A configuration at rest with the tip at `target`, its static pressures inside the chamber
/// limits moved inwards by `settings.pressure_margin` of each range, and within the joint limits.
///
/// Order of the search (deterministic): the plain IK answers of IK seeds `1..=ik_seeds` (each
/// from `start`, or `q = 0`, then the IK's own seeds), accepted unchanged when they hold; then
/// the constrained problem ([`StaticProblem`], minimizing `|q - q_ref|^2` with `q_ref` the solve's
/// own start) from each of those answers, from `start` and from `q = 0`. The first configuration
/// that verifies (tip within `tolerance_m`, margin at least `pressure_margin`, joint limits) is
/// returned.
///
/// Errors: [`PlanError::NoStaticConfiguration`] with the best tip residual and the best margin
/// found when none verifies; `NotPressureActuated` for a model without pressure actuation;
/// invalid settings or a non-finite target.
pub fn static_ik(
    model: &dyn RobotModel,
    target: [f64; 3],
    start: Option<&[f64]>,
    settings: &StaticIkSettings,
) -> Result<StaticSolution, PlanError> {
    settings.validate()?;
    model.pressure_actuation()?;
    if target.iter().any(|x| !x.is_finite()) {
        return Err(PlanError::task("target", target, "must be finite"));
    }
    let mut data = model.create_data();
    let mut best = Best::default();
    let mut seeds: Vec<(Vec<f64>, StaticSource)> = Vec::new();
    for seed in 1..=settings.ik_seeds as u64 {
        let ik = IkSettings {
            seed,
            ..IkSettings::default()
        };
        let sol = inverse_kinematics(model, &mut data, target, start, &ik)?;
        if let Some(s) = verify(
            model,
            &mut data,
            target,
            &sol.q,
            settings,
            StaticSource::PlainIk { seed },
            &mut best,
        )? {
            return Ok(s);
        }
        if !seeds.iter().any(|(q, _)| *q == sol.q) {
            seeds.push((sol.q, StaticSource::ConstrainedFromIk { seed }));
        }
    }
    let lim = model.limits();
    let clamp = |q: &[f64]| -> Vec<f64> {
        q.iter()
            .enumerate()
            .map(|(i, x)| x.clamp(lim.lower[i], lim.upper[i]))
            .collect()
    };
    if let Some(s) = start {
        seeds.push((clamp(s), StaticSource::ConstrainedFromStart));
    }
    seeds.push((
        clamp(&vec![0.0; model.nq()]),
        StaticSource::ConstrainedFromZero,
    ));

    let solver_settings = SolverSettings {
        sqp: softplan_optim::SqpSettings {
            max_iterations: settings.max_iterations,
            ..softplan_optim::SqpSettings::default()
        },
        ..SolverSettings::default()
    };
    let mut solver = softplan_optim::create("sqp", &solver_settings)?;
    for (q0, source) in seeds {
        let mut problem = StaticProblem::new(model, target, &q0, settings.pressure_margin)?;
        let report = solver.minimize(&mut problem, &q0)?;
        // Whatever the status: the answer counts only if it verifies.
        let q = clamp(&report.x);
        if let Some(s) = verify(model, &mut data, target, &q, settings, source, &mut best)? {
            return Ok(s);
        }
    }
    Err(PlanError::NoStaticConfiguration {
        position: target,
        residual_m: best.residual_m,
        margin_pa: best.margin_pa,
        margin_fraction: best.margin_fraction,
        required_fraction: settings.pressure_margin,
        unbalanced: best.unbalanced,
    })
}

/// The best residual and (among configurations that reach the target) the best margin seen.
struct Best {
    residual_m: f64,
    margin_pa: Option<f64>,
    margin_fraction: Option<f64>,
    unbalanced: Option<(String, f64)>,
}

impl Default for Best {
    fn default() -> Self {
        Best {
            residual_m: f64::INFINITY,
            margin_pa: None,
            margin_fraction: None,
            unbalanced: None,
        }
    }
}

/// Check `q` independently (forward kinematics, static pressures, joint limits, and the static
/// torque residual: a configuration whose static torque has a part no chamber makes is not
/// statically feasible); `Some` when it holds the target within the settings.
fn verify(
    model: &dyn RobotModel,
    data: &mut Data,
    target: [f64; 3],
    q: &[f64],
    settings: &StaticIkSettings,
    source: StaticSource,
    best: &mut Best,
) -> Result<Option<StaticSolution>, PlanError> {
    if q.iter().any(|x| !x.is_finite()) {
        return Ok(None);
    }
    let lim = model.limits();
    let within_joints = q
        .iter()
        .enumerate()
        .all(|(i, &x)| x >= lim.lower[i] && x <= lim.upper[i]);
    let tip = algorithms::forward_kinematics(model, data, q)?.position;
    let residual = ((0..3).map(|i| (target[i] - tip[i]).powi(2)).sum::<f64>()).sqrt();
    best.residual_m = best.residual_m.min(residual);
    if residual > settings.tolerance_m || !within_joints {
        return Ok(None);
    }
    // Torque along a direction no chamber drives (gravity or the spring on a passive joint) is
    // not held statically, whatever the pressures.
    if let Some((i, r)) = crate::check::static_residual(model, data, q)? {
        if best
            .unbalanced
            .as_ref()
            .is_none_or(|(_, b)| r.abs() < b.abs())
        {
            best.unbalanced = Some((model.coordinate_names()[i].clone(), r));
        }
        return Ok(None);
    }
    let margin = StaticMargin::of(model, data, q)?;
    if best
        .margin_fraction
        .is_none_or(|m| margin.margin_fraction > m)
    {
        best.margin_fraction = Some(margin.margin_fraction);
    }
    if best.margin_pa.is_none_or(|m| margin.margin_pa > m) {
        best.margin_pa = Some(margin.margin_pa);
    }
    if margin.margin_fraction < settings.pressure_margin - MARGIN_TOLERANCE {
        return Ok(None);
    }
    Ok(Some(StaticSolution {
        q: q.to_vec(),
        tip_residual_m: residual,
        margin,
        source,
    }))
}

/// The constrained static IK problem of [`static_ik`] as a `softplan-optim` problem.
///
/// Variables `q` (nq), bounds the joint limits; cost `|q - q_ref|^2`; equalities
/// `h = tip(q) - target` \[m\] (3 rows); inequalities `g <= 0`, rows `0..nc`:
/// `(p_c - (p_max_c - m r_c)) / r_c`, rows `nc..2 nc`: `((p_min_c + m r_c) - p_c) / r_c` (fractions
/// of each chamber's range `r_c`). Values and derivatives are cached per `x` (one model pass
/// each).
pub struct StaticProblem<'m> {
    model: &'m dyn RobotModel,
    data: Data,
    target: [f64; 3],
    q_ref: Vec<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    p_lo: Vec<f64>,
    p_hi: Vec<f64>,
    range: Vec<f64>,
    alloc: DMatrix<f64>,
    x: Vec<f64>,
    values_at_x: bool,
    derivatives_at_x: bool,
    tip: [f64; 3],
    p: Vec<f64>,
    /// Tip Jacobian, 3 x nq row-major.
    jtip: Vec<f64>,
    /// `dp/dq`, nc x nq row-major.
    dp: Vec<f64>,
}

impl<'m> StaticProblem<'m> {
    /// The problem for `target` \[m\], cost reference `q_ref` \[rad\] and margin `pressure_margin`
    /// (a fraction of each chamber's range).
    pub fn new(
        model: &'m dyn RobotModel,
        target: [f64; 3],
        q_ref: &[f64],
        pressure_margin: f64,
    ) -> Result<Self, PlanError> {
        let act = model.pressure_actuation()?;
        let nq = model.nq();
        if q_ref.len() != nq {
            return Err(PlanError::task(
                "q_ref",
                q_ref.len(),
                &format!("needs {nq} entries"),
            ));
        }
        let nc = act.num_chambers();
        let range: Vec<f64> = act.chambers().iter().map(|c| c.range()).collect();
        let (p_lo, p_hi) = act
            .chambers()
            .iter()
            .map(|c| c.band(pressure_margin))
            .unzip();
        let lim = model.limits();
        Ok(StaticProblem {
            model,
            data: model.create_data(),
            target,
            q_ref: q_ref.to_vec(),
            lower: lim.lower.clone(),
            upper: lim.upper.clone(),
            p_lo,
            p_hi,
            range,
            alloc: act.allocation_matrix().clone(),
            x: vec![f64::NAN; nq],
            values_at_x: false,
            derivatives_at_x: false,
            tip: [0.0; 3],
            p: vec![0.0; nc],
            jtip: vec![0.0; 3 * nq],
            dp: vec![0.0; nc * nq],
        })
    }

    fn nc(&self) -> usize {
        self.p.len()
    }

    fn at(&mut self, x: &[f64]) {
        if self.x != x {
            self.x.copy_from_slice(x);
            self.values_at_x = false;
            self.derivatives_at_x = false;
        }
    }

    fn ensure_values(&mut self, x: &[f64]) -> Result<(), EvalError> {
        self.at(x);
        if self.values_at_x {
            return Ok(());
        }
        let m = self.model;
        let tip =
            algorithms::forward_kinematics(m, &mut self.data, x).map_err(EvalError::from_source)?;
        self.tip = [tip.position[0], tip.position[1], tip.position[2]];
        let p =
            algorithms::static_pressures(m, &mut self.data, x).map_err(EvalError::from_source)?;
        self.p.copy_from_slice(p.as_slice());
        self.values_at_x = true;
        Ok(())
    }

    fn ensure_derivatives(&mut self, x: &[f64]) -> Result<(), EvalError> {
        self.at(x);
        if self.derivatives_at_x {
            return Ok(());
        }
        let m = self.model;
        let nq = x.len();
        let tip = algorithms::tip_jacobian(m, &mut self.data, x).map_err(EvalError::from_source)?;
        self.tip = [tip.position[0], tip.position[1], tip.position[2]];
        for r in 0..3 {
            for j in 0..nq {
                self.jtip[r * nq + j] = self.data.tip_jacobian[(r, j)];
            }
        }
        let zero = vec![0.0; nq];
        let p = algorithms::pressures_and_derivatives(m, &mut self.data, x, &zero, &zero)
            .map_err(EvalError::from_source)?;
        self.p.copy_from_slice(p.as_slice());
        let dp = &self.alloc * &self.data.dtau_dq;
        for c in 0..self.nc() {
            for j in 0..nq {
                self.dp[c * nq + j] = dp[(c, j)];
            }
        }
        self.values_at_x = true;
        self.derivatives_at_x = true;
        Ok(())
    }
}

impl Domain for StaticProblem<'_> {
    fn dim(&self) -> usize {
        self.q_ref.len()
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
    }
}

impl Cost for StaticProblem<'_> {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(x.iter()
            .zip(&self.q_ref)
            .map(|(a, b)| (a - b) * (a - b))
            .sum())
    }
}

impl Constraints for StaticProblem<'_> {
    fn num_ineq(&self) -> usize {
        2 * self.nc()
    }
    fn num_eq(&self) -> usize {
        3
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_values(x)?;
        let nc = self.nc();
        for c in 0..nc {
            g[c] = (self.p[c] - self.p_hi[c]) / self.range[c];
            g[nc + c] = (self.p_lo[c] - self.p[c]) / self.range[c];
        }
        Ok(())
    }
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_values(x)?;
        for (i, hi) in h.iter_mut().enumerate() {
            *hi = self.tip[i] - self.target[i];
        }
        Ok(())
    }
}

impl Gradient for StaticProblem<'_> {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        for (i, g) in grad.iter_mut().enumerate() {
            *g = 2.0 * (x[i] - self.q_ref[i]);
        }
        Ok(())
    }
}

impl Jacobians for StaticProblem<'_> {
    fn ineq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        let (nc, nq) = (self.nc(), x.len());
        for c in 0..nc {
            let s = 1.0 / self.range[c];
            for j in 0..nq {
                let d = self.dp[c * nq + j] * s;
                jac[c * nq + j] = d;
                jac[(nc + c) * nq + j] = -d;
            }
        }
        Ok(())
    }
    fn eq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        jac.copy_from_slice(&self.jtip);
        Ok(())
    }
}

impl Problem for StaticProblem<'_> {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
}

#[cfg(test)]
mod tests;
