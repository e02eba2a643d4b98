//! The dual active-set iteration of Goldfarb & Idnani: the equalities, the warm constraints,
//! the drops that make the warm point dual feasible, then one violated constraint after another
//! until the point is primal feasible.

use super::{DenseQp, QpData, QpStatus, dot, eq_code, norm2};

impl DenseQp {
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
    pub(super) fn run(&mut self, data: &QpData<'_>, warm: &[usize]) -> QpStatus {
        self.reset(data, warm);
        if !self.factor_start(data) {
            self.x.iter_mut().for_each(|v| *v = 0.0);
            return QpStatus::NotConvex;
        }
        if !self.add_equalities(data) {
            return QpStatus::Infeasible;
        }
        self.add_warm(data, warm);
        self.drop_negative_multipliers(data);
        loop {
            let Some(p) = self.most_violated(data) else {
                return QpStatus::Solved;
            };
            if let Err(status) = self.add_violated(data, p) {
                return status;
            }
        }
    }

    /// An empty active set, the warm constraints marked as preferred, the row norms of `A`.
    fn reset(&mut self, data: &QpData<'_>, warm: &[usize]) {
        let (n, mi) = (self.n, self.mi);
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
    }

    /// The equalities, with full steps (never dropped); false when they contradict each other
    /// (a row dependent on the ones added with a different right-hand side).
    fn add_equalities(&mut self, data: &QpData<'_>) -> bool {
        let n = self.n;
        for e in 0..self.me {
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
                return false;
            }
            let t = s / znp;
            self.step(t, true);
            self.add_column(eq_code(e), t);
        }
        true
    }

    /// Warm start: the warm constraints made active as equalities (skipping infinite bounds and
    /// constraints dependent on the ones already added).
    fn add_warm(&mut self, data: &QpData<'_>, warm: &[usize]) {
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
    }

    /// Drop the active inequality with the most negative multiplier, moving to the minimizer
    /// over the rest, until the point is dual feasible.
    fn drop_negative_multipliers(&mut self, data: &QpData<'_>) {
        let nc = self.mi + 2 * self.n;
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
    }

    /// The most violated inactive constraint by distance to its plane, preferred (warm) ones
    /// first; `None` when the point is primal feasible.
    fn most_violated(&self, data: &QpData<'_>) -> Option<usize> {
        let nc = self.mi + 2 * self.n;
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
        best_pref.or(best).map(|(c, _)| c)
    }

    /// Make the violated constraint `p` active: partial steps drop blocking constraints until a
    /// full step is taken. `Err` with the status when the constraints are inconsistent or the
    /// iteration limit is reached.
    fn add_violated(&mut self, data: &QpData<'_>, p: usize) -> Result<(), QpStatus> {
        let nc = self.mi + 2 * self.n;
        let mut up = 0.0;
        loop {
            if self.iterations >= self.settings.max_iterations {
                return Err(QpStatus::MaxIterations);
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
                return Err(QpStatus::Infeasible);
            }
            self.iterations += 1;
            self.step(t, t2.is_finite());
            up += t;
            if t2 <= t1 {
                self.add_column(p, up);
                self.is_active[p] = true;
                return Ok(());
            }
            let dropped = self.active[l];
            self.is_active[dropped] = false;
            self.drop_column(l);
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
}
