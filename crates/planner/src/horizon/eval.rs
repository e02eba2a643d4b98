//! The cached evaluation of one horizon: sampled states from the design variables, one model pass
//! per point for values and one for derivatives, the cost and its knot gradient.

use softplan_model::algorithms;
use softplan_optim::EvalError;

use super::HorizonProblem;

impl HorizonProblem<'_> {
    #[inline]
    pub(super) fn block<'a>(&'a self, x: &'a [f64], j: isize) -> &'a [f64] {
        let nq = self.c.nq;
        if j < 0 {
            &self.state.x[(-j - 1) as usize]
        } else {
            &x[j as usize * nq..(j as usize + 1) * nq]
        }
    }

    /// Sample index of knot `k`.
    #[inline]
    pub(super) fn knot_sample(&self, k: usize) -> usize {
        k * self.c.m + self.c.m - 1
    }

    pub(super) fn sample_states(&mut self, x: &[f64]) {
        let nq = self.c.nq;
        for k in 0..self.c.nk {
            for j in 0..self.c.m {
                let st = self.c.stencils[j];
                let smp = k * self.c.m + j;
                for i in 0..nq {
                    let (mut q, mut v, mut a) = (0.0, 0.0, 0.0);
                    for s in 0..4 {
                        if st.cq[s] == 0.0 && st.cv[s] == 0.0 && st.ca[s] == 0.0 {
                            continue;
                        }
                        let xv = self.block(x, k as isize - s as isize)[i];
                        q += st.cq[s] * xv;
                        v += st.cv[s] * xv;
                        a += st.ca[s] * xv;
                    }
                    self.d.sq[smp * nq + i] = q;
                    self.d.sv[smp * nq + i] = v;
                    self.d.sa[smp * nq + i] = a;
                }
            }
        }
    }

    pub(super) fn check_x(&self, x: &[f64]) -> Result<(), EvalError> {
        if x.len() != self.c.n {
            return Err(EvalError::new(format!(
                "horizon problem: x has length {}, expected {}",
                x.len(),
                self.c.n
            )));
        }
        Ok(())
    }

    /// The values at `x`. When the values of the last new points were each followed by a
    /// derivative request at the same point (an SQP accepting full steps), this makes the
    /// derivative pass at once (it gives the values too) instead of a value pass now and the
    /// derivative pass after it; a point whose derivatives are then not asked for ends that.
    pub(super) fn ensure_values(&mut self, x: &[f64]) -> Result<(), EvalError> {
        if self.d.values_ok && self.d.cx == x {
            return Ok(());
        }
        if self.d.speculative {
            // The last point's derivatives were made for nothing.
            self.d.eager = false;
            self.d.speculative = false;
        }
        if self.d.eager {
            self.derivative_pass(x)?;
            self.d.speculative = true;
            return Ok(());
        }
        self.check_x(x)?;
        self.d.cx.copy_from_slice(x);
        self.d.derivs_ok = false;
        self.d.values_ok = false;
        self.sample_states(x);
        let (nq, nc) = (self.c.nq, self.c.nc);
        for smp in 0..self.c.nk * self.c.m {
            let r = smp * nq..(smp + 1) * nq;
            if smp % self.c.m == self.c.m - 1 {
                let tip = algorithms::forward_kinematics(
                    self.c.model,
                    &mut self.d.data,
                    &self.d.sq[r.clone()],
                )
                .map_err(|e| EvalError::new(e.to_string()))?;
                self.d.tips[smp / self.c.m] = [tip.position[0], tip.position[1], tip.position[2]];
            }
            let p = algorithms::pressures(
                self.c.model,
                &mut self.d.data,
                &self.d.sq[r.clone()],
                &self.d.sv[r.clone()],
                &self.d.sa[r],
            )
            .map_err(|e| EvalError::new(e.to_string()))?;
            self.d.sp[smp * nc..(smp + 1) * nc].copy_from_slice(p.as_slice());
            self.torque_rows(smp);
        }
        self.d.evaluations += 1;
        self.d.values_ok = true;
        Ok(())
    }

    pub(super) fn ensure_derivatives(&mut self, x: &[f64]) -> Result<(), EvalError> {
        if self.d.derivs_ok && self.d.cx == x {
            self.d.speculative = false;
            return Ok(());
        }
        // A value pass at this very point followed by this request: make both at once next time.
        self.d.eager = self.d.values_ok && self.d.cx == x;
        self.d.speculative = false;
        self.derivative_pass(x)
    }

    /// One model pass over the horizon for values and derivatives at `x`.
    fn derivative_pass(&mut self, x: &[f64]) -> Result<(), EvalError> {
        self.check_x(x)?;
        self.d.cx.copy_from_slice(x);
        self.d.values_ok = false;
        self.d.derivs_ok = false;
        self.sample_states(x);
        let (nq, nc, n) = (self.c.nq, self.c.nc, self.c.n);
        // `sdp` and `sdh` are not cleared: the blocks written below depend only on the sizes and
        // the stencils, never on `x`, so every other entry stays the zero of construction.
        for smp in 0..self.c.nk * self.c.m {
            let (k, j) = (smp / self.c.m, smp % self.c.m);
            let r = smp * nq..(smp + 1) * nq;
            if j == self.c.m - 1 {
                let tip =
                    algorithms::tip_jacobian(self.c.model, &mut self.d.data, &self.d.sq[r.clone()])
                        .map_err(|e| EvalError::new(e.to_string()))?;
                self.d.tips[k] = [tip.position[0], tip.position[1], tip.position[2]];
                for row in 0..3 {
                    for col in 0..nq {
                        self.d.jac[(k * 3 + row) * nq + col] = self.d.data.tip_jacobian[(row, col)];
                    }
                }
            }
            let p = algorithms::pressures_and_derivatives(
                self.c.model,
                &mut self.d.data,
                &self.d.sq[r.clone()],
                &self.d.sv[r.clone()],
                &self.d.sa[r],
            )
            .map_err(|e| EvalError::new(e.to_string()))?;
            self.d.sp[smp * nc..(smp + 1) * nc].copy_from_slice(p.as_slice());
            self.torque_rows(smp);
            let st = self.c.stencils[j];
            for s in 0..4 {
                let b = k as isize - s as isize;
                let (cq, cv, ca) = (st.cq[s], st.cv[s], st.ca[s]);
                if b < 0 || (cq == 0.0 && cv == 0.0 && ca == 0.0) {
                    continue;
                }
                let b = b as usize;
                for i in 0..nq {
                    for c in 0..nq {
                        self.d.dmat[i * nq + c] = cq * self.d.data.dtau_dq[(i, c)]
                            + cv * self.d.data.dtau_dqd[(i, c)]
                            + ca * self.d.data.mass_matrix[(i, c)];
                    }
                }
                let ne = if j == self.c.m - 1 { self.c.ne } else { 0 };
                for e in 0..ne {
                    let w = &self.c.null[e * nq..(e + 1) * nq];
                    let row = &mut self.d.sdh[(k * ne + e) * n..(k * ne + e + 1) * n];
                    for c in 0..nq {
                        let acc: f64 = (0..nq).map(|i| w[i] * self.d.dmat[i * nq + c]).sum();
                        row[b * nq + c] = super::TORQUE_ROW_SCALE * acc;
                    }
                }
                for ch in 0..nc {
                    let nz = &self.c.alloc[self.c.alloc_start[ch]..self.c.alloc_start[ch + 1]];
                    let row = &mut self.d.sdp
                        [(smp * nc + ch) * n + b * nq..(smp * nc + ch) * n + (b + 1) * nq];
                    for (c, out) in row.iter_mut().enumerate() {
                        let mut acc = 0.0;
                        for &(i, a) in nz {
                            acc += a * self.d.dmat[i * nq + c];
                        }
                        *out = acc;
                    }
                }
            }
        }
        self.d.evaluations += 1;
        self.d.values_ok = true;
        self.d.derivs_ok = true;
        Ok(())
    }

    /// The equality rows of sample `smp` (when it is a knot) from the torque of the model pass
    /// just made (`data.tau`): `TORQUE_ROW_SCALE W tau`.
    #[inline]
    fn torque_rows(&mut self, smp: usize) {
        let (nq, ne, m) = (self.c.nq, self.c.ne, self.c.m);
        if smp % m != m - 1 {
            return;
        }
        let k = smp / m;
        for e in 0..ne {
            let w = &self.c.null[e * nq..(e + 1) * nq];
            let v: f64 = (0..nq).map(|i| w[i] * self.d.data.tau[i]).sum();
            self.d.sh[k * ne + e] = super::TORQUE_ROW_SCALE * v;
        }
    }

    pub(super) fn cost_value(&self) -> f64 {
        let nq = self.c.nq;
        let mut f = 0.0;
        for k in 0..self.c.nk {
            let c = &self.d.tips[k];
            let cp = if k == 0 {
                &self.state.tip
            } else {
                &self.d.tips[k - 1]
            };
            for d in 0..3 {
                let e = c[d] - self.target[d];
                f += self.c.w_q[d] * e * e;
                for (wp, w) in &self.future {
                    let e = c[d] - wp[d];
                    f += w * self.c.w_q[d] * e * e;
                }
                let dc = c[d] - cp[d];
                f += self.c.w_h[d] * dc * dc;
            }
            for i in 0..nq {
                let dq = self.x_diff(k, i);
                f += self.c.w_r[i] * dq * dq;
            }
        }
        f
    }

    pub(super) fn knot_gradient(&mut self) {
        let nq = self.c.nq;
        let nk = self.c.nk;
        self.d.kgrad.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..nk {
            let mut gc = [0.0; 3];
            let c = self.d.tips[k];
            let cp = if k == 0 {
                self.state.tip
            } else {
                self.d.tips[k - 1]
            };
            for d in 0..3 {
                gc[d] += 2.0 * self.c.w_q[d] * (c[d] - self.target[d]);
                for (wp, w) in &self.future {
                    gc[d] += 2.0 * w * self.c.w_q[d] * (c[d] - wp[d]);
                }
                gc[d] += 2.0 * self.c.w_h[d] * (c[d] - cp[d]);
                if k + 1 < nk {
                    gc[d] -= 2.0 * self.c.w_h[d] * (self.d.tips[k + 1][d] - c[d]);
                }
            }
            for i in 0..nq {
                let mut g = 0.0;
                for d in 0..3 {
                    g += self.d.jac[(k * 3 + d) * nq + i] * gc[d];
                }
                self.d.kgrad[k * nq + i] = g;
            }
        }
    }

    /// Scatter knot-level gradient blocks to the design variables through the knot stencil.
    pub(super) fn scatter_gradient(&self, grad: &mut [f64]) {
        let nq = self.c.nq;
        let st = self.knot_stencil();
        grad.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..self.c.nk {
            for s in 0..4 {
                let j = k as isize - s as isize;
                if j < 0 || st.cq[s] == 0.0 {
                    continue;
                }
                let j = j as usize;
                for i in 0..nq {
                    grad[j * nq + i] += st.cq[s] * self.d.kgrad[k * nq + i];
                }
            }
        }
        // The R term acts on the design variables directly.
        for k in 0..self.c.nk {
            for i in 0..nq {
                let g = 2.0 * self.c.w_r[i] * self.x_diff(k, i);
                grad[k * nq + i] += g;
                if k > 0 {
                    grad[(k - 1) * nq + i] -= g;
                }
            }
        }
    }
}
