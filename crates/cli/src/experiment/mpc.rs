//! The closed-loop replanner's rows of the experiment (`--controller mpc`): the planned
//! trajectory tracked by `softplan-mpc` on the nominal and the hardware-like plant.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use serde::Serialize;
use softplan_model::RobotModel;
use softplan_mpc::{MpcController, MpcSettings, Target, TrackReference};
use softplan_planner::Trajectory;
use softplan_sim::{
    ControllerSummary, PlantSettings, Reference, Simulation, SimulationResult, SimulationSettings,
};

use crate::reference::reference_of;

/// One closed-loop run.
pub struct MpcRun {
    /// `mpc_nominal` or `mpc_hardware_like`.
    pub key: &'static str,
    /// What the simulator recorded.
    pub result: SimulationResult,
    /// `track` or `goal`.
    pub mode: &'static str,
    /// Goal mode: the tip's distance to the goal at the end \[m\].
    pub final_distance_to_goal_m: Option<f64>,
}

/// What the replanner aims at.
#[derive(Clone, Debug)]
pub enum Aim {
    /// The offline plan (tip and joints with the plan's timing).
    Track,
    /// The task's way points in turn (the last is the goal), from the measured state, with no
    /// offline plan (the paper's Algorithm 1 run online); the plan is then only the statistics'
    /// reference.
    Goal(Vec<[f64; 3]>),
}

impl Aim {
    fn target(&self, model: &dyn RobotModel, traj: &Trajectory) -> anyhow::Result<Target> {
        Ok(match self {
            Aim::Track => Target::Track(TrackReference::new(model, traj)?),
            Aim::Goal(points) => Target::Goal {
                points: points.clone(),
            },
        })
    }
}

/// The real-time figures of one run, for the JSON.
#[derive(Serialize)]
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

/// The replanner's settings: the JSON file `path` (absent fields keep their defaults), or the
/// defaults; validated.
pub fn load_settings(path: Option<&Path>) -> anyhow::Result<MpcSettings> {
    let s: MpcSettings = match path {
        None => MpcSettings::default(),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("reading the mpc settings {}", p.display()))?;
            serde_json::from_str(&text)
                .with_context(|| format!("parsing the mpc settings {}", p.display()))?
        }
    };
    s.validate().with_context(|| match path {
        Some(p) => format!("checking the mpc settings {}", p.display()),
        None => "checking the default mpc settings".to_string(),
    })?;
    Ok(s)
}

/// Run `traj` through a simulation on `plant` with the replanner of `mpc` as the outer loop.
pub fn run_one(
    model: &Arc<dyn RobotModel>,
    traj: &Trajectory,
    plant: PlantSettings,
    settle: f64,
    mpc: &MpcSettings,
    aim: &Aim,
) -> anyhow::Result<SimulationResult> {
    let reference = Reference::Trajectory(reference_of(traj));
    let s = SimulationSettings {
        plant,
        settle_time_s: settle,
        ..SimulationSettings::default()
    };
    let sim = Simulation::new(Arc::clone(model), &reference, &s)
        .context("preparing the closed-loop simulation")?;
    let c = &sim.settings().controller;
    let lag = c.feedforward.effective_lag_scale(
        sim.plant().pressure_dynamics().command_kind(),
        c.pressure.kp,
    );
    let target = aim.target(model.as_ref(), traj)?;
    let mut controller = MpcController::new(model.as_ref(), mpc, target, lag)?;
    Ok(sim.run_with(&mut controller)?)
}

/// The nominal and hardware-like closed-loop runs, their files under `out_dir/<key>`.
pub fn execute(
    model: &Arc<dyn RobotModel>,
    traj: &Trajectory,
    seed: u64,
    settle: f64,
    mpc: &MpcSettings,
    aim: &Aim,
    out_dir: &Path,
) -> anyhow::Result<Vec<MpcRun>> {
    let hardware = PlantSettings {
        seed,
        ..PlantSettings::hardware_like()
    };
    let mut runs = Vec::new();
    for (key, label, plant) in [
        (
            "mpc_nominal",
            "nominal plant, closed-loop replanner (mpc)",
            PlantSettings::nominal(),
        ),
        (
            "mpc_hardware_like",
            "hardware-like plant, closed-loop replanner (mpc)",
            hardware,
        ),
    ] {
        let result = run_one(model, traj, plant, settle, mpc, aim)
            .with_context(|| format!("simulating {label}"))?;
        result.write_files(&out_dir.join(key))?;
        let final_distance_to_goal_m = match aim {
            Aim::Track => None,
            Aim::Goal(points) => {
                let tip = &result.series.tip;
                let goal = points.last().copied().unwrap_or_default();
                (!tip.is_empty()).then(|| {
                    let t = tip.row(tip.len() - 1);
                    ((t[0] - goal[0]).powi(2) + (t[1] - goal[1]).powi(2) + (t[2] - goal[2]).powi(2))
                        .sqrt()
                })
            }
        };
        runs.push(MpcRun {
            key,
            result,
            mode: match aim {
                Aim::Track => "track",
                Aim::Goal(_) => "goal",
            },
            final_distance_to_goal_m,
        });
    }
    Ok(runs)
}
