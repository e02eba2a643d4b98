//! The factorization of the dual method: `G = LLᵀ`, `J = L⁻ᵀQ` and the upper triangle `R` of
//! the QR of `L⁻¹N` over the active normals `N`, with the Givens updates that add and drop one
//! active constraint (`O(n²)` each), and the primal and dual step directions it gives.

use super::{DenseQp, QpData, dot};

impl DenseQp {
    /// `G = LLᵀ` and `J = L⁻ᵀ`; `x = −G⁻¹c`. False if `G` is not positive definite.
    pub(super) fn factor_start(&mut self, data: &QpData<'_>) -> bool {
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
    pub(super) fn directions(&mut self) {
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
    pub(super) fn add_column(&mut self, code: usize, u: f64) {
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
    pub(super) fn drop_column(&mut self, l: usize) {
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
}

/// `(a, b) ← (c a + s b, −s a + c b)` over the first `min(len)` entries.
fn rotate(a: &mut [f64], b: &mut [f64], c: f64, s: f64) {
    for (x, y) in a.iter_mut().zip(b.iter_mut()) {
        let (xa, yb) = (*x, *y);
        *x = c * xa + s * yb;
        *y = -s * xa + c * yb;
    }
}
