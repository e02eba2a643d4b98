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

use std::collections::VecDeque;
use std::time::Instant;

use softplan_model::{Data, PressureActuation, RobotModel, algorithms};
use softplan_optim::{Optimizer, Status, WarmStart};
use softplan_planner::{Scheme, Stencil};
use softplan_sim::quantile_of_sorted as quantile;
use softplan_sim::{ControllerSummary, OuterController, SimError, TickInput};

use crate::error::MpcError;
use crate::horizon::Horizon;
use crate::observer::{MomentumObserver, VelocityFilter};
use crate::settings::MpcSettings;
use crate::target::Target;

/// The accepted solution the commands come from.
#[derive(Clone, Debug)]
struct Solution {
    /// Its `now` \[s\].
    origin: f64,
    x: Vec<f64>,
    carried: [Vec<f64>; 3],
    ad: Vec<f64>,
}

/// The closed-loop replanner (see the module docs). Build one per run.
pub struct MpcController<'m> {
    model: &'m dyn RobotModel,
    act: &'m PressureActuation,
    settings: MpcSettings,
    target: Target,
    waypoint: usize,
    lag_t: Vec<f64>,
    horizon: Horizon<'m>,
    optimizer: Box<dyn Optimizer>,
    warm: Option<WarmStart>,
    solution: Option<Solution>,
    filter: Option<VelocityFilter>,
    observer: MomentumObserver,
    data: Data,
    queue: VecDeque<Vec<f64>>,
    applied: Vec<f64>,
    last: Vec<f64>,
    buf_q: Vec<f64>,
    buf_v: Vec<f64>,
    buf_a: Vec<f64>,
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
        let optimizer = softplan_optim::create("sqp", &settings.solver_settings())?;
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
            horizon: Horizon::new(model, act, settings),
            optimizer,
            warm: None,
            solution: None,
            filter: None,
            observer: MomentumObserver::new(nq, settings.observer.bandwidth_hz),
            data: model.create_data(),
            queue: VecDeque::with_capacity(settings.latency_ticks + 1),
            applied: vec![0.0; nc],
            last: vec![0.0; nc],
            buf_q: vec![0.0; nq],
            buf_v: vec![0.0; nq],
            buf_a: vec![0.0; nq],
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
        let Some(sol) = self.solution.as_ref() else {
            return false;
        };
        let h = self.horizon.h;
        let s = (t - sol.origin) / h;
        if s > self.horizon.nk as f64 + 1e-9 {
            return false;
        }
        // Knot -1 (the solution's `now`) is the limit `u -> 0` of interval 0.
        let (k, u) = if s <= 1e-12 {
            (0usize, 1e-12)
        } else {
            let k = ((s - 1e-12).floor() as usize).min(self.horizon.nk - 1);
            (k, s - k as f64)
        };
        self.horizon.state_at_with(
            &sol.carried,
            &sol.x,
            k,
            u,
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
        let ad = self
            .solution
            .as_ref()
            .map(|s| s.ad.clone())
            .unwrap_or_default();
        self.horizon
            .pressures_with(&self.buf_q, &self.buf_v, &self.buf_a, &ad, out)
            .map_err(MpcError::model("pressures of the solution"))?;
        Ok(true)
    }

    fn step(&mut self, input: &TickInput<'_>, p_ref: &mut [f64]) -> Result<(), MpcError> {
        let dt = input.dt;
        let (nq, nc) = (self.horizon.nq, self.act.num_chambers());
        self.ticks += 1;
        // 1. Estimation: filtered angles and velocities, the disturbance.
        if self.filter.is_none() {
            self.filter = Some(VelocityFilter::new(
                nq,
                self.settings.filter.bandwidth_hz,
                dt,
            ));
            self.applied.copy_from_slice(input.p_meas);
            for _ in 0..self.settings.latency_ticks {
                self.queue.push_back(input.p_meas.to_vec());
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
        let mut q0 = filter.angles().to_vec();
        let mut v0 = filter.velocities().to_vec();
        self.observer
            .update(
                self.model,
                self.act,
                &mut self.data,
                &q0,
                &v0,
                input.p_meas,
                dt,
            )
            .map_err(MpcError::model("updating the disturbance observer"))?;

        // 2. Prediction to `now`, when the command computed now starts to act, with the
        // accepted solution's acceleration (the motion the committed commands were made for).
        let lat = self.queue.len() as f64 * dt;
        let now = input.t + lat;
        let mut a0 = vec![0.0; nq];
        if self.solution_state(input.t) {
            a0.copy_from_slice(&self.buf_a);
        }
        for i in 0..nq {
            q0[i] += v0[i] * lat + 0.5 * a0[i] * lat * lat;
            v0[i] += a0[i] * lat;
        }
        if self.solution_state(now) {
            a0.copy_from_slice(&self.buf_a);
        }

        // 3. The horizon from `now`.
        let h = self.horizon.h;
        self.horizon.carried = Stencil::carried_from_state(Scheme::Bspline, h, &q0, &v0, &a0);
        let a_mat = self.act.allocation_matrix();
        for c in 0..nc {
            self.horizon.ad[c] = if self.settings.observer.enabled {
                (0..nq)
                    .map(|i| a_mat[(c, i)] * self.observer.disturbance()[i])
                    .sum()
            } else {
                0.0
            };
        }
        // The rows' pressure at `now`: the inverse dynamics of the predicted state (the
        // pressures the committed commands were computed to produce).
        let ad = self.horizon.ad.clone();
        let mut pn = vec![0.0; nc];
        self.horizon
            .pressures_with(&q0, &v0, &a0, &ad, &mut pn)
            .map_err(MpcError::model("pressures at the predicted state"))?;
        self.horizon.p_now = pn;
        self.aim(now, &q0)?;
        self.horizon.invalidate();
        let mut warm = match self.warm.take() {
            Some(w) => w,
            None => {
                let mut x = Vec::with_capacity(self.horizon.nk * nq);
                for r in &self.horizon.refs {
                    x.extend_from_slice(&r.q);
                }
                WarmStart::new(x)
            }
        };
        self.horizon.clamp(&mut warm.x);
        let t_solve = Instant::now();
        let report = self.optimizer.solve(&mut self.horizon, &warm, None)?;
        self.times.push(t_solve.elapsed().as_secs_f64());
        self.iterations.push(report.iterations);
        if report.status == Status::Converged {
            self.solution = Some(Solution {
                origin: now,
                x: report.x.clone(),
                carried: self.horizon.carried.clone(),
                ad: self.horizon.ad.clone(),
            });
            self.warm = Some(WarmStart::from_report(&report));
        } else {
            // Fallback: the previous solution stays in force (it still covers `now` unless
            // the fallbacks outlast its horizon).
            self.fallbacks += 1;
            self.warm = Some(warm);
        }

        // 4. The command for [now, now + dt]: the lag's exact inverse over one tick.
        let (mut pa, mut pb) = (vec![0.0; nc], vec![0.0; nc]);
        let covered =
            self.solution_pressures(now, &mut pa)? && self.solution_pressures(now + dt, &mut pb)?;
        let command = if covered {
            let mut u = vec![0.0; nc];
            for (c, ch) in self.act.chambers().iter().enumerate() {
                let t = self.lag_t[c];
                let x = if self.settings.lag_compensation && t > 0.0 {
                    pa[c] + (pb[c] - pa[c]) / (1.0 - (-dt / t).exp())
                } else {
                    pb[c]
                };
                u[c] = x.clamp(ch.p_min, ch.p_max);
            }
            u
        } else {
            self.holds += 1;
            self.queue
                .back()
                .cloned()
                .unwrap_or_else(|| self.applied.clone())
        };
        self.last.copy_from_slice(&command);
        self.queue.push_back(command);
        let out = self
            .queue
            .pop_front()
            .unwrap_or_else(|| unreachable!("pushed above"));
        p_ref.copy_from_slice(&out);
        self.applied.copy_from_slice(&out);
        Ok(())
    }

    /// Set the knots' targets for a horizon starting at `now`.
    fn aim(&mut self, now: f64, q0: &[f64]) -> Result<(), MpcError> {
        let h = self.horizon.h;
        match &self.target {
            Target::Track(r) => {
                for (k, kr) in self.horizon.refs.iter_mut().enumerate() {
                    r.sample(now + (k + 1) as f64 * h, kr);
                }
            }
            Target::Goal { points } => {
                // Advance past the way points the (filtered) tip has reached.
                let tip = algorithms::forward_kinematics(self.model, &mut self.data, q0)
                    .map_err(MpcError::model("the tip of the predicted state"))?;
                let tip = [tip.position[0], tip.position[1], tip.position[2]];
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
                for kr in self.horizon.refs.iter_mut() {
                    kr.tip = p;
                    kr.q.copy_from_slice(q0);
                    kr.qd.iter_mut().for_each(|v| *v = 0.0);
                }
            }
        }
        Ok(())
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
