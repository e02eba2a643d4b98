//! Planner settings: the horizon, the cost weights of Eq. 2, the constraint options, the stopping
//! rules of Algorithm 1 and the optimizer backend. Plain data with `Default`, serde and
//! [`PlannerSettings::validate`]; the paper's experiments are named presets in [`crate::task`].
//!
//! Units: SI (m, s, rad), pressures in Pa, pressure rates in Pa/s.

use serde::{Deserialize, Serialize};
use softplan_optim::SolverSettings;

use crate::error::PlanError;

/// How knot velocities and accelerations follow from the design variables (see `docs/planner.md`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// The design variables are the control points `P_k` of a uniform cubic B-spline with knot
    /// spacing `dt`; knot `k` is the spline at the breakpoint between `P_{k-1}` and its
    /// neighbours: `q_k = (P_k + 4 P_{k-1} + P_{k-2})/6`, `qd_k = (P_k - P_{k-2})/(2 dt)`,
    /// `qdd_k = (P_k - 2 P_{k-1} + P_{k-2})/dt^2`. The trajectory is C2 (continuous
    /// pressures) and the knot values are exact, so resampling it (constant jerk between knots)
    /// reproduces the planned motion exactly.
    #[default]
    Bspline,
    /// The paper's differencing (its Algorithm 2): the design variables are the knot angles,
    /// `qd_k = (q_k - q_{k-1})/dt`, `qdd_k = (q_k - 2 q_{k-1} + q_{k-2})/dt^2`. The knots are
    /// not exactly consistent with any C2 motion, so the resampled trajectory can exceed the
    /// limits slightly between knots (the checker shows by how much).
    BackwardDifference,
}

/// Size limit: the largest entry of the weights `Q`, `R`, `H` (beyond it the horizon cost of a
/// metre-scale error overflows the solver's arithmetic).
pub const MAX_WEIGHT: f64 = 1e12;

/// The bound on the pressure rate `p_dot`, per chamber.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind", deny_unknown_fields)]
pub enum RateLimit {
    /// The bound the chambers' first-order lag implies (model-spec §3.4):
    /// `(p_min - p)/tau_p <= p_dot <= (p_max - p)/tau_p`, i.e. the lag-compensating command
    /// `p + tau_p p_dot` stays within `[p_min, p_max]`.
    #[default]
    Lag,
    /// The paper's constant box `|p_dot| <= rate` for every chamber; without `rate_pa_s`, each
    /// chamber's envelope `(p_max - p_min)/tau_p`.
    ConstantBox {
        /// The bound [Pa/s]; `None` for each chamber's `(p_max - p_min)/tau_p`.
        #[serde(default)]
        rate_pa_s: Option<f64>,
    },
}

/// The weights of Eq. 2 (diagonals of Q, R, H).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Weights {
    /// `diag(Q)`: tip distance to the target [1/m^2]; in a file, three values or one for all
    /// axes (`tip = 5.0`; files written before the rename say `q`, which still reads).
    #[serde(alias = "q", deserialize_with = "broadcast::axes")]
    pub tip: [f64; 3],
    /// `diag(R)`: joint-space smoothness, one per coordinate or a single value for all [1/rad^2];
    /// in a file, a list or a number (`r = 10.0`).
    #[serde(deserialize_with = "broadcast::list")]
    pub r: Vec<f64>,
    /// `diag(H)`: Cartesian smoothness of the tip [1/m^2]; three values or one for all axes.
    #[serde(deserialize_with = "broadcast::axes")]
    pub h: [f64; 3],
}

impl Default for Weights {
    /// The paper's weights: `Q = diag(5,5,5)`, `R = diag(10,...,10)` (one value for every
    /// coordinate of whatever robot), `H = diag(5,5,5)`.
    fn default() -> Self {
        Weights {
            tip: [5.0; 3],
            r: vec![10.0],
            h: [5.0; 3],
        }
    }
}

/// Settings written as one number for every entry, or as the full list.
mod broadcast {
    use serde::{Deserialize, Deserializer};

    #[derive(Deserialize)]
    #[serde(untagged)]
    enum OneOrMany {
        One(f64),
        Many(Vec<f64>),
    }

    /// A list, or one number (a list of one entry, broadcast by the user of the field).
    pub(super) fn list<'de, D: Deserializer<'de>>(de: D) -> Result<Vec<f64>, D::Error> {
        Ok(match OneOrMany::deserialize(de)? {
            OneOrMany::One(x) => vec![x],
            OneOrMany::Many(v) => v,
        })
    }

    /// Three values (x, y, z), or one number for all three.
    pub(super) fn axes<'de, D: Deserializer<'de>>(de: D) -> Result<[f64; 3], D::Error> {
        match OneOrMany::deserialize(de)? {
            OneOrMany::One(x) => Ok([x; 3]),
            OneOrMany::Many(v) => <[f64; 3]>::try_from(v.as_slice()).map_err(|_| {
                serde::de::Error::custom(format!(
                    "expected one number or 3 (x, y, z), got {} entries",
                    v.len()
                ))
            }),
        }
    }
}

impl Weights {
    /// `diag(R)` expanded to `nq` entries.
    pub fn r_diag(&self, nq: usize) -> Vec<f64> {
        if self.r.len() == 1 {
            vec![self.r[0]; nq]
        } else {
            self.r.clone()
        }
    }
}

/// Everything that configures [`crate::Planner`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerSettings {
    /// Optimization horizon `T` [s] (the paper: 0.3 s).
    pub horizon_s: f64,
    /// Knot spacing `dt` [s] (the paper: 0.1 s). `T/dt` must be a whole number of knots.
    pub dt_s: f64,
    /// Cost weights.
    pub weights: Weights,
    /// Knot scheme (how velocities and accelerations follow from the design variables).
    pub scheme: Scheme,
    /// Pressure-rate bound.
    pub rate_limit: RateLimit,
    /// Pressure samples per knot interval for the rate bound (B-spline scheme only): the rate
    /// rows are imposed on the exact spline at `dt/substeps` spacing as well as across each knot
    /// interval, so the continuous trajectory (resampled at a controller rate) keeps the bound.
    /// 1 imposes it at the knots only (the backward scheme requires 1).
    pub substeps: usize,
    /// Safety margin kept from every bound, as a fraction: of each chamber's range
    /// `p_max - p_min` for the pressure box and the lag bound, of the rate for the constant box.
    /// It absorbs the difference between the sub-sampled rate rows and the controller-rate
    /// check (the checker tests the true limits). Default 0.01 (3.1 kPa on 310 kPa).
    pub pressure_margin: f64,
    /// Algorithm 1 stops with `reached` when the predicted tip is within this distance of the
    /// final goal [m]. Default 0.01 m (the paper gives no value).
    pub epsilon_m: f64,
    /// Stop with `step-limit` after this many receding-horizon steps.
    pub max_steps: usize,
    /// Stop with `step-limit` when the planned duration reaches this [s].
    pub max_duration_s: f64,
    /// Stop with `stalled` when the remaining distance has not shrunk by `stall_tolerance_m`
    /// within this many steps.
    pub stall_window: usize,
    /// Progress that counts against a stall [m].
    pub stall_tolerance_m: f64,
    /// Registry name of the optimizer backend (`softplan solvers` lists them).
    pub solver: String,
    /// Settings of every backend (each reads its own part).
    pub solver_settings: SolverSettings,
    /// A horizon solution is accepted (whatever the backend's status) when its worst constraint
    /// violation, in the scaled units of the constraint rows (fractions of the pressure range),
    /// is at most this. Keep it well below `pressure_margin` so accepted plans stay inside the
    /// true limits. Default 1e-4 (31 Pa on a 310 kPa range).
    pub accept_violation: f64,
    /// Give the optimizer one row `max(upper, lower)` per two-sided bound instead of two rows
    /// (half the rows; the kink lies mid-range, far from where the bound is active). `None`:
    /// merge for derivative-free backends (COBYLA's cost grows with the number of rows), keep
    /// two smooth rows for gradient-based ones.
    pub merge_two_sided: Option<bool>,
    /// Warm start each solve from the shifted previous solution (with multipliers and Hessian
    /// for backends that use them); otherwise from the held current configuration.
    pub warm_start: bool,
}

/// The default backend: `sqp` when it is built into this `softplan-optim`, else `cobyla`.
pub fn default_solver() -> String {
    match softplan_optim::backend_info("sqp") {
        Some(info) if info.built => "sqp".to_string(),
        _ => "cobyla".to_string(),
    }
}

/// Solver settings tuned for the horizon problem (design variables in rad, changes of a few
/// hundredths of a radian per knot; constraints scaled to fractions of the pressure range).
pub fn default_solver_settings() -> SolverSettings {
    let mut s = SolverSettings::default();
    s.cobyla.rho_begin = 0.01;
    s.cobyla.rho_end = 3e-4;
    s.cobyla.max_evaluations = 1500;
    s.cobyla.constraint_tol = 1e-5;
    s.sqp.hessian = softplan_optim::HessianMode::GaussNewton;
    // Relative to max(1, |grad f|): a receding-horizon step needs no tighter optimality (1e-6
    // took 40 % longer for the same plan, to the step).
    s.sqp.stationarity_tol = 1e-4;
    s.sqp.complementarity_tol = 1e-4;
    s.sqp.step_tol = 1e-9;
    s
}

/// Size limit: knots per horizon (`horizon_s / dt_s`); the horizon's caches grow with its
/// square.
pub const MAX_KNOTS: usize = 100;
/// Size limit: the knot spacing `dt_s` [s].
pub const MAX_DT_S: f64 = 10.0;
/// Size limit: the planned duration `max_duration_s` [s] (one hour).
pub const MAX_DURATION_S: f64 = 3600.0;
/// Largest goal tolerance `epsilon_m` [m].
pub const MAX_EPSILON_M: f64 = 0.1;
/// Size limit: receding-horizon steps `max_steps`.
pub const MAX_STEPS: usize = 1_000_000;

impl Default for PlannerSettings {
    fn default() -> Self {
        PlannerSettings {
            horizon_s: 0.3,
            dt_s: 0.1,
            weights: Weights::default(),
            scheme: Scheme::default(),
            rate_limit: RateLimit::default(),
            substeps: 4,
            pressure_margin: 0.01,
            epsilon_m: 0.01,
            max_steps: 2000,
            max_duration_s: 120.0,
            stall_window: 30,
            stall_tolerance_m: 1e-3,
            solver: default_solver(),
            solver_settings: default_solver_settings(),
            accept_violation: 1e-4,
            merge_two_sided: None,
            warm_start: true,
        }
    }
}

impl PlannerSettings {
    /// Whether the horizon merges the two sides of each bound into one row: as
    /// `merge_two_sided` says, else when the backend is derivative free (the planner decides and
    /// passes it down to the horizon).
    pub fn merged_rows(&self) -> bool {
        self.merge_two_sided.unwrap_or_else(|| {
            softplan_optim::backend_info(&self.solver).is_some_and(|b| !b.uses_derivatives)
        })
    }

    /// Number of knots in the horizon, `round(T/dt)`.
    pub fn knots(&self) -> usize {
        (self.horizon_s / self.dt_s).round() as usize
    }

    /// What one horizon of this planner is built from: `knots()` knots of `dt_s`, the scheme,
    /// sub-steps, rate bound and margin as set, the planner's row layout
    /// ([`RowLayout::Knots`]), and the row merging of [`Self::merged_rows`].
    pub fn horizon(&self) -> HorizonSettings {
        HorizonSettings {
            knots: self.knots(),
            dt_s: self.dt_s,
            scheme: self.scheme,
            substeps: self.substeps,
            rate_limit: self.rate_limit,
            rows: RowLayout::Knots,
            pressure_margin: self.pressure_margin,
            merge_two_sided: self.merged_rows(),
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self, nq: usize) -> Result<(), PlanError> {
        self.validate_horizon()?;
        self.validate_weights(nq)?;
        self.validate_rows()?;
        self.validate_stopping()?;
        self.validate_solver()
    }

    /// The knot spacing and the horizon: positive, within the size limits, a whole number of
    /// knots.
    fn validate_horizon(&self) -> Result<(), PlanError> {
        let pos = positive;
        pos("dt_s", self.dt_s)?;
        pos("horizon_s", self.horizon_s)?;
        if self.dt_s > MAX_DT_S {
            return Err(PlanError::setting(
                "dt_s",
                self.dt_s,
                &format!("must be at most {MAX_DT_S} s (the size limit)"),
            ));
        }
        let n = self.horizon_s / self.dt_s;
        if n.round() > MAX_KNOTS as f64 {
            return Err(PlanError::setting(
                "horizon_s",
                self.horizon_s,
                &format!(
                    "gives {n:e} knots of dt_s = {} s; at most {MAX_KNOTS} knots per horizon (the size limit)",
                    self.dt_s
                ),
            ));
        }
        if n.round() < 1.0 || (n - n.round()).abs() > 1e-6 {
            return Err(PlanError::setting(
                "horizon_s",
                self.horizon_s,
                "must be a whole (>= 1) multiple of dt_s",
            ));
        }
        Ok(())
    }

    /// The weights: finite, non-negative, within the size limit, `r` one or one per
    /// coordinate, some tip weight positive.
    fn validate_weights(&self, nq: usize) -> Result<(), PlanError> {
        let w = &self.weights;
        for (name, v) in [
            ("weights.tip", &w.tip[..]),
            ("weights.h", &w.h[..]),
            ("weights.r", &w.r[..]),
        ] {
            if v.iter().any(|x| !x.is_finite() || *x < 0.0) {
                return Err(PlanError::setting(name, v, "must be finite and >= 0"));
            }
            if v.iter().any(|x| *x > MAX_WEIGHT) {
                return Err(PlanError::setting(
                    name,
                    v,
                    &format!(
                        "must be at most {MAX_WEIGHT:e} (the size limit: the cost would overflow)"
                    ),
                ));
            }
        }
        if w.r.len() != 1 && w.r.len() != nq {
            return Err(PlanError::setting(
                "weights.r",
                &w.r,
                &format!(
                    "has {} entries, but the robot has {nq} coordinates: the task was written for another robot; give one value, or {nq} (one per coordinate of this robot)",
                    w.r.len()
                ),
            ));
        }
        if w.r.iter().any(|x| !x.is_finite() || *x < 0.0) {
            return Err(PlanError::setting(
                "weights.r",
                &w.r,
                "must be finite and >= 0",
            ));
        }
        if w.tip.iter().all(|&x| x == 0.0) {
            return Err(PlanError::setting(
                "weights.tip",
                w.tip,
                "at least one entry must be > 0 (nothing would drive the tip to the goal)",
            ));
        }
        Ok(())
    }

    /// What shapes the constraint rows: the rate bound, the samples per interval and the
    /// scheme, the pressure margin.
    fn validate_rows(&self) -> Result<(), PlanError> {
        check_sampling(
            self.scheme,
            self.substeps,
            &self.rate_limit,
            self.pressure_margin,
        )
    }

    /// The stopping rules of Algorithm 1: goal tolerance, accepted violation, duration and
    /// step limits, stall window and tolerance.
    fn validate_stopping(&self) -> Result<(), PlanError> {
        let pos = positive;
        pos("epsilon_m", self.epsilon_m)?;
        if self.epsilon_m > MAX_EPSILON_M {
            return Err(PlanError::setting(
                "epsilon_m",
                self.epsilon_m,
                &format!(
                    "must be at most {MAX_EPSILON_M} m (a larger goal tolerance would call a plan reached far from its goal)"
                ),
            ));
        }
        if !(self.accept_violation.is_finite() && self.accept_violation >= 0.0) {
            return Err(PlanError::setting(
                "accept_violation",
                self.accept_violation,
                "must be finite and >= 0",
            ));
        }
        pos("max_duration_s", self.max_duration_s)?;
        if self.max_duration_s > MAX_DURATION_S {
            return Err(PlanError::setting(
                "max_duration_s",
                self.max_duration_s,
                &format!("must be at most {MAX_DURATION_S} s (the size limit)"),
            ));
        }
        if self.max_steps == 0 {
            return Err(PlanError::setting("max_steps", 0, "must be >= 1"));
        }
        if self.max_steps > MAX_STEPS {
            return Err(PlanError::setting(
                "max_steps",
                self.max_steps,
                &format!("must be at most {MAX_STEPS} (the size limit)"),
            ));
        }
        if self.stall_window == 0 {
            return Err(PlanError::setting("stall_window", 0, "must be >= 1"));
        }
        if !(self.stall_tolerance_m.is_finite() && self.stall_tolerance_m >= 0.0) {
            return Err(PlanError::setting(
                "stall_tolerance_m",
                self.stall_tolerance_m,
                "must be finite and >= 0",
            ));
        }
        Ok(())
    }

    /// The backend: known to the registry, built, and its settings valid.
    fn validate_solver(&self) -> Result<(), PlanError> {
        match softplan_optim::backend_info(&self.solver) {
            None => {
                return Err(PlanError::Optim(
                    softplan_optim::OptimError::UnknownBackend {
                        name: self.solver.clone(),
                        known: softplan_optim::backend_names()
                            .iter()
                            .map(|s| s.to_string())
                            .collect(),
                    },
                ));
            }
            Some(info) if !info.built => {
                return Err(PlanError::Optim(
                    softplan_optim::OptimError::BackendNotBuilt {
                        name: self.solver.clone(),
                        feature: info.feature.unwrap_or("?").to_string(),
                    },
                ));
            }
            Some(_) => {}
        }
        self.solver_settings.validate()?;
        Ok(())
    }
}

/// `v` finite and > 0, or the setting error naming `field`.
fn positive(field: &str, v: f64) -> Result<(), PlanError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(PlanError::setting(field, v, "must be finite and > 0"))
    }
}

/// The rate bound, sub-steps and margin of a horizon: the checks that [`PlannerSettings`] and
/// [`HorizonSettings`] share (the field names are the same in both).
fn check_sampling(
    scheme: Scheme,
    substeps: usize,
    rate_limit: &RateLimit,
    pressure_margin: f64,
) -> Result<(), PlanError> {
    if let RateLimit::ConstantBox { rate_pa_s: Some(r) } = *rate_limit
        && !(r.is_finite() && r > 0.0)
    {
        return Err(PlanError::setting(
            "rate_limit.rate_pa_s",
            r,
            "must be finite and > 0",
        ));
    }
    if substeps == 0 || substeps > 50 {
        return Err(PlanError::setting(
            "substeps",
            substeps,
            "must be in 1..=50",
        ));
    }
    if scheme == Scheme::BackwardDifference && substeps != 1 {
        return Err(PlanError::setting(
            "substeps",
            substeps,
            "the backward-difference scheme defines the motion only at the knots: use substeps = 1",
        ));
    }
    if !(0.0..0.5).contains(&pressure_margin) {
        return Err(PlanError::setting(
            "pressure_margin",
            pressure_margin,
            "must be in [0, 0.5)",
        ));
    }
    Ok(())
}

/// Which rows bound the pressures of a horizon (the rate rows' spacing and where the pressure
/// box is imposed).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RowLayout {
    /// The planner's: at every knot the pressure box and the rate bound across the knot interval
    /// (`dt`), and with `substeps > 1` the rate bound at every sample point of the interval
    /// from the polynomial through the interval's samples (`4 nc + 2 nc (substeps + 1)` rows per
    /// knot).
    #[default]
    Knots,
    /// The closed-loop replanner's: at every sample the pressure box and the rate bound as the
    /// backward difference over the sample spacing `dt / substeps` (`4 nc substeps` rows per
    /// knot).
    Samples,
}

/// What one horizon ([`crate::HorizonProblem`]) is built from: its size, knot scheme and rows.
/// The planner makes it from its settings ([`PlannerSettings::horizon`]), the closed-loop
/// replanner from its own; the cost terms are given beside it. Units: SI, margin as a fraction.
#[derive(Clone, Debug, PartialEq)]
pub struct HorizonSettings {
    /// Knots `N` (the design blocks); knot `k` lies `(k + 1) dt_s` after the horizon's start.
    pub knots: usize,
    /// Knot spacing `dt` \[s\].
    pub dt_s: f64,
    /// Knot scheme.
    pub scheme: Scheme,
    /// Pressure samples per knot interval (1 for the backward-difference scheme).
    pub substeps: usize,
    /// Pressure-rate bound.
    pub rate_limit: RateLimit,
    /// Which rows impose the pressure box and the rate bound.
    pub rows: RowLayout,
    /// Safety margin kept from every pressure bound, a fraction of each chamber's range (of the
    /// rate for the constant box).
    pub pressure_margin: f64,
    /// One row `max(upper, lower)` per two-sided bound instead of two rows.
    pub merge_two_sided: bool,
}

impl Default for HorizonSettings {
    /// The paper's horizon as the planner builds it with its default settings (3 knots of
    /// 0.1 s, B-spline, 4 sub-steps, the lag bound, 1 % margin), two rows per bound.
    fn default() -> Self {
        HorizonSettings {
            knots: 3,
            dt_s: 0.1,
            scheme: Scheme::Bspline,
            substeps: 4,
            rate_limit: RateLimit::Lag,
            rows: RowLayout::Knots,
            pressure_margin: 0.01,
            merge_two_sided: false,
        }
    }
}

impl HorizonSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), PlanError> {
        if self.knots == 0 || self.knots > MAX_KNOTS {
            return Err(PlanError::setting(
                "knots",
                self.knots,
                &format!("must be in 1..={MAX_KNOTS}"),
            ));
        }
        if !(self.dt_s.is_finite() && self.dt_s > 0.0 && self.dt_s <= MAX_DT_S) {
            return Err(PlanError::setting(
                "dt_s",
                self.dt_s,
                &format!("must be finite, > 0 and at most {MAX_DT_S} s"),
            ));
        }
        check_sampling(
            self.scheme,
            self.substeps,
            &self.rate_limit,
            self.pressure_margin,
        )
    }
}
