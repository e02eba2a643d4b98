//! The seed paper's published numbers (Sanders & Killpack, Tables I and II, section V), for
//! side-by-side comparison in the statistics and the report. Each table is the simulator's own
//! [`ErrorTable`](softplan_sim::ErrorTable), known only by its rows (no window, no samples).

use softplan_sim::{Axes, ErrorTable};

const fn rows(mean: Axes, median: Axes, max: Axes) -> ErrorTable {
    ErrorTable::from_rows(mean, median, max)
}

const fn ax(x: f64, y: f64, z: f64, total: f64) -> Axes {
    Axes::new(x, y, z, total)
}

/// The paper's numbers for one experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperExperiment {
    /// Its "Simulation" rows [m].
    pub simulation: ErrorTable,
    /// Its "Hardware" rows [m].
    pub hardware: ErrorTable,
    /// Planned duration [s].
    pub planned_duration_s: f64,
}

/// Table I (the line).
pub const LINE: PaperExperiment = PaperExperiment {
    simulation: rows(
        ax(0.034, 0.027, 0.018, 0.051),
        ax(0.011, 0.003, 0.008, 0.015),
        ax(0.279, 0.167, 0.079, 0.320),
    ),
    hardware: rows(
        ax(0.039, 0.023, 0.024, 0.056),
        ax(0.020, 0.007, 0.022, 0.032),
        ax(0.159, 0.097, 0.081, 0.183),
    ),
    planned_duration_s: 4.3,
};

/// Table II (the circle).
pub const CIRCLE: PaperExperiment = PaperExperiment {
    simulation: rows(
        ax(0.011, 0.010, 0.002, 0.017),
        ax(0.011, 0.009, 0.002, 0.019),
        ax(0.025, 0.028, 0.006, 0.029),
    ),
    hardware: rows(
        ax(0.018, 0.011, 0.006, 0.025),
        ax(0.016, 0.007, 0.004, 0.025),
        ax(0.060, 0.042, 0.029, 0.072),
    ),
    planned_duration_s: 18.9,
};

/// The header of a Tables I/II style Markdown table.
pub const TABLE_HEADER: &str =
    "| Cartesian directions | x | y | z | Total |\n|---|---|---|---|---|\n";
