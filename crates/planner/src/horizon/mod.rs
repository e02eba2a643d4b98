//! One horizon of Eq. 2 as an optimization problem for `softplan-optim`: design variables, the
//! knot scheme, a sum of cost terms, the pressure constraints, and their exact derivatives. The
//! planner solves it at every receding-horizon step and the closed-loop replanner
//! (`softplan-mpc`) at every control tick; both build it from a [`HorizonSettings`] and a
//! [`CostSum`].
//!
//! Layout. `x = [X_0, ..., X_{N-1}]`, `N` blocks of `nq` joint values each (knot angles for
//! [`Scheme::BackwardDifference`], B-spline control points for [`Scheme::Bspline`]). Knot `k`
//! (at `(k + 1) dt` after the horizon's start) has `q_k, qd_k, qdd_k` from a stencil over
//! `X_k, ..., X_{k-3}`, where `X_{-1}, X_{-2}, X_{-3}` are carried over from the previous step
//! ([`CarriedState`]); `substeps` samples per knot interval (at `j dt / substeps`, the last is
//! the knot) carry the pressures the rows bound.
//!
//! Pressures at a sample: `p = alloc(tau_ID(q, qd, qdd)) - offset`, with a per-chamber
//! `offset` \[Pa\] ([`HorizonProblem::set_pressure_offset`], zero for the planner; the
//! replanner's disturbance estimate `A d`).
//!
//! Constraints, each divided by the chamber's range `p_max - p_min` (so values are fractions of
//! the range, the same scale for every chamber), with `p_lo`, `p_hi` the chamber limits moved
//! inwards by the margin, laid out as [`RowLayout`] says:
//! - [`RowLayout::Knots`], `4 nc` rows per knot, then `2 nc (substeps + 1)` more when
//!   `substeps > 1`: `p_k - p_hi`, `p_lo - p_k`, then for [`RateLimit::Lag`] `u_k - p_hi` and
//!   `p_lo - u_k` with the lag-compensating command `u_k = p_k + tau_p (p_k - p_{k-1})/dt`, or
//!   for [`RateLimit::ConstantBox`] `(pd_k - r)/r` and `(-r - pd_k)/r` with
//!   `pd_k = (p_k - p_{k-1})/dt` (the `r` rows are divided by `r` instead); then the same rate
//!   rows at every point of the knot interval with the rate from the polynomial through the
//!   interval's samples.
//! - [`RowLayout::Samples`], `4 nc` rows per sample: the pressure box and the rate rows of every
//!   sample, the rate as the backward difference over `dt / substeps`.
//!
//! The joint limits are the variable bounds.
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
//! Cost: the [`CostSum`] of the horizon's terms (the planner's goal, Cartesian and joint
//! smoothness; the replanner's tracking), each a set of weighted residuals of the knot
//! quantities (see [`cost`]).
//!
//! Derivatives are exact: `p_k = offset + A tau_k` with `A = dp/dtau` (the allocation), and
//! `d tau_k / d X_{k-s} = cq_s dtau/dq + cv_s dtau/dqd + ca_s M` from the model's
//! `pressures_and_derivatives`; the cost's derivatives go from the knot quantities to `x`
//! through the tip Jacobian and the knot stencil. One model evaluation per `x` is cached
//! (values, and derivatives on demand), so cost, constraints and their derivatives at the same
//! `x` share it; while every new point's values are followed by its derivatives (an SQP taking
//! full steps), a value request makes the derivative pass at once, so such a point costs one
//! pass, not two. Nothing allocates after construction.

mod build;
mod chain;
pub mod cost;
mod eval;
mod jacobian;
mod rows;
mod traits;

use softplan_model::{Chamber, Data, RobotModel};

use crate::error::PlanError;
pub use crate::settings::{HorizonSettings, RowLayout};
pub use crate::stencil::{CarriedState, KnotState, Stencil};
pub use cost::{
    Component, CostSum, CostTerm, Goal, KnotQuantity, KnotView, Residual, Residuals, Smoothness,
    Tracking, TrackingTarget,
};
pub use eval::offset_pressures;

/// How the pressure rate is bounded in the rows.
#[derive(Clone, Debug)]
enum Rate {
    Lag,
    /// The bound of each chamber, margin applied \[Pa/s\].
    Box(Vec<f64>),
}

/// The constants of one horizon (the Model of crocoddyl's action model/data split): sizes, knot
/// stencils, variable bounds, pressure bounds and rate rows. Fixed at construction.
#[derive(Debug)]
struct HorizonModel<'m> {
    robot: &'m dyn RobotModel,
    chambers: &'m [Chamber],
    nq: usize,
    nc: usize,
    nk: usize,
    /// Pressure samples per knot interval.
    substeps: usize,
    /// Design variables `nk nq`.
    n: usize,
    dt: f64,
    scheme: crate::settings::Scheme,
    /// The stencils of the samples `j = 1..=substeps` of an interval (the last is the knot's).
    stencils: Vec<Stencil>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    rate: Rate,
    layout: RowLayout,
    p_lo: Vec<f64>,
    p_hi: Vec<f64>,
    range: Vec<f64>,
    /// Whether the two sides of each bound share one row.
    merge: bool,
    /// Unactuated torque directions `W` (`ne x nq`, row-major, orthonormal rows).
    null: Vec<f64>,
    /// Their number `ne` (equality rows per knot).
    ne: usize,
    /// The structural nonzeros `(coordinate, dp/dtau)` of the allocation `A`, chamber by chamber
    /// in coordinate order (a chamber's pressure depends on its own joint's torques only); chamber
    /// `c` owns `alloc[alloc_start[c]..alloc_start[c + 1]]`.
    alloc: Vec<(usize, f64)>,
    alloc_start: Vec<usize>,
    /// The sub-step rate stencils of the interval points `0..=substeps` at spacing
    /// `dt/substeps` ([`RowLayout::Knots`] only, computed once).
    rate_st: Vec<[(usize, f64); rows::RATE_POINTS]>,
}

/// Scale of the equality rows: `W tau` in mN m, so the accepted violation (1e-4 by default) is
/// 1e-7 N m of unproducible torque.
pub(crate) const TORQUE_ROW_SCALE: f64 = 1e3;

/// The evaluation caches of one horizon (the Data of the split): the model's scratch, the point
/// `cx` the caches hold, the sampled states, pressures and their derivatives, tips and tip
/// Jacobians, the cost's derivatives by knot quantity, and the full-row buffers of the merged
/// layout. Nothing allocates after construction.
#[derive(Debug)]
struct HorizonData {
    model: Data,
    cx: Vec<f64>,
    values_ok: bool,
    derivs_ok: bool,
    /// Sampled angles, velocities, accelerations (`ns nq` each, sample-major).
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    /// Sampled pressures (`ns nc`) and their derivatives (`ns nc` rows of `n`).
    p: Vec<f64>,
    dp: Vec<f64>,
    tips: Vec<[f64; 3]>,
    /// Tip Jacobians of the knots (`nk` blocks of `3 x nq`).
    tip_jac: Vec<f64>,
    /// `d tau / d X` of one sample and block (`nq x nq`).
    dmat: Vec<f64>,
    /// Cost gradient by knot quantity, and the diagonal and previous-knot coupling of its
    /// Gauss-Newton Hessian (`nk` blocks of [`HorizonProblem::quantities_per_knot`]).
    fgrad: Vec<f64>,
    fdiag: Vec<f64>,
    fcross: Vec<f64>,
    /// Gradient and Gauss-Newton Hessian with respect to the knot angles.
    kgrad: Vec<f64>,
    khess: Vec<f64>,
    gfull: Vec<f64>,
    jfull: Vec<f64>,
    /// Equality row values per knot (`nk ne`).
    eq: Vec<f64>,
    /// Their derivatives (`nk ne` rows of `n`).
    deq: Vec<f64>,
    evaluations: usize,
    /// Make the derivative pass on value requests (see `ensure_values`).
    eager: bool,
    /// The cached derivatives were made by such a request and not asked for yet.
    speculative: bool,
}

/// Eq. 2 over one horizon (see the module docs for the layout): its constants, its evaluation
/// caches, its cost terms, and the state and pressure offset of the current solve.
#[derive(Debug)]
pub struct HorizonProblem<'m> {
    model: HorizonModel<'m>,
    data: HorizonData,
    state: CarriedState,
    /// Subtracted from every sample's pressures \[Pa\].
    offset: Vec<f64>,
    cost: CostSum,
}

impl HorizonProblem<'_> {
    /// Number of knots `N`.
    pub fn knots(&self) -> usize {
        self.model.nk
    }
    /// Coordinates per knot.
    pub fn nq(&self) -> usize {
        self.model.nq
    }
    /// Chambers.
    pub fn nc(&self) -> usize {
        self.model.nc
    }
    /// Equality rows per knot: the unactuated torque directions `ne` (0 when fully actuated).
    pub fn eq_rows_per_knot(&self) -> usize {
        self.model.ne
    }
    /// Pressure samples per knot interval.
    pub fn substeps(&self) -> usize {
        self.model.substeps
    }
    /// Knot spacing `dt` \[s\].
    pub fn dt(&self) -> f64 {
        self.model.dt
    }
    /// The row layout.
    pub fn row_layout(&self) -> RowLayout {
        self.model.layout
    }
    /// The stencil of the knots.
    pub fn knot_stencil(&self) -> Stencil {
        self.model.stencils[self.model.substeps - 1]
    }
    /// Model evaluations (passes over the whole horizon) so far.
    pub fn model_evaluations(&self) -> usize {
        self.data.evaluations
    }
    /// The carried state.
    pub fn state(&self) -> &CarriedState {
        &self.state
    }
    /// The per-chamber offset subtracted from every sample's pressures \[Pa\].
    pub fn pressure_offset(&self) -> &[f64] {
        &self.offset
    }
    /// The cost terms.
    pub fn cost_terms(&self) -> &CostSum {
        &self.cost
    }

    /// The first cost term of type `T`, to change its weights or targets (the cached residuals
    /// are dropped; the model evaluation is kept).
    pub fn term_mut<T: CostTerm>(&mut self) -> Option<&mut T> {
        self.cost.get_mut::<T>()
    }

    /// Set the state carried into the next solve.
    pub fn set_state(&mut self, state: CarriedState) -> Result<(), PlanError> {
        build::check_state(&state, self.model.nq, self.model.nc)?;
        self.state = state;
        self.invalidate();
        Ok(())
    }

    /// Set the carried state from a predicted knot state `(q, qd, qdd)` (`nq` each) in place:
    /// the carried blocks that reproduce it in the horizon's scheme
    /// ([`Stencil::carried_from_state`]), its angles, its pressures
    /// `alloc(tau_ID(q, qd, qdd)) - offset` (so set the offset first) and its tip.
    pub fn set_state_from_prediction(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
    ) -> Result<(), PlanError> {
        let nq = self.model.nq;
        for (what, v) in [("q", q), ("qd", qd), ("qdd", qdd)] {
            if v.len() != nq {
                return Err(PlanError::setting(
                    what,
                    v.len(),
                    &format!("needs {nq} entries"),
                ));
            }
        }
        self.invalidate();
        let (scheme, dt) = (self.model.scheme, self.model.dt);
        Stencil::carried_from_state_into(scheme, dt, q, qd, qdd, &mut self.state.x);
        self.state.q.copy_from_slice(q);
        let robot = self.model.robot;
        eval::offset_pressures(
            robot,
            &mut self.data.model,
            q,
            qd,
            qdd,
            &self.offset,
            &mut self.state.p,
        )?;
        let tip = softplan_model::algorithms::forward_kinematics(robot, &mut self.data.model, q)?;
        self.state.tip = [tip.position[0], tip.position[1], tip.position[2]];
        Ok(())
    }

    /// Set the per-chamber offset subtracted from every sample's pressures \[Pa\] (`nc`
    /// entries; the replanner's disturbance `A d`).
    pub fn set_pressure_offset(&mut self, offset: &[f64]) -> Result<(), PlanError> {
        if offset.len() != self.model.nc {
            return Err(PlanError::setting(
                "pressure_offset",
                offset.len(),
                &format!("needs {} entries (one per chamber)", self.model.nc),
            ));
        }
        if let Some(v) = offset.iter().find(|v| !v.is_finite()) {
            return Err(PlanError::setting("pressure_offset", *v, "must be finite"));
        }
        self.offset.copy_from_slice(offset);
        self.invalidate();
        Ok(())
    }

    /// Set the [`Goal`] term's tip target `c_e` and future way points with their (relative)
    /// weights: each adds `w (c - c_f)^T Q (c - c_f)` per knot. A horizon without a goal term
    /// (the replanner's) has no target to set and is left as it is.
    pub fn set_target(&mut self, target: [f64; 3], future: &[([f64; 3], f64)]) {
        if let Some(goal) = self.term_mut::<Goal>() {
            goal.set_target(target, future);
        }
    }

    /// The warm start of the next horizon from the solution of this one (after
    /// [`Self::advance`] and [`Self::set_state`]): the blocks and the multipliers shifted one
    /// knot forward, the last block repeated (crocoddyl's `circularAppend`), clamped into the
    /// bounds.
    pub fn shifted_warm_start(&self, report: &softplan_optim::Report) -> softplan_optim::WarmStart {
        let mut w = softplan_optim::WarmStart::from_report(report);
        w.shift(self.model.nq, self.rows_per_knot(), self.eq_rows_per_knot());
        self.clamp(&mut w.x);
        w
    }

    /// Drop every cache (the state or the offset changed).
    fn invalidate(&mut self) {
        self.data.values_ok = false;
        self.data.derivs_ok = false;
        self.cost.invalidate();
    }

    /// A start that holds the current configuration: every block set to `X_{-1}`, clamped into
    /// the bounds.
    pub fn hold_start(&self) -> Vec<f64> {
        let mut x = Vec::with_capacity(self.model.n);
        for _ in 0..self.model.nk {
            x.extend_from_slice(&self.state.x[0]);
        }
        self.clamp(&mut x);
        x
    }

    /// Clamp `x` into the variable bounds.
    pub fn clamp(&self, x: &mut [f64]) {
        for (i, v) in x.iter_mut().enumerate() {
            *v = v.clamp(self.model.lower[i], self.model.upper[i]);
        }
    }

    /// The knot states at `x` (angles, velocities, accelerations, pressures, rates, tips).
    pub fn knots_at(&mut self, x: &[f64]) -> Result<Vec<KnotState>, PlanError> {
        if x.len() != self.model.n {
            return Err(PlanError::setting(
                "x",
                x.len(),
                &format!("needs {} entries", self.model.n),
            ));
        }
        self.ensure_values(x)?;
        let (nq, nc, m) = (self.model.nq, self.model.nc, self.model.substeps);
        let d = &self.data;
        Ok((0..self.model.nk)
            .map(|k| {
                let s = self.knot_sample(k);
                KnotState {
                    q: d.q[s * nq..(s + 1) * nq].to_vec(),
                    qd: d.qd[s * nq..(s + 1) * nq].to_vec(),
                    qdd: d.qdd[s * nq..(s + 1) * nq].to_vec(),
                    p: d.p[s * nc..(s + 1) * nc].to_vec(),
                    p_dot: (0..nc)
                        .map(|c| (d.p[s * nc + c] - self.p_at(s, m, c)) / self.model.dt)
                        .collect(),
                    tip: d.tips[k],
                }
            })
            .collect())
    }

    /// The state carried into the next solve after accepting the first knot of `x`.
    pub fn advance(&mut self, x: &[f64]) -> Result<(CarriedState, KnotState), PlanError> {
        let first = self.knots_at(x)?.swap_remove(0);
        let next = CarriedState {
            x: [
                x[..self.model.nq].to_vec(),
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
