//! A minimal progress line on stderr (only when stderr is a terminal, so logs stay clean).

use std::io::{IsTerminal, Write};

/// A progress bar for `total` steps.
pub struct Bar {
    label: String,
    total: usize,
    tty: bool,
}

impl Bar {
    /// Start a bar.
    pub fn new(label: &str, total: usize) -> Self {
        let tty = std::io::stderr().is_terminal();
        let b = Bar {
            label: label.to_string(),
            total: total.max(1),
            tty,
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
        if !self.tty {
            return;
        }
        let frac = (i as f64 / self.total as f64).min(1.0);
        let width = 30;
        let filled = (frac * width as f64).round() as usize;
        let mut e = std::io::stderr().lock();
        let _ = write!(
            e,
            "\r{} [{}{}] {:>3.0}% {}\x1b[K",
            self.label,
            "#".repeat(filled),
            "-".repeat(width - filled),
            100.0 * frac,
            detail
        );
        let _ = e.flush();
    }

    /// End the bar with a final message.
    pub fn finish(&mut self, msg: &str) {
        if self.tty {
            let mut e = std::io::stderr().lock();
            let _ = writeln!(e, "\r{}: {}\x1b[K", self.label, msg);
        } else {
            self.print_line(&format!("{}: {}", self.label, msg));
        }
    }
}
