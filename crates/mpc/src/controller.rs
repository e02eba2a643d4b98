//! The closed-loop replanner as the simulator's outer loop ([`OuterController`]).
//!
//! Each joint tick `j` (time `t_j`), in this order:
//! 1. the velocity filter takes the measured angles, its prediction driven by the accepted
//!    solution's acceleration over the last tick; the momentum observer takes the filtered
//!    state and the measured pressures and updates the disturbance estimate `d`;
//! 2. the state is predicted `latency_ticks` ahead, to `now = t_j + L dt`, when the command
//!    computed now will act, with the accepted solution's acceleration (the motion the commands
//!    already committed were computed for);
//! 3. the horizon is solved from `now` (warm started from the previous solution) within the
//!    iteration budget; a solve that fails or runs over falls back to the previous solution,
//!    which still covers `now`;
//! 4. the command for `[now, now + dt]`: the one that takes the chambers from the solution's
//!    pressures at `now` to its pressures at `now + dt` (the exact inverse of the first-order
//!    lag over one tick), clamped to the limits;
//!    it is queued and leaves the queue `L` ticks later.
//!
//! The horizon is the planner's [`HorizonProblem`] (see [`MpcSettings::horizon_settings`]) with
//! one [`Tracking`] term. Every buffer is made at construction: a tick allocates nothing but the
//! optimizer's report and the growth of the solve-time record (the first tick also makes the
//! velocity filter, for the simulator's tick period).

use std::collections::VecDeque;
use std::time::Instant;

use softplan_model::{Data, PressureActuation, RobotModel};
use softplan_optim::{Optimizer, Report, Status, WarmStart};
use softplan_planner::{
    CarriedState, CostSum, HorizonProblem, Scheme, Stencil, Tracking, offset_pressures,
};
use softplan_sim::quantile_of_sorted as quantile;
use softplan_sim::{ControllerSummary, OuterController, SimError, TickInput};

use crate::error::MpcError;
use crate::estimator::{MomentumObserver, VelocityFilter};
use crate::settings::MpcSettings;
use crate::target::Target;

/// The accepted solution the commands come from (buffers of the horizon's sizes, filled in
/// place).
#[derive(Clone, Debug)]
struct Solution {
    /// Whether a solve has converged yet.
    valid: bool,
    /// Its `now` \[s\].
    origin: f64,
    x: Vec<f64>,
    /// The carried state it was solved from.
    state: CarriedState,
    /// Its pressure offset `A d` \[Pa\].
    offset: Vec<f64>,
}

/// The closed-loop replanner (see the module docs). Build one per run.
pub struct MpcController<'m> {
    model: &'m dyn RobotModel,
    act: &'m PressureActuation,
    settings: MpcSettings,
    target: Target,
    waypoint: usize,
    lag_t: Vec<f64>,
    horizon: HorizonProblem<'m>,
    optimizer: Box<dyn Optimizer>,
    /// The next solve's start (the last converged report's point and multipliers, or the
    /// previous start after a fallback); `None` before the first solve.
    warm: Option<WarmStart>,
    solution: Solution,
    filter: Option<VelocityFilter>,
    observer: MomentumObserver,
    data: Data,
    /// The commands on their way to the pressure loop (`latency_ticks` of them between ticks).
    queue: VecDeque<Vec<f64>>,
    /// The buffer the next command is written into (it then joins the queue).
    spare: Vec<f64>,
    applied: Vec<f64>,
    last: Vec<f64>,
    /// The predicted state `(q0, v0, a0)` at `now`, the solution's state at a time, the
    /// pressure offset and the solution's pressures at `now` and `now + dt`.
    q0: Vec<f64>,
    v0: Vec<f64>,
    a0: Vec<f64>,
    buf_q: Vec<f64>,
    buf_v: Vec<f64>,
    buf_a: Vec<f64>,
    offset: Vec<f64>,
    pa: Vec<f64>,
    pb: Vec<f64>,
    times: Vec<f64>,
    iterations: Vec<usize>,
    fallbacks: usize,
    holds: usize,
    ticks: usize,
}

impl std::fmt::Debug for MpcController<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MpcController")
            .field("settings", &self.settings)
            .field("ticks", &self.ticks)
            .field("fallbacks", &self.fallbacks)
            .finish_non_exhaustive()
    }
}

impl<'m> MpcController<'m> {
    /// A replanner for `model` (the controller's model) aiming at `target`. `lag_scale`
    /// multiplies each chamber's `tau_p` to give the pressure loop's time constant as the
    /// controller knows it (see `softplan_sim::FeedforwardSettings::effective_lag_scale`).
    pub fn new(
        model: &'m dyn RobotModel,
        settings: &MpcSettings,
        target: Target,
        lag_scale: f64,
    ) -> Result<Self, MpcError> {
        settings.validate()?;
        if !(lag_scale.is_finite() && lag_scale >= 0.0) {
            return Err(MpcError::invalid(
                "lag_scale",
                lag_scale,
                "must be finite and >= 0",
            ));
        }
        let act = model
            .pressure_actuation()
            .map_err(MpcError::model("building the replanner"))?;
        if !act.unactuated_directions().is_empty() {
            return Err(MpcError::UnsupportedModel {
                robot: model.name().to_string(),
                reason: "the closed-loop replanner needs chambers that can produce every joint \
                         torque (this robot has unactuated directions)"
                    .into(),
            });
        }
        if let Target::Goal { points } = &target
            && points.is_empty()
        {
            return Err(MpcError::invalid(
                "target.points",
                "[]",
                "needs at least one point",
            ));
        }
        let (nq, nc) = (model.nq(), act.num_chambers());
        let w = &settings.weights;
        let mut cost = CostSum::new();
        cost.add(Tracking::new(
            w.tip,
            w.joint,
            w.velocity,
            settings.knots,
            nq,
        ));
        let horizon = HorizonProblem::with_terms(model, &settings.horizon_settings(), cost)
            .map_err(MpcError::horizon("building the horizon"))?;
        let optimizer = softplan_optim::create("sqp", &settings.solver_settings())?;
        let latency = settings.latency_ticks;
        Ok(MpcController {
            model,
            act,
            settings: settings.clone(),
            target,
            waypoint: 0,
            lag_t: act
                .chambers()
                .iter()
                .map(|c| lag_scale * settings.lag_factor * c.tau_p)
                .collect(),
            solution: Solution {
                valid: false,
                origin: 0.0,
                x: vec![0.0; horizon.knots() * nq],
                state: CarriedState::zeros(nq, nc),
                offset: vec![0.0; nc],
            },
            horizon,
            optimizer,
            warm: None,
            filter: None,
            observer: MomentumObserver::new(nq, settings.observer.bandwidth_hz),
            data: model.create_data(),
            queue: {
                let mut q = VecDeque::with_capacity(latency + 1);
                q.extend((0..latency).map(|_| vec![0.0; nc]));
                q
            },
            spare: vec![0.0; nc],
            applied: vec![0.0; nc],
            last: vec![0.0; nc],
            q0: vec![0.0; nq],
            v0: vec![0.0; nq],
            a0: vec![0.0; nq],
            buf_q: vec![0.0; nq],
            buf_v: vec![0.0; nq],
            buf_a: vec![0.0; nq],
            offset: vec![0.0; nc],
            pa: vec![0.0; nc],
            pb: vec![0.0; nc],
            times: Vec::new(),
            iterations: Vec::new(),
            fallbacks: 0,
            holds: 0,
            ticks: 0,
        })
    }

    /// The disturbance estimate \[N m\].
    pub fn disturbance(&self) -> &[f64] {
        self.observer.disturbance()
    }

    /// Solves that fell back to the previous solution so far.
    pub fn fallbacks(&self) -> usize {
        self.fallbacks
    }

    /// Ticks with no solution covering them at all (the last command was held).
    pub fn holds(&self) -> usize {
        self.holds
    }

    /// The wall-clock time of every solve so far \[s\].
    pub fn solve_times(&self) -> &[f64] {
        &self.times
    }

    /// The command computed at the last tick \[Pa\] (it reaches the pressure loop
    /// `latency_ticks` later).
    pub fn last_command(&self) -> Option<&[f64]> {
        (self.ticks > 0).then_some(self.last.as_slice())
    }

    /// The current way point (goal mode).
    pub fn waypoint(&self) -> usize {
        self.waypoint
    }

    /// The state of the accepted solution at time `t` into the buffers; `false` when there is no
    /// solution or `t` is past its horizon.
    fn solution_state(&mut self, t: f64) -> bool {
        let sol = &self.solution;
        if !sol.valid {
            return false;
        }
        let (h, nk) = (self.horizon.dt(), self.horizon.knots());
        let s = (t - sol.origin) / h;
        if s > nk as f64 + 1e-9 {
            return false;
        }
        // Knot -1 (the solution's `now`) is the limit `u -> 0` of interval 0.
        let (k, u) = if s <= 1e-12 {
            (0usize, 1e-12)
        } else {
            let k = ((s - 1e-12).floor() as usize).min(nk - 1);
            (k, s - k as f64)
        };
        Stencil::new(Scheme::Bspline, h, u).apply(
            &sol.state,
            &sol.x,
            k,
            &mut self.buf_q,
            &mut self.buf_v,
            &mut self.buf_a,
        );
        true
    }

    /// The pressures of the accepted solution at time `t` into `out` (`false`: not covered).
    fn solution_pressures(&mut self, t: f64, out: &mut [f64]) -> Result<bool, MpcError> {
        if !self.solution_state(t) {
            return Ok(false);
        }
        offset_pressures(
            self.model,
            &mut self.data,
            &self.buf_q,
            &self.buf_v,
            &self.buf_a,
            &self.solution.offset,
            out,
        )
        .map_err(MpcError::model("pressures of the solution"))?;
        Ok(true)
    }

    fn step(&mut self, input: &TickInput<'_>, p_ref: &mut [f64]) -> Result<(), MpcError> {
        self.ticks += 1;
        self.estimate(input)?;
        let now = self.predict(input);
        self.solve(now)?;
        self.command(now, input.dt, p_ref)
    }

    /// Step 1, estimation: filtered angles and velocities into `q0`, `v0`, and the disturbance.
    fn estimate(&mut self, input: &TickInput<'_>) -> Result<(), MpcError> {
        let dt = input.dt;
        if self.filter.is_none() {
            let nq = self.q0.len();
            self.filter = Some(VelocityFilter::new(
                nq,
                self.settings.filter.bandwidth_hz,
                dt,
            ));
            self.applied.copy_from_slice(input.p_meas);
            for queued in self.queue.iter_mut() {
                queued.copy_from_slice(input.p_meas);
            }
        }
        // The acceleration the accepted solution commanded over the last tick (its middle).
        let planned = self.settings.filter.planned_acceleration
            && self.ticks > 1
            && self.solution_state(input.t - 0.5 * dt);
        let filter = self
            .filter
            .as_mut()
            .unwrap_or_else(|| unreachable!("set above"));
        filter.update(input.q_meas, planned.then_some(self.buf_a.as_slice()), dt);
        self.q0.copy_from_slice(filter.angles());
        self.v0.copy_from_slice(filter.velocities());
        self.observer
            .update(
                self.model,
                self.act,
                &mut self.data,
                &self.q0,
                &self.v0,
                input.p_meas,
                dt,
            )
            .map_err(MpcError::model("updating the disturbance observer"))
    }

    /// Step 2, prediction to `now`, when the command computed now starts to act, with the accepted
    /// solution's acceleration (the motion the committed commands were made for): `q0`, `v0`,
    /// `a0` at `now`, which is returned.
    fn predict(&mut self, input: &TickInput<'_>) -> f64 {
        let lat = self.queue.len() as f64 * input.dt;
        let now = input.t + lat;
        self.a0.fill(0.0);
        if self.solution_state(input.t) {
            self.a0.copy_from_slice(&self.buf_a);
        }
        for i in 0..self.q0.len() {
            self.q0[i] += self.v0[i] * lat + 0.5 * self.a0[i] * lat * lat;
            self.v0[i] += self.a0[i] * lat;
        }
        if self.solution_state(now) {
            self.a0.copy_from_slice(&self.buf_a);
        }
        now
    }

    /// Step 3, the horizon from `now`: the disturbance as the pressure offset, the predicted state
    /// (its pressures are what the committed commands were computed to produce), the knots'
    /// targets; solved warm within the budget. A solve that does not converge keeps the previous
    /// solution in force (it still covers `now` unless the fallbacks outlast its horizon).
    fn solve(&mut self, now: f64) -> Result<(), MpcError> {
        let a_mat = self.act.allocation_matrix();
        for c in 0..self.offset.len() {
            self.offset[c] = if self.settings.observer.enabled {
                (0..self.q0.len())
                    .map(|i| a_mat[(c, i)] * self.observer.disturbance()[i])
                    .sum()
            } else {
                0.0
            };
        }
        self.horizon
            .set_pressure_offset(&self.offset)
            .map_err(MpcError::horizon("the disturbance offset"))?;
        self.horizon
            .set_state_from_prediction(&self.q0, &self.v0, &self.a0)
            .map_err(MpcError::horizon("the predicted state"))?;
        self.aim(now);
        let mut warm = match self.warm.take() {
            Some(w) => w,
            None => WarmStart::new(
                tracking(&mut self.horizon)
                    .targets()
                    .iter()
                    .flat_map(|r| r.q.iter().copied())
                    .collect(),
            ),
        };
        self.horizon.clamp(&mut warm.x);
        let t_solve = Instant::now();
        let report = self.optimizer.solve(&mut self.horizon, &warm, None)?;
        self.times.push(t_solve.elapsed().as_secs_f64());
        self.iterations.push(report.iterations);
        if report.status == Status::Converged {
            let sol = &mut self.solution;
            sol.valid = true;
            sol.origin = now;
            sol.x.copy_from_slice(&report.x);
            sol.state.clone_from(self.horizon.state());
            sol.offset.copy_from_slice(&self.offset);
            self.warm = Some(warm_from(report));
        } else {
            self.fallbacks += 1;
            self.warm = Some(warm);
        }
        Ok(())
    }

    /// Step 4, the command for `[now, now + dt]`: the lag's exact inverse over one tick between the
    /// solution's pressures at `now` and at `now + dt`, clamped to the limits (or the last
    /// command held when no solution covers them); queued, and the one due leaves into `p_ref`.
    fn command(&mut self, now: f64, dt: f64, p_ref: &mut [f64]) -> Result<(), MpcError> {
        let (mut pa, mut pb) = (std::mem::take(&mut self.pa), std::mem::take(&mut self.pb));
        let covered =
            self.solution_pressures(now, &mut pa)? && self.solution_pressures(now + dt, &mut pb)?;
        if covered {
            for (c, ch) in self.act.chambers().iter().enumerate() {
                let t = self.lag_t[c];
                let x = if self.settings.lag_compensation && t > 0.0 {
                    pa[c] + (pb[c] - pa[c]) / (1.0 - (-dt / t).exp())
                } else {
                    pb[c]
                };
                self.spare[c] = x.clamp(ch.p_min, ch.p_max);
            }
        } else {
            self.holds += 1;
            let held = self.queue.back().unwrap_or(&self.applied);
            self.spare.copy_from_slice(held);
        }
        (self.pa, self.pb) = (pa, pb);
        self.last.copy_from_slice(&self.spare);
        self.queue.push_back(std::mem::take(&mut self.spare));
        let out = self
            .queue
            .pop_front()
            .unwrap_or_else(|| unreachable!("pushed above"));
        p_ref.copy_from_slice(&out);
        self.applied.copy_from_slice(&out);
        self.spare = out;
        Ok(())
    }

    /// Set the knots' targets for a horizon starting at `now` (the predicted state is the
    /// horizon's carried state).
    fn aim(&mut self, now: f64) {
        let h = self.horizon.dt();
        match &self.target {
            Target::Track(r) => {
                let targets = tracking(&mut self.horizon).targets_mut();
                for (k, kr) in targets.iter_mut().enumerate() {
                    r.sample(now + (k + 1) as f64 * h, kr);
                }
            }
            Target::Goal { points } => {
                // Advance past the way points the (filtered) tip has reached.
                let tip = self.horizon.state().tip;
                while self.waypoint + 1 < points.len() {
                    let p = points[self.waypoint];
                    let d = ((tip[0] - p[0]).powi(2)
                        + (tip[1] - p[1]).powi(2)
                        + (tip[2] - p[2]).powi(2))
                    .sqrt();
                    if d > self.settings.goal_epsilon_m {
                        break;
                    }
                    self.waypoint += 1;
                }
                let p = points[self.waypoint];
                for kr in tracking(&mut self.horizon).targets_mut() {
                    kr.tip = p;
                    kr.q.copy_from_slice(&self.q0);
                    kr.qd.fill(0.0);
                }
            }
        }
    }
}

/// The horizon's tracking term.
fn tracking<'a>(horizon: &'a mut HorizonProblem<'_>) -> &'a mut Tracking {
    horizon
        .term_mut::<Tracking>()
        .unwrap_or_else(|| unreachable!("the replanner's horizon is built with a tracking term"))
}

/// The next solve's start from a converged report: its point, multipliers and Hessian (moved,
/// not copied).
fn warm_from(report: Report) -> WarmStart {
    WarmStart {
        x: report.x,
        multipliers_ineq: report.multipliers_ineq,
        multipliers_eq: report.multipliers_eq,
        hessian: report.hessian,
    }
}

impl OuterController for MpcController<'_> {
    fn tick(&mut self, input: &TickInput<'_>, p_ref: &mut [f64]) -> Result<(), SimError> {
        self.step(input, p_ref).map_err(|e| SimError::Controller {
            controller: "mpc".into(),
            tick: input.tick,
            time: input.t,
            source: Box::new(e),
        })
    }

    fn summary(&self) -> Option<ControllerSummary> {
        let mut t = self.times.clone();
        t.sort_by(f64::total_cmp);
        let mut it: Vec<f64> = self.iterations.iter().map(|&i| i as f64).collect();
        it.sort_by(f64::total_cmp);
        let solves = self.times.len();
        Some(ControllerSummary {
            name: "mpc".into(),
            ticks: self.ticks,
            solves,
            fallbacks: self.fallbacks,
            fallback_fraction: self.fallbacks as f64 / solves.max(1) as f64,
            solve_time_median_s: quantile(&t, 0.5),
            solve_time_p99_s: quantile(&t, 0.99),
            solve_time_max_s: t.last().copied().unwrap_or(0.0),
            iterations_median: quantile(&it, 0.5),
            iterations_max: self.iterations.iter().copied().max().unwrap_or(0),
        })
    }
}
