#![doc = include_str!("../README.md")]

pub mod control;
pub mod error;
pub mod integrator;
pub mod output;
pub mod perturb;
pub mod plant;
mod prepare;
pub mod reference;
pub mod result;
pub mod settings;
pub mod simulation;
pub mod stats;
pub mod valve;

pub use control::{
    ControllerSettings, ControllerSummary, FeedforwardSettings, JointPid, JointPidController,
    JointPidSettings, OuterController, PressurePid, PressurePidSettings, TickInput,
    derive_joint_gains,
};
pub use error::SimError;
pub use integrator::{IntegratorMethod, IntegratorSettings};
pub use output::{Rows, TimeSeries, write_atomic};
pub use perturb::{Perturbation, PlantSettings};
pub use plant::{Energy, Plant, PlantData, PlantState};
pub use reference::{
    PAPER_LINE_GOAL, PAPER_LINE_START, Reference, ReferenceTrajectory, paper_line_configurations,
    paper_line_reference,
};
pub use simulation::{
    DivergenceSettings, MAX_JOINT_TICKS, MAX_SIMULATED_S, RunSummary, RunTiming, Simulation,
    SimulationResult, SimulationSettings,
};
pub use stats::{Axes, ErrorTable, TrackingStatistics};
pub use valve::{
    CommandKind, FirstOrderLag, OrificeSettings, OrificeSizing, OrificeValves, PressureDynamics,
    PwmMode, ValveParameter, ValveSettings,
};
