//! The cached evaluation of one horizon: sampled states from the design variables, one model pass
//! per point for values and one for derivatives, the pressures with their offset, the torque
//! rows.

use softplan_model::{Data, ModelError, RobotModel, algorithms};
use softplan_optim::EvalError;

use super::HorizonProblem;

/// The pressures of the state `(q, qd, qdd)` less a per-chamber offset,
/// `alloc(tau_ID(q, qd, qdd)) - offset` \[Pa\], into `out` (`nc` entries): the pressures of a
/// horizon's samples (see [`HorizonProblem::set_pressure_offset`]), for a state anywhere.
pub fn offset_pressures(
    model: &dyn RobotModel,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    offset: &[f64],
    out: &mut [f64],
) -> Result<(), ModelError> {
    let p = algorithms::pressures(model, data, q, qd, qdd)?;
    subtract(p.as_slice(), offset, out);
    Ok(())
}

/// `out = p - offset`.
#[inline]
fn subtract(p: &[f64], offset: &[f64], out: &mut [f64]) {
    for ((o, p), off) in out.iter_mut().zip(p).zip(offset) {
        *o = p - off;
    }
}

impl HorizonProblem<'_> {
    /// Sample index of knot `k`.
    #[inline]
    pub(super) fn knot_sample(&self, k: usize) -> usize {
        k * self.model.substeps + self.model.substeps - 1
    }

    pub(super) fn sample_states(&mut self, x: &[f64]) {
        let (nq, m) = (self.model.nq, self.model.substeps);
        for k in 0..self.model.nk {
            for j in 0..m {
                let r = (k * m + j) * nq..(k * m + j + 1) * nq;
                self.model.stencils[j].apply(
                    &self.state,
                    x,
                    k,
                    &mut self.data.q[r.clone()],
                    &mut self.data.qd[r.clone()],
                    &mut self.data.qdd[r],
                );
            }
        }
    }

    pub(super) fn check_x(&self, x: &[f64]) -> Result<(), EvalError> {
        if x.len() != self.model.n {
            return Err(EvalError::new(format!(
                "horizon problem: x has length {}, expected {}",
                x.len(),
                self.model.n
            )));
        }
        Ok(())
    }

    /// The values at `x`. When the values of the last new points were each followed by a
    /// derivative request at the same point (an SQP accepting full steps), this makes the
    /// derivative pass at once (it gives the values too) instead of a value pass now and the
    /// derivative pass after it; a point whose derivatives are then not asked for ends that.
    pub(super) fn ensure_values(&mut self, x: &[f64]) -> Result<(), EvalError> {
        if self.data.values_ok && self.data.cx == x {
            return Ok(());
        }
        if self.data.speculative {
            // The last point's derivatives were made for nothing.
            self.data.eager = false;
            self.data.speculative = false;
        }
        if self.data.eager {
            self.model_pass(x, true)?;
            self.data.speculative = true;
            return Ok(());
        }
        self.model_pass(x, false)
    }

    pub(super) fn ensure_derivatives(&mut self, x: &[f64]) -> Result<(), EvalError> {
        if self.data.derivs_ok && self.data.cx == x {
            self.data.speculative = false;
            return Ok(());
        }
        // A value pass at this very point followed by this request: make both at once next time.
        self.data.eager = self.data.values_ok && self.data.cx == x;
        self.data.speculative = false;
        self.model_pass(x, true)
    }

    /// Start a pass at `x`: check it, drop the caches, sample the states.
    fn begin_pass(&mut self, x: &[f64]) -> Result<(), EvalError> {
        self.check_x(x)?;
        self.data.cx.copy_from_slice(x);
        self.data.values_ok = false;
        self.data.derivs_ok = false;
        self.cost.invalidate();
        self.sample_states(x);
        Ok(())
    }

    /// One model pass over the horizon at `x`: per sample the pressures (and at a knot the tip
    /// and the equality rows), with `derivs` their derivatives (and the tip Jacobian) too.
    fn model_pass(&mut self, x: &[f64], derivs: bool) -> Result<(), EvalError> {
        self.begin_pass(x)?;
        let (nq, nc, m) = (self.model.nq, self.model.nc, self.model.substeps);
        let robot = self.model.robot;
        // `dp` and `deq` are not cleared: the blocks written below depend only on the sizes and
        // the stencils, never on `x`, so every other entry stays the zero of construction.
        for smp in 0..self.model.nk * m {
            let (k, j) = (smp / m, smp % m);
            let r = smp * nq..(smp + 1) * nq;
            let d = &mut self.data;
            if j == m - 1 {
                let q = &d.q[r.clone()];
                let tip = if derivs {
                    algorithms::tip_jacobian(robot, &mut d.model, q)
                } else {
                    algorithms::forward_kinematics(robot, &mut d.model, q)
                }
                .map_err(EvalError::from_source)?;
                d.tips[k] = [tip.position[0], tip.position[1], tip.position[2]];
                if derivs {
                    for row in 0..3 {
                        for col in 0..nq {
                            d.tip_jac[(k * 3 + row) * nq + col] = d.model.tip_jacobian[(row, col)];
                        }
                    }
                }
            }
            let (q, qd, qdd) = (&d.q[r.clone()], &d.qd[r.clone()], &d.qdd[r]);
            let p = if derivs {
                algorithms::pressures_and_derivatives(robot, &mut d.model, q, qd, qdd)
            } else {
                algorithms::pressures(robot, &mut d.model, q, qd, qdd)
            }
            .map_err(EvalError::from_source)?;
            subtract(
                p.as_slice(),
                &self.offset,
                &mut d.p[smp * nc..(smp + 1) * nc],
            );
            self.torque_rows(smp);
            if derivs {
                self.sample_derivatives(k, j);
            }
        }
        self.data.evaluations += 1;
        self.data.values_ok = true;
        self.data.derivs_ok = derivs;
        Ok(())
    }

    /// The pressure (and, at a knot, equality-row) derivatives of sample `j` of interval `k`
    /// from the model pass just made: the chain rule `cq_s dtau/dq + cv_s dtau/dqd + ca_s M` for
    /// each block `X_{k-s}` the stencil reaches, through the allocation's nonzeros.
    fn sample_derivatives(&mut self, k: usize, j: usize) {
        let (nq, nc, n, m) = (
            self.model.nq,
            self.model.nc,
            self.model.n,
            self.model.substeps,
        );
        let smp = k * m + j;
        let st = self.model.stencils[j];
        let d = &mut self.data;
        for s in 0..4 {
            let b = k as isize - s as isize;
            let (cq, cv, ca) = (st.cq[s], st.cv[s], st.ca[s]);
            if b < 0 || (cq == 0.0 && cv == 0.0 && ca == 0.0) {
                continue;
            }
            let b = b as usize;
            for i in 0..nq {
                for c in 0..nq {
                    d.dmat[i * nq + c] = cq * d.model.dtau_dq[(i, c)]
                        + cv * d.model.dtau_dqd[(i, c)]
                        + ca * d.model.mass_matrix[(i, c)];
                }
            }
            let ne = if j == m - 1 { self.model.ne } else { 0 };
            for e in 0..ne {
                let w = &self.model.null[e * nq..(e + 1) * nq];
                let row = &mut d.deq[(k * ne + e) * n..(k * ne + e + 1) * n];
                for c in 0..nq {
                    let acc: f64 = (0..nq).map(|i| w[i] * d.dmat[i * nq + c]).sum();
                    row[b * nq + c] = super::TORQUE_ROW_SCALE * acc;
                }
            }
            for ch in 0..nc {
                let nz =
                    &self.model.alloc[self.model.alloc_start[ch]..self.model.alloc_start[ch + 1]];
                let row =
                    &mut d.dp[(smp * nc + ch) * n + b * nq..(smp * nc + ch) * n + (b + 1) * nq];
                for (c, out) in row.iter_mut().enumerate() {
                    let mut acc = 0.0;
                    for &(i, a) in nz {
                        acc += a * d.dmat[i * nq + c];
                    }
                    *out = acc;
                }
            }
        }
    }

    /// The equality rows of sample `smp` (when it is a knot) from the torque of the model pass
    /// just made (`data.tau`): `TORQUE_ROW_SCALE W tau`.
    #[inline]
    fn torque_rows(&mut self, smp: usize) {
        let (nq, ne, m) = (self.model.nq, self.model.ne, self.model.substeps);
        if smp % m != m - 1 {
            return;
        }
        let k = smp / m;
        for e in 0..ne {
            let w = &self.model.null[e * nq..(e + 1) * nq];
            let v: f64 = (0..nq).map(|i| w[i] * self.data.model.tau[i]).sum();
            self.data.eq[k * ne + e] = super::TORQUE_ROW_SCALE * v;
        }
    }
}
