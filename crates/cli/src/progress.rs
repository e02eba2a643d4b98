//! Progress on stderr through `indicatif`: a bar with an ETA when the number of steps is known, a
//! spinner when it is not. Nothing is drawn when stderr is not a terminal (CI logs, redirected
//! runs); there a bar writes one plain line when it starts and one when it finishes.
//!
//! [`Reporter`] draws the library's progress events (`softplan_experiment::Event`): a spinner per
//! plan, one bar over all the simulated runs of a stage.

use std::io::{IsTerminal, Write};
use std::sync::Mutex;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use softplan_experiment::{Event, Progress};

/// A progress bar for `total` steps.
pub struct Bar {
    label: String,
    bar: ProgressBar,
}

impl Bar {
    /// Start a bar for `total` steps; `total == 0` means the count is unknown (a spinner).
    pub fn new(label: &str, total: usize) -> Self {
        Self::with_target(label, total, std::io::stderr().is_terminal())
    }

    fn with_target(label: &str, total: usize, tty: bool) -> Self {
        let target = if tty {
            ProgressDrawTarget::stderr()
        } else {
            ProgressDrawTarget::hidden()
        };
        let bar = if total > 0 {
            let style = ProgressStyle::with_template(
                "{prefix} [{bar:30}] {percent:>3}% ETA {eta} {wide_msg}",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("#>-");
            ProgressBar::with_draw_target(Some(total as u64), target).with_style(style)
        } else {
            let style =
                ProgressStyle::with_template("{spinner} {prefix} step {pos} {elapsed} {wide_msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner());
            let bar = ProgressBar::with_draw_target(None, target).with_style(style);
            if tty {
                bar.enable_steady_tick(Duration::from_millis(120));
            }
            bar
        };
        bar.set_prefix(label.to_string());
        let b = Bar {
            label: label.to_string(),
            bar,
        };
        if !tty {
            b.print_line(&format!("{label} ..."));
        }
        b
    }

    fn print_line(&self, s: &str) {
        let mut e = std::io::stderr().lock();
        let _ = writeln!(e, "{s}");
    }

    /// Report step `i` with a detail text.
    pub fn set(&mut self, i: usize, detail: &str) {
        self.bar.set_position(i as u64);
        self.bar.set_message(detail.to_string());
    }

    /// End the bar with a final message (one line on stderr, also without a terminal).
    pub fn finish(&mut self, msg: &str) {
        self.bar.finish_and_clear();
        self.print_line(&format!("{}: {}", self.label, msg));
    }
}

/// How a command words its plans' progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlanStyle {
    /// `planning <task>`: the planned time and the distance at each step; outcome, steps,
    /// planned time and final distance at the end.
    Experiment,
    /// One line per backend (`softplan compare`): the distance; outcome, wall and planned time.
    Compare,
}

/// The library's progress events as bars on stderr (module documentation).
pub struct Reporter {
    style: PlanStyle,
    plan: Mutex<Option<Bar>>,
    simulations: Mutex<Option<Bar>>,
}

impl Reporter {
    /// A reporter wording its plans in `style`.
    pub fn new(style: PlanStyle) -> Self {
        Reporter {
            style,
            plan: Mutex::new(None),
            simulations: Mutex::new(None),
        }
    }

    fn with(slot: &Mutex<Option<Bar>>, f: impl FnOnce(&mut Option<Bar>)) {
        if let Ok(mut b) = slot.lock() {
            f(&mut b);
        }
    }
}

impl Progress for Reporter {
    fn event(&self, e: &Event<'_>) {
        match *e {
            Event::PlanStarted { label } => Self::with(&self.plan, |b| {
                let name = match self.style {
                    PlanStyle::Experiment => format!("planning {label}"),
                    PlanStyle::Compare => format!("{label:<20}"),
                };
                *b = Some(Bar::new(&name, 0));
            }),
            Event::PlanStep {
                step,
                t_s,
                distance_m,
                ..
            } => Self::with(&self.plan, |b| {
                if let Some(bar) = b {
                    let detail = match self.style {
                        PlanStyle::Experiment => {
                            format!("t = {t_s:5.2} s, distance {distance_m:.3} m")
                        }
                        PlanStyle::Compare => format!("distance {distance_m:.3} m"),
                    };
                    bar.set(step, &detail);
                }
            }),
            Event::PlanFinished { summary: s, .. } => Self::with(&self.plan, |b| {
                if let Some(mut bar) = b.take() {
                    bar.finish(&match self.style {
                        PlanStyle::Experiment => format!(
                            "{} after {} steps, {:.2} s planned, final distance {:.4} m",
                            s.outcome.as_str(),
                            s.steps,
                            s.duration_s,
                            s.final_distance_m
                        ),
                        PlanStyle::Compare => format!(
                            "{} in {:.2} s wall, {:.2} s planned",
                            s.outcome.as_str(),
                            s.timing.wall_time_s,
                            s.duration_s
                        ),
                    });
                }
            }),
            Event::PlanFailed { error, .. } => Self::with(&self.plan, |b| {
                if let Some(mut bar) = b.take() {
                    bar.finish(&format!("error: {error}"));
                }
            }),
            Event::SimulationsStarted { total } => Self::with(&self.simulations, |b| {
                *b = Some(Bar::new("simulating", total));
            }),
            Event::SimulationFinished { done, label, .. } => Self::with(&self.simulations, |b| {
                if let Some(bar) = b {
                    bar.set(done, label);
                }
            }),
            Event::SimulationsFinished { total } => Self::with(&self.simulations, |b| {
                if let Some(mut bar) = b.take() {
                    bar.finish(&format!("{total} runs"));
                }
            }),
            // Events this version does not draw.
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_a_terminal_nothing_is_drawn() {
        for total in [0, 5] {
            let mut b = Bar::with_target("test", total, false);
            assert!(b.bar.is_hidden());
            b.set(3, "detail");
            assert_eq!(b.bar.position(), 3);
            b.finish("done");
            assert!(b.bar.is_finished());
        }
    }

    #[test]
    fn a_known_total_is_a_bar_and_an_unknown_one_a_spinner() {
        assert_eq!(Bar::with_target("a", 7, false).bar.length(), Some(7));
        assert_eq!(Bar::with_target("b", 0, false).bar.length(), None);
    }
}
