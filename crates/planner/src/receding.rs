//! Algorithm 1: the receding horizon. Solve Eq. 2 over the horizon, keep the first knot, advance
//! by `dt`, warm start the next solve from the shifted solution, until the predicted tip is within
//! `epsilon_m` of the final goal, or a step/duration limit, a stall or a solver failure ends it.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use softplan_model::RobotModel;
use softplan_optim::{Control, Optimizer, Report, Status, WarmStart};

use crate::error::PlanError;
use crate::horizon::{CarriedState, HorizonProblem, KnotState, Stencil};
use crate::settings::PlannerSettings;
use crate::switching::Switching;
use crate::task::start::StartState;
use crate::task::{Task, dist};
use crate::trajectory::summary::{OutcomeKind, PlanTiming, SolverTotals, StepStats, Summary};
use crate::trajectory::{Sampling, Trajectory};
use crate::violation::Margins;
use crate::warning::{PlanWarning, plan_warnings};

/// How a plan ended, with its details.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum PlanOutcome {
    /// The predicted tip came within `epsilon_m` of the final goal.
    Reached,
    /// The remaining distance did not shrink by `stall_tolerance_m` within `stall_window` steps.
    Stalled {
        /// Closest approach to the final goal [m].
        closest_distance_m: f64,
        /// The step of the closest approach.
        closest_step: usize,
        /// The tip there [m].
        closest_tip: [f64; 3],
    },
    /// `max_steps` or `max_duration_s` was reached.
    StepLimit {
        /// Steps taken.
        steps: usize,
    },
    /// The solve of step `step` found no feasible point, warm and cold.
    SolverFailure {
        /// The failing step (from 1).
        step: usize,
        /// The backend's status.
        #[serde(with = "softplan_optim::report::status_text")]
        status: Status,
        /// The backend's message.
        message: String,
    },
    /// The observer asked to stop after step `step`.
    Stopped {
        /// The last step taken.
        step: usize,
    },
}

impl PlanOutcome {
    /// The outcome's kind.
    pub fn kind(&self) -> OutcomeKind {
        match self {
            PlanOutcome::Reached => OutcomeKind::Reached,
            PlanOutcome::Stalled { .. } => OutcomeKind::Stalled,
            PlanOutcome::StepLimit { .. } => OutcomeKind::StepLimit,
            PlanOutcome::SolverFailure { .. } => OutcomeKind::SolverFailure,
            PlanOutcome::Stopped { .. } => OutcomeKind::Stopped,
        }
    }

    fn message(&self) -> String {
        match self {
            PlanOutcome::Reached => "the predicted tip is within epsilon of the goal".into(),
            PlanOutcome::Stalled {
                closest_distance_m,
                closest_step,
                ..
            } => format!(
                "no progress within the stall window; closest approach {closest_distance_m:.4} m at step {closest_step}"
            ),
            PlanOutcome::StepLimit { steps } => {
                format!("step or duration limit reached after {steps} steps")
            }
            PlanOutcome::SolverFailure {
                step,
                status,
                message,
            } => format!("no feasible solution at step {step} ({status}) {message}"),
            PlanOutcome::Stopped { step } => format!("stopped by the observer after step {step}"),
        }
    }
}

/// A finished plan: how it ended and the trajectory so far (its `summary` is set).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// How the plan ended.
    pub outcome: PlanOutcome,
    /// The knots: the start at `t = 0`, then one per step.
    pub trajectory: Trajectory,
}

impl Plan {
    /// The trajectory's summary.
    pub fn summary(&self) -> &Summary {
        // Always set by the planner.
        self.trajectory
            .summary
            .as_ref()
            .unwrap_or_else(|| unreachable!("a plan always has a summary"))
    }
}

/// What the observer sees after each accepted step.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct StepRecord<'a> {
    /// Step number, from 1.
    pub step: usize,
    /// Time of the accepted knot [s].
    pub t_s: f64,
    /// Predicted tip [m].
    pub tip: [f64; 3],
    /// Distance to the final goal [m].
    pub distance_m: f64,
    /// Index of the current target and the number of targets.
    pub target: (usize, usize),
    /// The step limit in force.
    pub max_steps: usize,
    /// The accepted solve's report.
    pub report: &'a Report,
}

/// Called after each accepted step; [`Control::Stop`] ends the plan with [`PlanOutcome::Stopped`].
pub trait PlanObserver {
    /// Looks at one step.
    fn on_step(&mut self, record: &StepRecord<'_>) -> Control;
}

impl<F: FnMut(&StepRecord<'_>) -> Control> PlanObserver for F {
    fn on_step(&mut self, record: &StepRecord<'_>) -> Control {
        self(record)
    }
}

/// The receding-horizon planner for one robot and one set of settings.
#[derive(Debug, Clone)]
pub struct Planner<'m> {
    model: &'m dyn RobotModel,
    settings: PlannerSettings,
}

impl<'m> Planner<'m> {
    /// A planner for a pressure-driven `model`; the settings are validated.
    pub fn new(model: &'m dyn RobotModel, settings: PlannerSettings) -> Result<Self, PlanError> {
        let act = model.pressure_actuation()?;
        let dirs = act.unactuated_directions();
        if !dirs.is_empty()
            && softplan_optim::backend_info(&settings.solver).is_some_and(|b| !b.equality)
        {
            let names = model.coordinate_names();
            let coords: Vec<&str> = (0..model.nq())
                .filter(|&i| dirs.iter().any(|d| d[i] != 0.0))
                .map(|i| names[i].as_str())
                .collect();
            return Err(PlanError::EqualityUnsupported {
                solver: settings.solver.clone(),
                directions: dirs.len(),
                coordinates: coords.join(", "),
            });
        }
        settings.validate(model.nq())?;
        Ok(Planner { model, settings })
    }

    /// The settings.
    pub fn settings(&self) -> &PlannerSettings {
        &self.settings
    }

    /// The horizon problem at a state, for one-off solves and benchmarks.
    pub fn horizon_problem(
        &self,
        start: &StartState,
        target: [f64; 3],
    ) -> Result<HorizonProblem<'m>, PlanError> {
        let s = &self.settings;
        let mut hp = HorizonProblem::for_planner(self.model, s, carried_from_start(s, start))?;
        hp.set_target(target, &[]);
        Ok(hp)
    }

    /// Plan from `start` for `task`, calling `observer` after every step.
    ///
    /// A start that violates a joint or pressure limit is refused with
    /// [`PlanError::InfeasibleStart`]; every other ending is a [`PlanOutcome`].
    pub fn plan(
        &self,
        start: &StartState,
        task: &Task,
        mut observer: Option<&mut dyn PlanObserver>,
    ) -> Result<Plan, PlanError> {
        let s = &self.settings;
        task.validate(self.model)?;
        let violations = start.violations(self.model);
        if !violations.is_empty() {
            return Err(PlanError::InfeasibleStart { violations });
        }
        let mut run = Run::new(self.model, s, start, task);
        if run.distance_to_goal(&start.tip) <= s.epsilon_m && run.points.len() == 1 {
            return Ok(run.finish(PlanOutcome::Reached));
        }

        let mut hp = HorizonProblem::for_planner(self.model, s, carried_from_start(s, start))?;
        let mut optimizer: Box<dyn Optimizer> =
            softplan_optim::create(&s.solver, &s.solver_settings)?;
        // Skip way points the start already satisfies.
        run.target = run.next_target(&start.tip, None, 0);
        run.aim(&mut hp, run.target);
        run.best = (run.remaining(&start.tip, run.target), 0);
        let max_steps = self.max_steps();
        let mut warm = WarmStart::new(hp.hold_start());
        for step in 1..=max_steps {
            let t_solve = Instant::now();
            let (report, cold_retry) = match run.solve(optimizer.as_mut(), &mut hp, &warm)? {
                Ok(solved) => solved,
                Err(failed) => {
                    return Ok(run.finish(PlanOutcome::SolverFailure {
                        step,
                        status: failed.status,
                        message: format!(
                            "(worst scaled violation {:.3e}; {})",
                            failed.max_violation, failed.message
                        ),
                    }));
                }
            };
            run.step_wall_time_s.push(t_solve.elapsed().as_secs_f64());
            accumulate(&mut run.totals, &mut run.solver_time_s, &report);

            // Keep the first knot; tell the observer; then the stopping tests of Algorithm 1.
            let (next, knot) = hp.advance(&report.x)?;
            let kept = run.keep(step, &knot, &report, cold_retry);
            if let Some(obs) = observer.as_deref_mut() {
                let rec = StepRecord {
                    step,
                    t_s: kept.t_s,
                    tip: knot.tip,
                    distance_m: kept.distance_to_goal,
                    target: (kept.target, run.points.len()),
                    max_steps,
                    report: &report,
                };
                if obs.on_step(&rec) == Control::Stop {
                    return Ok(run.finish(PlanOutcome::Stopped { step }));
                }
            }
            if let Some(outcome) = run.stopping(step, &kept) {
                return Ok(run.finish(outcome));
            }

            // Advance the horizon and warm start the next solve from the shifted solution.
            hp.set_state(next)?;
            if kept.target != run.target {
                run.target = kept.target;
                run.aim(&mut hp, run.target);
            }
            warm = if s.warm_start {
                hp.shifted_warm_start(&report)
            } else {
                WarmStart::new(hp.hold_start())
            };
        }
        Ok(run.finish(PlanOutcome::StepLimit { steps: max_steps }))
    }

    /// The step limit in force: `max_steps`, or fewer when `max_duration_s / dt_s` is smaller.
    fn max_steps(&self) -> usize {
        let s = &self.settings;
        s.max_steps
            .min((s.max_duration_s / s.dt_s + 1e-9).floor().max(1.0) as usize)
    }
}

/// What one accepted step left: the knot's time, its distance to the final goal, the target
/// after the switching rule and the remaining distance along the targets.
struct Kept {
    t_s: f64,
    distance_to_goal: f64,
    target: usize,
    remaining: f64,
}

/// The state of one receding-horizon run: the targets, the knots so far, per-step statistics,
/// solver totals and the closest approach.
struct Run<'a> {
    model: &'a dyn RobotModel,
    settings: &'a PlannerSettings,
    wall: Instant,
    start_tip: [f64; 3],
    points: Vec<[f64; 3]>,
    goal: [f64; 3],
    switching: Switching,
    future: (f64, usize),
    warnings: Vec<PlanWarning>,
    traj: Trajectory,
    stats: Vec<StepStats>,
    totals: SolverTotals,
    /// Wall time inside the backend, summed [s] (goes to the summary's `timing`).
    solver_time_s: f64,
    /// Wall time of each step's solve(s) [s].
    step_wall_time_s: Vec<f64>,
    /// Closest approach: the smallest remaining distance along the targets (for a single goal,
    /// the distance to it), its step and tip.
    closest: (f64, usize, [f64; 3]),
    /// The way point the horizon aims at.
    target: usize,
    /// The predicted tip of the last accepted knot (the start's before the first) [m].
    previous_tip: [f64; 3],
    /// Progress for the stall test: the best remaining distance and the step that reached it.
    best: (f64, usize),
}

impl<'a> Run<'a> {
    fn new(
        model: &'a dyn RobotModel,
        settings: &'a PlannerSettings,
        start: &StartState,
        task: &Task,
    ) -> Self {
        let nq = model.nq();
        let nc = start.p.len();
        let mut traj = Trajectory::new(model, Sampling::Knots);
        traj.push(
            0.0,
            start.q.clone(),
            start.qd.clone(),
            vec![0.0; nq],
            start.p.clone(),
            vec![0.0; nc],
            start.tip,
        );
        let mut run = Run {
            model,
            settings,
            wall: Instant::now(),
            start_tip: start.tip,
            points: task.points().to_vec(),
            goal: task.final_goal(),
            switching: Switching::new(
                task.points(),
                task.switch_tolerance(),
                task.future(),
                settings.stall_tolerance_m,
                settings.stall_window,
            ),
            future: task.future(),
            warnings: plan_warnings(task, settings),
            traj,
            stats: Vec::new(),
            totals: SolverTotals::default(),
            solver_time_s: 0.0,
            step_wall_time_s: Vec::new(),
            closest: (0.0, 0, start.tip),
            target: 0,
            previous_tip: start.tip,
            best: (0.0, 0),
        };
        run.closest.0 = run.remaining(&start.tip, 0);
        run
    }

    fn distance_to_goal(&self, tip: &[f64; 3]) -> f64 {
        dist(tip, &self.goal)
    }

    /// Distance from `tip` to the way point `target`, then along the remaining way points.
    fn remaining(&self, tip: &[f64; 3], target: usize) -> f64 {
        let mut d = dist(tip, &self.points[target]);
        for j in target + 1..self.points.len() {
            d += dist(&self.points[j - 1], &self.points[j]);
        }
        d
    }

    /// The target after `target` for a predicted tip at `tip` that was at `previous` one step
    /// before: the way points the switching rule passes are skipped ([`Switching`]).
    fn next_target(&self, tip: &[f64; 3], previous: Option<&[f64; 3]>, target: usize) -> usize {
        self.switching
            .next_target(&self.points, tip, previous, target)
    }

    /// Point the horizon at way point `target`, with the following way points as future terms.
    fn aim(&self, hp: &mut HorizonProblem<'_>, target: usize) {
        let (weight, look) = self.future;
        let future: Vec<([f64; 3], f64)> = self
            .points
            .iter()
            .skip(target + 1)
            .take(look)
            .map(|p| (*p, weight))
            .collect();
        hp.set_target(self.points[target], &future);
    }

    /// Append the accepted `knot` of `step` to the trajectory and its statistics, move the
    /// closest approach, and apply the switching rule.
    fn keep(&mut self, step: usize, knot: &KnotState, report: &Report, cold_retry: bool) -> Kept {
        let t = step as f64 * self.settings.dt_s;
        self.traj.push(
            t,
            knot.q.clone(),
            knot.qd.clone(),
            knot.qdd.clone(),
            knot.p.clone(),
            knot.p_dot.clone(),
            knot.tip,
        );
        let distance_to_goal = self.distance_to_goal(&knot.tip);
        let target = self.next_target(&knot.tip, Some(&self.previous_tip), self.target);
        self.previous_tip = knot.tip;
        let remaining = self.remaining(&knot.tip, target);
        if remaining < self.closest.0 {
            self.closest = (remaining, step, knot.tip);
        }
        self.stats.push(StepStats {
            step,
            t_s: t,
            status: report.status,
            iterations: report.iterations,
            evaluations: report.evaluations,
            cost: report.cost,
            max_violation: report.max_violation,
            distance_m: dist(&knot.tip, &self.points[self.target]),
            target: self.target,
            cold_retry,
        });
        Kept {
            t_s: t,
            distance_to_goal,
            target,
            remaining,
        }
    }

    /// The stopping tests of Algorithm 1 after `step`: the final goal within `epsilon_m`, or no
    /// progress of `stall_tolerance_m` within `stall_window` steps.
    fn stopping(&mut self, step: usize, kept: &Kept) -> Option<PlanOutcome> {
        let s = self.settings;
        if kept.target + 1 == self.points.len() && kept.distance_to_goal <= s.epsilon_m {
            return Some(PlanOutcome::Reached);
        }
        if kept.remaining < self.best.0 - s.stall_tolerance_m {
            self.best = (kept.remaining, step);
        } else if step - self.best.1 >= s.stall_window {
            let (closest_distance_m, closest_step, closest_tip) = self.closest;
            return Some(PlanOutcome::Stalled {
                closest_distance_m,
                closest_step,
                closest_tip,
            });
        }
        None
    }

    /// Solve the horizon from `warm`, retrying cold once if the warm solve is not acceptable:
    /// `Ok((report, cold_retry))`, or the failed report when the cold solve is not acceptable
    /// either (both solves are counted in the totals except the accepted one, which the caller
    /// counts).
    fn solve(
        &mut self,
        optimizer: &mut dyn Optimizer,
        hp: &mut HorizonProblem<'_>,
        warm: &WarmStart,
    ) -> Result<Result<(Report, bool), Report>, PlanError> {
        let tol = self.settings.accept_violation;
        let report = optimizer.solve(hp, warm, None)?;
        if acceptable(&report, tol) {
            return Ok(Ok((report, false)));
        }
        accumulate(&mut self.totals, &mut self.solver_time_s, &report);
        let cold = WarmStart::new(hp.hold_start());
        let report = optimizer.solve(hp, &cold, None)?;
        if acceptable(&report, tol) {
            Ok(Ok((report, true)))
        } else {
            accumulate(&mut self.totals, &mut self.solver_time_s, &report);
            Ok(Err(report))
        }
    }

    /// The plan with its summary.
    fn finish(self, outcome: PlanOutcome) -> Plan {
        let s = self.settings;
        let mut traj = self.traj;
        let final_tip = *traj.tip.last().unwrap_or(&self.start_tip);
        let failure_step = match &outcome {
            PlanOutcome::SolverFailure { step, .. } => Some(*step),
            _ => None,
        };
        let margins = knot_margins(self.model, &traj, s);
        traj.summary = Some(Summary {
            outcome: outcome.kind(),
            message: outcome.message(),
            failure_step,
            duration_s: traj.duration(),
            final_distance_m: dist(&final_tip, &self.goal),
            closest_distance_m: self.closest.0,
            goal: self.goal,
            solver: s.solver.clone(),
            scheme: s.scheme,
            rate_limit: s.rate_limit,
            steps: self.stats.len(),
            totals: self.totals,
            margins,
            per_step: self.stats,
            warnings: self.warnings,
            timing: PlanTiming {
                wall_time_s: self.wall.elapsed().as_secs_f64(),
                solver_time_s: self.solver_time_s,
                step_wall_time_s: self.step_wall_time_s,
            },
        });
        Plan {
            outcome,
            trajectory: traj,
        }
    }
}

fn acceptable(r: &Report, tol: f64) -> bool {
    r.max_violation <= tol && r.x.iter().all(|v| v.is_finite()) && r.cost.is_finite()
}

fn accumulate(t: &mut SolverTotals, solver_time_s: &mut f64, r: &Report) {
    t.iterations += r.iterations;
    t.evaluations.cost += r.evaluations.cost;
    t.evaluations.constraints += r.evaluations.constraints;
    t.evaluations.gradient += r.evaluations.gradient;
    t.evaluations.jacobian += r.evaluations.jacobian;
    t.evaluations.hessian += r.evaluations.hessian;
    *solver_time_s += r.wall_time.as_secs_f64();
}

/// The carried state of a start (its knot state `(q, qd, 0)` in the settings' scheme).
fn carried_from_start(s: &PlannerSettings, start: &StartState) -> CarriedState {
    let zero = vec![0.0; start.q.len()];
    let x = Stencil::carried_from_state(s.scheme, s.dt_s, &start.q, &start.qd, &zero);
    CarriedState {
        x,
        q: start.q.clone(),
        p: start.p.clone(),
        tip: start.tip,
    }
}

fn knot_margins(model: &dyn RobotModel, traj: &Trajectory, s: &PlannerSettings) -> Margins {
    let cs = crate::check::CheckSettings {
        rate_limit: s.rate_limit,
        ..Default::default()
    };
    traj.check(model, &cs)
        .map(|r| r.margins)
        .unwrap_or_default()
}
