//! `softplan experiment ... --seeds N`: the planned trajectory executed on `N` hardware-like
//! plant draws (seeds `seed, seed + 1, ...`) by every controller, on both cores (rayon; each draw
//! is independent and deterministic, so the result is the serial one), with the distribution of
//! the per-run median and maximum tip errors and a figure of it.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::Context;
use rayon::prelude::*;
use serde::Serialize;
use softplan_model::RobotModel;
use softplan_mpc::{MpcController, MpcSettings, Target, TrackReference};
use softplan_planner::Trajectory;
use softplan_sim::{
    ControllerSettings, ControllerSummary, PlantSettings, Reference, Simulation, SimulationResult,
    SimulationSettings,
};

use crate::plot::{Figure, HLine, Panel, Series, Style, Width, write_figure};
use crate::reference::reference_of;

/// The controllers of the study, in order; `mpc` only with `--controller mpc`.
const CONTROLLERS: [&str; 3] = ["default", "paper-pid", "mpc"];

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
    /// `default`, `paper-pid` or `mpc`.
    pub controller: &'static str,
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

/// The replanner's solve times across the draws (wall clock, so machine dependent).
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

/// The Monte-Carlo study of the experiment's JSON (`monte_carlo`).
#[derive(Clone, Debug, Serialize)]
pub struct MonteCarlo {
    /// Number of draws.
    pub draws: usize,
    /// First seed (the draws use `first_seed .. first_seed + draws`).
    pub first_seed: u64,
    /// Per controller.
    pub controllers: Vec<ControllerDistribution>,
    /// The replanner's solve-time figures (`--controller mpc` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mpc_solve_times: Option<SolveTimes>,
}

/// The `p`-quantile of `v` (nearest rank; 0 when empty).
pub fn quantile(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return 0.0;
    }
    let i = ((p * s.len() as f64).ceil() as usize).clamp(1, s.len()) - 1;
    s[i]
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

/// One draw: `traj` on the hardware-like plant of `seed` under `controller`.
fn run_draw(
    model: &Arc<dyn RobotModel>,
    traj: &Trajectory,
    seed: u64,
    settle: f64,
    controller: &str,
    mpc: &MpcSettings,
) -> anyhow::Result<RunOutcome> {
    let reference = Reference::Trajectory(reference_of(traj));
    let plant = PlantSettings {
        seed,
        ..PlantSettings::hardware_like()
    };
    let s = SimulationSettings {
        plant,
        controller: if controller == "paper-pid" {
            ControllerSettings::paper_pid()
        } else {
            ControllerSettings::default()
        },
        settle_time_s: settle,
        ..SimulationSettings::default()
    };
    let sim = Simulation::new(Arc::clone(model), &reference, &s)
        .with_context(|| format!("preparing draw {seed} ({controller})"))?;
    let result = if controller == "mpc" {
        let c = &sim.settings().controller;
        let lag = c.feedforward.effective_lag_scale(
            sim.plant().pressure_dynamics().command_kind(),
            c.pressure.kp,
        );
        let target = Target::Track(TrackReference::new(model.as_ref(), traj)?);
        let mut ctl = MpcController::new(model.as_ref(), mpc, target, lag)?;
        sim.run_with(&mut ctl)?
    } else {
        sim.run()?
    };
    Ok(RunOutcome {
        errors: errors_of(seed, &result),
        controller: result.controller.clone(),
        realtime_factor: result.summary.timing.realtime_factor,
    })
}

/// Run the study: `draws` seeds from `first_seed`, every controller (`with_mpc`: also the
/// replanner), in parallel when `parallel` (the same numbers as serially: only the wall-clock
/// figures differ).
#[allow(clippy::too_many_arguments)]
pub fn run(
    model: &Arc<dyn RobotModel>,
    traj: &Trajectory,
    first_seed: u64,
    draws: usize,
    settle: f64,
    with_mpc: bool,
    mpc: &MpcSettings,
    parallel: bool,
) -> anyhow::Result<MonteCarlo> {
    let controllers: Vec<&'static str> = CONTROLLERS
        .iter()
        .copied()
        .filter(|c| with_mpc || *c != "mpc")
        .collect();
    let jobs: Vec<(u64, &'static str)> = (0..draws as u64)
        .flat_map(|i| controllers.iter().map(move |c| (first_seed + i, *c)))
        .collect();
    let one = |&(seed, c): &(u64, &'static str)| run_draw(model, traj, seed, settle, c, mpc);
    let outcomes: Vec<RunOutcome> = if parallel {
        jobs.par_iter().map(one).collect::<anyhow::Result<_>>()?
    } else {
        jobs.iter().map(one).collect::<anyhow::Result<_>>()?
    };
    let mut out = Vec::new();
    let mut solve = None;
    for (ci, &name) in controllers.iter().enumerate() {
        let runs: Vec<&RunOutcome> = outcomes
            .iter()
            .skip(ci)
            .step_by(controllers.len())
            .collect();
        let med: Vec<f64> = runs.iter().map(|r| r.errors.median_m).collect();
        let max: Vec<f64> = runs.iter().map(|r| r.errors.max_m).collect();
        out.push(ControllerDistribution {
            controller: name,
            median_of_median_m: quantile(&med, 0.5),
            p95_of_median_m: quantile(&med, 0.95),
            median_of_max_m: quantile(&max, 0.5),
            p95_of_max_m: quantile(&max, 0.95),
            draws: runs.iter().map(|r| r.errors.clone()).collect(),
        });
        if name == "mpc" {
            let cs: Vec<&ControllerSummary> =
                runs.iter().filter_map(|r| r.controller.as_ref()).collect();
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
        draws,
        first_seed,
        controllers: out,
        mpc_solve_times: solve,
    })
}

/// The figure: for each controller the empirical distribution (fraction of draws at or below)
/// of the per-run median and of the per-run maximum tip error, the 95 % level marked; written as
/// `<dir>/monte_carlo.{png,svg}`.
pub fn write_figure_of(dir: &Path, mc: &MonteCarlo) -> anyhow::Result<[PathBuf; 2]> {
    let cdf = |v: Vec<f64>| -> Vec<(f64, f64)> {
        let mut s = v;
        s.sort_by(f64::total_cmp);
        let n = s.len() as f64;
        // The empirical distribution as a staircase from 0 to 1: up by 1/n at each draw.
        let mut pts = Vec::with_capacity(2 * s.len());
        for (i, &x) in s.iter().enumerate() {
            pts.push((x * 1e3, i as f64 / n));
            pts.push((x * 1e3, (i + 1) as f64 / n));
        }
        pts
    };
    let panel = |title: &str, pick: fn(&DrawErrors) -> f64| Panel {
        title: title.into(),
        x_label: "tip error [mm]".into(),
        y_label: "fraction of draws".into(),
        series: mc
            .controllers
            .iter()
            .enumerate()
            .map(|(i, c)| Series {
                label: c.controller.into(),
                points: cdf(c.draws.iter().map(pick).collect()),
                color: i,
                style: Style::Solid,
            })
            .collect(),
        hlines: vec![HLine {
            label: "95th percentile".into(),
            y: 0.95,
        }],
        ..Panel::default()
    };
    let fig = Figure {
        panels: vec![
            panel("per-run median", |d| d.median_m),
            panel("per-run maximum", |d| d.max_m),
        ],
        columns: 2,
        width: Width::TwoColumn,
        panel_aspect: 0.75,
    };
    write_figure(&dir.join("monte_carlo"), &fig)
}

#[cfg(test)]
mod tests {
    use super::*;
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
    fn the_parallel_study_is_the_serial_one_and_its_quantiles_are_nearest_rank() {
        let arm = SoftArm::default_robot();
        let traj = short_line(&arm);
        let model: Arc<dyn RobotModel> = Arc::new(arm);
        let mpc = MpcSettings::default();
        let par = run(&model, &traj, 3, 3, 0.2, true, &mpc, true).unwrap();
        let ser = run(&model, &traj, 3, 3, 0.2, true, &mpc, false).unwrap();
        assert_eq!(par.controllers.len(), 3);
        for (a, b) in par.controllers.iter().zip(&ser.controllers) {
            assert_eq!(a.controller, b.controller);
            assert_eq!(a.draws, b.draws);
            assert_eq!(
                a.draws.iter().map(|d| d.seed).collect::<Vec<_>>(),
                vec![3, 4, 5]
            );
            assert_eq!(a.p95_of_max_m, b.p95_of_max_m);
            // Different draws give different runs (the seeds are used).
            assert_ne!(a.draws[0].max_m, a.draws[1].max_m);
        }
        let t = par.mpc_solve_times.unwrap();
        assert!(t.solves > 0 && t.solve_time_median_of_median_s > 0.0);
        assert_eq!(quantile(&[3.0, 1.0, 2.0], 0.5), 2.0);
        assert_eq!(quantile(&[1.0, 2.0, 3.0, 4.0], 0.95), 4.0);
        assert_eq!(quantile(&[], 0.5), 0.0);
    }
}
