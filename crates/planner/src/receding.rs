//! Algorithm 1: the receding horizon. Solve Eq. 2 over the horizon, keep the first knot, advance
//! by `dt`, warm start the next solve from the shifted solution, until the predicted tip is within
//! `epsilon_m` of the final goal, or a step/duration limit, a stall or a solver failure ends it.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use softplan_model::RobotModel;
use softplan_optim::{Control, Optimizer, Report, WarmStart};

use crate::check::{Margins, Violation};
use crate::error::PlanError;
use crate::horizon::{CarriedState, HorizonProblem, Stencil};
use crate::settings::PlannerSettings;
use crate::task::{StartState, Task, dist};
use crate::trajectory::{OutcomeKind, Sampling, SolverTotals, StepStats, Summary, Trajectory};

/// How a plan ended, with its details.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind")]
pub enum Outcome {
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
    /// The start state violates a joint or pressure limit.
    InfeasibleStart {
        /// The violated bounds.
        violations: Vec<Violation>,
    },
    /// The solve of step `step` found no feasible point, warm and cold.
    SolverFailure {
        /// The failing step (from 1).
        step: usize,
        /// The backend's status.
        status: String,
        /// The backend's message.
        message: String,
    },
    /// The observer asked to stop after step `step`.
    Stopped {
        /// The last step taken.
        step: usize,
    },
}

impl Outcome {
    /// The outcome's kind.
    pub fn kind(&self) -> OutcomeKind {
        match self {
            Outcome::Reached => OutcomeKind::Reached,
            Outcome::Stalled { .. } => OutcomeKind::Stalled,
            Outcome::StepLimit { .. } => OutcomeKind::StepLimit,
            Outcome::InfeasibleStart { .. } => OutcomeKind::InfeasibleStart,
            Outcome::SolverFailure { .. } => OutcomeKind::SolverFailure,
            Outcome::Stopped { .. } => OutcomeKind::Stopped,
        }
    }

    fn message(&self) -> String {
        match self {
            Outcome::Reached => "the predicted tip is within epsilon of the goal".into(),
            Outcome::Stalled {
                closest_distance_m,
                closest_step,
                ..
            } => format!(
                "no progress within the stall window; closest approach {closest_distance_m:.4} m at step {closest_step}"
            ),
            Outcome::StepLimit { steps } => {
                format!("step or duration limit reached after {steps} steps")
            }
            Outcome::InfeasibleStart { violations } => {
                let v: Vec<String> = violations.iter().map(|v| v.to_string()).collect();
                format!("infeasible start: {}", v.join("; "))
            }
            Outcome::SolverFailure {
                step,
                status,
                message,
            } => format!("no feasible solution at step {step} ({status}) {message}"),
            Outcome::Stopped { step } => format!("stopped by the observer after step {step}"),
        }
    }
}

/// A finished plan: how it ended and the trajectory so far (its `summary` is set).
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// How the plan ended.
    pub outcome: Outcome,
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

/// Called after each accepted step; [`Control::Stop`] ends the plan with [`Outcome::Stopped`].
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
        settings.validate(model.nq())?;
        model.pressure_actuation()?;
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
        let mut hp = HorizonProblem::new(self.model, &self.settings)?;
        hp.set_state(carried_from_start(&self.settings, start))?;
        hp.set_target(target, &[]);
        Ok(hp)
    }

    /// Plan from `start` for `task`, calling `observer` after every step.
    pub fn plan(
        &self,
        start: &StartState,
        task: &Task,
        mut observer: Option<&mut dyn PlanObserver>,
    ) -> Result<Plan, PlanError> {
        let wall = Instant::now();
        let s = &self.settings;
        let model = self.model;
        task.validate(model)?;
        let nq = model.nq();
        let mut hp = HorizonProblem::new(model, s)?;
        let nc = hp.nc();
        let points = task.points().to_vec();
        let goal = task.final_goal();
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
        let mut stats: Vec<StepStats> = Vec::new();
        let mut totals = SolverTotals::default();
        let d0 = dist(&start.tip, &goal);
        let remaining0 = {
            let mut d = dist(&start.tip, &points[0]);
            for j in 1..points.len() {
                d += dist(&points[j - 1], &points[j]);
            }
            d
        };
        // Closest approach: the smallest remaining distance along the targets (for a single goal,
        // the distance to it).
        let mut closest = (remaining0, 0usize, start.tip);

        let finish = |outcome: Outcome,
                      mut traj: Trajectory,
                      stats: Vec<StepStats>,
                      totals: SolverTotals,
                      closest: (f64, usize, [f64; 3])| {
            let final_tip = *traj.tip.last().unwrap_or(&start.tip);
            let failure_step = match &outcome {
                Outcome::SolverFailure { step, .. } => Some(*step),
                _ => None,
            };
            let margins = knot_margins(model, &traj, s);
            traj.summary = Some(Summary {
                outcome: outcome.kind(),
                message: outcome.message(),
                failure_step,
                duration_s: traj.duration(),
                final_distance_m: dist(&final_tip, &goal),
                closest_distance_m: closest.0,
                goal,
                solver: s.solver.clone(),
                scheme: s.scheme,
                rate_limit: s.rate_limit,
                steps: stats.len(),
                wall_time_s: wall.elapsed().as_secs_f64(),
                totals,
                margins,
                per_step: stats,
            });
            Plan {
                outcome,
                trajectory: traj,
            }
        };

        let v = start.violations(model);
        if !v.is_empty() {
            return Ok(finish(
                Outcome::InfeasibleStart { violations: v },
                traj,
                stats,
                totals,
                closest,
            ));
        }
        if d0 <= s.epsilon_m && points.len() == 1 {
            return Ok(finish(Outcome::Reached, traj, stats, totals, closest));
        }

        hp.set_state(carried_from_start(s, start))?;
        let mut optimizer: Box<dyn Optimizer> =
            softplan_optim::create(&s.solver, &s.solver_settings)?;
        let (fw, look) = task.future();
        let mut target = 0usize;
        // Skip way points the start already satisfies.
        let tol_switch = task.switch_tolerance();
        while target + 1 < points.len() && dist(&start.tip, &points[target]) <= tol_switch {
            target += 1;
        }
        let set_target = |hp: &mut HorizonProblem<'_>, target: usize| {
            let future: Vec<([f64; 3], f64)> = points
                .iter()
                .skip(target + 1)
                .take(look)
                .map(|p| (*p, fw))
                .collect();
            hp.set_target(points[target], &future);
        };
        set_target(&mut hp, target);
        let remaining = |tip: &[f64; 3], target: usize| {
            let mut d = dist(tip, &points[target]);
            for j in target + 1..points.len() {
                d += dist(&points[j - 1], &points[j]);
            }
            d
        };
        let mut best_remaining = remaining(&start.tip, target);
        let mut best_step = 0usize;
        let max_steps = s
            .max_steps
            .min((s.max_duration_s / s.dt_s + 1e-9).floor().max(1.0) as usize);
        let mut warm = WarmStart::new(hp.hold_start());
        let rows = hp.rows_per_knot();
        for step in 1..=max_steps {
            let t_solve = Instant::now();
            let mut report = optimizer.solve(&mut hp, &warm, None)?;
            let mut cold_retry = false;
            if !acceptable(&report, s.accept_violation) {
                cold_retry = true;
                let first = report;
                let cold = WarmStart::new(hp.hold_start());
                report = optimizer.solve(&mut hp, &cold, None)?;
                accumulate(&mut totals, &first);
                if !acceptable(&report, s.accept_violation) {
                    accumulate(&mut totals, &report);
                    let outcome = Outcome::SolverFailure {
                        step,
                        status: report.status.to_string(),
                        message: format!(
                            "(worst scaled violation {:.3e}; {})",
                            report.max_violation, report.message
                        ),
                    };
                    return Ok(finish(outcome, traj, stats, totals, closest));
                }
            }
            let solve_time = t_solve.elapsed().as_secs_f64();
            accumulate(&mut totals, &report);
            let (next, knot) = hp.advance(&report.x)?;
            let t = step as f64 * s.dt_s;
            traj.push(
                t,
                knot.q.clone(),
                knot.qd.clone(),
                knot.qdd.clone(),
                knot.p.clone(),
                knot.p_dot.clone(),
                knot.tip,
            );
            let d_goal = dist(&knot.tip, &goal);
            let mut new_target = target;
            while new_target + 1 < points.len()
                && dist(&knot.tip, &points[new_target]) <= tol_switch
            {
                new_target += 1;
            }
            let rem = remaining(&knot.tip, new_target);
            if rem < closest.0 {
                closest = (rem, step, knot.tip);
            }
            stats.push(StepStats {
                step,
                t_s: t,
                status: report.status.to_string(),
                iterations: report.iterations,
                evaluations: report.evaluations,
                wall_time_s: solve_time,
                cost: report.cost,
                max_violation: report.max_violation,
                distance_m: dist(&knot.tip, &points[target]),
                target,
                cold_retry,
            });
            if let Some(obs) = observer.as_deref_mut() {
                let rec = StepRecord {
                    step,
                    t_s: t,
                    tip: knot.tip,
                    distance_m: d_goal,
                    target: (new_target, points.len()),
                    max_steps,
                    report: &report,
                };
                if obs.on_step(&rec) == Control::Stop {
                    return Ok(finish(
                        Outcome::Stopped { step },
                        traj,
                        stats,
                        totals,
                        closest,
                    ));
                }
            }
            if new_target + 1 == points.len() && d_goal <= s.epsilon_m {
                return Ok(finish(Outcome::Reached, traj, stats, totals, closest));
            }
            if rem < best_remaining - s.stall_tolerance_m {
                best_remaining = rem;
                best_step = step;
            } else if step - best_step >= s.stall_window {
                let outcome = Outcome::Stalled {
                    closest_distance_m: closest.0,
                    closest_step: closest.1,
                    closest_tip: closest.2,
                };
                return Ok(finish(outcome, traj, stats, totals, closest));
            }
            hp.set_state(next)?;
            if new_target != target {
                target = new_target;
                set_target(&mut hp, target);
            }
            warm = if s.warm_start {
                let mut w = WarmStart::from_report(&report);
                w.shift(nq, rows, 0);
                hp.clamp(&mut w.x);
                w
            } else {
                WarmStart::new(hp.hold_start())
            };
        }
        Ok(finish(
            Outcome::StepLimit { steps: max_steps },
            traj,
            stats,
            totals,
            closest,
        ))
    }
}

fn acceptable(r: &Report, tol: f64) -> bool {
    r.max_violation <= tol && r.x.iter().all(|v| v.is_finite()) && r.cost.is_finite()
}

fn accumulate(t: &mut SolverTotals, r: &Report) {
    t.iterations += r.iterations;
    t.evaluations.cost += r.evaluations.cost;
    t.evaluations.constraints += r.evaluations.constraints;
    t.evaluations.gradient += r.evaluations.gradient;
    t.evaluations.jacobian += r.evaluations.jacobian;
    t.evaluations.hessian += r.evaluations.hessian;
    t.solver_time_s += r.wall_time.as_secs_f64();
}

/// The carried state of a start (its knot state `(q, qd, 0)` in the settings' scheme).
pub fn carried_from_start(s: &PlannerSettings, start: &StartState) -> CarriedState {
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
