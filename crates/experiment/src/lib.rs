#![doc = include_str!("../README.md")]

mod baseline;
mod bridge;
mod closed_loop;
mod compare;
mod controllers;
mod error;
mod experiment;
mod export;
mod input;
pub mod layout;
mod monte_carlo;
mod paper;
mod planning;
mod progress;
mod report;
mod runs;
mod statistics;

pub use baseline::{Baseline, StepShape, step_reference};
pub use bridge::{reference, reference_of};
pub use closed_loop::{ClosedLoopRun, ClosedLoopSpec, RealTime};
pub use compare::{Comparison, Entry, EntryTiming, compare, markdown as compare_markdown};
pub use controllers::{Aim, Controller, ControllerInfo, ControllerOptions, controllers};
pub use error::ExperimentError;
pub use experiment::{Experiment, ExperimentSpec, Which, run};
pub use export::{
    ExportFormat, ExportInput, ExportOptions, ExportSource, Exported, export, parse_export_source,
    read_export_input,
};
pub use input::{Input, InputFormat, read_trajectory};
pub use monte_carlo::{ControllerDistribution, DrawErrors, MonteCarlo, MonteCarloSpec, SolveTimes};
pub use paper::{CIRCLE, LINE, PaperExperiment, TABLE_HEADER};
pub use planning::{Feasibility, PlanOptions, PlannedTask, feasibility, plan_task};
pub use progress::{Event, Progress};
pub use report::{markdown, table};
pub use runs::{Executed, Job, Run};
pub use statistics::{ExperimentStatistics, PaperRows, step_against_plan, table_of};
