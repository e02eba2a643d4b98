//! Shared by the closed-loop tests: the paper's line planned once, and runs of it.
#![allow(dead_code, missing_docs)]

use std::sync::{Arc, OnceLock};

use softplan_model::{RobotModel, SoftArm};
use softplan_mpc::{MpcController, MpcSettings, Target, TrackReference};
use softplan_planner::{Planner, Trajectory};
use softplan_sim::{
    ControllerSettings, PlantSettings, Reference, Simulation, SimulationResult, SimulationSettings,
};

/// The default arm.
pub fn arm() -> Arc<dyn RobotModel> {
    Arc::new(SoftArm::default_robot())
}

/// Plan a task preset.
pub fn plan(preset: &str) -> Trajectory {
    let arm = SoftArm::default_robot();
    let tf = softplan_planner::preset(preset).unwrap();
    let (start, task, settings) = tf.resolve(&arm).unwrap();
    let planner = Planner::new(&arm, settings).unwrap();
    planner.plan(&start, &task, None).unwrap().trajectory
}

/// The paper's line, planned once.
pub fn line() -> &'static Trajectory {
    static LINE: OnceLock<Trajectory> = OnceLock::new();
    LINE.get_or_init(|| plan("paper-line"))
}

/// The first 0.6 s of the line (short runs for the real-time tests).
pub fn short_line() -> &'static Trajectory {
    static SHORT: OnceLock<Trajectory> = OnceLock::new();
    SHORT.get_or_init(|| {
        let mut t = line().clone();
        let n = 7.min(t.t.len());
        t.t.truncate(n);
        t.tip.truncate(n);
        for v in [
            &mut t.q,
            &mut t.qd,
            &mut t.qdd,
            &mut t.pressures,
            &mut t.p_dot,
        ] {
            v.truncate(n);
        }
        t
    })
}

/// The simulator's reference of a plan (the one bridge, `softplan_experiment::reference`).
pub fn reference_of(traj: &Trajectory) -> Reference {
    softplan_experiment::reference(traj)
}

/// Default simulation settings on `plant`.
pub fn settings(plant: PlantSettings, settle: f64) -> SimulationSettings {
    SimulationSettings {
        plant,
        controller: ControllerSettings::default(),
        settle_time_s: settle,
        ..SimulationSettings::default()
    }
}

/// Run the replanner as the outer loop of `sim`.
pub fn run_mpc_on(sim: &Simulation, traj: &Trajectory, mpc: &MpcSettings) -> SimulationResult {
    let model = sim.model().clone();
    let lag = sim
        .settings()
        .controller
        .feedforward
        .effective_lag_scale(sim.plant().pressure_dynamics().command_kind(), 12.0);
    let target = Target::Track(TrackReference::new(model.as_ref(), traj).unwrap());
    let mut c = MpcController::new(model.as_ref(), mpc, target, lag).unwrap();
    sim.run_with(&mut c).unwrap()
}

/// Run the replanner on a fresh simulation of `traj`.
pub fn run_mpc(
    traj: &Trajectory,
    plant: PlantSettings,
    mpc: &MpcSettings,
    settle: f64,
) -> SimulationResult {
    let sim = Simulation::new(arm(), &reference_of(traj), &settings(plant, settle)).unwrap();
    run_mpc_on(&sim, traj, mpc)
}
