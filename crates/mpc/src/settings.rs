//! The settings block of the closed-loop replanner (`[mpc]` in a settings file, `--controller
//! mpc` on the command line). Units: SI; pressures in Pa.

use serde::{Deserialize, Serialize};
use softplan_optim::{HessianMode, SolverSettings};
use softplan_planner::{HorizonSettings, RateLimit, RowLayout, Scheme};

use crate::error::MpcError;

/// Cost weights of the tracking horizon: per knot `k` at time `t_k`,
/// `w_tip |c_k - c_ref(t_k)|^2 + w_q |q_k - q_ref(t_k)|^2 + w_v |qd_k - qd_ref(t_k)|^2`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MpcWeights {
    /// Tip position [1/m^2].
    pub tip: f64,
    /// Joint angles [1/rad^2] (in goal mode: toward the measured angles, a regularization).
    pub joint: f64,
    /// Joint velocities [s^2/rad^2] (in goal mode toward zero).
    pub velocity: f64,
}

impl Default for MpcWeights {
    fn default() -> Self {
        MpcWeights {
            tip: 1e4,
            joint: 1e2,
            velocity: 1.0,
        }
    }
}

/// The velocity filter on the measured angles: an alpha-beta observer per coordinate, driven by
/// the commanded acceleration, whose error dynamics have a double pole at `bandwidth_hz` (see
/// docs/closed-loop.md).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FilterSettings {
    /// Bandwidth of the angle/velocity observer \[Hz\].
    pub bandwidth_hz: f64,
    /// Drive the prediction with the accepted solution's acceleration (off: a constant-velocity
    /// model, which lags an accelerating arm).
    pub planned_acceleration: bool,
}

impl Default for FilterSettings {
    fn default() -> Self {
        FilterSettings {
            bandwidth_hz: 8.0,
            planned_acceleration: true,
        }
    }
}

/// The generalized-momentum disturbance observer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ObserverSettings {
    /// Use the estimate in the horizon's inverse dynamics (off: the horizon assumes no
    /// disturbance, and a model error leaves a steady-state offset).
    pub enabled: bool,
    /// Observer gain as a bandwidth \[Hz\]: the estimate follows the true disturbance through a
    /// first-order lag of this corner.
    pub bandwidth_hz: f64,
}

impl Default for ObserverSettings {
    fn default() -> Self {
        ObserverSettings {
            enabled: true,
            bandwidth_hz: 3.0,
        }
    }
}

/// Pressure samples per knot interval of the replanner's horizon: the middle and the end.
pub const SUBSTEPS: usize = 2;

/// Everything that configures [`crate::MpcController`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MpcSettings {
    /// Knots of the horizon.
    pub knots: usize,
    /// Knot spacing \[s\]; the knots sit at `now + (k + 1) knot_dt_s`, relative to the current
    /// time (not on the offline plan's grid).
    pub knot_dt_s: f64,
    /// Cost weights.
    pub weights: MpcWeights,
    /// Chamber limits moved inwards by this fraction of the range in the horizon's rows.
    pub pressure_margin: f64,
    /// Iteration budget of a solve (the deterministic real-time budget); a solve that does not
    /// converge within it falls back to the previous solution.
    pub max_iterations: usize,
    /// Optional wall-clock budget of a solve \[s\] (off by default: it makes runs depend on the
    /// machine's load).
    pub max_time_s: Option<f64>,
    /// Ticks between the measurement and the application of the command computed from it.
    pub latency_ticks: usize,
    /// Send lag-compensated pressure commands (the inverse of the chamber lag over one tick).
    pub lag_compensation: bool,
    /// Multiplier of the lag time constant the command's inversion assumes (on top of the
    /// controller's `lag_scale`). Above 1 the command overshoots a chamber that is as fast as
    /// the model says, and still drives a slower one: the replanner's error grows much faster
    /// with an underestimated lag than with an overestimated one (docs/closed-loop.md). The
    /// default 1.2 covers the hardware-like preset's ±20 % `tau_p`; 1.0 is the exact inverse
    /// for a plant that matches the model.
    pub lag_factor: f64,
    /// Velocity filter.
    pub filter: FilterSettings,
    /// Disturbance observer.
    pub observer: ObserverSettings,
    /// Goal mode: the way point counts as reached when the measured tip is within this distance
    /// \[m\].
    pub goal_epsilon_m: f64,
}

impl Default for MpcSettings {
    fn default() -> Self {
        MpcSettings {
            knots: 4,
            knot_dt_s: 0.05,
            weights: MpcWeights::default(),
            pressure_margin: 0.0,
            max_iterations: 10,
            max_time_s: None,
            latency_ticks: 1,
            lag_compensation: true,
            lag_factor: 1.2,
            filter: FilterSettings::default(),
            observer: ObserverSettings::default(),
            goal_epsilon_m: 0.005,
        }
    }
}

fn positive(field: &str, v: f64) -> Result<(), MpcError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(MpcError::invalid(field, v, "must be finite and > 0"))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), MpcError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(MpcError::invalid(field, v, "must be finite and >= 0"))
    }
}

impl MpcSettings {
    /// Check every field.
    pub fn validate(&self) -> Result<(), MpcError> {
        if self.knots == 0 || self.knots > 20 {
            return Err(MpcError::invalid("mpc.knots", self.knots, "must be 1..=20"));
        }
        positive("mpc.knot_dt_s", self.knot_dt_s)?;
        non_negative("mpc.weights.tip", self.weights.tip)?;
        non_negative("mpc.weights.joint", self.weights.joint)?;
        non_negative("mpc.weights.velocity", self.weights.velocity)?;
        if self.weights.tip + self.weights.joint == 0.0 {
            return Err(MpcError::invalid(
                "mpc.weights",
                "tip = joint = 0",
                "the tip or the joint weight must be positive",
            ));
        }
        if !(0.0..0.5).contains(&self.pressure_margin) {
            return Err(MpcError::invalid(
                "mpc.pressure_margin",
                self.pressure_margin,
                "must be in [0, 0.5)",
            ));
        }
        if self.max_iterations == 0 {
            return Err(MpcError::invalid("mpc.max_iterations", 0, "must be >= 1"));
        }
        if let Some(t) = self.max_time_s {
            positive("mpc.max_time_s", t)?;
        }
        if self.latency_ticks > 10 {
            return Err(MpcError::invalid(
                "mpc.latency_ticks",
                self.latency_ticks,
                "must be 0..=10",
            ));
        }
        if !(self.lag_factor.is_finite() && (0.5..=2.0).contains(&self.lag_factor)) {
            return Err(MpcError::invalid(
                "mpc.lag_factor",
                self.lag_factor,
                "must be in [0.5, 2]",
            ));
        }
        positive("mpc.filter.bandwidth_hz", self.filter.bandwidth_hz)?;
        positive("mpc.observer.bandwidth_hz", self.observer.bandwidth_hz)?;
        positive("mpc.goal_epsilon_m", self.goal_epsilon_m)?;
        Ok(())
    }

    /// The horizon the replanner solves: `knots` knots of `knot_dt_s` (relative to the current
    /// time), B-spline control points, [`SUBSTEPS`] pressure samples per knot interval each
    /// with the pressure box and the lag bound over the sample spacing
    /// ([`RowLayout::Samples`]), the margin, two rows per bound.
    pub fn horizon_settings(&self) -> HorizonSettings {
        HorizonSettings {
            knots: self.knots,
            dt_s: self.knot_dt_s,
            scheme: Scheme::Bspline,
            substeps: SUBSTEPS,
            rate_limit: RateLimit::Lag,
            rows: RowLayout::Samples,
            pressure_margin: self.pressure_margin,
            merge_two_sided: false,
        }
    }

    /// The `sqp` settings of a solve: the Gauss-Newton Hessian of the least-squares cost, the
    /// iteration budget, and tolerances at the scale of a tick's change.
    pub fn solver_settings(&self) -> SolverSettings {
        let mut s = SolverSettings::default();
        s.sqp.max_iterations = self.max_iterations;
        s.sqp.max_time_s = self.max_time_s;
        s.sqp.hessian = HessianMode::GaussNewton;
        s.sqp.stationarity_tol = 1e-3;
        s.sqp.complementarity_tol = 1e-3;
        s.sqp.feasibility_tol = 1e-6;
        s.sqp.step_tol = 1e-7;
        s
    }
}
