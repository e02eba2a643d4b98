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

    /// Changes the settings.
    pub fn set_settings(&mut self, settings: DenseQpSettings) {
        self.settings = settings;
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

    /// Writes the outward normal `−a` of constraint `c` (numbered) into `self.np`, and returns
    /// its right-hand side `β` of `−a x >= β` (so the slack is `−a x − β`).
    fn normal(&mut self, data: &QpData<'_>, c: usize) -> f64 {
        let (n, mi) = (self.n, self.mi);
        if c < mi {
            for (o, a) in self
                .np
                .iter_mut()
                .zip(&data.ineq_matrix[c * n..(c + 1) * n])
            {
                *o = -a;
            }
            -data.ineq_rhs[c]
        } else {
            self.np.iter_mut().for_each(|v| *v = 0.0);
            if c < mi + n {
                self.np[c - mi] = -1.0;
                -data.upper[c - mi]
            } else {
                self.np[c - mi - n] = 1.0;
                data.lower[c - mi - n]
            }
        }
    }

    /// Slack `b_c − a_c x` of constraint `c` at `self.x` (negative when violated), its
    /// violation threshold `tol (1 + |b_c| + |a_c x|)` and its normal's length; `None` for an
    /// infinite bound.
    fn slack(&self, data: &QpData<'_>, c: usize) -> Option<(f64, f64, f64)> {
        let (n, mi, tol) = (self.n, self.mi, self.settings.tol);
        if c < mi {
            let b = data.ineq_rhs[c];
            let ax = dot(&data.ineq_matrix[c * n..(c + 1) * n], &self.x);
            Some((b - ax, tol * (1.0 + b.abs() + ax.abs()), self.row_norm[c]))
        } else if c < mi + n {
            let (u, x) = (data.upper[c - mi], self.x[c - mi]);
            u.is_finite()
                .then(|| (u - x, tol * (1.0 + u.abs() + x.abs()), 1.0))
        } else {
            let (l, x) = (data.lower[c - mi - n], self.x[c - mi - n]);
            l.is_finite()
                .then(|| (x - l, tol * (1.0 + l.abs() + x.abs()), 1.0))
        }
    }

    /// The dual active-set iteration; leaves the point in `x` and the multipliers in `u`.
    fn run(&mut self, data: &QpData<'_>, warm: &[usize]) -> QpStatus {
        let (n, me, mi) = (self.n, self.me, self.mi);
        self.iterations = 0;
        self.active.clear();
        self.u.clear();
        self.is_active.iter_mut().for_each(|v| *v = false);
        self.preferred.iter_mut().for_each(|v| *v = false);
        for &c in warm {
            self.preferred[c] = true;
        }
        for i in 0..mi {
            self.row_norm[i] = norm2(&data.ineq_matrix[i * n..(i + 1) * n])
                .sqrt()
                .max(1e-300);
        }
        if !self.factor_start(data) {
            self.x.iter_mut().for_each(|v| *v = 0.0);
            return QpStatus::NotConvex;
        }
        // equalities: full steps, never dropped
        for e in 0..me {
            let row = &data.eq_matrix[e * n..(e + 1) * n];
            for (o, a) in self.np.iter_mut().zip(row) {
                *o = -a;
            }
            // minus the slack of `−a x >= −e`, which the step makes zero
            let s = -data.eq_rhs[e] - dot(&self.np, &self.x);
            self.directions();
            let znp = dot(&self.z, &self.np);
            let scale = 1.0 + data.eq_rhs[e].abs();
            if znp <= 1e-14 * norm2(&self.np).max(1e-300) {
                // dependent on the equalities already added
                if s.abs() <= 1e3 * self.settings.tol * scale {
                    continue;
                }
                return QpStatus::Infeasible;
            }
            let t = s / znp;
            self.step(t, true);
            self.add_column(eq_code(e), t);
        }
        let nc = mi + 2 * n;
        // warm start: the warm constraints as equalities, then drop those with negative
        // multipliers until the point is the dual-feasible minimizer over the rest
        for &c in warm {
            if self.is_active[c] || self.slack(data, c).is_none() {
                continue;
            }
            let beta = self.normal(data, c);
            let s = dot(&self.np, &self.x) - beta;
            self.directions();
            let znp = dot(&self.z, &self.np);
            if znp <= 1e-10 * norm2(&self.np) {
                continue; // dependent on the constraints already added
            }
            let t = -s / znp;
            self.step(t, true);
            self.add_column(c, t);
            self.is_active[c] = true;
            self.iterations += 1;
        }
        loop {
            let mut worst: Option<(usize, f64)> = None;
            for (k, (&c, &u)) in self.active.iter().zip(&self.u).enumerate() {
                if c < nc && u < 0.0 && worst.is_none_or(|(_, w)| u < w) {
                    worst = Some((k, u));
                }
            }
            let Some((k, uk)) = worst else { break };
            let c = self.active[k];
            self.is_active[c] = false;
            self.drop_column(k);
            self.normal(data, c);
            self.directions();
            self.step(-uk, true);
            self.iterations += 1;
        }
        loop {
            // the most violated constraint, preferred ones first
            let mut best: Option<(usize, f64)> = None;
            let mut best_pref: Option<(usize, f64)> = None;
            for c in 0..nc {
                if self.is_active[c] {
                    continue;
                }
                let Some((s, thr, norm)) = self.slack(data, c) else {
                    continue;
                };
                if s < -thr {
                    // the most violated by distance to the constraint's plane
                    let v = s / norm;
                    let slot = if self.preferred[c] {
                        &mut best_pref
                    } else {
                        &mut best
                    };
                    if slot.is_none_or(|(_, bv)| v < bv) {
                        *slot = Some((c, v));
                    }
                }
            }
            let Some((p, _)) = best_pref.or(best) else {
                return QpStatus::Solved;
            };
            // add p: partial steps drop blocking constraints until a full step is taken
            let mut up = 0.0;
            loop {
                if self.iterations >= self.settings.max_iterations {
                    return QpStatus::MaxIterations;
                }
                let beta = self.normal(data, p);
                let s = dot(&self.np, &self.x) - beta; // < 0 while p is violated
                self.directions();
                let q = self.active.len();
                // dual step length: the first active inequality whose multiplier hits zero
                let mut t1 = f64::INFINITY;
                let mut l = usize::MAX;
                for k in 0..q {
                    if self.active[k] < nc && self.rv[k] > 0.0 {
                        let tk = self.u[k].max(0.0) / self.rv[k];
                        if tk < t1 {
                            t1 = tk;
                            l = k;
                        }
                    }
                }
                let znp = dot(&self.z, &self.np);
                let t2 = if znp > 1e-14 * norm2(&self.np) {
                    -s / znp
                } else {
                    f64::INFINITY
                };
                let t = t1.min(t2);
                if !t.is_finite() {
                    return QpStatus::Infeasible;
                }
                self.iterations += 1;
                self.step(t, t2.is_finite());
                up += t;
                if t2 <= t1 {
                    self.add_column(p, up);
                    self.is_active[p] = true;
                    break;
                }
                let dropped = self.active[l];
                self.is_active[dropped] = false;
                self.drop_column(l);
            }
        }
    }

    /// The step of length `t` along the directions: `x += t z` (if `primal`), `u −= t rv`.
    fn step(&mut self, t: f64, primal: bool) {
        if primal {
            for (xi, zi) in self.x.iter_mut().zip(&self.z) {
                *xi += t * zi;
            }
        }
        let q = self.active.len();
        for (uk, rk) in self.u.iter_mut().zip(&self.rv[..q]) {
            *uk -= t * rk;
        }
    }

    /// `G = LLᵀ` and `J = L⁻ᵀ`; `x = −G⁻¹c`. False if `G` is not positive definite.
    fn factor_start(&mut self, data: &QpData<'_>) -> bool {
        let n = self.n;
        // Cholesky of G into r (row-major lower triangle L), reusing r as scratch
        let l = &mut self.r;
        for i in 0..n {
            for k in 0..=i {
                let mut s = data.hessian[i * n + k];
                for m in 0..k {
                    s -= l[i * n + m] * l[k * n + m];
                }
                if i == k {
                    if s <= 1e-14 * data.hessian[i * n + i].abs().max(1e-300) || !s.is_finite() {
                        return false;
                    }
                    l[i * n + i] = s.sqrt();
                } else {
                    l[i * n + k] = s / l[k * n + k];
                }
            }
        }
        // J = L⁻ᵀ: column k of J is row k of L⁻¹ (`y L = e_kᵀ`, solved for `y_k, ..., y_0`).
        self.j.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..n {
            let col = &mut self.j[k * n..(k + 1) * n];
            col[k] = 1.0 / l[k * n + k];
            for i in (0..k).rev() {
                let mut s = 0.0;
                for m in i + 1..=k {
                    s += col[m] * l[m * n + i];
                }
                col[i] = -s / l[i * n + i];
            }
        }
        // x = −G⁻¹c = −J Jᵀ c
        for k in 0..n {
            self.d[k] = dot(&self.j[k * n..(k + 1) * n], data.linear);
        }
        self.x.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..n {
            let dk = self.d[k];
            for (xi, jk) in self.x.iter_mut().zip(&self.j[k * n..(k + 1) * n]) {
                *xi -= dk * jk;
            }
        }
        self.r.iter_mut().for_each(|v| *v = 0.0);
        true
    }

    /// From the normal in `np`: `d = Jᵀ np`, the primal direction `z = J₂ d₂` and the dual
    /// direction `rv = R⁻¹ d₁` (over the `q` active constraints).
    fn directions(&mut self) {
        let n = self.n;
        let q = self.active.len();
        for k in 0..n {
            self.d[k] = dot(&self.j[k * n..(k + 1) * n], &self.np);
        }
        self.z.iter_mut().for_each(|v| *v = 0.0);
        for k in q..n {
            let dk = self.d[k];
            for (zi, jk) in self.z.iter_mut().zip(&self.j[k * n..(k + 1) * n]) {
                *zi += dk * jk;
            }
        }
        for i in (0..q).rev() {
            let mut s = self.d[i];
            for k in i + 1..q {
                s -= self.r[k * n + i] * self.rv[k];
            }
            self.rv[i] = s / self.r[i * n + i];
        }
    }

    /// Appends the constraint whose `d = Jᵀ np` is in `self.d` to the factorization, with
    /// multiplier `u`.
    fn add_column(&mut self, code: usize, u: f64) {
        let n = self.n;
        let q = self.active.len();
        for jj in (q + 1..n).rev() {
            let (a, b) = (self.d[jj - 1], self.d[jj]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (c, s) = (a / h, b / h);
            self.d[jj - 1] = h;
            self.d[jj] = 0.0;
            let (left, right) = self.j.split_at_mut(jj * n);
            rotate(&mut left[(jj - 1) * n..], &mut right[..n], c, s);
        }
        for i in 0..=q {
            self.r[q * n + i] = self.d[i];
        }
        self.active.push(code);
        self.u.push(u);
    }

    /// Removes active constraint `l` (position) from the factorization.
    fn drop_column(&mut self, l: usize) {
        let n = self.n;
        let q = self.active.len();
        // shift the columns of R left
        for k in l..q - 1 {
            for i in 0..=k + 1 {
                self.r[k * n + i] = self.r[(k + 1) * n + i];
            }
        }
        for i in 0..n {
            self.r[(q - 1) * n + i] = 0.0;
        }
        // restore the triangle: rotate rows jj, jj+1 of R and columns jj, jj+1 of J
        for jj in l..q - 1 {
            let (a, b) = (self.r[jj * n + jj], self.r[jj * n + jj + 1]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (c, s) = (a / h, b / h);
            for k in jj..q - 1 {
                let (x, y) = (self.r[k * n + jj], self.r[k * n + jj + 1]);
                self.r[k * n + jj] = c * x + s * y;
                self.r[k * n + jj + 1] = -s * x + c * y;
            }
            self.r[jj * n + jj + 1] = 0.0;
            let (left, right) = self.j.split_at_mut((jj + 1) * n);
            rotate(&mut left[jj * n..], &mut right[..n], c, s);
        }
        self.active.remove(l);
        self.u.remove(l);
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

/// `(a, b) ← (c a + s b, −s a + c b)` over the first `min(len)` entries.
fn rotate(a: &mut [f64], b: &mut [f64], c: f64, s: f64) {
    for (x, y) in a.iter_mut().zip(b.iter_mut()) {
        let (xa, yb) = (*x, *y);
        *x = c * xa + s * yb;
        *y = -s * xa + c * yb;
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm2(a: &[f64]) -> f64 {
    dot(a, a)
}
