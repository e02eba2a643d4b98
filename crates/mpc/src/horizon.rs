//! The horizon solved at every tick: Eq. 2's constraints from the measured state, a tracking (or
//! goal) cost, and the disturbance estimate in the inverse dynamics.
//!
//! Layout. `x = [P_0, ..., P_{N-1}]`, `N` blocks of `nq` control points of a uniform cubic
//! B-spline with spacing `h` (the planner's [`Scheme::Bspline`]); the carried blocks
//! `P_{-1}, P_{-2}, P_{-3}` reproduce the predicted state `(q_0, qd_0, qdd_0)` at `now` exactly
//! ([`Stencil::carried_from_state`]), so the motion starts from the measurement. Knot `k` is at
//! `now + (k + 1) h`. Samples: the middle and the end of every interval (`2 N`).
//!
//! Pressures at a sample: `p = alloc(tau_ID(q, qd, qdd) - d) = alloc(tau_ID) - A d` with the
//! disturbance estimate `d` (the plant is `M qdd + C qd + G + K q + D qd = K_prs p + d`).
//!
//! Rows, `4 nc` per sample, divided by the chamber's range: `p - p_hi`, `p_lo - p`, and the lag
//! command `u = p + tau_p (p - p_prev) / (h / 2)` within `[p_lo, p_hi]` (the rate bound of
//! Eq. 2, [`softplan_planner::RateLimit::Lag`]); `p_prev` of the first sample is the pressure at
//! `now`. Joint limits are the variable bounds (the B-spline's control points bound its
//! convex hull).
//!
//! Cost: a sum of squared residuals, `w_tip |c_k - c_ref|^2 + w_q |q_k - q_ref|^2 +
//! w_v |qd_k - qd_ref|^2` over the knots; its gradient `2 J^T r` and Gauss-Newton Hessian
//! `2 J^T J` are exact up to the tip's second derivatives.

use softplan_model::{Data, PressureActuation, RobotModel, algorithms};
use softplan_optim::{
    Constraints, Cost, Domain, EvalError, GaussNewtonHessian, Gradient, Jacobians, Problem,
};
use softplan_planner::{Scheme, Stencil};

use crate::settings::MpcSettings;

/// The targets of one knot.
#[derive(Clone, Debug)]
pub(crate) struct KnotRef {
    pub(crate) tip: [f64; 3],
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
}

/// One horizon: constants, the state of the current solve, and the evaluation caches (nothing
/// allocates after construction).
#[derive(Debug)]
pub(crate) struct Horizon<'m> {
    model: &'m dyn RobotModel,
    act: &'m PressureActuation,
    pub(crate) nq: usize,
    nc: usize,
    pub(crate) nk: usize,
    n: usize,
    pub(crate) h: f64,
    stencils: [Stencil; 2],
    lower: Vec<f64>,
    upper: Vec<f64>,
    p_lo: Vec<f64>,
    p_hi: Vec<f64>,
    range: Vec<f64>,
    tau_p: Vec<f64>,
    sw: [f64; 3],
    // state of the solve
    pub(crate) carried: [Vec<f64>; 3],
    pub(crate) p_now: Vec<f64>,
    /// `A d` per chamber.
    pub(crate) ad: Vec<f64>,
    pub(crate) refs: Vec<KnotRef>,
    // caches
    data: Data,
    cx: Vec<f64>,
    values_ok: bool,
    derivs_ok: bool,
    sq: Vec<f64>,
    sv: Vec<f64>,
    sa: Vec<f64>,
    sp: Vec<f64>,
    sdp: Vec<f64>,
    tips: Vec<[f64; 3]>,
    jtip: Vec<f64>,
    res: Vec<f64>,
    jres: Vec<f64>,
    dmat: Vec<f64>,
}

const RATE: usize = 2; // samples per interval

impl<'m> Horizon<'m> {
    pub(crate) fn new(
        model: &'m dyn RobotModel,
        act: &'m PressureActuation,
        s: &MpcSettings,
    ) -> Self {
        let nq = model.nq();
        let nc = act.num_chambers();
        let nk = s.knots;
        let n = nk * nq;
        let h = s.knot_dt_s;
        let ns = RATE * nk;
        let lim = model.limits();
        let (mut lower, mut upper) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for _ in 0..nk {
            lower.extend_from_slice(&lim.lower);
            upper.extend_from_slice(&lim.upper);
        }
        let ch = act.chambers();
        let range: Vec<f64> = ch.iter().map(|c| c.p_max - c.p_min).collect();
        let mg = s.pressure_margin;
        let nres = nk * (3 + 2 * nq);
        Horizon {
            model,
            act,
            nq,
            nc,
            nk,
            n,
            h,
            stencils: [
                Stencil::new(Scheme::Bspline, h, 0.5),
                Stencil::new(Scheme::Bspline, h, 1.0),
            ],
            lower,
            upper,
            p_lo: ch
                .iter()
                .zip(&range)
                .map(|(c, r)| c.p_min + mg * r)
                .collect(),
            p_hi: ch
                .iter()
                .zip(&range)
                .map(|(c, r)| c.p_max - mg * r)
                .collect(),
            range,
            tau_p: ch.iter().map(|c| c.tau_p).collect(),
            sw: [
                s.weights.tip.sqrt(),
                s.weights.joint.sqrt(),
                s.weights.velocity.sqrt(),
            ],
            carried: [vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]],
            p_now: vec![0.0; nc],
            ad: vec![0.0; nc],
            refs: vec![
                KnotRef {
                    tip: [0.0; 3],
                    q: vec![0.0; nq],
                    qd: vec![0.0; nq],
                };
                nk
            ],
            data: model.create_data(),
            cx: vec![f64::NAN; n],
            values_ok: false,
            derivs_ok: false,
            sq: vec![0.0; ns * nq],
            sv: vec![0.0; ns * nq],
            sa: vec![0.0; ns * nq],
            sp: vec![0.0; ns * nc],
            sdp: vec![0.0; ns * nc * n],
            tips: vec![[0.0; 3]; nk],
            jtip: vec![0.0; nk * 3 * nq],
            res: vec![0.0; nres],
            jres: vec![0.0; nres * n],
            dmat: vec![0.0; nq * nq],
        }
    }

    /// The state or targets changed: drop the caches.
    pub(crate) fn invalidate(&mut self) {
        self.values_ok = false;
        self.derivs_ok = false;
    }

    /// Clamp `x` into the bounds.
    pub(crate) fn clamp(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = v.clamp(self.lower[i], self.upper[i]);
        }
    }

    #[inline]
    fn block<'a>(carried: &'a [Vec<f64>; 3], x: &'a [f64], nq: usize, j: isize) -> &'a [f64] {
        if j < 0 {
            &carried[(-j - 1) as usize]
        } else {
            &x[j as usize * nq..(j as usize + 1) * nq]
        }
    }

    /// `(q, qd, qdd)` of the spline `x` with carried blocks `carried` at fraction `u` of
    /// interval `k` into the buffers.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn state_at_with(
        &self,
        carried: &[Vec<f64>; 3],
        x: &[f64],
        k: usize,
        u: f64,
        q: &mut [f64],
        v: &mut [f64],
        a: &mut [f64],
    ) {
        let st = Stencil::new(Scheme::Bspline, self.h, u);
        for i in 0..self.nq {
            let (mut qq, mut vv, mut aa) = (0.0, 0.0, 0.0);
            for s in 0..4 {
                let xv = Self::block(carried, x, self.nq, k as isize - s as isize)[i];
                qq += st.cq[s] * xv;
                vv += st.cv[s] * xv;
                aa += st.ca[s] * xv;
            }
            q[i] = qq;
            v[i] = vv;
            a[i] = aa;
        }
    }

    /// Pressures `alloc(tau_ID) - ad` of a state into `p` (`ad = A d` per chamber).
    pub(crate) fn pressures_with(
        &mut self,
        q: &[f64],
        v: &[f64],
        a: &[f64],
        ad: &[f64],
        p: &mut [f64],
    ) -> Result<(), softplan_model::ModelError> {
        let pr = algorithms::pressures(self.model, &mut self.data, q, v, a)?;
        for c in 0..self.nc {
            p[c] = pr[c] - ad[c];
        }
        Ok(())
    }

    fn sample_states(&mut self, x: &[f64]) {
        let nq = self.nq;
        for k in 0..self.nk {
            for (j, st) in self.stencils.iter().enumerate() {
                let smp = RATE * k + j;
                for i in 0..nq {
                    let (mut q, mut v, mut a) = (0.0, 0.0, 0.0);
                    for s in 0..4 {
                        let xv = Self::block(&self.carried, x, nq, k as isize - s as isize)[i];
                        q += st.cq[s] * xv;
                        v += st.cv[s] * xv;
                        a += st.ca[s] * xv;
                    }
                    self.sq[smp * nq + i] = q;
                    self.sv[smp * nq + i] = v;
                    self.sa[smp * nq + i] = a;
                }
            }
        }
    }

    fn ensure(&mut self, x: &[f64], derivs: bool) -> Result<(), EvalError> {
        if x.len() != self.n {
            return Err(EvalError::new(format!(
                "mpc horizon: x has length {}, expected {}",
                x.len(),
                self.n
            )));
        }
        if self.cx == x && (self.derivs_ok || (!derivs && self.values_ok)) {
            return Ok(());
        }
        self.cx.copy_from_slice(x);
        self.values_ok = false;
        self.derivs_ok = false;
        self.sample_states(x);
        let (nq, nc, n) = (self.nq, self.nc, self.n);
        if derivs {
            self.sdp.iter_mut().for_each(|v| *v = 0.0);
            self.jres.iter_mut().for_each(|v| *v = 0.0);
        }
        let a_mat = self.act.allocation_matrix();
        let m = |e: softplan_model::ModelError| EvalError::new(e.to_string());
        for smp in 0..RATE * self.nk {
            let (k, j) = (smp / RATE, smp % RATE);
            let r = smp * nq..(smp + 1) * nq;
            if j == RATE - 1 {
                let tip = if derivs {
                    let t =
                        algorithms::tip_jacobian(self.model, &mut self.data, &self.sq[r.clone()])
                            .map_err(m)?;
                    let t = [t.position[0], t.position[1], t.position[2]];
                    for row in 0..3 {
                        for col in 0..nq {
                            self.jtip[(k * 3 + row) * nq + col] =
                                self.data.tip_jacobian[(row, col)];
                        }
                    }
                    t
                } else {
                    let t = algorithms::forward_kinematics(
                        self.model,
                        &mut self.data,
                        &self.sq[r.clone()],
                    )
                    .map_err(m)?;
                    [t.position[0], t.position[1], t.position[2]]
                };
                self.tips[k] = tip;
            }
            let p = if derivs {
                algorithms::pressures_and_derivatives(
                    self.model,
                    &mut self.data,
                    &self.sq[r.clone()],
                    &self.sv[r.clone()],
                    &self.sa[r],
                )
            } else {
                algorithms::pressures(
                    self.model,
                    &mut self.data,
                    &self.sq[r.clone()],
                    &self.sv[r.clone()],
                    &self.sa[r],
                )
            }
            .map_err(m)?;
            for c in 0..nc {
                self.sp[smp * nc + c] = p[c] - self.ad[c];
            }
            if derivs {
                let st = self.stencils[j];
                for s in 0..4 {
                    let b = k as isize - s as isize;
                    let (cq, cv, ca) = (st.cq[s], st.cv[s], st.ca[s]);
                    if b < 0 || (cq == 0.0 && cv == 0.0 && ca == 0.0) {
                        continue;
                    }
                    let b = b as usize;
                    for i in 0..nq {
                        for c in 0..nq {
                            self.dmat[i * nq + c] = cq * self.data.dtau_dq[(i, c)]
                                + cv * self.data.dtau_dqd[(i, c)]
                                + ca * self.data.mass_matrix[(i, c)];
                        }
                    }
                    for ch in 0..nc {
                        let row = &mut self.sdp[(smp * nc + ch) * n..(smp * nc + ch + 1) * n];
                        for c in 0..nq {
                            let mut acc = 0.0;
                            for i in 0..nq {
                                acc += a_mat[(ch, i)] * self.dmat[i * nq + c];
                            }
                            row[b * nq + c] = acc;
                        }
                    }
                }
            }
        }
        // Residuals (and their Jacobian).
        let per = 3 + 2 * nq;
        let st = self.stencils[RATE - 1];
        for k in 0..self.nk {
            let smp = RATE * k + RATE - 1;
            let base = k * per;
            let rf = &self.refs[k];
            for d in 0..3 {
                self.res[base + d] = self.sw[0] * (self.tips[k][d] - rf.tip[d]);
            }
            for i in 0..nq {
                self.res[base + 3 + i] = self.sw[1] * (self.sq[smp * nq + i] - rf.q[i]);
                self.res[base + 3 + nq + i] = self.sw[2] * (self.sv[smp * nq + i] - rf.qd[i]);
            }
            if derivs {
                for s in 0..4 {
                    let b = k as isize - s as isize;
                    if b < 0 {
                        continue;
                    }
                    let b = b as usize;
                    for d in 0..3 {
                        for c in 0..nq {
                            self.jres[(base + d) * n + b * nq + c] =
                                self.sw[0] * self.jtip[(k * 3 + d) * nq + c] * st.cq[s];
                        }
                    }
                    for i in 0..nq {
                        self.jres[(base + 3 + i) * n + b * nq + i] = self.sw[1] * st.cq[s];
                        self.jres[(base + 3 + nq + i) * n + b * nq + i] = self.sw[2] * st.cv[s];
                    }
                }
            }
        }
        self.values_ok = true;
        self.derivs_ok = derivs;
        Ok(())
    }

    /// Lag-command coefficients over half an interval: `u = a p + b p_prev`.
    #[inline]
    fn lag(&self, c: usize) -> (f64, f64) {
        let r = self.tau_p[c] / (self.h / RATE as f64);
        (1.0 + r, -r)
    }
}

impl Domain for Horizon<'_> {
    fn dim(&self) -> usize {
        self.n
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
    }
}

impl Cost for Horizon<'_> {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.ensure(x, false)?;
        Ok(self.res.iter().map(|r| r * r).sum())
    }
}

impl Constraints for Horizon<'_> {
    fn num_ineq(&self) -> usize {
        RATE * self.nk * 4 * self.nc
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.ensure(x, false)?;
        let nc = self.nc;
        for smp in 0..RATE * self.nk {
            let base = smp * 4 * nc;
            for c in 0..nc {
                let s = 1.0 / self.range[c];
                let p = self.sp[smp * nc + c];
                let pp = if smp == 0 {
                    self.p_now[c]
                } else {
                    self.sp[(smp - 1) * nc + c]
                };
                let (a, b) = self.lag(c);
                let u = a * p + b * pp;
                g[base + c] = (p - self.p_hi[c]) * s;
                g[base + nc + c] = (self.p_lo[c] - p) * s;
                g[base + 2 * nc + c] = (u - self.p_hi[c]) * s;
                g[base + 3 * nc + c] = (self.p_lo[c] - u) * s;
            }
        }
        Ok(())
    }
}

impl Gradient for Horizon<'_> {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.ensure(x, true)?;
        let n = self.n;
        grad.iter_mut().for_each(|v| *v = 0.0);
        for (r, row) in self.res.iter().zip(self.jres.chunks_exact(n)) {
            for (g, j) in grad.iter_mut().zip(row) {
                *g += 2.0 * r * j;
            }
        }
        Ok(())
    }
}

impl Jacobians for Horizon<'_> {
    fn ineq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        self.ensure(x, true)?;
        let (nc, n) = (self.nc, self.n);
        for smp in 0..RATE * self.nk {
            let base = smp * 4 * nc;
            for c in 0..nc {
                let s = 1.0 / self.range[c];
                let (a, b) = self.lag(c);
                let cur = (smp * nc + c) * n;
                for col in 0..n {
                    let d = self.sdp[cur + col];
                    let dp = if smp == 0 {
                        0.0
                    } else {
                        self.sdp[((smp - 1) * nc + c) * n + col]
                    };
                    let du = a * d + b * dp;
                    jac[(base + c) * n + col] = d * s;
                    jac[(base + nc + c) * n + col] = -d * s;
                    jac[(base + 2 * nc + c) * n + col] = du * s;
                    jac[(base + 3 * nc + c) * n + col] = -du * s;
                }
            }
        }
        Ok(())
    }
}

impl GaussNewtonHessian for Horizon<'_> {
    fn gauss_newton_hessian(&mut self, x: &[f64], hess: &mut [f64]) -> Result<(), EvalError> {
        self.ensure(x, true)?;
        let n = self.n;
        hess.iter_mut().for_each(|v| *v = 0.0);
        for row in self.jres.chunks_exact(n) {
            for i in 0..n {
                if row[i] == 0.0 {
                    continue;
                }
                for j in 0..n {
                    hess[i * n + j] += 2.0 * row[i] * row[j];
                }
            }
        }
        Ok(())
    }
}

impl Problem for Horizon<'_> {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
    fn as_gauss_newton_hessian(&mut self) -> Option<&mut dyn GaussNewtonHessian> {
        Some(self)
    }
}
