//! What a violated bound is: its kind, the record of one violation, and the smallest slack of each
//! bound family. Shared by the checker, the start-state test, the planner's outcome and its
//! errors, and imported by all of them (this module imports none of them).

use serde::{Deserialize, Serialize};

/// Which bound a [`Violation`] breaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BoundKind {
    /// `q >= q_min`.
    JointLower,
    /// `q <= q_max`.
    JointUpper,
    /// `p >= p_min`.
    PressureMin,
    /// `p <= p_max`.
    PressureMax,
    /// Lag bound, lower side: `p + tau_p p_dot >= p_min`.
    CommandMin,
    /// Lag bound, upper side: `p + tau_p p_dot <= p_max`.
    CommandMax,
    /// Constant box, lower side: `p_dot >= -rate`.
    RateMin,
    /// Constant box, upper side: `p_dot <= rate`.
    RateMax,
    /// A computed quantity is NaN or infinite (the model's pass overflowed, or the input held a
    /// non-finite number); which quantity is the payload. `value` is the non-finite value,
    /// `bound` and `amount` are NaN.
    NonFinite(Quantity),
    /// Torque the chambers cannot produce: `|tau - K_prs p| <= tol` on one coordinate, where `p`
    /// is the allocated pressure (the allocation projects `tau` onto what the chambers can make).
    TorqueResidual,
}

/// A quantity the checker computes at each sample, named in [`BoundKind::NonFinite`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Quantity {
    /// Joint angle `q` [rad].
    Q,
    /// Joint velocity `qd` [rad/s] (given or differenced).
    Qd,
    /// Joint acceleration `qdd` [rad/s^2] (given or differenced).
    Qdd,
    /// Joint torque `tau` of the inverse dynamics [N m].
    Torque,
    /// Chamber pressure `p` [Pa].
    Pressure,
    /// Pressure rate `p_dot` [Pa/s].
    PressureRate,
    /// Lag command `p + tau_p p_dot` [Pa].
    Command,
}

impl Quantity {
    /// `(name, unit)` as written in messages.
    pub fn describe(self) -> (&'static str, &'static str) {
        match self {
            Quantity::Q => ("angle q", "rad"),
            Quantity::Qd => ("velocity qd", "rad/s"),
            Quantity::Qdd => ("acceleration qdd", "rad/s^2"),
            Quantity::Torque => ("torque tau", "N m"),
            Quantity::Pressure => ("pressure p", "Pa"),
            Quantity::PressureRate => ("pressure rate p_dot", "Pa/s"),
            Quantity::Command => ("lag command p + tau_p p_dot", "Pa"),
        }
    }
}

impl BoundKind {
    fn describe(self) -> (&'static str, &'static str, &'static str) {
        // (quantity, relation, unit)
        match self {
            BoundKind::JointLower => ("angle", "below q_min", "rad"),
            BoundKind::JointUpper => ("angle", "above q_max", "rad"),
            BoundKind::PressureMin => ("pressure", "below p_min", "Pa"),
            BoundKind::PressureMax => ("pressure", "above p_max", "Pa"),
            BoundKind::CommandMin => ("lag command p + tau_p p_dot", "below p_min", "Pa"),
            BoundKind::CommandMax => ("lag command p + tau_p p_dot", "above p_max", "Pa"),
            BoundKind::RateMin => ("pressure rate", "below -rate", "Pa/s"),
            BoundKind::RateMax => ("pressure rate", "above rate", "Pa/s"),
            BoundKind::NonFinite(q) => (q.describe().0, "not finite", q.describe().1),
            BoundKind::TorqueResidual => (
                "torque residual tau - K_prs p",
                "beyond the tolerance",
                "N m",
            ),
        }
    }
}

/// One violated bound at one sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    /// Time [s].
    pub t: f64,
    /// Sample index.
    pub sample: usize,
    /// Which bound.
    pub kind: BoundKind,
    /// Index of the coordinate (joint bounds, joint quantities, torque residual) or chamber
    /// (pressure quantities and bounds).
    pub index: usize,
    /// Its name (e.g. `joint1.v`, `joint0.+u`).
    pub name: String,
    /// The value [rad, Pa or Pa/s].
    pub value: f64,
    /// The bound [same unit].
    pub bound: f64,
    /// How far outside (> 0) [same unit].
    pub amount: f64,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (what, rel, unit) = self.kind.describe();
        if let BoundKind::NonFinite(_) = self.kind {
            return write!(
                f,
                "t = {:.3} s (sample {}): {} {} = {} {unit} is {rel}",
                self.t, self.sample, self.name, what, self.value
            );
        }
        write!(
            f,
            "t = {:.3} s: {} {} = {:.6} {unit} is {rel} {:.6} {unit} by {:.6} {unit}",
            self.t, self.name, what, self.value, self.bound, self.amount
        )
    }
}

/// The smallest slack of every bound family over a trajectory (negative: violated; NaN: some
/// value of the family was not finite, which is a failure too).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    /// `min (q - q_min, q_max - q)` [rad].
    pub joint_rad: f64,
    /// `min (p - p_min)` [Pa].
    pub pressure_min_pa: f64,
    /// `min (p_max - p)` [Pa].
    pub pressure_max_pa: f64,
    /// Lag bound: `min (p + tau_p p_dot - p_min)` [Pa]; constant box: `min (p_dot + rate)` [Pa/s].
    pub rate_lower: f64,
    /// Lag bound: `min (p_max - p - tau_p p_dot)` [Pa]; constant box: `min (rate - p_dot)` [Pa/s].
    pub rate_upper: f64,
}

impl Default for Margins {
    fn default() -> Self {
        Margins {
            joint_rad: f64::INFINITY,
            pressure_min_pa: f64::INFINITY,
            pressure_max_pa: f64::INFINITY,
            rate_lower: f64::INFINITY,
            rate_upper: f64::INFINITY,
        }
    }
}

/// The smaller of `a` and `b`, or NaN when either is NaN (`f64::min` would drop the NaN and hide
/// a failed evaluation behind a finite or infinite margin): how margins are combined.
pub fn nan_min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}
