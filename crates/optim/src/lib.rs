#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod backends;
mod error;
mod eval;
mod observer;
mod problem;
pub mod qp;
mod registry;
pub mod report;
mod settings;

pub use error::{EvalError, OptimError};
pub use observer::{Control, History, IterationRecord, Observer, StopFlag};
pub use problem::{
    Constraints, Cost, Domain, GaussNewtonHessian, Gradient, Jacobians, LagrangianHessian, Problem,
};
pub use registry::{
    BackendInfo, Entry, MakeFn, REGISTRY, backend_info, backend_names, backends, create,
};
pub use report::{EvalCounts, FiniteDifferenceUse, Report, Status, WarmStart};
pub use settings::{
    AugLagSettings, CobylaSettings, FiniteDifference, HessianMode, NloptLocal, NloptSettings,
    QpSolver, SolverSettings, SqpSettings,
};

/// An optimizer backend: takes a problem and a start, returns a [`Report`].
///
/// Object safe, so backends are chosen at run time by name through [`create`]. A backend
/// holds only its settings (no per-problem state), so one instance can solve many problems
/// in turn; it is `Send` so it can move to a worker thread.
///
/// `Err` is returned only for bad input (dimension mismatch, bad bounds, a start outside the
/// bounds or non-finite), a missing capability the settings require, or a broken backend;
/// every other outcome is a [`Status`] in the report.
pub trait Optimizer: Send {
    /// The registry name (e.g. `"cobyla"`).
    fn name(&self) -> &str;

    /// Solves `problem` from `start`, calling `observer` after each iteration.
    fn solve(
        &mut self,
        problem: &mut dyn Problem,
        start: &WarmStart,
        observer: Option<&mut dyn Observer>,
    ) -> Result<Report, OptimError>;

    /// Shorthand for a cold start from `x0` without an observer.
    fn minimize(&mut self, problem: &mut dyn Problem, x0: &[f64]) -> Result<Report, OptimError> {
        self.solve(problem, &WarmStart::new(x0.to_vec()), None)
    }
}
