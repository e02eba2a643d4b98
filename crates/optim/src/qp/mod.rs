//! A dense dual active-set QP solver (Goldfarb & Idnani, 1983) for small strictly convex QPs,
//! with a warm start from a previous active set. The `sqp` backend solves its subproblems with
//! it by default (`SqpSettings::qp_solver`).
//!
//! The problem, with `G` symmetric positive definite (`n × n`), row-major matrices:
//!
//! ```text
//! min_x  ½ xᵀ G x + cᵀ x
//! s.t.   E x  = e            (me rows)
//!        A x <= b            (mi rows)
//!        l <= x <= u         (infinite entries mean no bound)
//! ```
//!
//! Stationarity with the returned multipliers: `G x + c + Eᵀμ + Aᵀλ + z = 0`, `λ >= 0`, and
//! `z_j = λ_upper_j − λ_lower_j` for the bounds (positive at an active upper bound, negative at
//! an active lower bound); the same sign convention as the SQP's.
//!
//! **Method.** The dual method starts from the unconstrained minimizer `−G⁻¹c`, adds the
//! equalities, then repeatedly picks a violated inequality and moves primal and dual variables
//! so that it becomes active, dropping active inequalities whose multipliers would turn
//! negative. Every iterate is dual feasible; the first primal feasible one is the optimum. The
//! factorization is `J = L⁻ᵀQ` with `G = LLᵀ` and `R` (upper triangular) from the QR of
//! `L⁻¹N` over the active normals `N`, updated by Givens rotations: `O(n²)` per added or dropped
//! constraint, `O(n·rows)` per violation scan. Bounds are rows with unit normals (`O(n)`).
//!
//! **Warm start.** The constraints of a warm active set (the previous QP's) are first made
//! active as equalities (one Givens update each), then those whose multipliers came out
//! negative are dropped one by one, each time moving to the minimizer over the rest, until the
//! point is dual feasible; the dual method then continues from there, preferring the warm
//! constraints when it picks a violated one. When the warm set is the optimal one, the solve is
//! one addition per active constraint and no drops; a wrong warm set costs drops but reaches
//! the same optimum.
//!
//! **Status.** A non-positive-definite `G` ([`QpStatus::NotConvex`]; the QP may then be
//! unbounded), inconsistent constraints ([`QpStatus::Infeasible`]: a violated constraint that no
//! change of the active set can satisfy, or contradictory equalities), and the iteration limit
//! ([`QpStatus::MaxIterations`]) are status data, not errors. Errors are bad dimensions and
//! non-finite data (named).
//!
//! **Constraint numbering** (for [`DenseQp::active_set`] and the warm start): inequality row
//! `i` is `i`, the upper bound of variable `j` is `mi + j`, its lower bound `mi + n + j`.
//! Equalities are always active and are not listed.
//!
//! Nothing allocates after construction unless the problem sizes change.
//!
//! This file holds the problem, the settings, the solver's state and its public face; the dual
//! iteration is `dual.rs`, the factorization `J`, `R` and its Givens updates `factor.rs`.

mod dual;
mod factor;

use crate::OptimError;

/// Outcome of one QP solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum QpStatus {
    /// Optimal: primal and dual feasible to the tolerance.
    Solved,
    /// The constraints have no common point (detected exactly by the dual method).
    Infeasible,
    /// `G` is not (numerically) positive definite; the solver needs a strictly convex QP.
    NotConvex,
    /// The limit on add / drop steps was reached; the point held is dual but not primal
    /// feasible.
    MaxIterations,
}

/// Settings of [`DenseQp`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseQpSettings {
    /// Maximum number of active-set changes (additions plus drops).
    pub max_iterations: usize,
    /// A constraint counts as violated when `b_i − a_i x < −tol · (1 + |b_i|)` (rows) or the
    /// bound is exceeded by more than `tol · (1 + |bound|)`.
    pub tol: f64,
}

impl Default for DenseQpSettings {
    fn default() -> Self {
        Self {
            max_iterations: 1000,
            tol: 1e-11,
        }
    }
}

/// The data of one QP (see the module docs), borrowed. Matrices are row-major.
#[derive(Debug, Clone, Copy)]
pub struct QpData<'a> {
    /// `G`, `n × n`, symmetric positive definite (only the lower triangle is read).
    pub hessian: &'a [f64],
    /// `c`, `n`.
    pub linear: &'a [f64],
    /// `E`, `me × n`.
    pub eq_matrix: &'a [f64],
    /// `e`, `me`.
    pub eq_rhs: &'a [f64],
    /// `A`, `mi × n`.
    pub ineq_matrix: &'a [f64],
    /// `b`, `mi`.
    pub ineq_rhs: &'a [f64],
    /// `l`, `n` (`−∞`: no lower bound).
    pub lower: &'a [f64],
    /// `u`, `n` (`+∞`: no upper bound).
    pub upper: &'a [f64],
}

/// The dense dual active-set solver with its workspace (sizes `n`, `me`, `mi`).
#[derive(Debug, Clone)]
pub struct DenseQp {
    n: usize,
    me: usize,
    mi: usize,
    settings: DenseQpSettings,
    /// `J = L⁻ᵀQ`, column-major (`j[k n + i]` = row `i`, column `k`).
    j: Vec<f64>,
    /// `R`, column-major upper triangle, `n × n` (first `q` columns used).
    r: Vec<f64>,
    /// Active constraints in factorization order: equalities as `usize::MAX − e`, then
    /// inequalities by their number.
    active: Vec<usize>,
    /// Multipliers of the active constraints (same order).
    u: Vec<f64>,
    /// Whether each inequality (numbered) is active.
    is_active: Vec<bool>,
    /// Whether each inequality (numbered) is preferred for the next additions.
    preferred: Vec<bool>,
    /// Euclidean norms of the inequality rows.
    row_norm: Vec<f64>,
    x: Vec<f64>,
    // scratch
    np: Vec<f64>,
    d: Vec<f64>,
    z: Vec<f64>,
    rv: Vec<f64>,
    // results
    mult_eq: Vec<f64>,
    mult_ineq: Vec<f64>,
    mult_bounds: Vec<f64>,
    active_out: Vec<usize>,
    iterations: usize,
}

/// Code of equality `e` in the active list.
fn eq_code(e: usize) -> usize {
    usize::MAX - e
}

impl DenseQp {
    /// A solver for `n` variables, `me` equalities and `mi` inequality rows.
    pub fn new(n: usize, me: usize, mi: usize, settings: DenseQpSettings) -> Self {
        let nc = mi + 2 * n;
        Self {
            n,
            me,
            mi,
            settings,
            j: vec![0.0; n * n],
            r: vec![0.0; n * n],
            active: Vec::with_capacity(n),
            u: Vec::with_capacity(n),
            is_active: vec![false; nc],
            preferred: vec![false; nc],
            row_norm: vec![0.0; mi],
            x: vec![0.0; n],
            np: vec![0.0; n],
            d: vec![0.0; n],
            z: vec![0.0; n],
            rv: vec![0.0; n],
            mult_eq: vec![0.0; me],
            mult_ineq: vec![0.0; mi],
            mult_bounds: vec![0.0; n],
            active_out: Vec::with_capacity(n),
            iterations: 0,
        }
    }

    /// The sizes `(n, me, mi)`.
    pub fn sizes(&self) -> (usize, usize, usize) {
        (self.n, self.me, self.mi)
    }

    /// The settings in use.
    pub fn settings(&self) -> &DenseQpSettings {
        &self.settings
    }

    /// The point of the last solve (the optimum when it returned [`QpStatus::Solved`]).
    pub fn x(&self) -> &[f64] {
        &self.x
    }

    /// Equality multipliers `μ` of the last solve.
    pub fn multipliers_eq(&self) -> &[f64] {
        &self.mult_eq
    }

    /// Inequality multipliers `λ >= 0` of the last solve (0 for inactive rows).
    pub fn multipliers_ineq(&self) -> &[f64] {
        &self.mult_ineq
    }

    /// Bound multipliers `z` of the last solve: `+λ` at an active upper bound, `−λ` at an
    /// active lower bound, 0 otherwise.
    pub fn multipliers_bounds(&self) -> &[f64] {
        &self.mult_bounds
    }

    /// The active inequalities and bounds of the last solve (numbered as in the module docs),
    /// in the order they were added; pass it as the next warm start.
    pub fn active_set(&self) -> &[usize] {
        &self.active_out
    }

    /// Active-set changes (additions and drops) of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Solves the QP `data`, adding the constraints in `warm` (numbered as in the module docs;
    /// out-of-range entries are an error) first when they are violated.
    pub fn solve(&mut self, data: &QpData<'_>, warm: &[usize]) -> Result<QpStatus, OptimError> {
        self.check(data, warm)?;
        let status = self.run(data, warm);
        self.collect();
        Ok(status)
    }

    /// Dimension and finiteness checks.
    fn check(&self, data: &QpData<'_>, warm: &[usize]) -> Result<(), OptimError> {
        let (n, me, mi) = (self.n, self.me, self.mi);
        for (what, len, expected) in [
            ("QP hessian", data.hessian.len(), n * n),
            ("QP linear term", data.linear.len(), n),
            ("QP equality matrix", data.eq_matrix.len(), me * n),
            ("QP equality right-hand side", data.eq_rhs.len(), me),
            ("QP inequality matrix", data.ineq_matrix.len(), mi * n),
            ("QP inequality right-hand side", data.ineq_rhs.len(), mi),
            ("QP lower bounds", data.lower.len(), n),
            ("QP upper bounds", data.upper.len(), n),
        ] {
            if len != expected {
                return Err(OptimError::DimensionMismatch {
                    what,
                    expected,
                    got: len,
                });
            }
        }
        for (what, v) in [
            ("QP hessian", data.hessian),
            ("QP linear term", data.linear),
            ("QP equality matrix", data.eq_matrix),
            ("QP equality right-hand side", data.eq_rhs),
            ("QP inequality matrix", data.ineq_matrix),
            ("QP inequality right-hand side", data.ineq_rhs),
        ] {
            if let Some((index, &value)) = v.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(OptimError::NonFinite { what, index, value });
            }
        }
        for j in 0..n {
            let (l, u) = (data.lower[j], data.upper[j]);
            if l.is_nan() || u.is_nan() || l == f64::INFINITY || u == f64::NEG_INFINITY {
                return Err(OptimError::InvalidBounds {
                    index: j,
                    lower: l,
                    upper: u,
                });
            }
        }
        let nc = mi + 2 * n;
        if let Some(&bad) = warm.iter().find(|&&c| c >= nc) {
            return Err(OptimError::DimensionMismatch {
                what: "QP warm active set (constraint number out of range)",
                expected: nc,
                got: bad,
            });
        }
        Ok(())
    }

    /// Multipliers and the active set from the final `active` / `u`.
    fn collect(&mut self) {
        let (n, mi) = (self.n, self.mi);
        self.mult_eq.iter_mut().for_each(|v| *v = 0.0);
        self.mult_ineq.iter_mut().for_each(|v| *v = 0.0);
        self.mult_bounds.iter_mut().for_each(|v| *v = 0.0);
        self.active_out.clear();
        for (&c, &u) in self.active.iter().zip(&self.u) {
            if c >= mi + 2 * n {
                self.mult_eq[usize::MAX - c] = u;
                continue;
            }
            self.active_out.push(c);
            if c < mi {
                self.mult_ineq[c] = u.max(0.0);
            } else if c < mi + n {
                self.mult_bounds[c - mi] += u.max(0.0);
            } else {
                self.mult_bounds[c - mi - n] -= u.max(0.0);
            }
        }
    }
}

/// `aᵀ b`.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `aᵀ a`.
fn norm2(a: &[f64]) -> f64 {
    dot(a, a)
}
