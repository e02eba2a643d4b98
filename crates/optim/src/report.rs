//! The result of a solve ([`Report`], [`Status`]) and warm starts ([`WarmStart`]).

use std::time::Duration;

use serde::{Deserialize, Serialize};

/// How a solve ended. Status is data: every outcome that is not bad input is a status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[non_exhaustive]
pub enum Status {
    /// The backend's convergence test passed *and* the final point is feasible to the
    /// backend's constraint tolerance.
    Converged,
    /// The iteration limit was reached.
    MaxIterations,
    /// The evaluation limit was reached.
    MaxEvaluations,
    /// The wall-time limit was reached.
    MaxTime,
    /// The backend stopped at a point that violates the constraints by more than its
    /// tolerance (a local method cannot prove global infeasibility: this means "no
    /// feasible point found").
    Infeasible,
    /// The backend failed numerically (singular subproblem, roundoff-limited line search, ...).
    NumericalFailure,
    /// A problem function returned an [`EvalError`](crate::EvalError) or a NaN / infinite
    /// value; see [`Report::message`].
    EvaluationFailed,
    /// The [`Observer`](crate::Observer) asked to stop.
    StoppedByCallback,
}

impl Status {
    /// `true` only for [`Status::Converged`].
    pub fn is_converged(self) -> bool {
        matches!(self, Status::Converged)
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let s = match self {
            Status::Converged => "converged",
            Status::MaxIterations => "max iterations",
            Status::MaxEvaluations => "max evaluations",
            Status::MaxTime => "max time",
            Status::Infeasible => "infeasible",
            Status::NumericalFailure => "numerical failure",
            Status::EvaluationFailed => "evaluation failed",
            Status::StoppedByCallback => "stopped by callback",
        };
        f.write_str(s)
    }
}

impl Status {
    /// Every status, in declaration order.
    pub const ALL: [Status; 8] = [
        Status::Converged,
        Status::MaxIterations,
        Status::MaxEvaluations,
        Status::MaxTime,
        Status::Infeasible,
        Status::NumericalFailure,
        Status::EvaluationFailed,
        Status::StoppedByCallback,
    ];
}

impl std::str::FromStr for Status {
    type Err = String;

    /// The inverse of `Display` (`"converged"`, `"max iterations"`, ...).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Status::ALL
            .into_iter()
            .find(|v| v.to_string() == s)
            .ok_or_else(|| format!("unknown solver status `{s}`"))
    }
}

/// Serde of a [`Status`] as its display text (`"max iterations"`), for file formats that record
/// a status as a person reads it: `#[serde(with = "softplan_optim::report::status_text")]`.
pub mod status_text {
    use super::Status;
    use serde::{Deserialize, Deserializer, Serializer};

    /// Serialize as the display text.
    pub fn serialize<S: Serializer>(s: &Status, ser: S) -> Result<S::Ok, S::Error> {
        ser.collect_str(s)
    }

    /// Deserialize from the display text.
    pub fn deserialize<'de, D: Deserializer<'de>>(de: D) -> Result<Status, D::Error> {
        let text = String::deserialize(de)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

/// How many times each problem function was called (finite-difference calls included).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EvalCounts {
    /// Cost evaluations `f(x)`.
    pub cost: usize,
    /// Constraint evaluations (one count = `g(x)` and `h(x)` at one point).
    pub constraints: usize,
    /// Analytic cost-gradient evaluations.
    pub gradient: usize,
    /// Analytic constraint-Jacobian evaluations (one count = both Jacobians at one point).
    pub jacobian: usize,
    /// Analytic Hessian evaluations (Lagrangian or Gauss-Newton).
    pub hessian: usize,
}

/// Which derivatives were approximated by finite differences during a solve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FiniteDifferenceUse {
    /// The cost gradient was approximated.
    pub gradient: bool,
    /// The constraint Jacobians were approximated.
    pub jacobian: bool,
}

impl FiniteDifferenceUse {
    /// `true` if any derivative was approximated.
    pub fn any(&self) -> bool {
        self.gradient || self.jacobian
    }
}

/// The result of [`Optimizer::solve`](crate::Optimizer::solve).
///
/// On [`Status::Converged`], `x` is the solution. On any other status, `x` is the best point
/// seen: the feasible point with the lowest cost if one was evaluated, otherwise the point with
/// the smallest constraint violation. `cost` and `max_violation` are always the values at `x`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// Registry name of the backend that produced this report.
    pub backend: String,
    /// How the solve ended.
    pub status: Status,
    /// Final (or best) point.
    pub x: Vec<f64>,
    /// `f(x)`.
    pub cost: f64,
    /// Worst constraint violation at `x`: `max(0, maxᵢ gᵢ(x), maxⱼ |hⱼ(x)|, bound violation)`.
    pub max_violation: f64,
    /// Backend iterations (for COBYLA-type methods, evaluations).
    pub iterations: usize,
    /// Problem-function call counts.
    pub evaluations: EvalCounts,
    /// Wall time of the solve.
    pub wall_time: Duration,
    /// The backend's own final status, verbatim (e.g. `"XtolReached"`).
    pub backend_status: String,
    /// Extra detail, e.g. the evaluation error message; empty if none.
    pub message: String,
    /// Which derivatives were approximated by finite differences.
    pub finite_differences: FiniteDifferenceUse,
    /// KKT stationarity residual `‖∇f + Jᵀλ‖∞` at `x`, when the backend computes it.
    pub kkt_residual: Option<f64>,
    /// Inequality multipliers `λ >= 0` (length `m_I`), when the backend computes them.
    pub multipliers_ineq: Option<Vec<f64>>,
    /// Equality multipliers `μ` (length `m_E`), when the backend computes them.
    pub multipliers_eq: Option<Vec<f64>>,
    /// The backend's Hessian approximation at `x` (`n × n` row-major), when it keeps one
    /// (SQP with BFGS); pass it back through [`WarmStart::from_report`].
    pub hessian: Option<Vec<f64>>,
}

impl Report {
    /// `true` if `status` is [`Status::Converged`].
    pub fn converged(&self) -> bool {
        self.status.is_converged()
    }
}

/// Where a solve starts: the initial point, and for backends that can use them (`sqp`),
/// constraint multipliers and a Hessian approximation from a previous solve.
///
/// Backends ignore what they cannot use. Multipliers or a Hessian of the wrong size are an
/// [`OptimError::DimensionMismatch`](crate::OptimError::DimensionMismatch).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WarmStart {
    /// Initial point (length `n`, inside the bounds, finite).
    pub x: Vec<f64>,
    /// Inequality multipliers (length `m_I`).
    pub multipliers_ineq: Option<Vec<f64>>,
    /// Equality multipliers (length `m_E`).
    pub multipliers_eq: Option<Vec<f64>>,
    /// Hessian approximation (`n × n` row-major, symmetric positive definite).
    pub hessian: Option<Vec<f64>>,
}

impl WarmStart {
    /// A cold start from `x`.
    pub fn new(x: Vec<f64>) -> Self {
        Self {
            x,
            ..Self::default()
        }
    }

    /// A warm start from everything a previous report carries (its `x`, multipliers and
    /// Hessian).
    pub fn from_report(report: &Report) -> Self {
        Self {
            x: report.x.clone(),
            multipliers_ineq: report.multipliers_ineq.clone(),
            multipliers_eq: report.multipliers_eq.clone(),
            hessian: report.hessian.clone(),
        }
    }

    /// Receding-horizon shift: drops the first `var_block` variables (and the first
    /// `ineq_block` / `eq_block` multipliers), moves the rest forward, and repeats the last
    /// block to fill the tail. The Hessian is shifted the same way (rows and columns); its
    /// new tail block is the old tail diagonal block with zero coupling. A block size of 0 or
    /// larger than the vector leaves that vector unchanged.
    pub fn shift(&mut self, var_block: usize, ineq_block: usize, eq_block: usize) {
        shift_vec(&mut self.x, var_block);
        if let Some(l) = self.multipliers_ineq.as_mut() {
            shift_vec(l, ineq_block);
        }
        if let Some(m) = self.multipliers_eq.as_mut() {
            shift_vec(m, eq_block);
        }
        let n = self.x.len();
        if let Some(h) = self.hessian.as_mut()
            && h.len() == n * n
            && var_block > 0
            && var_block <= n
        {
            {
                let b = var_block;
                let old = h.clone();
                for i in 0..n {
                    for j in 0..n {
                        // source index: shifted, with the tail block mapped to the old tail.
                        let si = if i + b < n { i + b } else { i };
                        let sj = if j + b < n { j + b } else { j };
                        let tail_i = i + b >= n;
                        let tail_j = j + b >= n;
                        h[i * n + j] = if tail_i != tail_j {
                            0.0
                        } else {
                            old[si * n + sj]
                        };
                    }
                }
            }
        }
    }
}

fn shift_vec(v: &mut [f64], block: usize) {
    let len = v.len();
    if block == 0 || block > len {
        return;
    }
    // After the move the tail still holds the old last block, which is the repeat we want.
    v.copy_within(block.., 0);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shift_repeats_last_block() {
        let mut w = WarmStart::new(vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        w.multipliers_ineq = Some(vec![10.0, 20.0, 30.0]);
        w.shift(2, 1, 0);
        assert_eq!(w.x, vec![3.0, 4.0, 5.0, 6.0, 5.0, 6.0]);
        assert_eq!(w.multipliers_ineq.unwrap(), vec![20.0, 30.0, 30.0]);
    }

    #[test]
    fn shift_hessian_keeps_symmetry() {
        let n = 4;
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                h[i * n + j] = (1 + i.min(j)) as f64 * 10.0 + (i.max(j)) as f64;
            }
        }
        let mut w = WarmStart::new(vec![0.0; n]);
        w.hessian = Some(h.clone());
        w.shift(2, 0, 0);
        let s = w.hessian.unwrap();
        for i in 0..n {
            for j in 0..n {
                assert_eq!(s[i * n + j], s[j * n + i]);
            }
        }
        assert_eq!(s[0], h[2 * n + 2]);
        assert_eq!(s[2 * n + 2], h[2 * n + 2]);
        assert_eq!(s[2 * n], 0.0);
    }
}
