//! The Jacobian of the inequality rows, at the cached derivatives: both layouts, and the merged
//! rows as the Jacobian of the side that is larger.

use super::HorizonProblem;
use crate::settings::RowLayout;

impl HorizonProblem<'_> {
    /// The inequality Jacobian (`num_ineq x n`, row-major) into `jac`.
    pub(super) fn ineq_jacobian_into(&mut self, jac: &mut [f64]) {
        if !self.model.merge {
            self.jacobian_full(jac);
            return;
        }
        let (nc, n) = (self.model.nc, self.model.n);
        let mut gf = std::mem::take(&mut self.data.gfull);
        let mut jf = std::mem::take(&mut self.data.jfull);
        self.ineq_full(&mut gf);
        self.jacobian_full(&mut jf);
        for i in 0..jac.len() / n {
            let (b, c) = (i / nc, i % nc);
            let (up, lo) = (2 * b * nc + c, 2 * b * nc + nc + c);
            let src = if gf[up] >= gf[lo] { up } else { lo };
            jac[i * n..(i + 1) * n].copy_from_slice(&jf[src * n..(src + 1) * n]);
        }
        self.data.gfull = gf;
        self.data.jfull = jf;
    }

    /// The inequality Jacobian in the full layout (both sides).
    ///
    /// A knot's rows depend on the pressure samples of intervals `k` and `k - 1`, whose
    /// derivatives are zero beyond block `k` (a sample of interval `k` depends on `X_k` and
    /// earlier blocks only): columns from `(k + 1) nq` on are set to zero, not computed. A lower
    /// side row is the negated upper one.
    fn jacobian_full(&self, jac: &mut [f64]) {
        match self.model.layout {
            RowLayout::Knots => self.knot_jacobian(jac),
            RowLayout::Samples => self.sample_jacobian(jac),
        }
    }

    fn knot_jacobian(&self, jac: &mut [f64]) {
        let (nc, n, m, nq) = (
            self.model.nc,
            self.model.n,
            self.model.substeps,
            self.model.nq,
        );
        let rows = self.model.full_rows_per_knot();
        let sdp = &self.data.dp;
        for k in 0..self.model.nk {
            let base = k * rows;
            let hi = (k + 1) * nq;
            for row in jac[base * n..(base + rows) * n].chunks_exact_mut(n) {
                row[hi..].fill(0.0);
            }
            let ks = self.knot_sample(k);
            for c in 0..nc {
                let s = 1.0 / self.model.range[c];
                let cur = (ks * nc + c) * n;
                let prev = (ks >= m).then(|| ((ks - m) * nc + c) * n);
                let (a, b, _, _) = self.rate_coeffs(c, self.model.dt);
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
                    self.substep_jacobian(jac, k, c, base, hi);
                }
            }
        }
    }

    /// The sub-step rate rows of chamber `c` at knot `k` ([`RowLayout::Knots`]).
    fn substep_jacobian(&self, jac: &mut [f64], k: usize, c: usize, base: usize, hi: usize) {
        let (nc, n, m) = (self.model.nc, self.model.n, self.model.substeps);
        let sdp = &self.data.dp;
        let (wp, wd) = self.rate_row_weights(c);
        for j in 0..=m {
            let r = base + 4 * nc + 2 * nc * j;
            let st = &self.model.rate_st[j];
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

    /// [`RowLayout::Samples`]: per sample the box rows `dp s` and the rate rows
    /// `a dp + b dp_prev` over `dt / substeps`.
    fn sample_jacobian(&self, jac: &mut [f64]) {
        let (nc, n, m, nq) = (
            self.model.nc,
            self.model.n,
            self.model.substeps,
            self.model.nq,
        );
        let h = self.model.dt / m as f64;
        let sdp = &self.data.dp;
        for smp in 0..self.model.nk * m {
            let base = smp * 4 * nc;
            let hi = (smp / m + 1) * nq;
            for row in jac[base * n..(base + 4 * nc) * n].chunks_exact_mut(n) {
                row[hi..].fill(0.0);
            }
            for c in 0..nc {
                let s = 1.0 / self.model.range[c];
                let (a, b, _, _) = self.rate_coeffs(c, h);
                let cur = (smp * nc + c) * n;
                let prev = (smp >= 1).then(|| ((smp - 1) * nc + c) * n);
                for col in 0..hi {
                    let d = sdp[cur + col];
                    let dprev = prev.map_or(0.0, |p| sdp[p + col]);
                    let du = a * d + b * dprev;
                    jac[(base + c) * n + col] = d * s;
                    jac[(base + nc + c) * n + col] = -d * s;
                    jac[(base + 2 * nc + c) * n + col] = du;
                    jac[(base + 3 * nc + c) * n + col] = -du;
                }
            }
        }
    }
}
