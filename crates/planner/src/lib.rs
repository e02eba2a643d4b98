#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

// Private modules, their items re-exported below (as `softplan-optim` does); `horizon`,
// `spline` and `switching` stay public for the items they do not re-export.
mod check;
mod error;
pub mod horizon;
mod import;
mod receding;
mod settings;
pub mod spline;
mod statics;
mod stencil;
pub mod switching;
mod task;
mod trajectory;
mod violation;
mod warning;

pub use check::{CheckReport, CheckSettings, TrajectoryView, check_trajectory};
pub use error::PlanError;
pub use horizon::HorizonProblem;
pub use import::{
    DerivativeSource, ImportedTrajectory, RawSamples, TrajectoryFormat, import_samples,
    parse_trajectory, read_trajectory,
};
pub use receding::{Plan, PlanObserver, PlanOutcome, Planner, StepRecord};
pub use settings::{
    MAX_DT_S, MAX_DURATION_S, MAX_EPSILON_M, MAX_KNOTS, MAX_STEPS, MAX_WEIGHT, PlannerSettings,
    RateLimit, Scheme, Weights, default_solver, default_solver_settings,
};
pub use statics::{
    StaticIkSettings, StaticMargin, StaticProblem, StaticSolution, StaticSource, static_ik,
};
pub use stencil::{CarriedState, KnotState, Stencil};
pub use task::{
    Circle, MAX_WAYPOINTS, PRESETS, StartSpec, StartState, Task, TaskFile, TaskSpec, Waypoints,
    paper_settings, preset, reach,
};
pub use trajectory::{
    MAX_RESAMPLED_SAMPLES, OLDEST_SCHEMA_VERSION, OutcomeKind, PlanTiming, SCHEMA_VERSION,
    Sampling, SolverTotals, StepStats, Summary, Trajectory,
};
pub use violation::{BoundKind, Margins, Quantity, Violation, nan_min};
pub use warning::{PlanWarning, plan_warnings};
