//! The closed-loop replanner's rows of an experiment (`--controller mpc`): the planned trajectory
//! tracked (or the task's way points steered to, with no plan) by a controller of the registry
//! that needs a target, on the nominal and the hardware-like plant, one after the other (each
//! run's solve-time figures are measured alone).

use std::sync::Arc;

use serde::Serialize;
use softplan_model::RobotModel;
use softplan_planner::Trajectory;
use softplan_sim::{ControllerSummary, PlantSettings, SimulationResult, SimulationSettings};

use crate::bridge::reference;
use crate::controllers::{Aim, Controller};
use crate::error::ExperimentError;
use crate::progress::SimulationCounter;
use crate::runs::{Job, hardware_like, simulate_all};

/// What the closed-loop rows run.
#[derive(Clone, Debug)]
pub struct ClosedLoopSpec {
    /// The controller (`mpc`).
    pub controller: Controller,
    /// Steer to the task's way points from the measured state (the plan is then only the
    /// statistics' reference) instead of tracking the plan.
    pub goal: bool,
}

/// Number of runs [`execute`] simulates.
pub const CLOSED_LOOP_RUNS: usize = 2;

/// One closed-loop run.
#[derive(Clone, Debug, Serialize)]
pub struct ClosedLoopRun {
    /// `mpc_nominal` or `mpc_hardware_like`.
    pub key: &'static str,
    /// What the simulator recorded.
    pub result: SimulationResult,
    /// `track` or `goal`.
    pub mode: &'static str,
    /// Goal mode: the tip's distance to the goal at the end \[m\].
    pub final_distance_to_goal_m: Option<f64>,
}

/// The real-time figures of one run, for the statistics.
#[derive(Clone, Debug, Serialize)]
pub struct RealTime {
    /// Which run.
    pub run: &'static str,
    /// `track` (the offline plan) or `goal` (the task's way points, no plan).
    pub mode: &'static str,
    /// Goal mode: the distance of the tip to the goal at the end of the run \[m\].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_distance_to_goal_m: Option<f64>,
    /// Realtime factor of the whole closed-loop simulation.
    pub realtime_factor: f64,
    /// The replanner's figures.
    #[serde(flatten)]
    pub controller: ControllerSummary,
}

/// The distance of the last recorded tip to `goal` \[m\] (`None` without samples).
fn final_distance(result: &SimulationResult, goal: [f64; 3]) -> Option<f64> {
    let tip = &result.series.tip;
    (!tip.is_empty()).then(|| {
        let t = tip.row3(tip.len() - 1);
        ((t[0] - goal[0]).powi(2) + (t[1] - goal[1]).powi(2) + (t[2] - goal[2]).powi(2)).sqrt()
    })
}

/// The nominal and hardware-like (draw `seed`) closed-loop runs of `traj`, settling `settle`
/// seconds; in goal mode aimed at `targets`.
pub(crate) fn execute(
    model: &Arc<dyn RobotModel>,
    spec: &ClosedLoopSpec,
    traj: &Trajectory,
    targets: &[[f64; 3]],
    seed: u64,
    settle: f64,
    counter: &SimulationCounter<'_>,
) -> Result<Vec<ClosedLoopRun>, ExperimentError> {
    let planned = reference(traj);
    let aim = if spec.goal {
        Aim::Goal(targets)
    } else {
        Aim::Track(traj)
    };
    let name = spec.controller.name();
    let rows: [(&'static str, PlantSettings); CLOSED_LOOP_RUNS] = [
        ("mpc_nominal", PlantSettings::nominal()),
        ("mpc_hardware_like", hardware_like(seed)),
    ];
    let jobs: Vec<Job<'_>> = rows
        .iter()
        .map(|(key, plant)| Job {
            key: key.to_string(),
            label: format!(
                "{} plant, closed-loop replanner ({name})",
                if *key == "mpc_nominal" {
                    "nominal"
                } else {
                    "hardware-like"
                }
            ),
            what: "closed-loop simulation",
            reference: &planned,
            settings: SimulationSettings {
                plant: plant.clone(),
                controller: spec.controller.settings(),
                settle_time_s: settle,
                ..SimulationSettings::default()
            },
            controller: spec.controller.clone(),
            aim,
        })
        .collect();
    let results = simulate_all(model, &jobs, false, counter)?;
    let goal = targets.last().copied().unwrap_or_default();
    Ok(rows
        .iter()
        .zip(results)
        .map(|((key, _), result)| ClosedLoopRun {
            key,
            final_distance_to_goal_m: if spec.goal {
                final_distance(&result, goal)
            } else {
                None
            },
            result,
            mode: if spec.goal { "goal" } else { "track" },
        })
        .collect())
}
