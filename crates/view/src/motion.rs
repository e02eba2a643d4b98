//! A motion to show: configurations `q` (and chamber pressures, when known) at increasing
//! times, sampled at any time by linear interpolation and held before the first and after the
//! last sample. Made from a plan (resampled by the planner's quintic Hermite interpolation,
//! pressures from the model), from a simulation's recorded series, or a single configuration.

use softplan_model::RobotModel;
use softplan_model::algorithms;
use softplan_planner::Trajectory;
use softplan_sim::Rows;

use crate::error::ViewError;

/// Configurations over time.
#[derive(Clone, Debug, PartialEq)]
pub struct Motion {
    /// Sample times, increasing \[s\].
    pub t: Vec<f64>,
    /// Joint coordinates per sample \[rad or m\].
    pub q: Vec<Vec<f64>>,
    /// Chamber pressures per sample, gauge \[Pa\] (empty rows when unknown).
    pub pressures: Vec<Vec<f64>>,
}

fn rows_of(r: &Rows) -> Vec<Vec<f64>> {
    r.iter().map(<[f64]>::to_vec).collect()
}

impl Motion {
    /// One configuration at `t = 0`, with the static pressures that hold it when the robot is
    /// pressure driven (`algorithms::static_pressures`).
    pub fn at_rest(model: &dyn RobotModel, q: &[f64]) -> Result<Motion, ViewError> {
        let mut data = model.create_data();
        let pressures = match model.actuation() {
            Some(_) => algorithms::static_pressures(model, &mut data, q)?
                .as_slice()
                .to_vec(),
            None => Vec::new(),
        };
        // Checks the length of q for robots without chambers too.
        algorithms::forward_kinematics(model, &mut data, q)?;
        Ok(Motion {
            t: vec![0.0],
            q: vec![q.to_vec()],
            pressures: vec![pressures],
        })
    }

    /// A plan, resampled at `rate_hz` (`Trajectory::resample`: quintic Hermite through the
    /// knots' `q`, `qd`, `qdd`; pressures from inverse dynamics).
    pub fn from_plan(
        model: &dyn RobotModel,
        plan: &Trajectory,
        rate_hz: f64,
    ) -> Result<Motion, ViewError> {
        let fine = if plan.len() > 1 {
            plan.resample(model, rate_hz)?
        } else {
            plan.clone()
        };
        Ok(Motion {
            t: fine.t,
            q: fine.q,
            pressures: fine.pressures,
        })
    }

    /// A recorded series: times, joint rows and pressure rows (as a simulation writes them).
    pub fn from_rows(t: &[f64], q: &Rows, pressures: &Rows) -> Motion {
        Motion {
            t: t.to_vec(),
            q: rows_of(q),
            pressures: rows_of(pressures),
        }
    }

    /// The last sample time \[s\] (0 for an empty motion).
    pub fn end(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// Check the shape against a robot of `nq` coordinates and `nc` chambers: one row of each
    /// per time, increasing finite times, finite values. `what` names the source in errors.
    pub(crate) fn validate(&self, nq: usize, nc: usize, what: &str) -> Result<(), ViewError> {
        let bad = |reason: String| ViewError::setting("motion", what, reason);
        if self.t.is_empty() {
            return Err(bad("has no samples".into()));
        }
        if self.q.len() != self.t.len() || self.pressures.len() != self.t.len() {
            return Err(bad(format!(
                "has {} times, {} configurations and {} pressure rows",
                self.t.len(),
                self.q.len(),
                self.pressures.len()
            )));
        }
        for (k, w) in self.t.windows(2).enumerate() {
            if w[1].partial_cmp(&w[0]).is_none_or(|o| o.is_lt()) {
                return Err(bad(format!(
                    "time {} at sample {} does not increase",
                    w[1],
                    k + 1
                )));
            }
        }
        for (k, (q, p)) in self.q.iter().zip(&self.pressures).enumerate() {
            if q.len() != nq {
                return Err(bad(format!(
                    "sample {k} has {} coordinates, the robot {nq}",
                    q.len()
                )));
            }
            if !p.is_empty() && p.len() != nc {
                return Err(bad(format!(
                    "sample {k} has {} pressures, the robot {nc} chambers",
                    p.len()
                )));
            }
            if !self.t[k].is_finite() || q.iter().chain(p).any(|x| !x.is_finite()) {
                return Err(bad(format!("sample {k} holds a non-finite number")));
            }
        }
        Ok(())
    }

    /// `q` and pressures at time `t`: linear between the neighbouring samples, the first
    /// sample before the start and the last after the end. `hint` is the index of the
    /// interval of the previous call (times asked in increasing order cost O(1) each).
    pub(crate) fn sample(&self, t: f64, hint: &mut usize, q: &mut Vec<f64>, p: &mut Vec<f64>) {
        let n = self.t.len();
        let (a, b, w) = if n == 1 || t <= self.t[0] {
            (0, 0, 0.0)
        } else if t >= self.t[n - 1] {
            (n - 1, n - 1, 0.0)
        } else {
            let mut i = (*hint).min(n - 2);
            if self.t[i] > t {
                i = 0;
            }
            while i + 2 < n && self.t[i + 1] <= t {
                i += 1;
            }
            *hint = i;
            let dt = self.t[i + 1] - self.t[i];
            let w = if dt > 0.0 { (t - self.t[i]) / dt } else { 0.0 };
            (i, i + 1, w)
        };
        let mix = |x: &[f64], y: &[f64], out: &mut Vec<f64>| {
            out.clear();
            out.extend(x.iter().zip(y).map(|(x, y)| x + w * (y - x)));
        };
        mix(&self.q[a], &self.q[b], q);
        mix(&self.pressures[a], &self.pressures[b], p);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_interpolate_and_hold() {
        let m = Motion {
            t: vec![0.0, 1.0, 2.0],
            q: vec![vec![0.0], vec![1.0], vec![3.0]],
            pressures: vec![vec![10.0], vec![20.0], vec![30.0]],
        };
        m.validate(1, 1, "test").unwrap();
        let (mut q, mut p, mut h) = (vec![], vec![], 0);
        for (t, want_q, want_p) in [
            (-1.0, 0.0, 10.0),
            (0.5, 0.5, 15.0),
            (1.5, 2.0, 25.0),
            (2.0, 3.0, 30.0),
            (9.0, 3.0, 30.0),
        ] {
            m.sample(t, &mut h, &mut q, &mut p);
            assert!(
                (q[0] - want_q).abs() < 1e-12 && (p[0] - want_p).abs() < 1e-12,
                "t = {t}"
            );
        }
        // Asking an earlier time after a later one still works.
        m.sample(0.25, &mut h, &mut q, &mut p);
        assert!((q[0] - 0.25).abs() < 1e-12);
    }

    #[test]
    fn bad_shapes_are_refused() {
        let m = Motion {
            t: vec![0.0, 1.0],
            q: vec![vec![0.0], vec![1.0, 2.0]],
            pressures: vec![vec![], vec![]],
        };
        assert!(m.validate(1, 0, "test").is_err());
        let m = Motion {
            t: vec![1.0, 0.0],
            q: vec![vec![0.0], vec![1.0]],
            pressures: vec![vec![], vec![]],
        };
        assert!(m.validate(1, 0, "test").is_err());
    }
}
