//! The Monte-Carlo study (`--seeds N`): the planned trajectory executed on `N` hardware-like plant
//! draws (seeds `first_seed, first_seed + 1, ...`) by every controller of the study, on every
//! core (each draw is independent and deterministic, so the result is the serial one), with the
//! distribution of the per-run median and maximum tip errors (nearest-rank quantiles,
//! [`softplan_sim::quantile`]).

use std::sync::Arc;

use serde::Serialize;
use softplan_model::RobotModel;
use softplan_planner::Trajectory;
use softplan_sim::quantile;
use softplan_sim::{ControllerSummary, SimulationResult, SimulationSettings};

use crate::bridge::reference;
use crate::controllers::{Aim, Controller};
use crate::error::ExperimentError;
use crate::progress::SimulationCounter;
use crate::runs::{Job, hardware_like, simulate_each};

/// What the study runs.
#[derive(Clone, Debug)]
pub struct MonteCarloSpec {
    /// Number of draws (at least 1).
    pub draws: usize,
    /// The controllers, in order (each labelled by the name it was chosen by).
    pub controllers: Vec<Controller>,
}

impl MonteCarloSpec {
    /// The experiment's study: `draws` draws of the default controller (`default`), the paper's
    /// PID-only cascade (`paper-pid`) and, when given, the closed-loop rows' controller.
    pub fn of_experiment(draws: usize, closed_loop: Option<&crate::ClosedLoopSpec>) -> Self {
        let registered = |name: &str| {
            Controller::new(name, crate::ControllerOptions::default()).unwrap_or_else(|_| {
                unreachable!("`{name}` is in the registry and takes no options")
            })
        };
        let mut controllers = vec![registered("default"), registered("paper-pid")];
        controllers.extend(closed_loop.map(|c| c.controller.clone()));
        MonteCarloSpec { draws, controllers }
    }

    /// Number of runs the study simulates.
    pub fn runs(&self) -> usize {
        self.draws * self.controllers.len()
    }
}

/// One run's errors over the reference span.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DrawErrors {
    /// The plant's seed.
    pub seed: u64,
    /// Median tip error of the run \[m\].
    pub median_m: f64,
    /// Maximum tip error of the run \[m\].
    pub max_m: f64,
}

/// One controller across the draws.
#[derive(Clone, Debug, Serialize)]
pub struct ControllerDistribution {
    /// The controller's name (`default`, `paper-pid`, `mpc`, ...).
    pub controller: String,
    /// Median across draws of the per-run median tip error \[m\].
    pub median_of_median_m: f64,
    /// 95th percentile across draws of the per-run median tip error \[m\].
    pub p95_of_median_m: f64,
    /// Median across draws of the per-run maximum tip error \[m\].
    pub median_of_max_m: f64,
    /// 95th percentile across draws of the per-run maximum tip error \[m\].
    pub p95_of_max_m: f64,
    /// Every draw.
    pub draws: Vec<DrawErrors>,
}

/// A solving controller's solve times across the draws (wall clock, so machine dependent).
#[derive(Clone, Debug, Serialize)]
pub struct SolveTimes {
    /// Solves over all draws.
    pub solves: usize,
    /// Fallbacks over all draws.
    pub fallbacks: usize,
    /// Median across draws of the per-run median solve time \[s\].
    pub solve_time_median_of_median_s: f64,
    /// Largest per-run p99 solve time \[s\].
    pub solve_time_max_of_p99_s: f64,
    /// Largest solve time of all draws \[s\].
    pub solve_time_max_s: f64,
    /// Smallest realtime factor of the closed-loop simulations.
    pub realtime_factor_min: f64,
}

/// The Monte-Carlo study of the experiment's statistics (`monte_carlo`).
#[derive(Clone, Debug, Serialize)]
pub struct MonteCarlo {
    /// Number of draws.
    pub draws: usize,
    /// First seed (the draws use `first_seed .. first_seed + draws`).
    pub first_seed: u64,
    /// Per controller.
    pub controllers: Vec<ControllerDistribution>,
    /// The solve-time figures of the study's solving controller (the replanner), when it runs one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mpc_solve_times: Option<SolveTimes>,
}

struct RunOutcome {
    errors: DrawErrors,
    controller: Option<ControllerSummary>,
    realtime_factor: f64,
}

fn errors_of(seed: u64, r: &SimulationResult) -> DrawErrors {
    let t = r
        .statistics
        .reference_span
        .as_ref()
        .unwrap_or(&r.statistics.overall);
    DrawErrors {
        seed,
        median_m: t.median.total,
        max_m: t.max.total,
    }
}

/// Run the study of `spec` from `first_seed`, each run settling `settle` seconds, in parallel
/// when `parallel` (the same numbers as serially: only the wall-clock figures differ).
pub(crate) fn run(
    model: &Arc<dyn RobotModel>,
    traj: &Trajectory,
    spec: &MonteCarloSpec,
    first_seed: u64,
    settle: f64,
    parallel: bool,
    counter: &SimulationCounter<'_>,
) -> Result<MonteCarlo, ExperimentError> {
    if spec.draws == 0 || spec.controllers.is_empty() {
        return Err(ExperimentError::invalid(
            "monte_carlo",
            format!(
                "{} draws x {} controllers",
                spec.draws,
                spec.controllers.len()
            ),
            "needs at least one draw and one controller",
        ));
    }
    let planned = reference(traj);
    let mut jobs = Vec::with_capacity(spec.runs());
    for i in 0..spec.draws as u64 {
        let seed = first_seed + i;
        for c in &spec.controllers {
            jobs.push(Job {
                key: format!("draw_{seed}_{}", c.name()),
                label: format!("draw {seed} ({})", c.name()),
                what: "Monte-Carlo run",
                reference: &planned,
                settings: SimulationSettings {
                    plant: hardware_like(seed),
                    controller: c.settings(),
                    settle_time_s: settle,
                    ..SimulationSettings::default()
                },
                controller: c.clone(),
                aim: if c.info().needs_target {
                    Aim::Track(traj)
                } else {
                    Aim::Reference
                },
            });
        }
    }
    let outcomes = simulate_each(model, &jobs, parallel, counter, |job, r| RunOutcome {
        errors: errors_of(job.settings.plant.seed, &r),
        controller: r.controller,
        realtime_factor: r.summary.timing.realtime_factor,
    })?;
    let n = spec.controllers.len();
    let mut out = Vec::with_capacity(n);
    let mut solve = None;
    for (ci, c) in spec.controllers.iter().enumerate() {
        let runs: Vec<&RunOutcome> = outcomes.iter().skip(ci).step_by(n).collect();
        let med: Vec<f64> = runs.iter().map(|r| r.errors.median_m).collect();
        let max: Vec<f64> = runs.iter().map(|r| r.errors.max_m).collect();
        out.push(ControllerDistribution {
            controller: c.name().to_string(),
            median_of_median_m: quantile(&med, 0.5),
            p95_of_median_m: quantile(&med, 0.95),
            median_of_max_m: quantile(&max, 0.5),
            p95_of_max_m: quantile(&max, 0.95),
            draws: runs.iter().map(|r| r.errors.clone()).collect(),
        });
        // A controller that solves something at every tick reports its figures (the replanner).
        let cs: Vec<&ControllerSummary> =
            runs.iter().filter_map(|r| r.controller.as_ref()).collect();
        if solve.is_none() && !cs.is_empty() {
            let medians: Vec<f64> = cs.iter().map(|c| c.solve_time_median_s).collect();
            solve = Some(SolveTimes {
                solves: cs.iter().map(|c| c.solves).sum(),
                fallbacks: cs.iter().map(|c| c.fallbacks).sum(),
                solve_time_median_of_median_s: quantile(&medians, 0.5),
                solve_time_max_of_p99_s: cs.iter().map(|c| c.solve_time_p99_s).fold(0.0, f64::max),
                solve_time_max_s: cs.iter().map(|c| c.solve_time_max_s).fold(0.0, f64::max),
                realtime_factor_min: runs
                    .iter()
                    .map(|r| r.realtime_factor)
                    .fold(f64::INFINITY, f64::min),
            });
        }
    }
    Ok(MonteCarlo {
        draws: spec.draws,
        first_seed,
        controllers: out,
        mpc_solve_times: solve,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::ControllerOptions;
    use softplan_model::SoftArm;

    /// The first 0.6 s of the paper's line.
    fn short_line(arm: &SoftArm) -> Trajectory {
        let tf = softplan_planner::preset("paper-line").unwrap();
        let (start, task, settings) = tf.resolve(arm).unwrap();
        let planner = softplan_planner::Planner::new(arm, settings).unwrap();
        let mut t = planner.plan(&start, &task, None).unwrap().trajectory;
        let n = 7.min(t.t.len());
        t.t.truncate(n);
        t.q.truncate(n);
        t.qd.truncate(n);
        t.qdd.truncate(n);
        t.pressures.truncate(n);
        t.p_dot.truncate(n);
        t.tip.truncate(n);
        t
    }

    #[test]
    fn the_parallel_study_is_the_serial_one_over_the_seeds_of_each_controller() {
        let arm = SoftArm::default_robot();
        let traj = short_line(&arm);
        let model: Arc<dyn RobotModel> = Arc::new(arm);
        let spec = MonteCarloSpec {
            draws: 3,
            controllers: ["default", "paper-pid", "mpc"]
                .map(|n| Controller::new(n, ControllerOptions::default()).unwrap())
                .to_vec(),
        };
        let counter = SimulationCounter::start(&(), 2 * spec.runs());
        let par = run(&model, &traj, &spec, 3, 0.2, true, &counter).unwrap();
        let ser = run(&model, &traj, &spec, 3, 0.2, false, &counter).unwrap();
        assert_eq!(par.controllers.len(), 3);
        assert_eq!(
            par.controllers
                .iter()
                .map(|c| c.controller.as_str())
                .collect::<Vec<_>>(),
            ["default", "paper-pid", "mpc"]
        );
        for (a, b) in par.controllers.iter().zip(&ser.controllers) {
            assert_eq!(a.draws, b.draws);
            assert_eq!(
                a.draws.iter().map(|d| d.seed).collect::<Vec<_>>(),
                [3, 4, 5]
            );
            // Different draws give different runs (the seeds are used).
            assert_ne!(a.draws[0].max_m, a.draws[1].max_m);
            // Nearest rank over three draws: the median is the middle draw, the p95 the largest.
            let mut max: Vec<f64> = a.draws.iter().map(|d| d.max_m).collect();
            max.sort_by(f64::total_cmp);
            assert_eq!((a.median_of_max_m, a.p95_of_max_m), (max[1], max[2]));
        }
        let t = par.mpc_solve_times.unwrap();
        assert!(t.solves > 0 && t.solve_time_median_of_median_s > 0.0);
        assert!(ser.mpc_solve_times.is_some());
    }
}
