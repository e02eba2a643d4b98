//! Settings: one flat, documented, serde-able struct per backend family, each with
//! `Default` and `validate()`. [`SolverSettings`] bundles them so a backend can be created
//! from a name and one settings value (e.g. read from a TOML file).
//!
//! Units: times in seconds; tolerances are absolute unless named `*_rel`. A time limit of
//! `None` means no limit.

use serde::{Deserialize, Serialize};

use crate::OptimError;

/// Finite-difference scheme used when a backend needs a derivative the problem does not
/// provide.
///
/// The step for variable `j` is `step * max(1, |x_j|)`; `step` defaults to `√ε ≈ 1.5e-8`
/// (forward) or `∛ε ≈ 6.1e-6` (central). Steps that would leave the box are taken on the
/// other side (one-sided), so the problem is never evaluated outside its bounds.
/// Cost: `n` extra evaluations per gradient (forward) or `2n` (central); constraint
/// Jacobians share those evaluations.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FiniteDifference {
    /// `(F(x + h e_j) - F(x)) / h`: `n` evaluations, error `O(h)`.
    #[default]
    Forward,
    /// `(F(x + h e_j) - F(x - h e_j)) / 2h`: `2n` evaluations, error `O(h²)`.
    Central,
}

impl FiniteDifference {
    /// The default relative step of this scheme.
    pub fn default_step(self) -> f64 {
        match self {
            FiniteDifference::Forward => f64::EPSILON.sqrt(),
            FiniteDifference::Central => f64::EPSILON.cbrt(),
        }
    }
}

/// Which Hessian the `sqp` backend puts in its QP subproblems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HessianMode {
    /// Damped (Powell) BFGS approximation of the Lagrangian Hessian; needs only first
    /// derivatives. Warm-startable through [`WarmStart::hessian`](crate::WarmStart::hessian).
    #[default]
    Bfgs,
    /// The problem's exact [`LagrangianHessian`](crate::LagrangianHessian), regularized to
    /// be positive definite on the QP.
    Exact,
    /// The problem's [`GaussNewtonHessian`](crate::GaussNewtonHessian) (constraint curvature
    /// ignored), plus a small diagonal regularization.
    GaussNewton,
}

/// Which QP solver the `sqp` backend uses for its regular subproblems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum QpSolver {
    /// The dense dual active-set solver ([`crate::qp::DenseQp`]), warm-started from the
    /// previous subproblem's active set (and, on the first one, from the rows with positive
    /// warm-start multipliers). Every row is in every QP (no screening). Inconsistent
    /// linearizations go to the elastic QP on clarabel; a QP it cannot solve (iteration
    /// limit, Hessian not numerically positive definite) is solved again by clarabel.
    #[default]
    ActiveSet,
    /// The interior-point solver clarabel, with the row screening of `qp_screening`.
    Clarabel,
}

fn check(
    backend: &'static str,
    field: &'static str,
    ok: bool,
    reason: &str,
) -> Result<(), OptimError> {
    if ok {
        Ok(())
    } else {
        Err(OptimError::InvalidSetting {
            backend,
            field,
            reason: reason.to_string(),
        })
    }
}

fn check_time(backend: &'static str, t: Option<f64>) -> Result<(), OptimError> {
    check(
        backend,
        "max_time_s",
        t.is_none_or(|t| t.is_finite() && t > 0.0),
        "must be a positive finite number of seconds, or None",
    )
}

fn check_nonneg(backend: &'static str, field: &'static str, v: f64) -> Result<(), OptimError> {
    check(
        backend,
        field,
        v.is_finite() && v >= 0.0,
        "must be finite and >= 0",
    )
}

fn check_pos(backend: &'static str, field: &'static str, v: f64) -> Result<(), OptimError> {
    check(
        backend,
        field,
        v.is_finite() && v > 0.0,
        "must be finite and > 0",
    )
}

fn check_fd_step(backend: &'static str, step: Option<f64>) -> Result<(), OptimError> {
    check(
        backend,
        "fd_step",
        step.is_none_or(|h| h.is_finite() && h > 0.0 && h < 1.0),
        "must be in (0, 1), or None for the scheme's default",
    )
}

/// Settings of the COBYLA backends (`cobyla` and `nlopt-cobyla`; both get the same numbers, so
/// they run the same algorithm with the same parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CobylaSettings {
    /// Maximum number of cost evaluations (COBYLA evaluates cost and constraints together).
    pub max_evaluations: usize,
    /// Wall-time limit in seconds (`None`: no limit).
    pub max_time_s: Option<f64>,
    /// Initial trust-region radius `ρ_beg` (in units of x): the size of the first simplex.
    pub rho_begin: f64,
    /// Final trust-region radius `ρ_end`: the solve converges when the radius has shrunk to
    /// this; roughly the accuracy in x.
    pub rho_end: f64,
    /// Stop when the cost changes by less than `ftol_rel · |f|` (0 disables).
    pub ftol_rel: f64,
    /// Stop when the cost changes by less than `ftol_abs` (0 disables).
    pub ftol_abs: f64,
    /// Worst constraint violation accepted at a converged point; above it the status is
    /// [`Status::Infeasible`](crate::Status::Infeasible).
    pub constraint_tol: f64,
}

impl Default for CobylaSettings {
    fn default() -> Self {
        Self {
            max_evaluations: 20_000,
            max_time_s: None,
            rho_begin: 0.5,
            rho_end: 1e-8,
            ftol_rel: 0.0,
            ftol_abs: 0.0,
            constraint_tol: 1e-6,
        }
    }
}

impl CobylaSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), OptimError> {
        const B: &str = "cobyla";
        check(
            B,
            "max_evaluations",
            self.max_evaluations > 0,
            "must be > 0",
        )?;
        check(
            B,
            "max_evaluations",
            self.max_evaluations <= i32::MAX as usize,
            "must fit in an i32",
        )?;
        check_time(B, self.max_time_s)?;
        check_pos(B, "rho_begin", self.rho_begin)?;
        check_pos(B, "rho_end", self.rho_end)?;
        check(
            B,
            "rho_end",
            self.rho_end <= self.rho_begin,
            "must be <= rho_begin",
        )?;
        check_nonneg(B, "ftol_rel", self.ftol_rel)?;
        check_nonneg(B, "ftol_abs", self.ftol_abs)?;
        check_nonneg(B, "constraint_tol", self.constraint_tol)
    }
}

/// Settings of the `sqp` backend (SQP with dense active-set or clarabel QP subproblems).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SqpSettings {
    /// Maximum number of SQP (major) iterations.
    pub max_iterations: usize,
    /// Maximum number of cost evaluations (finite-difference calls included).
    pub max_evaluations: usize,
    /// Wall-time limit in seconds (`None`: no limit).
    pub max_time_s: Option<f64>,
    /// Converged when `‖∇f + Jᵀλ‖∞ <= stationarity_tol · max(1, ‖∇f‖∞)` (with the other two
    /// tests).
    pub stationarity_tol: f64,
    /// Converged only when the worst constraint violation is `<= feasibility_tol`.
    pub feasibility_tol: f64,
    /// Converged only when `maxᵢ λᵢ |gᵢ(x)| <= complementarity_tol · max(1, ‖∇f‖∞)`.
    pub complementarity_tol: f64,
    /// Also converged (if feasible) when the QP step is shorter than
    /// `step_tol · max(1, ‖x‖∞)`.
    pub step_tol: f64,
    /// Hessian in the QP subproblem.
    pub hessian: HessianMode,
    /// Finite-difference scheme for missing gradients / Jacobians.
    pub finite_difference: FiniteDifference,
    /// Relative finite-difference step (`None`: the scheme's default).
    pub fd_step: Option<f64>,
    /// Try a second-order correction step when the full step is rejected by the merit
    /// function (remedy for the Maratos effect).
    pub second_order_correction: bool,
    /// Initial l1 exact-penalty parameter `ν` of the merit `f + ν·(Σ max(0,gᵢ) + Σ|hⱼ|)`;
    /// raised automatically to exceed `‖λ‖∞`.
    pub penalty_initial: f64,
    /// Penalty on the elastic slacks when the linearized constraints are inconsistent
    /// (the QP is then re-solved with relaxed constraints).
    pub elastic_penalty: f64,
    /// Armijo sufficient-decrease constant of the merit line search, in (0, 0.5).
    pub armijo: f64,
    /// Smallest line-search step length before the solve is declared stalled.
    pub min_step: f64,
    /// Powell damping threshold θ in (0, 1) of the BFGS update (0.2 is Powell's value).
    pub bfgs_damping: f64,
    /// Maximum iterations per QP subproblem: clarabel's interior-point iterations, or the
    /// active-set solver's changes of its active set (additions plus drops).
    pub qp_max_iterations: u32,
    /// The QP solver of the regular subproblems (the elastic QP is always clarabel's).
    pub qp_solver: QpSolver,
    /// Scale the initial BFGS matrix by `yᵀy / sᵀy` after the first step (Shanno–Phua);
    /// off by default (the initial matrix is the identity, or the warm-start Hessian).
    pub bfgs_initial_scaling: bool,
    /// Solve each QP over a working set of rows: the first QP takes only the violated or
    /// active rows (and those with positive warm-start multipliers), later ones the rows that
    /// could become active within a quarter of the last step; after each solve every row left
    /// out is checked against the step and added back if violated (then the QP is re-solved),
    /// so the step is that of the full QP. Cuts the QP cost when most of many constraints are
    /// inactive; applied only when there are more than `4n` inequality and bound rows, and only to
    /// clarabel QPs (the active-set solver only ever looks at violated rows).
    pub qp_screening: bool,
}

impl Default for SqpSettings {
    fn default() -> Self {
        Self {
            max_iterations: 200,
            max_evaluations: 20_000,
            max_time_s: None,
            stationarity_tol: 1e-7,
            feasibility_tol: 1e-8,
            complementarity_tol: 1e-7,
            step_tol: 1e-12,
            hessian: HessianMode::Bfgs,
            finite_difference: FiniteDifference::Forward,
            fd_step: None,
            second_order_correction: true,
            penalty_initial: 1.0,
            elastic_penalty: 1e4,
            armijo: 1e-4,
            min_step: 1e-10,
            bfgs_damping: 0.2,
            qp_max_iterations: 200,
            qp_solver: QpSolver::ActiveSet,
            bfgs_initial_scaling: false,
            qp_screening: true,
        }
    }
}

impl SqpSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), OptimError> {
        const B: &str = "sqp";
        check(B, "max_iterations", self.max_iterations > 0, "must be > 0")?;
        check(
            B,
            "max_evaluations",
            self.max_evaluations > 0,
            "must be > 0",
        )?;
        check_time(B, self.max_time_s)?;
        check_pos(B, "stationarity_tol", self.stationarity_tol)?;
        check_pos(B, "feasibility_tol", self.feasibility_tol)?;
        check_pos(B, "complementarity_tol", self.complementarity_tol)?;
        check_nonneg(B, "step_tol", self.step_tol)?;
        check_fd_step(B, self.fd_step)?;
        check_pos(B, "penalty_initial", self.penalty_initial)?;
        check_pos(B, "elastic_penalty", self.elastic_penalty)?;
        check(
            B,
            "armijo",
            self.armijo > 0.0 && self.armijo < 0.5,
            "must be in (0, 0.5)",
        )?;
        check(
            B,
            "min_step",
            self.min_step > 0.0 && self.min_step < 1.0,
            "must be in (0, 1)",
        )?;
        check(
            B,
            "bfgs_damping",
            self.bfgs_damping > 0.0 && self.bfgs_damping < 1.0,
            "must be in (0, 1)",
        )?;
        check(
            B,
            "qp_max_iterations",
            self.qp_max_iterations > 0,
            "must be > 0",
        )
    }
}

/// Settings of the `argmin-auglag-lbfgs` backend (augmented Lagrangian, inner solves by
/// argmin's L-BFGS).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AugLagSettings {
    /// Maximum number of outer (multiplier-update) iterations.
    pub max_outer_iterations: usize,
    /// Maximum L-BFGS iterations per inner solve.
    pub max_inner_iterations: u64,
    /// Maximum number of cost evaluations in total (finite-difference calls included).
    pub max_evaluations: usize,
    /// Wall-time limit in seconds (`None`: no limit).
    pub max_time_s: Option<f64>,
    /// L-BFGS memory (number of correction pairs).
    pub lbfgs_memory: usize,
    /// Initial penalty parameter `ρ`.
    pub penalty_initial: f64,
    /// Factor by which `ρ` grows when the violation did not shrink enough.
    pub penalty_growth: f64,
    /// Upper limit of `ρ`.
    pub penalty_max: f64,
    /// Converged when the worst violation is `<= feasibility_tol` ...
    pub feasibility_tol: f64,
    /// ... and the projected gradient of the Lagrangian is `<= stationarity_tol · max(1, ‖∇f‖∞)`.
    pub stationarity_tol: f64,
    /// Finite-difference scheme for missing gradients / Jacobians.
    pub finite_difference: FiniteDifference,
    /// Relative finite-difference step (`None`: the scheme's default).
    pub fd_step: Option<f64>,
}

impl Default for AugLagSettings {
    fn default() -> Self {
        Self {
            max_outer_iterations: 60,
            max_inner_iterations: 500,
            max_evaluations: 100_000,
            max_time_s: None,
            lbfgs_memory: 10,
            penalty_initial: 10.0,
            penalty_growth: 10.0,
            penalty_max: 1e10,
            feasibility_tol: 1e-7,
            stationarity_tol: 1e-5,
            finite_difference: FiniteDifference::Central,
            fd_step: None,
        }
    }
}

impl AugLagSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), OptimError> {
        const B: &str = "argmin-auglag-lbfgs";
        check(
            B,
            "max_outer_iterations",
            self.max_outer_iterations > 0,
            "must be > 0",
        )?;
        check(
            B,
            "max_inner_iterations",
            self.max_inner_iterations > 0,
            "must be > 0",
        )?;
        check(
            B,
            "max_evaluations",
            self.max_evaluations > 0,
            "must be > 0",
        )?;
        check_time(B, self.max_time_s)?;
        check(B, "lbfgs_memory", self.lbfgs_memory > 0, "must be > 0")?;
        check_pos(B, "penalty_initial", self.penalty_initial)?;
        check(
            B,
            "penalty_growth",
            self.penalty_growth.is_finite() && self.penalty_growth > 1.0,
            "must be finite and > 1",
        )?;
        check(
            B,
            "penalty_max",
            self.penalty_max.is_finite() && self.penalty_max >= self.penalty_initial,
            "must be finite and >= penalty_initial",
        )?;
        check_pos(B, "feasibility_tol", self.feasibility_tol)?;
        check_pos(B, "stationarity_tol", self.stationarity_tol)?;
        check_fd_step(B, self.fd_step)
    }
}

/// The local (unconstrained) solver inside `nlopt-auglag`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NloptLocal {
    /// NLopt's L-BFGS (`NLOPT_LD_LBFGS`).
    #[default]
    Lbfgs,
    /// NLopt's MMA (`NLOPT_LD_MMA`).
    Mma,
    /// NLopt's SLSQP (`NLOPT_LD_SLSQP`) on the bound-constrained subproblem.
    Slsqp,
}

/// Settings of the gradient-based NLopt backends (`nlopt-slsqp`, `nlopt-ccsaq`, `nlopt-mma`,
/// `nlopt-auglag`). `nlopt-cobyla` uses [`CobylaSettings`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NloptSettings {
    /// Maximum number of cost evaluations.
    pub max_evaluations: usize,
    /// Wall-time limit in seconds (`None`: no limit).
    pub max_time_s: Option<f64>,
    /// Stop when the cost changes by less than `ftol_rel · |f|` (0 disables).
    pub ftol_rel: f64,
    /// Stop when the cost changes by less than `ftol_abs` (0 disables).
    pub ftol_abs: f64,
    /// Stop when every `x_j` changes by less than `xtol_rel · |x_j|` (0 disables).
    pub xtol_rel: f64,
    /// Stop when every `x_j` changes by less than `xtol_abs` (0 disables).
    pub xtol_abs: f64,
    /// Per-constraint feasibility tolerance given to NLopt, and the worst violation accepted
    /// at a converged point.
    pub constraint_tol: f64,
    /// Local solver of `nlopt-auglag`.
    pub auglag_local: NloptLocal,
    /// Finite-difference scheme for missing gradients / Jacobians.
    pub finite_difference: FiniteDifference,
    /// Relative finite-difference step (`None`: the scheme's default).
    pub fd_step: Option<f64>,
}

impl Default for NloptSettings {
    fn default() -> Self {
        Self {
            max_evaluations: 20_000,
            max_time_s: None,
            ftol_rel: 1e-12,
            ftol_abs: 0.0,
            xtol_rel: 1e-10,
            xtol_abs: 0.0,
            constraint_tol: 1e-6,
            auglag_local: NloptLocal::Lbfgs,
            finite_difference: FiniteDifference::Forward,
            fd_step: None,
        }
    }
}

impl NloptSettings {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), OptimError> {
        const B: &str = "nlopt";
        check(
            B,
            "max_evaluations",
            self.max_evaluations > 0,
            "must be > 0",
        )?;
        check(
            B,
            "max_evaluations",
            self.max_evaluations <= u32::MAX as usize,
            "must fit in a u32",
        )?;
        check_time(B, self.max_time_s)?;
        check_nonneg(B, "ftol_rel", self.ftol_rel)?;
        check_nonneg(B, "ftol_abs", self.ftol_abs)?;
        check_nonneg(B, "xtol_rel", self.xtol_rel)?;
        check_nonneg(B, "xtol_abs", self.xtol_abs)?;
        check(
            B,
            "xtol_rel",
            self.ftol_rel > 0.0
                || self.ftol_abs > 0.0
                || self.xtol_rel > 0.0
                || self.xtol_abs > 0.0,
            "at least one of ftol_rel, ftol_abs, xtol_rel, xtol_abs must be > 0",
        )?;
        check_nonneg(B, "constraint_tol", self.constraint_tol)?;
        check_fd_step(B, self.fd_step)
    }
}

/// Settings for every backend, so [`create`](crate::create) can build any of them from a name.
/// Each backend reads only its own part (see [`BackendInfo::settings`](crate::BackendInfo::settings)).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverSettings {
    /// For `cobyla` and `nlopt-cobyla`.
    pub cobyla: CobylaSettings,
    /// For `sqp`.
    pub sqp: SqpSettings,
    /// For `argmin-auglag-lbfgs`.
    pub auglag: AugLagSettings,
    /// For the gradient-based `nlopt-*` backends.
    pub nlopt: NloptSettings,
}

impl SolverSettings {
    /// Validates every part.
    pub fn validate(&self) -> Result<(), OptimError> {
        self.cobyla.validate()?;
        self.sqp.validate()?;
        self.auglag.validate()?;
        self.nlopt.validate()
    }
}
