//! The horizon as a `softplan-optim` problem: domain, cost, constraints, gradient, Jacobians and
//! the Gauss-Newton Hessian.

use softplan_optim::{
    Constraints, Cost, Domain, EvalError, GaussNewtonHessian, Gradient, Jacobians, Problem,
};

use super::HorizonProblem;

impl Domain for HorizonProblem<'_> {
    fn dim(&self) -> usize {
        self.c.n
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.c.lower, &self.c.upper)
    }
}

impl Cost for HorizonProblem<'_> {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.ensure_values(x)?;
        Ok(self.cost_value())
    }
}

impl Constraints for HorizonProblem<'_> {
    fn num_ineq(&self) -> usize {
        self.c.nk * self.rows_per_knot()
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_values(x)?;
        self.ineq_values(g);
        Ok(())
    }
    fn num_eq(&self) -> usize {
        self.c.nk * self.eq_rows_per_knot()
    }
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_values(x)?;
        h.copy_from_slice(&self.d.sh);
        Ok(())
    }
}

impl Gradient for HorizonProblem<'_> {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        self.knot_gradient();
        self.scatter_gradient(grad);
        Ok(())
    }
}

impl Jacobians for HorizonProblem<'_> {
    fn ineq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        if self.c.merge {
            let (nc, n) = (self.c.nc, self.c.n);
            let mut gf = std::mem::take(&mut self.d.gfull);
            let mut jf = std::mem::take(&mut self.d.jfull);
            self.ineq_full(&mut gf);
            self.jacobian_full(&mut jf);
            for i in 0..jac.len() / n {
                let (b, c) = (i / nc, i % nc);
                let (up, lo) = (2 * b * nc + c, 2 * b * nc + nc + c);
                let src = if gf[up] >= gf[lo] { up } else { lo };
                jac[i * n..(i + 1) * n].copy_from_slice(&jf[src * n..(src + 1) * n]);
            }
            self.d.gfull = gf;
            self.d.jfull = jf;
        } else {
            self.jacobian_full(jac);
        }
        Ok(())
    }
    fn eq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        jac.copy_from_slice(&self.d.sdh);
        Ok(())
    }
}

impl HorizonProblem<'_> {
    /// The inequality Jacobian in the full layout (both sides), at the cached derivatives.
    ///
    /// Knot `k`'s rows depend on the pressure samples of segments `k` and `k - 1`, whose
    /// derivatives are zero beyond block `k` (a sample of segment `k` depends on `X_k` and
    /// earlier blocks only): columns from `(k + 1) nq` on are set to zero, not computed. A lower
    /// side row is the negated upper one.
    pub(super) fn jacobian_full(&self, jac: &mut [f64]) {
        let (nc, n, m, nq) = (self.c.nc, self.c.n, self.c.m, self.c.nq);
        let rows = self.full_rows_per_knot();
        let sdp = &self.d.sdp;
        for k in 0..self.c.nk {
            let base = k * rows;
            let hi = (k + 1) * nq;
            for row in jac[base * n..(base + rows) * n].chunks_exact_mut(n) {
                row[hi..].fill(0.0);
            }
            let ks = self.knot_sample(k);
            for c in 0..nc {
                let s = 1.0 / self.c.range[c];
                let cur = (ks * nc + c) * n;
                let prev = (ks >= m).then(|| ((ks - m) * nc + c) * n);
                let (a, b, _, _) = self.rate_coeffs(c, self.c.dt);
                let d = &sdp[cur..cur + hi];
                for col in 0..hi {
                    jac[(base + c) * n + col] = d[col] * s;
                    jac[(base + nc + c) * n + col] = -d[col] * s;
                }
                for col in 0..hi {
                    let dprev = prev.map_or(0.0, |p| sdp[p + col]);
                    let du = a * d[col] + b * dprev;
                    jac[(base + 2 * nc + c) * n + col] = du;
                    jac[(base + 3 * nc + c) * n + col] = -du;
                }
                if m > 1 {
                    let (wp, wd) = self.rate_row_weights(c);
                    for j in 0..=m {
                        let r = base + 4 * nc + 2 * nc * j;
                        let st = &self.c.rate_st[j];
                        // Row = wp * P_j + wd * sum_i w_i P_i: accumulate the sample rows.
                        let mut terms = [(usize::MAX, 0.0); super::rows::RATE_POINTS + 1];
                        terms[0] = (j, wp);
                        for (t, &(i, w)) in st.iter().enumerate() {
                            terms[t + 1] = (i, wd * w);
                        }
                        let (up, lo) = jac[(r + c) * n..(r + nc + c + 1) * n].split_at_mut(nc * n);
                        let up = &mut up[..hi];
                        up.fill(0.0);
                        for &(i, w) in &terms {
                            if w == 0.0 {
                                continue;
                            }
                            let Some(smp) = self.point_sample(k, i) else {
                                continue;
                            };
                            let src = &sdp[(smp * nc + c) * n..(smp * nc + c) * n + hi];
                            for (u, d) in up.iter_mut().zip(src) {
                                *u += w * d;
                            }
                        }
                        for (l, u) in lo[..hi].iter_mut().zip(up.iter()) {
                            *l = -*u;
                        }
                    }
                }
            }
        }
    }
}

impl GaussNewtonHessian for HorizonProblem<'_> {
    fn gauss_newton_hessian(&mut self, x: &[f64], hess: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_derivatives(x)?;
        let (nq, nk, n) = (self.c.nq, self.c.nk, self.c.n);
        let wsum: f64 = 1.0 + self.future.iter().map(|(_, w)| w).sum::<f64>();
        // `khess` is block tridiagonal and the blocks written below are the same at every `x`:
        // the others stay the zero of construction.
        let jac = &self.d.jac;
        let jt = |k: usize, d: usize, i: usize| jac[(k * 3 + d) * nq + i];
        for k in 0..nk {
            // diagonal: 2 J^T (wsum Q + H [+ H of the next term]) J
            let next = k + 1 < nk;
            let f = if next { 2.0 } else { 1.0 };
            for i in 0..nq {
                for j in 0..nq {
                    let mut h = 0.0;
                    for d in 0..3 {
                        let w = wsum * self.c.w_q[d] + self.c.w_h[d] * f;
                        h += 2.0 * w * jt(k, d, i) * jt(k, d, j);
                    }
                    self.d.khess[(k * nq + i) * n + k * nq + j] = h;
                }
            }
            if next {
                for i in 0..nq {
                    for j in 0..nq {
                        let mut h = 0.0;
                        for d in 0..3 {
                            h -= 2.0 * self.c.w_h[d] * jt(k, d, i) * jt(k + 1, d, j);
                        }
                        self.d.khess[(k * nq + i) * n + (k + 1) * nq + j] = h;
                        self.d.khess[((k + 1) * nq + j) * n + k * nq + i] = h;
                    }
                }
            }
        }
        let st = self.knot_stencil();
        hess.iter_mut().for_each(|v| *v = 0.0);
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
                                    w * self.d.khess[(k * nq + i) * n + l * nq + j];
                            }
                        }
                    }
                }
            }
        }
        // The R term on X_k - X_{k-1} (exact: it is quadratic in x).
        for k in 0..nk {
            for i in 0..nq {
                let r2 = 2.0 * self.c.w_r[i];
                hess[(k * nq + i) * n + k * nq + i] += r2;
                if k > 0 {
                    hess[((k - 1) * nq + i) * n + (k - 1) * nq + i] += r2;
                    hess[(k * nq + i) * n + (k - 1) * nq + i] -= r2;
                    hess[((k - 1) * nq + i) * n + k * nq + i] -= r2;
                }
            }
        }
        Ok(())
    }
}

impl Problem for HorizonProblem<'_> {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
    fn as_gauss_newton_hessian(&mut self) -> Option<&mut dyn GaussNewtonHessian> {
        Some(self)
    }
    fn evaluate(&mut self, x: &[f64], g: &mut [f64], h: &mut [f64]) -> Result<f64, EvalError> {
        self.ensure_values(x)?;
        self.ineq_values(g);
        h.copy_from_slice(&self.d.sh);
        Ok(self.cost_value())
    }
    fn evaluate_derivatives(
        &mut self,
        x: &[f64],
        grad: &mut [f64],
        jac_ineq: &mut [f64],
        jac_eq: &mut [f64],
    ) -> Result<(), EvalError> {
        self.gradient(x, grad)?;
        self.ineq_jacobian(x, jac_ineq)?;
        self.eq_jacobian(x, jac_eq)
    }
}
