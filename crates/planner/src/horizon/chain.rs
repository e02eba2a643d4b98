//! The cost's derivatives from the knot quantities to the design variables (see [`super::cost`]):
//! the terms' residuals give the gradient and the Gauss-Newton Hessian with respect to each
//! knot's tip, angles, velocities and accelerations, which go to `x` through the tip Jacobian
//! and the knot stencil (`dq_k/dX_{k-s} = cq_s`, `dqd_k/dX_{k-s} = cv_s`,
//! `dqdd_k/dX_{k-s} = ca_s`, `dc_k/dX_{k-s} = J_k cq_s`); residuals of the design blocks act on
//! `x` directly.
//!
//! Residuals measure one component each, so the Gauss-Newton Hessian by knot quantity is
//! diagonal in the component, with a coupling of consecutive knots from the differences:
//! `fdiag[k]` and `fcross[k]` (knots `k` and `k - 1`).

use super::HorizonProblem;
use super::cost::{Component, KnotQuantity, KnotView};

impl HorizonProblem<'_> {
    /// The knot quantities per knot that go through the stencil: 3 tip coordinates and `nq`
    /// angles, velocities and accelerations.
    pub(super) fn quantities_per_knot(nq: usize) -> usize {
        3 + 3 * nq
    }

    /// The index of a component within a knot's quantities (`None` for a design block).
    #[inline]
    fn quantity_index(c: Component, nq: usize) -> Option<usize> {
        match c {
            Component::Tip(d) => Some(d),
            Component::Angle(i) => Some(3 + i),
            Component::Velocity(i) => Some(3 + nq + i),
            Component::Acceleration(i) => Some(3 + 2 * nq + i),
            Component::Block(_) => None,
        }
    }

    /// The cost's residuals at the cached point, unless they are current.
    pub(super) fn ensure_rows(&mut self) {
        let view = KnotView {
            nq: self.model.nq,
            substeps: self.model.substeps,
            tips: &self.data.tips,
            q: &self.data.q,
            qd: &self.data.qd,
            qdd: &self.data.qdd,
            x: &self.data.cx,
            state: &self.state,
        };
        self.cost.ensure_rows(&view);
    }

    /// The cost gradient at the cached derivatives and residuals into `grad`.
    pub(super) fn cost_gradient(&mut self, grad: &mut [f64]) {
        let (nq, nk) = (self.model.nq, self.model.nk);
        let f = Self::quantities_per_knot(nq);
        let fg = &mut self.data.fgrad;
        fg.fill(0.0);
        for row in self.cost.rows() {
            let Some(c) = Self::quantity_index(row.component, nq) else {
                continue;
            };
            let g = 2.0 * row.r.weight * row.r.value;
            fg[row.k * f + c] += g * row.r.d_knot;
            if row.k > 0 && row.r.d_prev != 0.0 {
                fg[(row.k - 1) * f + c] += g * row.r.d_prev;
            }
        }
        // The angles' gradient: the tip's through its Jacobian, plus the angles' own.
        let (tips, angles) = (
            self.cost.measures(KnotQuantity::Tip),
            self.cost.measures(KnotQuantity::Angle),
        );
        for k in 0..nk {
            for i in 0..nq {
                let mut g = 0.0;
                if tips {
                    for d in 0..3 {
                        g += self.data.tip_jac[(k * 3 + d) * nq + i] * fg[k * f + d];
                    }
                }
                if angles {
                    g += fg[k * f + 3 + i];
                }
                self.data.kgrad[k * nq + i] = g;
            }
        }
        grad.fill(0.0);
        let st = self.knot_stencil();
        self.scatter(&st.cq, |k, i| self.data.kgrad[k * nq + i], grad);
        if self.cost.measures(KnotQuantity::Velocity) {
            self.scatter(&st.cv, |k, i| self.data.fgrad[k * f + 3 + nq + i], grad);
        }
        if self.cost.measures(KnotQuantity::Acceleration) {
            self.scatter(&st.ca, |k, i| self.data.fgrad[k * f + 3 + 2 * nq + i], grad);
        }
        // Residuals of the design blocks act on the design variables directly.
        for row in self.cost.rows() {
            let Component::Block(i) = row.component else {
                continue;
            };
            let g = 2.0 * row.r.weight * row.r.value;
            grad[row.k * nq + i] += g * row.r.d_knot;
            if row.k > 0 {
                grad[(row.k - 1) * nq + i] += g * row.r.d_prev;
            }
        }
    }

    /// `grad[X_{k-s}, i] += w_s v(k, i)` for every knot `k` and stencil column `s` with
    /// `w_s != 0`.
    fn scatter(&self, w: &[f64; 4], v: impl Fn(usize, usize) -> f64, grad: &mut [f64]) {
        let nq = self.model.nq;
        for k in 0..self.model.nk {
            for (s, &ws) in w.iter().enumerate() {
                let j = k as isize - s as isize;
                if j < 0 || ws == 0.0 {
                    continue;
                }
                let j = j as usize;
                for i in 0..nq {
                    grad[j * nq + i] += ws * v(k, i);
                }
            }
        }
    }

    /// The cost's Gauss-Newton Hessian at the cached derivatives and residuals into `hess`.
    pub(super) fn cost_gauss_newton(&mut self, hess: &mut [f64]) {
        let (nq, nk, n) = (self.model.nq, self.model.nk, self.model.n);
        let f = Self::quantities_per_knot(nq);
        self.quantity_hessian();
        self.angle_hessian();
        let st = self.knot_stencil();
        hess.fill(0.0);
        // The angles' blocks (`khess` is block tridiagonal) through the stencil's `cq`.
        for k in 0..nk {
            for l in k.saturating_sub(1)..(k + 2).min(nk) {
                for s in 0..4 {
                    let a = k as isize - s as isize;
                    if a < 0 || st.cq[s] == 0.0 {
                        continue;
                    }
                    for t in 0..4 {
                        let b = l as isize - t as isize;
                        if b < 0 || st.cq[t] == 0.0 {
                            continue;
                        }
                        let w = st.cq[s] * st.cq[t];
                        let (a, b) = (a as usize, b as usize);
                        for i in 0..nq {
                            for j in 0..nq {
                                hess[(a * nq + i) * n + b * nq + j] +=
                                    w * self.data.khess[(k * nq + i) * n + l * nq + j];
                            }
                        }
                    }
                }
            }
        }
        for (quantity, w, first) in [
            (KnotQuantity::Velocity, &st.cv, 3 + nq),
            (KnotQuantity::Acceleration, &st.ca, 3 + 2 * nq),
        ] {
            if self.cost.measures(quantity) {
                self.scatter_diagonal(w, first, f, hess);
            }
        }
        // Residuals of the design blocks act on the design variables directly.
        for row in self.cost.rows() {
            let Component::Block(i) = row.component else {
                continue;
            };
            let (c2, a, b) = (2.0 * row.r.weight, row.r.d_knot, row.r.d_prev);
            let cur = row.k * nq + i;
            hess[cur * n + cur] += c2 * a * a;
            if row.k > 0 {
                let prev = cur - nq;
                hess[prev * n + prev] += c2 * b * b;
                let cross = c2 * a * b;
                hess[cur * n + prev] += cross;
                hess[prev * n + cur] += cross;
            }
        }
    }

    /// The Gauss-Newton Hessian by knot quantity from the residuals: `fdiag[k]` (knot `k` with
    /// itself) and `fcross[k]` (knot `k` with `k - 1`), per component.
    fn quantity_hessian(&mut self) {
        let nq = self.model.nq;
        let f = Self::quantities_per_knot(nq);
        let (fd, fc) = (&mut self.data.fdiag, &mut self.data.fcross);
        fd.fill(0.0);
        fc.fill(0.0);
        for row in self.cost.rows() {
            let Some(c) = Self::quantity_index(row.component, nq) else {
                continue;
            };
            let (c2, a, b) = (2.0 * row.r.weight, row.r.d_knot, row.r.d_prev);
            fd[row.k * f + c] += c2 * a * a;
            if row.k > 0 && b != 0.0 {
                fd[(row.k - 1) * f + c] += c2 * b * b;
                fc[row.k * f + c] += c2 * a * b;
            }
        }
    }

    /// The angles' Gauss-Newton blocks `khess[k][l]` (`|k - l| <= 1`): `J_k^T diag(tip) J_l`
    /// plus the angles' own diagonal. The blocks written are the same at every `x`; the others
    /// stay the zero of construction.
    fn angle_hessian(&mut self) {
        let (nq, nk, n) = (self.model.nq, self.model.nk, self.model.n);
        let f = Self::quantities_per_knot(nq);
        let (tips, angles) = (
            self.cost.measures(KnotQuantity::Tip),
            self.cost.measures(KnotQuantity::Angle),
        );
        let d = &mut self.data;
        let jt = |k: usize, e: usize, i: usize| d.tip_jac[(k * 3 + e) * nq + i];
        for k in 0..nk {
            let next = k + 1 < nk;
            for i in 0..nq {
                for j in 0..nq {
                    let (mut h, mut hn) = (0.0, 0.0);
                    if tips {
                        for e in 0..3 {
                            h += d.fdiag[k * f + e] * jt(k, e, i) * jt(k, e, j);
                            if next {
                                hn += d.fcross[(k + 1) * f + e] * jt(k, e, i) * jt(k + 1, e, j);
                            }
                        }
                    }
                    if angles && i == j {
                        h += d.fdiag[k * f + 3 + i];
                        if next {
                            hn += d.fcross[(k + 1) * f + 3 + i];
                        }
                    }
                    d.khess[(k * nq + i) * n + k * nq + j] = h;
                    if next {
                        d.khess[(k * nq + i) * n + (k + 1) * nq + j] = hn;
                        d.khess[((k + 1) * nq + j) * n + k * nq + i] = hn;
                    }
                }
            }
        }
    }

    /// `hess[X_{k-s} i, X_{l-t} i] += w_s w_t H(k, l, i)` for the diagonal quantity block that
    /// starts at `first` (velocities or accelerations), `|k - l| <= 1`.
    fn scatter_diagonal(&self, w: &[f64; 4], first: usize, f: usize, hess: &mut [f64]) {
        let (nq, nk, n) = (self.model.nq, self.model.nk, self.model.n);
        for k in 0..nk {
            for l in k.saturating_sub(1)..(k + 2).min(nk) {
                for s in 0..4 {
                    let a = k as isize - s as isize;
                    if a < 0 || w[s] == 0.0 {
                        continue;
                    }
                    for t in 0..4 {
                        let b = l as isize - t as isize;
                        if b < 0 || w[t] == 0.0 {
                            continue;
                        }
                        let (a, b, ws) = (a as usize, b as usize, w[s] * w[t]);
                        for i in 0..nq {
                            let h = match l.cmp(&k) {
                                std::cmp::Ordering::Equal => self.data.fdiag[k * f + first + i],
                                std::cmp::Ordering::Greater => self.data.fcross[l * f + first + i],
                                std::cmp::Ordering::Less => self.data.fcross[k * f + first + i],
                            };
                            hess[(a * nq + i) * n + b * nq + i] += ws * h;
                        }
                    }
                }
            }
        }
    }
}
