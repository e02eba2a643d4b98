//! Time-optimal retiming: keep a trajectory's path `q(s)` and find the fastest time law `s(t)`,
//! from rest to rest, under which the chamber pressures stay within their limits (with the
//! planner's margin) and, optionally, their rates within the lag-implied bound or the constant
//! box, at the control rate. See `docs/planner.md`, "Time-optimal retiming".
//!
//! The pieces, one per file: the path and its derivatives (`path.rs`), the grid (`grid.rs`),
//! the pressures as `a sdd + b sd^2 + c + d sd` along it (`coefficients.rs`), the limits per
//! chamber (`limits.rs`), the second-order part by TOPP-RA (`toppra.rs`), the rate rows
//! (`rows.rs`) on the continuous law's stencils (`law.rs`), the barrier method that adds them
//! (`barrier.rs`) and where it starts (`start.rs`), the sampled trajectory (`output.rs`), the
//! status of a solution (`report.rs`), and what is returned (`result.rs`).

mod barrier;
mod coefficients;
mod grid;
mod law;
mod limits;
mod output;
mod path;
mod report;
mod result;
mod rows;
mod settings;
mod start;
mod toppra;

use softplan_model::RobotModel;

pub use result::{
    ActiveConstraint, RatePart, RetimeCheck, RetimeSummary, Retimed, SecondOrderProblem,
};
pub use settings::{MAX_CONTROL_RATE_HZ, MAX_GRID_INTERVALS, RetimeSettings};

use crate::error::PlanError;
use crate::settings::RateLimit;
use crate::trajectory::Trajectory;
use coefficients::Coefficients;
use grid::{GridKind, along, refined_around};
use limits::Limits;
use output::{Sampler, TimeLaw};
use path::Path;
use report::{active_of_limits, active_of_rows, export, verify};
use rows::{RateRows, Rows};
use start::{Warm, feasible_start, warm_start};
use toppra::{Bounds, Profile, second_order};

/// Grid intervals per control period of the pressure-only duration, without a given grid.
const INTERVALS_PER_PERIOD: f64 = 3.0;
/// The smallest automatic grid.
const MIN_AUTO_INTERVALS: usize = 200;
/// With a rate bound, a refinement also splits every interval that lasts longer than this many
/// control periods (two evaluation points per interval: one period between them).
const MAX_INTERVAL_PERIODS: f64 = 2.0;
/// Slowdown steps of 1 % the final repair tries, at most.
const REPAIR_STEPS: usize = 30;

/// Retime `traj` on `model`: keep its path `q(s)` and find the fastest time law `s(t)` from rest
/// to rest under which the chamber pressures stay within their limits (with the margin of
/// `settings`) and, with `settings.rate_limit`, their rates within the lag-implied bound or the
/// constant box at the control rate, within any joint-velocity limits; slowed by the speed
/// factor, sampled at the control rate. TOPP-RA solves the pressure limits, a log-barrier
/// interior-point method adds the rate bound; the output is checked and, where the checker
/// refuses a sample, the grid refined (`docs/planner.md`, section 10).
///
/// Errors for bad settings or input, a model without pressure actuation, or a path no time law
/// can follow within the limits ([`PlanError::PathNotRetimeable`]); how the retiming went,
/// including the checker's verdict on the output, is data in the result ([`RetimeSummary`]).
///
/// ```
/// use softplan_model::SoftArm;
/// use softplan_planner::{Planner, RetimeSettings, preset, retime};
///
/// let robot = SoftArm::default_robot();
/// let (start, task, settings) = preset("paper-line")?.resolve(&robot)?;
/// let plan = Planner::new(&robot, settings.clone())?.plan(&start, &task, None)?;
/// let fast = retime(&robot, &plan.trajectory, &RetimeSettings::from_planner(&settings))?;
/// assert!(fast.summary.check.feasible);
/// assert!(fast.summary.duration_after_s < fast.summary.duration_before_s);
/// # Ok::<(), softplan_planner::PlanError>(())
/// ```
pub fn retime(
    model: &dyn RobotModel,
    traj: &Trajectory,
    settings: &RetimeSettings,
) -> Result<Retimed, PlanError> {
    let nq = model.nq();
    settings.validate(nq)?;
    let act = model.pressure_actuation()?;
    let path = Path::from_trajectory(traj, nq)?;
    let limits = Limits::new(act, settings);
    let kind = match limits.rows {
        RateRows::None => GridKind::Uniform,
        _ => GridKind::EndRefined,
    };
    let n = match settings.grid_intervals {
        Some(n) => n,
        None => auto_intervals(model, &path, &limits, settings)?,
    };
    let mut s = along(&path, n, kind);
    let mut refinements = 0;
    let mut warm: Option<Warm> = None;
    loop {
        let mut attempt = solve((model, &path, &limits), settings, &s, warm.as_ref())?;
        if attempt.check.feasible
            || refinements >= settings.max_refinements
            || s.len() > MAX_GRID_INTERVALS
        {
            let factor = slow_down((model, &path, &limits), settings, &mut attempt)?;
            let done = (settings, &limits, factor, refinements);
            return Ok(finish(model, traj, &path, done, attempt));
        }
        // Refine around the samples the checker refused (their motion time), and
        // (with a rate bound) every interval longer than two control periods.
        let offset = match limits.rows {
            RateRows::None => 0.0,
            _ => limits.period_s,
        };
        let at: Vec<f64> = attempt.violation_times.iter().map(|t| t - offset).collect();
        let max_dt = match limits.rows {
            RateRows::None => f64::INFINITY,
            _ => MAX_INTERVAL_PERIODS * limits.period_s,
        };
        let next = refined_around(&s, &attempt.times, &at, max_dt);
        warm = attempt.rate.map(|r| Warm {
            s,
            x: attempt.profile.x.clone(),
            gap_s: r.gap_s,
        });
        s = next;
        refinements += 1;
    }
}

/// The grid size from the pressure-only duration on a coarse uniform grid.
fn auto_intervals(
    model: &dyn RobotModel,
    path: &Path,
    limits: &Limits,
    settings: &RetimeSettings,
) -> Result<usize, PlanError> {
    let s = along(path, 200, GridKind::Uniform);
    let coef = Coefficients::compute(model, path, &s)?;
    let cap = velocity_caps(&coef, model.nq(), settings);
    let bounds = Bounds {
        lo: &limits.lo,
        hi: &limits.hi,
        x_cap: &cap,
    };
    let (profile, _, _) =
        second_order(&coef, &bounds).map_err(|e| infeasible(path, s[e.point], limits))?;
    let t = profile.duration(&s);
    let n = (INTERVALS_PER_PERIOD * t * settings.control_rate_hz).ceil();
    Ok((n as usize).clamp(MIN_AUTO_INTERVALS, MAX_GRID_INTERVALS))
}

/// The `sd^2` caps of the joint-velocity limits at every grid point.
pub(super) fn velocity_caps(coef: &Coefficients, nq: usize, settings: &RetimeSettings) -> Vec<f64> {
    let v = settings.velocity_limits(nq);
    (0..coef.points())
        .map(|i| coef.velocity_cap(i, &v))
        .collect()
}

/// The error of a path that no time law keeps within the pressure limits at `s`.
fn infeasible(path: &Path, s: f64, limits: &Limits) -> PlanError {
    let what = match limits.rows {
        RateRows::None => "the pressure limits",
        _ => "the pressure limits and their rate bound",
    };
    PlanError::PathNotRetimeable {
        s,
        t_s: path.input_time(s),
        reason: format!(
            "no path velocity keeps the chamber pressures within {what} (with the margin): the static pressures, or the path's curvature at any speed, need pressures outside them"
        ),
    }
}

/// One solve on one grid.
struct Attempt {
    coef: Coefficients,
    second: Profile,
    damping: (usize, bool),
    profile: Profile,
    rate: Option<result::RatePart>,
    active: Vec<ActiveConstraint>,
    trajectory: Trajectory,
    check: RetimeCheck,
    path_length_rad: f64,
    /// The grid points' times at speed factor 1, ending with the motion's duration [s].
    times: Vec<f64>,
    /// The output times of the samples the checker refused [s].
    violation_times: Vec<f64>,
}

/// Retime on the grid `s`: the second-order optimum, then (with a rate bound) the barrier
/// method from a slowed copy of it (or from the last grid's solution, `warm`), then the
/// trajectory sampled at full speed and its check.
fn solve(
    (model, path, limits): (&dyn RobotModel, &Path, &Limits),
    settings: &RetimeSettings,
    s: &[f64],
    warm: Option<&Warm>,
) -> Result<Attempt, PlanError> {
    // With a rate bound the rows need the interval midpoints too.
    let eval = match limits.rows {
        RateRows::None => None,
        _ => Some(Coefficients::compute(
            model,
            path,
            &law::evaluation_grid(s),
        )?),
    };
    let coef = match &eval {
        Some(e) => e.every_other(),
        None => Coefficients::compute(model, path, s)?,
    };
    let cap = velocity_caps(&coef, model.nq(), settings);
    let bounds = Bounds {
        lo: &limits.lo,
        hi: &limits.hi,
        x_cap: &cap,
    };
    let (second, it, converged) =
        second_order(&coef, &bounds).map_err(|e| infeasible(path, s[e.point], limits))?;
    let (profile, rate, active) = if let Some(eval) = &eval {
        let mut rows = Rows::new(
            eval,
            limits.rows,
            (&limits.lo, &limits.hi, &limits.range),
            &limits.rate,
            limits.period_s,
        );
        // A refined grid starts from the last solution carried over (slowed until it is strictly
        // feasible); a first solve, or a carried solution that fails, from the second order.
        let carried = warm.and_then(|w| warm_start(&mut rows, w, s, &cap));
        let warm_started = carried.is_some();
        let (x0, gap0) = match carried {
            Some((x0, gap0)) => (x0, Some(gap0)),
            None => (
                feasible_start(&mut rows, &second.x, &cap, s)
                    .ok_or_else(|| infeasible(path, 0.0, limits))?,
                None,
            ),
        };
        let (x, report) = barrier::minimize_time(
            &mut rows,
            (s, &cap),
            &x0,
            gap0,
            settings.tolerance,
            settings.max_iterations,
        );
        let active = active_of_rows(&mut rows, &x, &cap);
        let rate = result::RatePart {
            newton_steps: report.newton_steps,
            centerings: report.centerings,
            converged: report.converged,
            gap_s: report.gap_s,
            warm_started,
        };
        (Profile::from_x(x, s), Some(rate), active)
    } else {
        let active = active_of_limits(&second, &cap);
        (second.clone(), None, active)
    };
    let (trajectory, times) = sample_profile((model, path, limits), s, &profile, 1.0)?;
    let (check, violation_times) = verify(model, &trajectory, settings.rate_limit)?;
    Ok(Attempt {
        coef,
        second,
        damping: (it, converged),
        profile,
        rate,
        active,
        trajectory,
        check,
        path_length_rad: path.length_rad(),
        times,
        violation_times,
    })
}

/// The trajectory of `profile` on the grid `s` at `speed_factor`, and the grid points' times at
/// factor 1: the constant-acceleration law without a rate bound, the continuous one with it.
fn sample_profile(
    (model, path, limits): (&dyn RobotModel, &Path, &Limits),
    s: &[f64],
    profile: &Profile,
    speed_factor: f64,
) -> Result<(Trajectory, Vec<f64>), PlanError> {
    let sampler = Sampler {
        model,
        path,
        speed_factor,
        period_s: limits.period_s,
        rest_frames: limits.rows != RateRows::None,
    };
    if limits.rows == RateRows::None {
        let law = TimeLaw::piecewise_constant(s, profile);
        Ok((sampler.sample(&law)?, law.times().to_vec()))
    } else {
        let u = law::point_accelerations(s, &profile.x);
        let law = TimeLaw::continuous(s, profile, &u);
        Ok((sampler.sample(&law)?, law.times().to_vec()))
    }
}

/// The output at the speed factor `f` from the attempt at factor 1 (the law is optimized, and
/// its grid refined, at full speed, so the factor only stretches time). When the checker refuses
/// it (the refinements left samples it refuses, or the slower law misses a bound the full-speed
/// one met), the last resort: the same law slowed further by the first `0.99^k`
/// (`k <= REPAIR_STEPS`) at which the checker passes. Returns that repair factor, 1 when none
/// was needed or none passes (the attempt then keeps its verdict).
fn slow_down(
    (model, path, limits): (&dyn RobotModel, &Path, &Limits),
    settings: &RetimeSettings,
    a: &mut Attempt,
) -> Result<f64, PlanError> {
    let s = a.coef.s.clone();
    let f = settings.speed_factor;
    if f < 1.0 {
        let (traj, _) = sample_profile((model, path, limits), &s, &a.profile, f)?;
        let (check, times) = verify(model, &traj, settings.rate_limit)?;
        a.trajectory = traj;
        a.check = check;
        a.violation_times = times;
    }
    if a.check.feasible {
        return Ok(1.0);
    }
    for k in 1..=REPAIR_STEPS {
        let r = 0.99_f64.powi(k as i32);
        let (traj, _) = sample_profile((model, path, limits), &s, &a.profile, f * r)?;
        let (check, times) = verify(model, &traj, settings.rate_limit)?;
        if check.feasible {
            a.trajectory = traj;
            a.check = check;
            a.violation_times = times;
            return Ok(r);
        }
    }
    Ok(1.0)
}

/// The result of the last attempt.
fn finish(
    model: &dyn RobotModel,
    input: &Trajectory,
    path: &Path,
    (settings, limits, repair_factor, refinements): (&RetimeSettings, &Limits, f64, usize),
    a: Attempt,
) -> Retimed {
    let s = a.coef.s.clone();
    let t = a.times.clone();
    let motion_s = t.last().copied().unwrap_or(0.0);
    let mut trajectory = a.trajectory;
    trajectory.summary = input.summary.clone().map(|mut sum| {
        sum.duration_s = trajectory.duration();
        if let Some(r) = settings.rate_limit {
            sum.rate_limit = r;
        }
        sum.margins = a.check.margins;
        sum
    });
    let mut counts: Vec<(String, usize)> = Vec::new();
    for act in &a.active {
        let key = serde_json::to_value(act)
            .ok()
            .and_then(|v| v["kind"].as_str().map(String::from))
            .unwrap_or_default();
        match counts.iter_mut().find(|(k, _)| *k == key) {
            Some(e) => e.1 += 1,
            None => counts.push((key, 1)),
        }
    }
    let summary = RetimeSummary {
        duration_before_s: input.duration(),
        duration_after_s: trajectory.duration(),
        motion_s,
        pressure_only_s: a.second.duration(&s),
        speed_factor: settings.speed_factor,
        repair_factor,
        rate_limit: match settings.rate_limit {
            None => "none".into(),
            Some(RateLimit::Lag) => "lag".into(),
            Some(RateLimit::ConstantBox { .. }) => "constant-box".into(),
        },
        grid_intervals: s.len() - 1,
        refinements,
        path_length_rad: a.path_length_rad,
        damping_iterations: a.damping.0,
        damping_converged: a.damping.1,
        rate: a.rate,
        active_counts: counts,
        check: a.check,
    };
    let problem = export(model, path, &a.coef, &a.second, (settings, limits));
    Retimed {
        trajectory,
        summary,
        sd: a.profile.x.iter().map(|x| x.max(0.0).sqrt()).collect(),
        s,
        t,
        active: a.active,
        problem,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rate part's machinery without rate rows (the pressure box at the points and
    /// midpoints of its continuous law) against TOPP-RA on the same path: two discretizations of
    /// one problem, which must agree on its optimum.
    #[test]
    fn the_barrier_without_rate_rows_reproduces_topp_ra() {
        let robot = softplan_model::SoftArm::default_robot();
        let (start, task, settings) = crate::preset("paper-line")
            .and_then(|f| f.resolve(&robot))
            .unwrap();
        let plan = crate::Planner::new(&robot, settings)
            .and_then(|p| p.plan(&start, &task, None))
            .unwrap();
        let path = Path::from_trajectory(&plan.trajectory, 6).unwrap();
        let rs = RetimeSettings {
            rate_limit: None,
            ..RetimeSettings::default()
        };
        let limits = Limits::new(robot.pressure_actuation().unwrap(), &rs);
        let n = 400;
        let s = along(&path, n, GridKind::Uniform);
        let eval = Coefficients::compute(&robot, &path, &law::evaluation_grid(&s)).unwrap();
        let coef = eval.every_other();
        let cap = vec![f64::INFINITY; n + 1];
        let bounds = Bounds {
            lo: &limits.lo,
            hi: &limits.hi,
            x_cap: &cap,
        };
        let (second, _, converged) = second_order(&coef, &bounds).unwrap();
        assert!(converged);
        let t2 = second.duration(&s);
        let mut rows = Rows::new(
            &eval,
            RateRows::None,
            (&limits.lo, &limits.hi, &limits.range),
            &[],
            limits.period_s,
        );
        let x0 = feasible_start(&mut rows, &second.x, &cap, &s).unwrap();
        let (x, report) = barrier::minimize_time(&mut rows, (&s, &cap), &x0, None, 1e-6, 1000);
        assert!(report.converged, "{report:?}");
        rows.update(&x);
        let tb = rows.duration();
        assert!(
            (tb / t2 - 1.0).abs() < 0.01,
            "barrier {tb} s vs TOPP-RA {t2} s"
        );
    }
}
