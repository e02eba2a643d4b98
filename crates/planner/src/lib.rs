#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod check;
mod error;
pub mod horizon;
pub mod import;
pub mod receding;
mod retime;
pub mod settings;
pub mod spline;
pub mod statics;
pub mod stencil;
pub mod switching;
pub mod task;
pub mod trajectory;
pub mod violation;
pub mod warning;

pub use check::{CheckReport, CheckSettings, JointTrajectory, check_trajectory};
pub use error::PlanError;
pub use horizon::HorizonProblem;
pub use import::{
    DerivativeSource, ImportedTrajectory, RawSamples, TrajectoryFormat, import_samples,
    parse_trajectory, read_trajectory,
};
pub use receding::{Plan, PlanObserver, PlanOutcome, Planner, StepRecord};
pub use retime::{
    ActiveConstraint, MAX_CONTROL_RATE_HZ, MAX_GRID_INTERVALS, RatePart, RetimeCheck,
    RetimeSettings, RetimeSummary, Retimed, SecondOrderProblem, retime,
};
pub use settings::{
    MAX_DT_S, MAX_DURATION_S, MAX_EPSILON_M, MAX_KNOTS, MAX_STEPS, MAX_WEIGHT, PlannerSettings,
    RateLimit, Scheme, Weights, default_solver,
};
pub use statics::{
    StaticIkSettings, StaticMargin, StaticProblem, StaticSolution, StaticSource, static_ik,
};
pub use stencil::{CarriedState, KnotState, Stencil};
pub use task::{
    Circle, MAX_WAYPOINTS, PRESETS, StartSpec, StartState, Task, TaskFile, TaskSpec, Waypoints,
    preset,
};
pub use trajectory::{
    MAX_RESAMPLED_SAMPLES, OLDEST_SCHEMA_VERSION, OutcomeKind, PlanTiming, SCHEMA_VERSION,
    Sampling, StepStats, Summary, Trajectory,
};
pub use violation::{BoundKind, Margins, Quantity, Violation};
pub use warning::{PlanWarning, plan_warnings};
