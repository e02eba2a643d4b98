//! One horizon of Eq. 2 as an optimization problem for `softplan-optim`: design variables,
//! the knot scheme, cost, constraints, and their exact derivatives.
//!
//! Layout. `x = [X_0, ..., X_{N-1}]`, `N = T/dt` blocks of `nq` joint values each (knot angles
//! for [`Scheme::BackwardDifference`], B-spline control points for [`Scheme::Bspline`]). Knot `k`
//! (time `t_i + (k+1) dt`) has `q_k, qd_k, qdd_k` from a three-point stencil over
//! `X_k, X_{k-1}, X_{k-2}`, where `X_{-1}, X_{-2}` are carried over from the previous step
//! ([`CarriedState`]).
//!
//! Constraints, `4 * nc` rows per knot, in this order, each divided by the chamber's range
//! `p_max - p_min` (so values are fractions of the range, the same scale for every chamber):
//! `p_k - p_hi`, `p_lo - p_k`, then for [`RateLimit::Lag`] `u_k - p_hi` and `p_lo - u_k` with the
//! lag-compensating command `u_k = p_k + tau_p (p_k - p_{k-1})/dt`, or for
//! [`RateLimit::ConstantBox`] `(pd_k - r)/r` and `(-r - pd_k)/r` with `pd_k = (p_k - p_{k-1})/dt`
//! (the `r` rows are divided by `r` instead). `p_lo`, `p_hi` are the chamber limits moved inwards by
//! the margin. The joint limits are the variable bounds.
//!
//! Derivatives are exact: `p_k = offset + A tau_k` with `A = dp/dtau` (the allocation), and
//! `d tau_k / d X_{k-s} = cq_s dtau/dq + cv_s dtau/dqd + ca_s M` from the model's dual-number
//! `inverse_dynamics_derivatives`; the cost gradient uses the tip Jacobian. One model evaluation
//! per `x` is cached (values, and derivatives on demand), so cost, constraints and their
//! derivatives at the same `x` share it; nothing allocates after construction.

use softplan_model::{Data, PressureActuation, RobotModel, algorithms};
use softplan_optim::{
    Constraints, Cost, Domain, EvalError, GaussNewtonHessian, Gradient, Jacobians, Problem,
};

use crate::error::PlanError;
use crate::settings::{PlannerSettings, RateLimit, Scheme};

/// Weights of `X_k, X_{k-1}, X_{k-2}, X_{k-3}` for a sample's angle, velocity and acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stencil {
    /// Weights of the angle `q`.
    pub cq: [f64; 4],
    /// Weights of the velocity `qd` [1/s].
    pub cv: [f64; 4],
    /// Weights of the acceleration `qdd` [1/s^2].
    pub ca: [f64; 4],
}

impl Stencil {
    /// The stencil of `scheme` at fraction `u` in `(0, 1]` of segment `k` (from knot `k-1` to
    /// knot `k`) for knot spacing `dt`. `u = 1` is knot `k` itself. The backward-difference
    /// scheme exists only at knots (`u = 1`).
    pub fn new(scheme: Scheme, dt: f64, u: f64) -> Self {
        let dt2 = dt * dt;
        match scheme {
            Scheme::BackwardDifference => Stencil {
                cq: [1.0, 0.0, 0.0, 0.0],
                cv: [1.0 / dt, -1.0 / dt, 0.0, 0.0],
                ca: [1.0 / dt2, -2.0 / dt2, 1.0 / dt2, 0.0],
            },
            Scheme::Bspline => {
                // Uniform cubic B-spline basis on control points (X_{k-3}, X_{k-2}, X_{k-1}, X_k).
                let w = 1.0 - u;
                let b = [
                    w * w * w / 6.0,
                    (3.0 * u * u * u - 6.0 * u * u + 4.0) / 6.0,
                    (-3.0 * u * u * u + 3.0 * u * u + 3.0 * u + 1.0) / 6.0,
                    u * u * u / 6.0,
                ];
                let db = [
                    -0.5 * w * w,
                    1.5 * u * u - 2.0 * u,
                    -1.5 * u * u + u + 0.5,
                    0.5 * u * u,
                ];
                let ddb = [w, 3.0 * u - 2.0, 1.0 - 3.0 * u, u];
                // Reorder to (X_k, X_{k-1}, X_{k-2}, X_{k-3}).
                Stencil {
                    cq: [b[3], b[2], b[1], b[0]],
                    cv: [db[3] / dt, db[2] / dt, db[1] / dt, db[0] / dt],
                    ca: [ddb[3] / dt2, ddb[2] / dt2, ddb[1] / dt2, ddb[0] / dt2],
                }
            }
        }
    }

    /// The carried blocks `(X_{-1}, X_{-2}, X_{-3})` that reproduce a knot state
    /// `(q, qd, qdd)` (exactly for the B-spline; the backward scheme keeps `q` and `qd`).
    pub fn carried_from_state(
        scheme: Scheme,
        dt: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> [Vec<f64>; 3] {
        match scheme {
            Scheme::BackwardDifference => {
                let x2: Vec<f64> = q.iter().zip(qd).map(|(q, v)| q - dt * v).collect();
                let x3 = x2.iter().zip(qd).map(|(q, v)| q - dt * v).collect();
                [q.to_vec(), x2, x3]
            }
            Scheme::Bspline => {
                // centre P = q - a dt^2/6; neighbours P +- dt v + a dt^2/2.
                let c: Vec<f64> = q
                    .iter()
                    .zip(qdd)
                    .map(|(q, a)| q - a * dt * dt / 6.0)
                    .collect();
                let side = |sign: f64| -> Vec<f64> {
                    c.iter()
                        .zip(qd.iter().zip(qdd))
                        .map(|(c, (v, a))| c + sign * dt * v + a * dt * dt / 2.0)
                        .collect()
                };
                [side(1.0), c.clone(), side(-1.0)]
            }
        }
    }
}

/// What a horizon solve starts from: the last three design-variable blocks and the last
/// accepted knot's angles, pressures and tip.
#[derive(Clone, Debug, PartialEq)]
pub struct CarriedState {
    /// `X_{-1}, X_{-2}, X_{-3}` [rad].
    pub x: [Vec<f64>; 3],
    /// Angles of the last accepted knot `q_{-1}` [rad].
    pub q: Vec<f64>,
    /// Its chamber pressures `p_{-1}` [Pa].
    pub p: Vec<f64>,
    /// Its tip position `c_{-1}` [m].
    pub tip: [f64; 3],
}

/// The state at one knot.
#[derive(Clone, Debug, PartialEq)]
pub struct KnotState {
    /// Joint angles [rad].
    pub q: Vec<f64>,
    /// Joint velocities [rad/s].
    pub qd: Vec<f64>,
    /// Joint accelerations [rad/s^2].
    pub qdd: Vec<f64>,
    /// Chamber pressures [Pa].
    pub p: Vec<f64>,
    /// Pressure rates `(p_k - p_{k-1})/dt` [Pa/s].
    pub p_dot: Vec<f64>,
    /// Tip position [m].
    pub tip: [f64; 3],
}

/// A carried state of the right sizes, or the setting error naming the field.
fn check_state(state: &CarriedState, nq: usize, nc: usize) -> Result<(), PlanError> {
    for (what, v, len) in [
        ("state.x[0]", &state.x[0], nq),
        ("state.x[1]", &state.x[1], nq),
        ("state.x[2]", &state.x[2], nq),
        ("state.q", &state.q, nq),
        ("state.p", &state.p, nc),
    ] {
        if v.len() != len {
            return Err(PlanError::setting(
                what,
                v.len(),
                &format!("needs {len} entries"),
            ));
        }
    }
    Ok(())
}

#[derive(Clone, Debug)]
enum Rate {
    Lag,
    Box(Vec<f64>),
}

/// Eq. 2 over one horizon (see the module docs for the layout).
#[derive(Debug)]
pub struct HorizonProblem<'m> {
    model: &'m dyn RobotModel,
    act: &'m PressureActuation,
    nq: usize,
    nc: usize,
    nk: usize,
    m: usize,
    n: usize,
    dt: f64,
    stencils: Vec<Stencil>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    w_q: [f64; 3],
    w_r: Vec<f64>,
    w_h: [f64; 3],
    rate: Rate,
    p_lo: Vec<f64>,
    p_hi: Vec<f64>,
    range: Vec<f64>,
    tau_p: Vec<f64>,
    // carried state and targets
    state: CarriedState,
    target: [f64; 3],
    future: Vec<([f64; 3], f64)>,
    // cache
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
    jac: Vec<f64>,
    dmat: Vec<f64>,
    kgrad: Vec<f64>,
    khess: Vec<f64>,
    merge: bool,
    gfull: Vec<f64>,
    jfull: Vec<f64>,
    evaluations: usize,
}

impl<'m> HorizonProblem<'m> {
    /// Build the problem for `model` (which must be pressure driven) from `settings` (validated
    /// here) and the carried `state`; two-sided rows are merged as `settings.merge_two_sided`
    /// says, or when the backend is derivative free. Call [`Self::set_target`] before solving.
    pub fn new(
        model: &'m dyn RobotModel,
        settings: &PlannerSettings,
        state: CarriedState,
    ) -> Result<Self, PlanError> {
        settings.validate(model.nq())?;
        Self::with_state(
            model,
            settings,
            state,
            crate::receding::merged_rows(settings),
        )
    }

    /// [`Self::new`] for settings the caller has validated, with the row merging decided by the
    /// caller.
    pub(crate) fn with_state(
        model: &'m dyn RobotModel,
        settings: &PlannerSettings,
        state: CarriedState,
        merge: bool,
    ) -> Result<Self, PlanError> {
        let nq = model.nq();
        let act = model.pressure_actuation()?;
        let nc = act.num_chambers();
        let nk = settings.knots();
        let m = settings.substeps;
        let n = nk * nq;
        let ns = nk * m;
        let dt = settings.dt_s;
        let lim = model.limits();
        let mut lower = Vec::with_capacity(n);
        let mut upper = Vec::with_capacity(n);
        for _ in 0..nk {
            lower.extend_from_slice(&lim.lower);
            upper.extend_from_slice(&lim.upper);
        }
        let ch = act.chambers();
        let range: Vec<f64> = ch.iter().map(|c| c.p_max - c.p_min).collect();
        let mg = settings.pressure_margin;
        let p_lo = ch
            .iter()
            .zip(&range)
            .map(|(c, r)| c.p_min + mg * r)
            .collect();
        let p_hi = ch
            .iter()
            .zip(&range)
            .map(|(c, r)| c.p_max - mg * r)
            .collect();
        let tau_p: Vec<f64> = ch.iter().map(|c| c.tau_p).collect();
        let rate = match settings.rate_limit {
            RateLimit::Lag => Rate::Lag,
            RateLimit::ConstantBox { rate_pa_s } => Rate::Box(
                (0..nc)
                    .map(|c| rate_pa_s.unwrap_or(range[c] / tau_p[c]) * (1.0 - mg))
                    .collect(),
            ),
        };
        let stencils = (1..=m)
            .map(|j| Stencil::new(settings.scheme, dt, j as f64 / m as f64))
            .collect();
        let full_rows = nk * (4 * nc + if m > 1 { 2 * nc * (m + 1) } else { 0 });
        check_state(&state, nq, nc)?;
        let data = model.create_data();
        Ok(HorizonProblem {
            model,
            act,
            nq,
            nc,
            nk,
            m,
            n,
            dt,
            stencils,
            lower,
            upper,
            w_q: settings.weights.q,
            w_r: settings.weights.r_diag(nq),
            w_h: settings.weights.h,
            rate,
            p_lo,
            p_hi,
            range,
            tau_p,
            state,
            target: [0.0; 3],
            future: Vec::new(),
            data,
            cx: vec![f64::NAN; n],
            values_ok: false,
            derivs_ok: false,
            sq: vec![0.0; ns * nq],
            sv: vec![0.0; ns * nq],
            sa: vec![0.0; ns * nq],
            sp: vec![0.0; ns * nc],
            sdp: vec![0.0; ns * nc * n],
            tips: vec![[0.0; 3]; nk],
            jac: vec![0.0; nk * 3 * nq],
            dmat: vec![0.0; nq * nq],
            kgrad: vec![0.0; n],
            khess: vec![0.0; n * n],
            merge,
            gfull: vec![0.0; full_rows],
            jfull: if merge {
                vec![0.0; full_rows * n]
            } else {
                Vec::new()
            },
            evaluations: 0,
        })
    }

    /// Number of knots `N`.
    pub fn knots(&self) -> usize {
        self.nk
    }
    /// Coordinates per knot.
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// Chambers.
    pub fn nc(&self) -> usize {
        self.nc
    }
    /// Pressure samples per knot interval.
    pub fn substeps(&self) -> usize {
        self.m
    }
    /// Inequality rows per knot: `4 nc`, plus `2 nc (substeps + 1)` when `substeps > 1`; half of
    /// that when the two sides of each bound are merged into one row.
    pub fn rows_per_knot(&self) -> usize {
        let full = self.full_rows_per_knot();
        if self.merge { full / 2 } else { full }
    }

    fn full_rows_per_knot(&self) -> usize {
        4 * self.nc
            + if self.m > 1 {
                2 * self.nc * (self.m + 1)
            } else {
                0
            }
    }

    /// Whether the two sides of each bound share one row, `max(upper, lower)`.
    pub fn merged_rows(&self) -> bool {
        self.merge
    }

    /// `g` in the merged layout from the full one: row `b nc + c` is the larger of the full rows
    /// `2 b nc + c` (upper side) and `2 b nc + nc + c` (lower side).
    fn merge_values(nc: usize, full: &[f64], g: &mut [f64]) {
        for (i, v) in g.iter_mut().enumerate() {
            let (b, c) = (i / nc, i % nc);
            *v = full[2 * b * nc + c].max(full[2 * b * nc + nc + c]);
        }
    }

    /// The sub-step rate stencil of point `j` (0..=m) of a segment: `(point, coefficient)` pairs
    /// of the second-order one-sided (ends) or central (inside) difference, over the segment's
    /// points `0..=m` (point 0 is the previous knot).
    #[inline]
    fn rate_stencil(m: usize, j: usize, h: f64) -> [(usize, f64); 3] {
        let c = 0.5 / h;
        if j == 0 {
            [(0, -3.0 * c), (1, 4.0 * c), (2, -c)]
        } else if j == m {
            [(m, 3.0 * c), (m - 1, -4.0 * c), (m - 2, c)]
        } else {
            [(j + 1, c), (j - 1, -c), (j, 0.0)]
        }
    }

    /// Sample index of point `j` of segment `k` (`None`: the carried pressure).
    #[inline]
    fn point_sample(&self, k: usize, j: usize) -> Option<usize> {
        if j == 0 {
            if k == 0 { None } else { Some(k * self.m - 1) }
        } else {
            Some(k * self.m + j - 1)
        }
    }
    /// The stencil of the knots.
    pub fn knot_stencil(&self) -> Stencil {
        self.stencils[self.m - 1]
    }
    /// Model evaluations (passes over the whole horizon) so far.
    pub fn model_evaluations(&self) -> usize {
        self.evaluations
    }
    /// The carried state.
    pub fn state(&self) -> &CarriedState {
        &self.state
    }

    /// Set the state carried into the next solve.
    pub fn set_state(&mut self, state: CarriedState) -> Result<(), PlanError> {
        check_state(&state, self.nq, self.nc)?;
        self.state = state;
        self.invalidate();
        Ok(())
    }

    /// The warm start of the next horizon from the solution of this one (after
    /// [`Self::advance`] and [`Self::set_state`]): the blocks and the multipliers shifted one
    /// knot forward, the last block repeated (crocoddyl's `circularAppend`), clamped into the
    /// bounds.
    pub fn shifted_warm_start(&self, report: &softplan_optim::Report) -> softplan_optim::WarmStart {
        let mut w = softplan_optim::WarmStart::from_report(report);
        w.shift(self.nq, self.rows_per_knot(), 0);
        self.clamp(&mut w.x);
        w
    }

    /// Set the tip target `c_e` and the future way points with their (relative) weights: each
    /// adds `w (c - c_f)^T Q (c - c_f)` per knot.
    pub fn set_target(&mut self, target: [f64; 3], future: &[([f64; 3], f64)]) {
        self.target = target;
        self.future.clear();
        self.future.extend_from_slice(future);
        self.invalidate();
    }

    fn invalidate(&mut self) {
        self.values_ok = false;
        self.derivs_ok = false;
    }

    /// A start that holds the current configuration: every block set to `X_{-1}`, clamped into
    /// the bounds.
    pub fn hold_start(&self) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.n);
        for _ in 0..self.nk {
            x.extend_from_slice(&self.state.x[0]);
        }
        self.clamp(&mut x);
        x
    }

    /// Clamp `x` into the variable bounds.
    pub fn clamp(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = v.clamp(self.lower[i], self.upper[i]);
        }
    }

    #[inline]
    fn block<'a>(&'a self, x: &'a [f64], j: isize) -> &'a [f64] {
        let nq = self.nq;
        if j < 0 {
            &self.state.x[(-j - 1) as usize]
        } else {
            &x[j as usize * nq..(j as usize + 1) * nq]
        }
    }

    /// Sample index of knot `k`.
    #[inline]
    fn knot_sample(&self, k: usize) -> usize {
        k * self.m + self.m - 1
    }

    fn sample_states(&mut self, x: &[f64]) {
        let nq = self.nq;
        for k in 0..self.nk {
            for j in 0..self.m {
                let st = self.stencils[j];
                let smp = k * self.m + j;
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
                    self.sq[smp * nq + i] = q;
                    self.sv[smp * nq + i] = v;
                    self.sa[smp * nq + i] = a;
                }
            }
        }
    }

    fn check_x(&self, x: &[f64]) -> Result<(), EvalError> {
        if x.len() != self.n {
            return Err(EvalError::new(format!(
                "horizon problem: x has length {}, expected {}",
                x.len(),
                self.n
            )));
        }
        Ok(())
    }

    fn ensure_values(&mut self, x: &[f64]) -> Result<(), EvalError> {
        if self.values_ok && self.cx == x {
            return Ok(());
        }
        self.check_x(x)?;
        self.cx.copy_from_slice(x);
        self.derivs_ok = false;
        self.values_ok = false;
        self.sample_states(x);
        let (nq, nc) = (self.nq, self.nc);
        for smp in 0..self.nk * self.m {
            let r = smp * nq..(smp + 1) * nq;
            if smp % self.m == self.m - 1 {
                let tip =
                    algorithms::forward_kinematics(self.model, &mut self.data, &self.sq[r.clone()])
                        .map_err(|e| EvalError::new(e.to_string()))?;
                self.tips[smp / self.m] = [tip.position[0], tip.position[1], tip.position[2]];
            }
            let p = algorithms::pressures(
                self.model,
                &mut self.data,
                &self.sq[r.clone()],
                &self.sv[r.clone()],
                &self.sa[r],
            )
            .map_err(|e| EvalError::new(e.to_string()))?;
            self.sp[smp * nc..(smp + 1) * nc].copy_from_slice(p.as_slice());
        }
        self.evaluations += 1;
        self.values_ok = true;
        Ok(())
    }

    fn ensure_derivatives(&mut self, x: &[f64]) -> Result<(), EvalError> {
        if self.derivs_ok && self.cx == x {
            return Ok(());
        }
        self.check_x(x)?;
        self.cx.copy_from_slice(x);
        self.values_ok = false;
        self.derivs_ok = false;
        self.sample_states(x);
        let (nq, nc, n) = (self.nq, self.nc, self.n);
        self.sdp.iter_mut().for_each(|v| *v = 0.0);
        let a_mat = self.act.allocation_matrix();
        for smp in 0..self.nk * self.m {
            let (k, j) = (smp / self.m, smp % self.m);
            let r = smp * nq..(smp + 1) * nq;
            if j == self.m - 1 {
                let tip = algorithms::tip_jacobian(self.model, &mut self.data, &self.sq[r.clone()])
                    .map_err(|e| EvalError::new(e.to_string()))?;
                self.tips[k] = [tip.position[0], tip.position[1], tip.position[2]];
                for row in 0..3 {
                    for col in 0..nq {
                        self.jac[(k * 3 + row) * nq + col] = self.data.tip_jacobian[(row, col)];
                    }
                }
            }
            let p = algorithms::pressures_and_derivatives(
                self.model,
                &mut self.data,
                &self.sq[r.clone()],
                &self.sv[r.clone()],
                &self.sa[r],
            )
            .map_err(|e| EvalError::new(e.to_string()))?;
            self.sp[smp * nc..(smp + 1) * nc].copy_from_slice(p.as_slice());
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
        self.evaluations += 1;
        self.values_ok = true;
        self.derivs_ok = true;
        Ok(())
    }

    fn cost_value(&self) -> f64 {
        let nq = self.nq;
        let mut f = 0.0;
        for k in 0..self.nk {
            let c = &self.tips[k];
            let cp = if k == 0 {
                &self.state.tip
            } else {
                &self.tips[k - 1]
            };
            for d in 0..3 {
                let e = c[d] - self.target[d];
                f += self.w_q[d] * e * e;
                for (wp, w) in &self.future {
                    let e = c[d] - wp[d];
                    f += w * self.w_q[d] * e * e;
                }
                let dc = c[d] - cp[d];
                f += self.w_h[d] * dc * dc;
            }
            for i in 0..nq {
                let dq = self.x_diff(k, i);
                f += self.w_r[i] * dq * dq;
            }
        }
        f
    }

    /// `X_k - X_{k-1}` of coordinate `i` at the cached `x` (the R term).
    #[inline]
    fn x_diff(&self, k: usize, i: usize) -> f64 {
        let nq = self.nq;
        let prev = if k == 0 {
            self.state.x[0][i]
        } else {
            self.cx[(k - 1) * nq + i]
        };
        self.cx[k * nq + i] - prev
    }

    /// Pressure of chamber `c` at sample `smp - back` (`back` = 1 or `m`), or the carried one
    /// before the horizon.
    #[inline]
    fn p_at(&self, smp: usize, back: usize, c: usize) -> f64 {
        if smp < back {
            self.state.p[c]
        } else {
            self.sp[(smp - back) * self.nc + c]
        }
    }

    /// `(a, b, off_hi, off_lo)` of the rate rows over a spacing `h`: upper row
    /// `a p + b p_prev + off_hi`, lower row `-(a p + b p_prev) + off_lo`.
    #[inline]
    fn rate_coeffs(&self, c: usize, h: f64) -> (f64, f64, f64, f64) {
        match &self.rate {
            Rate::Lag => {
                let s = 1.0 / self.range[c];
                let r = self.tau_p[c] / h;
                ((1.0 + r) * s, -r * s, -self.p_hi[c] * s, self.p_lo[c] * s)
            }
            Rate::Box(rt) => {
                let a = 1.0 / (h * rt[c]);
                (a, -a, -1.0, -1.0)
            }
        }
    }

    fn ineq_values(&mut self, g: &mut [f64]) {
        if self.merge {
            let mut full = std::mem::take(&mut self.gfull);
            self.ineq_full(&mut full);
            Self::merge_values(self.nc, &full, g);
            self.gfull = full;
        } else {
            self.ineq_full(g);
        }
    }

    /// The inequality rows in the full layout (both sides).
    fn ineq_full(&self, g: &mut [f64]) {
        let (nc, m) = (self.nc, self.m);
        let rows = self.full_rows_per_knot();
        let h = self.dt / m as f64;
        for k in 0..self.nk {
            let base = k * rows;
            let ks = self.knot_sample(k);
            for c in 0..nc {
                let p = self.sp[ks * nc + c];
                let s = 1.0 / self.range[c];
                g[base + c] = (p - self.p_hi[c]) * s;
                g[base + nc + c] = (self.p_lo[c] - p) * s;
                let (a, b, oh, ol) = self.rate_coeffs(c, self.dt);
                let pp = self.p_at(ks, m, c);
                g[base + 2 * nc + c] = a * p + b * pp + oh;
                g[base + 3 * nc + c] = -(a * p + b * pp) + ol;
                if m > 1 {
                    let pt = |j: usize| match self.point_sample(k, j) {
                        Some(i) => self.sp[i * nc + c],
                        None => self.state.p[c],
                    };
                    for j in 0..=m {
                        let pd: f64 = Self::rate_stencil(m, j, h)
                            .iter()
                            .map(|&(i, w)| w * pt(i))
                            .sum();
                        let r = base + 4 * nc + 2 * nc * j;
                        let (hi, lo) = self.rate_rows(c, pt(j), pd);
                        g[r + c] = hi;
                        g[r + nc + c] = lo;
                    }
                }
            }
        }
    }

    /// Upper and lower rate rows for pressure `p` and rate `pd` of chamber `c`.
    #[inline]
    fn rate_rows(&self, c: usize, p: f64, pd: f64) -> (f64, f64) {
        match &self.rate {
            Rate::Lag => {
                let s = 1.0 / self.range[c];
                let u = p + self.tau_p[c] * pd;
                ((u - self.p_hi[c]) * s, (self.p_lo[c] - u) * s)
            }
            Rate::Box(r) => ((pd - r[c]) / r[c], (-r[c] - pd) / r[c]),
        }
    }

    /// `(d row / d p, d row / d pd)` of the upper rate row (the lower one is its negative).
    #[inline]
    fn rate_row_weights(&self, c: usize) -> (f64, f64) {
        match &self.rate {
            Rate::Lag => {
                let s = 1.0 / self.range[c];
                (s, self.tau_p[c] * s)
            }
            Rate::Box(r) => (0.0, 1.0 / r[c]),
        }
    }

    /// The knot states at `x` (angles, velocities, accelerations, pressures, rates, tips).
    pub fn knots_at(&mut self, x: &[f64]) -> Result<Vec<KnotState>, PlanError> {
        self.ensure_values(x)
            .map_err(|e| PlanError::setting("x", x.len(), &e.to_string()))?;
        let (nq, nc) = (self.nq, self.nc);
        Ok((0..self.nk)
            .map(|k| {
                let s = self.knot_sample(k);
                KnotState {
                    q: self.sq[s * nq..(s + 1) * nq].to_vec(),
                    qd: self.sv[s * nq..(s + 1) * nq].to_vec(),
                    qdd: self.sa[s * nq..(s + 1) * nq].to_vec(),
                    p: self.sp[s * nc..(s + 1) * nc].to_vec(),
                    p_dot: (0..nc)
                        .map(|c| (self.sp[s * nc + c] - self.p_at(s, self.m, c)) / self.dt)
                        .collect(),
                    tip: self.tips[k],
                }
            })
            .collect())
    }

    /// The state carried into the next solve after accepting the first knot of `x`.
    pub fn advance(&mut self, x: &[f64]) -> Result<(CarriedState, KnotState), PlanError> {
        let first = self.knots_at(x)?.swap_remove(0);
        let next = CarriedState {
            x: [
                x[..self.nq].to_vec(),
                self.state.x[0].clone(),
                self.state.x[1].clone(),
            ],
            q: first.q.clone(),
            p: first.p.clone(),
            tip: first.tip,
        };
        Ok((next, first))
    }

    fn knot_gradient(&mut self) {
        let nq = self.nq;
        let nk = self.nk;
        self.kgrad.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..nk {
            let mut gc = [0.0; 3];
            let c = self.tips[k];
            let cp = if k == 0 {
                self.state.tip
            } else {
                self.tips[k - 1]
            };
            for d in 0..3 {
                gc[d] += 2.0 * self.w_q[d] * (c[d] - self.target[d]);
                for (wp, w) in &self.future {
                    gc[d] += 2.0 * w * self.w_q[d] * (c[d] - wp[d]);
                }
                gc[d] += 2.0 * self.w_h[d] * (c[d] - cp[d]);
                if k + 1 < nk {
                    gc[d] -= 2.0 * self.w_h[d] * (self.tips[k + 1][d] - c[d]);
                }
            }
            for i in 0..nq {
                let mut g = 0.0;
                for d in 0..3 {
                    g += self.jac[(k * 3 + d) * nq + i] * gc[d];
                }
                self.kgrad[k * nq + i] = g;
            }
        }
    }

    /// Scatter knot-level gradient blocks to the design variables through the knot stencil.
    fn scatter_gradient(&self, grad: &mut [f64]) {
        let nq = self.nq;
        let st = self.knot_stencil();
        grad.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..self.nk {
            for s in 0..4 {
                let j = k as isize - s as isize;
                if j < 0 || st.cq[s] == 0.0 {
                    continue;
                }
                let j = j as usize;
                for i in 0..nq {
                    grad[j * nq + i] += st.cq[s] * self.kgrad[k * nq + i];
                }
            }
        }
        // The R term acts on the design variables directly.
        for k in 0..self.nk {
            for i in 0..nq {
                let g = 2.0 * self.w_r[i] * self.x_diff(k, i);
                grad[k * nq + i] += g;
                if k > 0 {
                    grad[(k - 1) * nq + i] -= g;
                }
            }
        }
    }
}

impl Domain for HorizonProblem<'_> {
    fn dim(&self) -> usize {
        self.n
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lower, &self.upper)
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
        self.nk * self.rows_per_knot()
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.ensure_values(x)?;
        self.ineq_values(g);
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
        if self.merge {
            let (nc, n) = (self.nc, self.n);
            let mut gf = std::mem::take(&mut self.gfull);
            let mut jf = std::mem::take(&mut self.jfull);
            self.ineq_full(&mut gf);
            self.jacobian_full(&mut jf);
            for i in 0..jac.len() / n {
                let (b, c) = (i / nc, i % nc);
                let (up, lo) = (2 * b * nc + c, 2 * b * nc + nc + c);
                let src = if gf[up] >= gf[lo] { up } else { lo };
                jac[i * n..(i + 1) * n].copy_from_slice(&jf[src * n..(src + 1) * n]);
            }
            self.gfull = gf;
            self.jfull = jf;
        } else {
            self.jacobian_full(jac);
        }
        Ok(())
    }
}

impl HorizonProblem<'_> {
    /// The inequality Jacobian in the full layout (both sides), at the cached derivatives.
    fn jacobian_full(&self, jac: &mut [f64]) {
        let (nc, n, m) = (self.nc, self.n, self.m);
        let rows = self.full_rows_per_knot();
        let h = self.dt / m as f64;
        jac.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..self.nk {
            let base = k * rows;
            let ks = self.knot_sample(k);
            for c in 0..nc {
                let s = 1.0 / self.range[c];
                let cur = (ks * nc + c) * n;
                let prev = (ks >= m).then(|| ((ks - m) * nc + c) * n);
                let (a, b, _, _) = self.rate_coeffs(c, self.dt);
                for col in 0..n {
                    let d = self.sdp[cur + col];
                    let dprev = prev.map_or(0.0, |p| self.sdp[p + col]);
                    jac[(base + c) * n + col] = d * s;
                    jac[(base + nc + c) * n + col] = -d * s;
                    let du = a * d + b * dprev;
                    jac[(base + 2 * nc + c) * n + col] = du;
                    jac[(base + 3 * nc + c) * n + col] = -du;
                }
                if m > 1 {
                    let (wp, wd) = self.rate_row_weights(c);
                    for j in 0..=m {
                        let r = base + 4 * nc + 2 * nc * j;
                        let st = Self::rate_stencil(m, j, h);
                        // Row = wp * P_j + wd * sum_i w_i P_i: accumulate the sample rows.
                        let mut terms = [(usize::MAX, 0.0); 4];
                        terms[0] = (j, wp);
                        for (t, &(i, w)) in st.iter().enumerate() {
                            terms[t + 1] = (i, wd * w);
                        }
                        for &(i, w) in &terms {
                            if w == 0.0 {
                                continue;
                            }
                            let Some(smp) = self.point_sample(k, i) else {
                                continue;
                            };
                            let src = (smp * nc + c) * n;
                            for col in 0..n {
                                let d = w * self.sdp[src + col];
                                jac[(r + c) * n + col] += d;
                                jac[(r + nc + c) * n + col] -= d;
                            }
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
        let (nq, nk, n) = (self.nq, self.nk, self.n);
        let wsum: f64 = 1.0 + self.future.iter().map(|(_, w)| w).sum::<f64>();
        self.khess.iter_mut().for_each(|v| *v = 0.0);
        let jac = &self.jac;
        let jt = |k: usize, d: usize, i: usize| jac[(k * 3 + d) * nq + i];
        for k in 0..nk {
            // diagonal: 2 J^T (wsum Q + H [+ H of the next term]) J
            let next = k + 1 < nk;
            let f = if next { 2.0 } else { 1.0 };
            for i in 0..nq {
                for j in 0..nq {
                    let mut h = 0.0;
                    for d in 0..3 {
                        let w = wsum * self.w_q[d] + self.w_h[d] * f;
                        h += 2.0 * w * jt(k, d, i) * jt(k, d, j);
                    }
                    self.khess[(k * nq + i) * n + k * nq + j] = h;
                }
            }
            if next {
                for i in 0..nq {
                    for j in 0..nq {
                        let mut h = 0.0;
                        for d in 0..3 {
                            h -= 2.0 * self.w_h[d] * jt(k, d, i) * jt(k + 1, d, j);
                        }
                        self.khess[(k * nq + i) * n + (k + 1) * nq + j] = h;
                        self.khess[((k + 1) * nq + j) * n + k * nq + i] = h;
                    }
                }
            }
        }
        let st = self.knot_stencil();
        hess.iter_mut().for_each(|v| *v = 0.0);
        for k in 0..nk {
            for l in 0..nk {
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
                                    w * self.khess[(k * nq + i) * n + l * nq + j];
                            }
                        }
                    }
                }
            }
        }
        // The R term on X_k - X_{k-1} (exact: it is quadratic in x).
        for k in 0..nk {
            for i in 0..nq {
                let r2 = 2.0 * self.w_r[i];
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
        let _ = h;
        self.ensure_values(x)?;
        self.ineq_values(g);
        Ok(self.cost_value())
    }
    fn evaluate_derivatives(
        &mut self,
        x: &[f64],
        grad: &mut [f64],
        jac_ineq: &mut [f64],
        jac_eq: &mut [f64],
    ) -> Result<(), EvalError> {
        let _ = jac_eq;
        self.gradient(x, grad)?;
        self.ineq_jacobian(x, jac_ineq)
    }
}
