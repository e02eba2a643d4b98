//! Per-iteration observation and stop requests.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// What a backend reports after each iteration (for derivative-free backends: after each
/// cost evaluation).
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct IterationRecord<'a> {
    /// Iteration number, starting at 1.
    pub iteration: usize,
    /// Cost evaluations so far (finite-difference calls included).
    pub evaluations: usize,
    /// The backend's current iterate.
    pub x: &'a [f64],
    /// `f(x)`.
    pub cost: f64,
    /// Worst constraint violation at `x` (see [`Report::max_violation`](crate::Report::max_violation)).
    pub max_violation: f64,
    /// Length (∞-norm) of the last step, when the backend knows it.
    pub step_norm: Option<f64>,
    /// KKT stationarity residual, when the backend computes it.
    pub kkt_residual: Option<f64>,
    /// Time since the solve started.
    pub elapsed: Duration,
}

/// The observer's answer: go on or stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Keep iterating.
    Continue,
    /// Stop now; the report gets [`Status::StoppedByCallback`](crate::Status::StoppedByCallback).
    Stop,
}

/// Called by the backend after each iteration. Must not panic.
pub trait Observer {
    /// Looks at one iteration; returning [`Control::Stop`] ends the solve.
    fn observe(&mut self, record: &IterationRecord<'_>) -> Control;
}

impl<F: FnMut(&IterationRecord<'_>) -> Control> Observer for F {
    fn observe(&mut self, record: &IterationRecord<'_>) -> Control {
        self(record)
    }
}

/// A stop request that can be raised from anywhere (another thread, a signal handler):
/// clone it, pass one copy as the observer, call [`StopFlag::request_stop`] on another.
#[derive(Debug, Clone, Default)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// A new, lowered flag.
    pub fn new() -> Self {
        Self::default()
    }

    /// Raises the flag: the solve that observes it stops at its next iteration.
    pub fn request_stop(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Lowers the flag again (for the next solve).
    pub fn reset(&self) {
        self.0.store(false, Ordering::Relaxed);
    }

    /// Whether a stop was requested.
    pub fn is_stop_requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

impl Observer for StopFlag {
    fn observe(&mut self, _record: &IterationRecord<'_>) -> Control {
        if self.is_stop_requested() {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

/// Records every iteration (cost, violation, step) for later inspection; handy in tests and
/// for convergence plots.
#[derive(Debug, Clone, Default)]
pub struct History {
    /// One entry per observed iteration: `(iteration, cost, max_violation, kkt_residual)`.
    pub entries: Vec<(usize, f64, f64, Option<f64>)>,
}

impl Observer for History {
    fn observe(&mut self, r: &IterationRecord<'_>) -> Control {
        self.entries
            .push((r.iteration, r.cost, r.max_violation, r.kkt_residual));
        Control::Continue
    }
}
