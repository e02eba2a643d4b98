//! The control cascade of the paper's Fig. 2 (section III-D): a joint-angle PID at 200 Hz computes
//! a joint torque, the controller model's pressure allocation turns it (plus, on the default
//! preset, the lag-compensated planned pressures) into 12 reference pressures, saturated at the
//! chamber limits; a pressure PID at 1 kHz turns each reference into a PWM duty for the valves.
//! With the first-order lag plant, whose lag stands for valves and pressure loop together, the
//! reference pressure is the lag's command (the pressure PID is bypassed).
//!
//! Anti-windup, both loops: conditional integration. The integrator of a coordinate (chamber) is
//! frozen while its output is saturated and the error would drive it further into saturation.
//!
//! Split by part of the cascade: the joint PID and its gain derivation (`joint_pid.rs`, with
//! the default outer controller), the pressure PID (`pressure_pid.rs`), the planned-pressure
//! feedforward (`feedforward.rs`) and the whole cascade's settings and presets (`presets.rs`);
//! this file holds the outer-controller plug-in point.

pub(crate) mod feedforward;
pub(crate) mod joint_pid;
pub(crate) mod presets;
pub(crate) mod pressure_pid;

use serde::{Deserialize, Serialize};

use crate::error::SimError;

/// What the outer (joint-level) controller sees at one joint tick: the measurements and the
/// resampled reference of this tick. Times are relative to the reference's start.
#[derive(Clone, Copy, Debug)]
pub struct TickInput<'a> {
    /// Joint tick index `j` (from 0).
    pub tick: usize,
    /// Time of the tick since the reference's start \[s\].
    pub t: f64,
    /// Joint-controller period \[s\].
    pub dt: f64,
    /// Measured joint angles (with the plant's joint noise) \[rad\].
    pub q_meas: &'a [f64],
    /// Measured chamber pressures (with the plant's pressure noise, drawn from a stream of its
    /// own so that controllers that ignore them see the same angle noise) \[Pa\].
    pub p_meas: &'a [f64],
    /// The reference angles at the tick \[rad\].
    pub q_ref: &'a [f64],
    /// The reference velocities at the tick \[rad/s\].
    pub qd_ref: &'a [f64],
    /// The planned-pressure feedforward at the tick (when enabled) \[Pa\].
    pub p_ff: Option<&'a [f64]>,
    /// The reference tip at the tick \[m\].
    pub tip_ref: [f64; 3],
}

/// Real-time figures of an outer controller that solves something at every tick (status as
/// data: a fallback is counted, not an error).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ControllerSummary {
    /// The controller's name (e.g. `mpc`).
    pub name: String,
    /// Ticks the controller ran.
    pub ticks: usize,
    /// Solves attempted.
    pub solves: usize,
    /// Solves that failed or ran over their budget, replaced by the shifted previous solution.
    pub fallbacks: usize,
    /// `fallbacks / solves`.
    pub fallback_fraction: f64,
    /// Median wall-clock time of a solve \[s\].
    pub solve_time_median_s: f64,
    /// 99th percentile of the solve times \[s\].
    pub solve_time_p99_s: f64,
    /// Largest solve time \[s\].
    pub solve_time_max_s: f64,
    /// Median number of iterations of a solve.
    pub iterations_median: f64,
    /// Largest number of iterations of a solve.
    pub iterations_max: usize,
}

/// The outer loop of the cascade: at every joint tick, the measured state and the reference in,
/// reference pressures for the pressure loop out. [`JointPidController`](crate::JointPidController)
/// (the paper's joint PID with the planned-pressure feedforward) is the simulator's own; the
/// closed-loop replanner of `softplan-mpc` is another. The sim crate knows no planner: a controller
/// that needs one is built outside and passed to [`crate::Simulation::run_with`].
pub trait OuterController {
    /// One joint tick: write the reference pressures \[Pa\] (saturated at the chamber limits)
    /// into `p_ref`.
    fn tick(&mut self, input: &TickInput<'_>, p_ref: &mut [f64]) -> Result<(), SimError>;

    /// Real-time figures of the run so far (`None` for a controller that solves nothing).
    fn summary(&self) -> Option<ControllerSummary> {
        None
    }
}
