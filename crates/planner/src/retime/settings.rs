//! Settings of the time-optimal retiming ([`crate::retime()`]): plain data with `Default`, serde
//! and [`RetimeSettings::validate`]. The limits honoured (the pressure-rate bound and the safety
//! margin) are the planner's ([`RetimeSettings::from_planner`]).
//!
//! Units: SI (s, rad), pressure rates in Pa/s.

use serde::{Deserialize, Serialize};

use crate::error::PlanError;
use crate::settings::{PlannerSettings, RateLimit};

/// Size limit: intervals of the path grid.
pub const MAX_GRID_INTERVALS: usize = 100_000;
/// Size limit: the control rate [Hz].
pub const MAX_CONTROL_RATE_HZ: f64 = 100_000.0;

/// Everything that configures [`crate::retime()`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RetimeSettings {
    /// Fraction of the limit-optimal speed, in (0, 1]: the output follows the time-optimal law
    /// `s*(t)` slowed uniformly, `s(t) = s*(f t)`, so its motion lasts exactly `T*/f`.
    pub speed_factor: f64,
    /// Joint-velocity limits `|qd_i| <= v_i` [rad/s]: one per coordinate, one value for all, or
    /// none (empty).
    pub joint_velocity_limits: Vec<f64>,
    /// The pressure-rate bound honoured; `None`: the pressure limits only (the second-order
    /// problem, exactly as TOPP-RA solves it).
    pub rate_limit: Option<RateLimit>,
    /// Safety margin kept from every bound, as a fraction (as
    /// [`PlannerSettings::pressure_margin`]: of each chamber's range for the pressure box and the
    /// lag bound, of the rate for the constant box).
    pub pressure_margin: f64,
    /// The control rate [Hz]: the output's sample rate and the period over which the
    /// checker differences pressures (200 Hz, the joint controller's).
    pub control_rate_hz: f64,
    /// Intervals of the path grid; `None`: chosen from the pressure-only duration (three
    /// intervals per control period of it, at least 200).
    pub grid_intervals: Option<usize>,
    /// The rate part stops when its barrier's duality-gap bound is below this fraction of the
    /// duration (default 1e-3).
    pub tolerance: f64,
    /// Newton steps of the rate part, at most.
    pub max_iterations: usize,
    /// Times the grid is refined (the intervals around the samples the checker refused split in
    /// two) when the output fails the checker at the control rate.
    pub max_refinements: usize,
}

impl Default for RetimeSettings {
    fn default() -> Self {
        RetimeSettings::from_planner(&PlannerSettings::default())
    }
}

impl RetimeSettings {
    /// The retiming of a plan made with `planner`: its rate bound and margin, full speed, no
    /// joint-velocity limits, 200 Hz.
    pub fn from_planner(planner: &PlannerSettings) -> Self {
        RetimeSettings {
            speed_factor: 1.0,
            joint_velocity_limits: Vec::new(),
            rate_limit: Some(planner.rate_limit),
            pressure_margin: planner.pressure_margin,
            control_rate_hz: 200.0,
            grid_intervals: None,
            tolerance: 1e-3,
            max_iterations: 400,
            max_refinements: 4,
        }
    }

    /// `|qd_i|` limits expanded to `nq` entries (`+inf` without limits).
    pub fn velocity_limits(&self, nq: usize) -> Vec<f64> {
        match self.joint_velocity_limits.len() {
            0 => vec![f64::INFINITY; nq],
            1 => vec![self.joint_velocity_limits[0]; nq],
            _ => self.joint_velocity_limits.clone(),
        }
    }

    /// The control period `1 / control_rate_hz` [s].
    pub fn control_period_s(&self) -> f64 {
        1.0 / self.control_rate_hz
    }

    /// Checks every field for a robot with `nq` coordinates; the error names the first bad one.
    pub fn validate(&self, nq: usize) -> Result<(), PlanError> {
        let f = self.speed_factor;
        if !(f.is_finite() && f > 0.0 && f <= 1.0) {
            return Err(PlanError::setting("speed_factor", f, "must be in (0, 1]"));
        }
        let v = &self.joint_velocity_limits;
        if v.len() > 1 && v.len() != nq {
            return Err(PlanError::setting(
                "joint_velocity_limits",
                v,
                &format!(
                    "has {} entries; give one value or {nq} (one per coordinate)",
                    v.len()
                ),
            ));
        }
        if v.iter().any(|x| x.is_nan() || *x <= 0.0) {
            return Err(PlanError::setting(
                "joint_velocity_limits",
                v,
                "must be > 0 (inf for no limit)",
            ));
        }
        if let Some(RateLimit::ConstantBox { rate_pa_s: Some(r) }) = self.rate_limit
            && !(r.is_finite() && r > 0.0)
        {
            return Err(PlanError::setting(
                "rate_limit.rate_pa_s",
                r,
                "must be finite and > 0",
            ));
        }
        if !(0.0..0.5).contains(&self.pressure_margin) {
            return Err(PlanError::setting(
                "pressure_margin",
                self.pressure_margin,
                "must be in [0, 0.5)",
            ));
        }
        let r = self.control_rate_hz;
        if !(r.is_finite() && r > 0.0 && r <= MAX_CONTROL_RATE_HZ) {
            return Err(PlanError::setting(
                "control_rate_hz",
                r,
                &format!("must be in (0, {MAX_CONTROL_RATE_HZ:e}]"),
            ));
        }
        if let Some(n) = self.grid_intervals
            && !(10..=MAX_GRID_INTERVALS).contains(&n)
        {
            return Err(PlanError::setting(
                "grid_intervals",
                n,
                &format!("must be in [10, {MAX_GRID_INTERVALS}]"),
            ));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(PlanError::setting(
                "tolerance",
                self.tolerance,
                "must be in (0, 1)",
            ));
        }
        if self.max_iterations == 0 {
            return Err(PlanError::setting("max_iterations", 0usize, "must be >= 1"));
        }
        if self.max_refinements > 16 {
            return Err(PlanError::setting(
                "max_refinements",
                self.max_refinements,
                "must be at most 16",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_planners_limits_and_validate() {
        let s = RetimeSettings::default();
        assert_eq!(s.rate_limit, Some(RateLimit::Lag));
        assert_eq!(s.pressure_margin, 0.01);
        assert!(s.validate(6).is_ok());
        assert_eq!(s.velocity_limits(2), vec![f64::INFINITY; 2]);
    }

    #[test]
    fn bad_fields_are_named() {
        let field = |s: RetimeSettings| match s.validate(6) {
            Err(PlanError::InvalidSetting { field, .. }) => field,
            other => panic!("{other:?}"),
        };
        let d = RetimeSettings::default;
        assert_eq!(
            field(RetimeSettings {
                speed_factor: 1.5,
                ..d()
            }),
            "speed_factor"
        );
        assert_eq!(
            field(RetimeSettings {
                speed_factor: 0.0,
                ..d()
            }),
            "speed_factor"
        );
        assert_eq!(
            field(RetimeSettings {
                joint_velocity_limits: vec![1.0, 2.0],
                ..d()
            }),
            "joint_velocity_limits"
        );
        assert_eq!(
            field(RetimeSettings {
                joint_velocity_limits: vec![-1.0],
                ..d()
            }),
            "joint_velocity_limits"
        );
        assert_eq!(
            field(RetimeSettings {
                control_rate_hz: f64::NAN,
                ..d()
            }),
            "control_rate_hz"
        );
        assert_eq!(
            field(RetimeSettings {
                grid_intervals: Some(3),
                ..d()
            }),
            "grid_intervals"
        );
        assert_eq!(
            field(RetimeSettings {
                rate_limit: Some(RateLimit::ConstantBox {
                    rate_pa_s: Some(-1.0)
                }),
                ..d()
            }),
            "rate_limit.rate_pa_s"
        );
    }

    #[test]
    fn serde_round_trip_with_pressure_limits_only() {
        let s = RetimeSettings {
            rate_limit: None,
            joint_velocity_limits: vec![2.0],
            ..RetimeSettings::default()
        };
        let text = serde_json::to_string(&s).unwrap();
        let back: RetimeSettings = serde_json::from_str(&text).unwrap();
        assert_eq!(back, s);
        assert!(serde_json::from_str::<RetimeSettings>(r#"{"speed":1}"#).is_err());
    }
}
