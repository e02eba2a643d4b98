#![doc = include_str!("../README.md")]

// Private modules, their items re-exported below (as `softplan-optim` does).
mod control;
mod error;
mod integrator;
mod output;
mod perturb;
mod plant;
mod prepare;
mod reference;
mod result;
mod settings;
mod simulation;
mod stats;
mod valve;

pub use control::feedforward::FeedforwardSettings;
pub use control::joint_pid::{JointPid, JointPidController, JointPidSettings, derive_joint_gains};
pub use control::presets::ControllerSettings;
pub use control::pressure_pid::{PressurePid, PressurePidSettings};
pub use control::{ControllerSummary, OuterController, TickInput};
pub use error::SimError;
pub use integrator::{IntegratorMethod, IntegratorSettings};
pub use output::{Rows, TimeSeries};
pub use perturb::{Perturbation, PlantSettings};
pub use plant::{Energy, Plant, PlantData, PlantState};
pub use reference::{Reference, ReferenceTrajectory};
pub use result::{RunSummary, RunTiming, SimulationResult};
pub use settings::{DivergenceSettings, MAX_JOINT_TICKS, MAX_SIMULATED_S, SimulationSettings};
pub use simulation::Simulation;
pub use stats::{Axes, ErrorTable, TrackingStatistics, median, quantile, quantile_of_sorted};
pub use valve::lag::FirstOrderLag;
pub use valve::orifice::OrificeValves;
pub use valve::orifice_settings::{OrificeSettings, OrificeSizing, PwmMode};
pub use valve::presets::ValveSettings;
pub use valve::{CommandKind, PressureDynamics, ValveParameter};
