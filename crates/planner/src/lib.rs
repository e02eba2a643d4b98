#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

// Private modules, their items re-exported below (as `softplan-optim` does); `horizon`,
// `spline` and `switching` stay public for the items they do not re-export.
mod check;
mod error;
pub mod horizon;
mod import;
mod receding;
mod retime;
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
pub use horizon::{
    CostSum, CostTerm, Goal, HorizonProblem, Smoothness, Tracking, TrackingTarget, offset_pressures,
};
pub use import::build::{DerivativeSource, ImportedTrajectory};
pub use import::format::TrajectoryFormat;
pub use import::samples::{RawSamples, import_samples};
pub use import::{parse_trajectory, read_trajectory};
pub use receding::{Plan, PlanObserver, PlanOutcome, Planner, StepRecord};
pub use retime::{
    ActiveConstraint, MAX_CONTROL_RATE_HZ, MAX_GRID_INTERVALS, RatePart, RetimeCheck,
    RetimeSettings, RetimeSummary, Retimed, SecondOrderProblem, retime,
};
pub use settings::{
    HorizonSettings, MAX_DT_S, MAX_DURATION_S, MAX_EPSILON_M, MAX_KNOTS, MAX_STEPS, MAX_WEIGHT,
    PlannerSettings, RateLimit, RowLayout, Scheme, Weights, default_solver,
    default_solver_settings,
};
pub use statics::{
    StaticIkSettings, StaticMargin, StaticProblem, StaticSolution, StaticSource, static_ik,
};
pub use stencil::{CarriedState, KnotState, Stencil};
pub use task::circle::Circle;
pub use task::presets::{PRESETS, paper_settings, preset};
pub use task::spec::{TaskFile, TaskSpec};
pub use task::start::{StartSpec, StartState};
pub use task::{MAX_WAYPOINTS, Task, Waypoints, reach};
pub use trajectory::resample::MAX_RESAMPLED_SAMPLES;
pub use trajectory::summary::{OutcomeKind, PlanTiming, SolverTotals, StepStats, Summary};
pub use trajectory::{OLDEST_SCHEMA_VERSION, SCHEMA_VERSION, Sampling, Trajectory};
pub use violation::{BoundKind, Margins, Quantity, Violation, nan_min};
pub use warning::{PlanWarning, plan_warnings};
