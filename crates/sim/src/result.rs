//! What a closed-loop run returns: the recorded time series, the tracking statistics and a
//! summary of the run.

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::output::TimeSeries;
use crate::perturb::Perturbation;
use crate::settings::SimulationSettings;
use crate::stats::TrackingStatistics;
use crate::valve::{CommandKind, ValveParameter};

/// The wall-clock measurements of a run: the only values of a simulation file that differ
/// between identical runs, gathered in one section (`summary.timing`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunTiming {
    /// Wall-clock time of the loop \[s\].
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub realtime_factor: f64,
}

/// Counters and timing of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Plant steps (pressure-controller ticks).
    pub steps: usize,
    /// Joint-controller ticks (= statistics samples).
    pub joint_ticks: usize,
    /// Simulated time \[s\].
    pub simulated_time: f64,
    /// Full forward-dynamics evaluations (with the mass matrix).
    pub mass_matrix_evaluations: u64,
    /// Bias-only evaluations (mass matrix held).
    pub bias_evaluations: u64,
    /// Fraction of joint ticks at which some reference pressure was clamped to its limits.
    pub saturated_fraction: f64,
    /// Wall-clock measurements (the only run-to-run differences of the file).
    #[serde(default)]
    pub timing: RunTiming,
}

/// The result of a run: what was run, the statistics, and the recorded time series.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimulationResult {
    /// The controller model's name.
    pub robot: String,
    /// Coordinate names.
    pub coordinates: Vec<String>,
    /// Chamber names.
    pub chambers: Vec<String>,
    /// Pressure model of the plant (`lag`, `orifice`).
    pub valve_model: String,
    /// Meaning of `series.valve_commands`.
    pub command_kind: CommandKind,
    /// The settings of the run.
    pub settings: SimulationSettings,
    /// Every plant parameter that differs from the controller's model.
    pub perturbations: Vec<Perturbation>,
    /// The pressure model's parameters.
    pub valve_parameters: Vec<ValveParameter>,
    /// Tip tracking statistics (paper Tables I/II layout).
    pub statistics: TrackingStatistics,
    /// Counters and timing.
    pub summary: RunSummary,
    /// The recorded time series.
    pub series: TimeSeries,
    /// Real-time figures of the outer controller, when it solves something at every tick (the
    /// closed-loop replanner); absent for the joint PID.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<crate::control::ControllerSummary>,
}

impl SimulationResult {
    /// The first non-finite number in the result, named.
    pub fn first_non_finite(&self) -> Option<String> {
        if let Some(f) = self.series.first_non_finite() {
            return Some(format!("series.{f}"));
        }
        let s = &self.statistics;
        let mut tables = vec![("overall", &s.overall)];
        if let Some(r) = &s.reference_span {
            tables.push(("reference_span", r));
        }
        for (n, t) in tables {
            for (row, a) in [("mean", &t.mean), ("median", &t.median), ("max", &t.max)] {
                if ![a.x, a.y, a.z, a.total].iter().all(|x| x.is_finite()) {
                    return Some(format!("statistics.{n}.{row}"));
                }
            }
        }
        if !s.final_error.is_finite() {
            return Some("statistics.final_error".into());
        }
        None
    }

    /// The recorded time series as CSV ([`TimeSeries::to_csv`]), the valve commands in their
    /// unit (`Pa` for pressure commands, `duty` for PWM duties).
    pub fn timeseries_csv(&self) -> String {
        self.series.to_csv(
            &self.coordinates,
            &self.chambers,
            match self.command_kind {
                CommandKind::PressureCommand => "Pa",
                CommandKind::PwmDuty => "duty",
            },
        )
    }

    /// The whole result as JSON.
    pub fn to_json(&self) -> Result<String, SimError> {
        serde_json::to_string_pretty(self).map_err(|e| SimError::Parse {
            source_name: "simulation result".into(),
            message: e.to_string(),
        })
    }
}
