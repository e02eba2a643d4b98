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
//! Equality rows, only for a robot whose chambers cannot produce every torque: with `W` an
//! orthonormal basis of the left null space of `K_prs` (`ne` rows,
//! [`softplan_model::PressureActuation::unactuated_directions`]), `1e3 W tau_k = 0` at every
//! knot `k` (`ne` rows per knot, in mN m): the torque the allocation would drop is zero there, so
//! an unactuated coordinate moves by the dynamics alone. Only at the knots: rows at every
//! sub-step sample would give `substeps ne` equations per knot against `nq` unknowns (over-
//! determined, the solve is infeasible). A fully actuated robot (the default arm) has `ne = 0`
//! and no equality rows.
//!
//! Derivatives are exact: `p_k = offset + A tau_k` with `A = dp/dtau` (the allocation), and
//! `d tau_k / d X_{k-s} = cq_s dtau/dq + cv_s dtau/dqd + ca_s M` from the model's dual-number
//! `inverse_dynamics_derivatives`; the cost gradient uses the tip Jacobian. One model evaluation
//! per `x` is cached (values, and derivatives on demand), so cost, constraints and their
//! derivatives at the same `x` share it; while every new point's values are followed by its
//! derivatives (an SQP taking full steps), a value request makes the derivative pass at once, so
//! such a point costs one pass, not two. Nothing allocates after construction.

mod eval;
mod rows;
mod traits;

use softplan_model::{Data, RobotModel};

use crate::error::PlanError;
use crate::settings::{PlannerSettings, RateLimit};
pub use crate::stencil::{CarriedState, KnotState, Stencil};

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

/// How the pressure rate is bounded in the rows.
#[derive(Clone, Debug)]
enum Rate {
    Lag,
    Box(Vec<f64>),
}

/// The constants of one horizon (the Model of crocoddyl's action model/data split): sizes, knot
/// stencils, variable bounds, weights, pressure bounds and rate rows. Fixed at construction.
#[derive(Debug)]
struct HorizonModel<'m> {
    model: &'m dyn RobotModel,
    nq: usize,
    nc: usize,
    nk: usize,
    /// Pressure samples per knot interval.
    m: usize,
    /// Design variables `nk nq`.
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
    /// Whether the two sides of each bound share one row (decided by the planner).
    merge: bool,
    /// Unactuated torque directions `W` (`ne x nq`, row-major, orthonormal rows).
    null: Vec<f64>,
    /// Their number `ne` (equality rows per sample).
    ne: usize,
    /// The structural nonzeros `(coordinate, dp/dtau)` of the allocation `A`, chamber by chamber
    /// in coordinate order (a chamber's pressure depends on its own joint's torques only); chamber
    /// `c` owns `alloc[alloc_start[c]..alloc_start[c + 1]]`.
    alloc: Vec<(usize, f64)>,
    alloc_start: Vec<usize>,
    /// The sub-step rate stencils of the segment points `0..=m` at spacing `dt/m`
    /// ([`HorizonProblem::rate_stencil`], computed once).
    rate_st: Vec<[(usize, f64); rows::RATE_POINTS]>,
}

/// Scale of the equality rows: `W tau` in mN m, so the accepted violation (1e-4 by default) is
/// 1e-7 N m of unproducible torque.
pub(crate) const TORQUE_ROW_SCALE: f64 = 1e3;

/// The evaluation caches of one horizon (the Data of the split): the model's scratch, the point
/// `cx` the caches hold, the sampled states, pressures and their derivatives, tips and tip
/// Jacobians, and the full-row buffers of the merged layout. Nothing allocates after
/// construction.
#[derive(Debug)]
struct HorizonData {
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
    gfull: Vec<f64>,
    jfull: Vec<f64>,
    /// Equality row values per knot (`nk ne`).
    sh: Vec<f64>,
    /// Their derivatives (`nk ne` rows of `n`).
    sdh: Vec<f64>,
    evaluations: usize,
    /// Make the derivative pass on value requests (see `ensure_values`).
    eager: bool,
    /// The cached derivatives were made by such a request and not asked for yet.
    speculative: bool,
}

/// Eq. 2 over one horizon (see the module docs for the layout): its constants, its evaluation
/// caches, and the state and targets of the current solve.
#[derive(Debug)]
pub struct HorizonProblem<'m> {
    c: HorizonModel<'m>,
    d: HorizonData,
    state: CarriedState,
    target: [f64; 3],
    future: Vec<([f64; 3], f64)>,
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
        Self::with_state(model, settings, state, settings.merged_rows())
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
        let dirs = act.unactuated_directions();
        let ne = dirs.len();
        let null: Vec<f64> = dirs.into_iter().flatten().collect();
        let data = model.create_data();
        let a_mat = act.allocation_matrix();
        let mut alloc = Vec::new();
        let mut alloc_start = vec![0];
        for ch in 0..nc {
            alloc.extend(
                (0..nq)
                    .map(|i| (i, a_mat[(ch, i)]))
                    .filter(|&(_, a)| a != 0.0),
            );
            alloc_start.push(alloc.len());
        }
        let rate_st = (0..=m)
            .map(|j| Self::rate_stencil(m, j, dt / m as f64))
            .collect();
        let c = HorizonModel {
            model,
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
            merge,
            null,
            ne,
            alloc,
            alloc_start,
            rate_st,
        };
        let d = HorizonData {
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
            gfull: vec![0.0; full_rows],
            jfull: if merge {
                vec![0.0; full_rows * n]
            } else {
                Vec::new()
            },
            sh: vec![0.0; nk * ne],
            sdh: vec![0.0; nk * ne * n],
            evaluations: 0,
            eager: false,
            speculative: false,
        };
        Ok(HorizonProblem {
            c,
            d,
            state,
            target: [0.0; 3],
            future: Vec::new(),
        })
    }

    /// Number of knots `N`.
    pub fn knots(&self) -> usize {
        self.c.nk
    }
    /// Coordinates per knot.
    pub fn nq(&self) -> usize {
        self.c.nq
    }
    /// Chambers.
    pub fn nc(&self) -> usize {
        self.c.nc
    }
    /// Unactuated torque directions `ne` (equality rows per sample; 0 when fully actuated).
    pub fn unactuated_directions(&self) -> usize {
        self.c.ne
    }
    /// Equality rows per knot: `ne`.
    pub fn eq_rows_per_knot(&self) -> usize {
        self.c.ne
    }
    /// Pressure samples per knot interval.
    pub fn substeps(&self) -> usize {
        self.c.m
    }
    /// The stencil of the knots.
    pub fn knot_stencil(&self) -> Stencil {
        self.c.stencils[self.c.m - 1]
    }
    /// Model evaluations (passes over the whole horizon) so far.
    pub fn model_evaluations(&self) -> usize {
        self.d.evaluations
    }
    /// The carried state.
    pub fn state(&self) -> &CarriedState {
        &self.state
    }

    /// Set the state carried into the next solve.
    pub fn set_state(&mut self, state: CarriedState) -> Result<(), PlanError> {
        check_state(&state, self.c.nq, self.c.nc)?;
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
        w.shift(self.c.nq, self.rows_per_knot(), self.eq_rows_per_knot());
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
        self.d.values_ok = false;
        self.d.derivs_ok = false;
    }

    /// A start that holds the current configuration: every block set to `X_{-1}`, clamped into
    /// the bounds.
    pub fn hold_start(&self) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.c.n);
        for _ in 0..self.c.nk {
            x.extend_from_slice(&self.state.x[0]);
        }
        self.clamp(&mut x);
        x
    }

    /// Clamp `x` into the variable bounds.
    pub fn clamp(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = v.clamp(self.c.lower[i], self.c.upper[i]);
        }
    }

    /// The knot states at `x` (angles, velocities, accelerations, pressures, rates, tips).
    pub fn knots_at(&mut self, x: &[f64]) -> Result<Vec<KnotState>, PlanError> {
        self.ensure_values(x)
            .map_err(|e| PlanError::setting("x", x.len(), &e.to_string()))?;
        let (nq, nc) = (self.c.nq, self.c.nc);
        Ok((0..self.c.nk)
            .map(|k| {
                let s = self.knot_sample(k);
                KnotState {
                    q: self.d.sq[s * nq..(s + 1) * nq].to_vec(),
                    qd: self.d.sv[s * nq..(s + 1) * nq].to_vec(),
                    qdd: self.d.sa[s * nq..(s + 1) * nq].to_vec(),
                    p: self.d.sp[s * nc..(s + 1) * nc].to_vec(),
                    p_dot: (0..nc)
                        .map(|c| (self.d.sp[s * nc + c] - self.p_at(s, self.c.m, c)) / self.c.dt)
                        .collect(),
                    tip: self.d.tips[k],
                }
            })
            .collect())
    }

    /// The state carried into the next solve after accepting the first knot of `x`.
    pub fn advance(&mut self, x: &[f64]) -> Result<(CarriedState, KnotState), PlanError> {
        let first = self.knots_at(x)?.swap_remove(0);
        let next = CarriedState {
            x: [
                x[..self.c.nq].to_vec(),
                self.state.x[0].clone(),
                self.state.x[1].clone(),
            ],
            q: first.q.clone(),
            p: first.p.clone(),
            tip: first.tip,
        };
        Ok((next, first))
    }
}
