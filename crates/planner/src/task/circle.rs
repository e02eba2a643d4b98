//! A circle of way points (the paper's second experiment), expanded to its points.

use serde::{Deserialize, Serialize};
use softplan_model::serde_util as strict;

use super::MAX_WAYPOINTS;
use crate::error::PlanError;

/// A circle of way points: `count` points evenly spaced on the circle through `start`, going
/// counter-clockwise about `normal`, the last one back at `start`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Circle {
    /// Centre [m].
    #[serde(deserialize_with = "strict::array")]
    pub centre: [f64; 3],
    /// Radius [m].
    pub radius_m: f64,
    /// Normal of the circle's plane (need not be unit length).
    #[serde(deserialize_with = "strict::array")]
    pub normal: [f64; 3],
    /// Number of way points (>= 3).
    pub count: usize,
    /// The point where the tip starts, on the circle [m].
    #[serde(deserialize_with = "strict::array")]
    pub start: [f64; 3],
}

impl Circle {
    /// The way points (validated: radius > 0, count >= 3, a non-zero normal, `start` on the
    /// circle within 1 mm).
    pub fn points(&self) -> Result<Vec<[f64; 3]>, PlanError> {
        if !(self.radius_m.is_finite() && self.radius_m > 0.0) {
            return Err(PlanError::task(
                "task.radius_m",
                self.radius_m,
                "must be finite and > 0",
            ));
        }
        if self.count < 3 {
            return Err(PlanError::task(
                "task.count",
                self.count,
                "a circle needs at least 3 way points",
            ));
        }
        if self.count > MAX_WAYPOINTS {
            return Err(PlanError::task(
                "task.count",
                self.count,
                &format!("must be at most {MAX_WAYPOINTS} way points (the size limit)"),
            ));
        }
        let nn = self.normal.iter().map(|x| x * x).sum::<f64>().sqrt();
        if !(nn.is_finite() && nn > 1e-12) {
            return Err(PlanError::task(
                "task.normal",
                self.normal,
                "must be a finite, non-zero vector",
            ));
        }
        let n = self.normal.map(|x| x / nn);
        let d: Vec<f64> = (0..3).map(|i| self.start[i] - self.centre[i]).collect();
        let off = d[0] * n[0] + d[1] * n[1] + d[2] * n[2];
        let u = [d[0] - off * n[0], d[1] - off * n[1], d[2] - off * n[2]];
        let un = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        if off.abs() > 1e-3 || (un - self.radius_m).abs() > 1e-3 || !un.is_finite() {
            return Err(PlanError::task(
                "task.start",
                self.start,
                &format!(
                    "must lie on the circle (it is {:.4} m out of plane and {:.4} m from the centre; radius {:.4} m)",
                    off, un, self.radius_m
                ),
            ));
        }
        let e1 = u.map(|x| x / un);
        let e2 = [
            n[1] * e1[2] - n[2] * e1[1],
            n[2] * e1[0] - n[0] * e1[2],
            n[0] * e1[1] - n[1] * e1[0],
        ];
        Ok((1..=self.count)
            .map(|i| {
                let th = 2.0 * std::f64::consts::PI * i as f64 / self.count as f64;
                let (s, c) = th.sin_cos();
                let r = self.radius_m;
                [
                    self.centre[0] + r * (c * e1[0] + s * e2[0]),
                    self.centre[1] + r * (c * e1[1] + s * e2[1]),
                    self.centre[2] + r * (c * e1[2] + s * e2[2]),
                ]
            })
            .collect())
    }
}
