//! Progress as data: the library reports what it is doing through [`Progress`], and whoever runs
//! it (the CLI's progress bars, a Python callback, nothing) decides what to show. Events of the
//! simulation stage come from every core at once, so a `Progress` is `Sync`.

use softplan_planner::Summary;

/// One thing that happened.
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub enum Event<'a> {
    /// A plan starts (its number of steps is known only when it ends).
    PlanStarted {
        /// What is planned (`planning paper-line`, a solver's name, ...).
        label: &'a str,
    },
    /// A receding-horizon step was accepted.
    PlanStep {
        /// What is planned.
        label: &'a str,
        /// Step index (from 1).
        step: usize,
        /// Planned time so far \[s\].
        t_s: f64,
        /// Distance of the predicted tip to what is left of the task \[m\].
        distance_m: f64,
        /// The current target and the number of targets.
        target: (usize, usize),
    },
    /// The plan ended (how it ended is in its summary).
    PlanFinished {
        /// What was planned.
        label: &'a str,
        /// Its summary.
        summary: &'a Summary,
    },
    /// The plan failed with an error (a comparison goes on with the next backend).
    PlanFailed {
        /// What was planned.
        label: &'a str,
        /// The error's text.
        error: &'a str,
    },
    /// The simulations of a stage start: `total` of them, the count known up front.
    SimulationsStarted {
        /// Number of simulated runs.
        total: usize,
    },
    /// One simulated run finished (runs finish in any order).
    SimulationFinished {
        /// Runs finished so far.
        done: usize,
        /// Number of simulated runs.
        total: usize,
        /// The run's label.
        label: &'a str,
    },
    /// Every simulation of the stage finished.
    SimulationsFinished {
        /// Number of simulated runs.
        total: usize,
    },
}

/// Receives the [`Event`]s of a run. `()` ignores them; any `Fn(&Event<'_>) + Sync` closure is
/// one.
pub trait Progress: Sync {
    /// Something happened.
    fn event(&self, event: &Event<'_>);
}

impl Progress for () {
    fn event(&self, _: &Event<'_>) {}
}

impl<F: Fn(&Event<'_>) + Sync> Progress for F {
    fn event(&self, event: &Event<'_>) {
        self(event)
    }
}

/// Counts the simulations of a stage and reports each as it finishes.
pub(crate) struct SimulationCounter<'p> {
    progress: &'p dyn Progress,
    done: std::sync::atomic::AtomicUsize,
    total: usize,
}

impl<'p> SimulationCounter<'p> {
    /// Start a stage of `total` simulations.
    pub(crate) fn start(progress: &'p dyn Progress, total: usize) -> Self {
        progress.event(&Event::SimulationsStarted { total });
        SimulationCounter {
            progress,
            done: 0.into(),
            total,
        }
    }

    /// One run finished.
    pub(crate) fn finished(&self, label: &str) {
        let done = self.done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        self.progress.event(&Event::SimulationFinished {
            done,
            total: self.total,
            label,
        });
    }

    /// The stage ended.
    pub(crate) fn finish(self) {
        self.progress
            .event(&Event::SimulationsFinished { total: self.total });
    }
}
