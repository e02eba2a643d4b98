//! Resampling a trajectory to a fixed rate: quintic Hermite interpolation of `(q, qd, qdd)`
//! between samples, pressures from inverse dynamics, tips from forward kinematics.

use softplan_model::{RobotModel, algorithms};

use super::{Sampling, Trajectory};
use crate::error::PlanError;

/// Size limit: samples of a resampled trajectory (duration times rate; 5000 s at 200 Hz).
pub const MAX_RESAMPLED_SAMPLES: usize = 1_000_000;

impl Trajectory {
    /// Resample at `rate_hz` by quintic Hermite interpolation: on each interval the unique quintic
    /// matching `q`, `qd`, `qdd` at both ends (C2, exact for the cubic B-spline plans of
    /// [`Scheme::Bspline`](crate::Scheme::Bspline), whose motion is cubic between knots). Samples
    /// at `t = j / rate_hz` up to the last sample time, which is always included. Pressures come
    /// from inverse dynamics of the interpolated state, rates from backward differences, tips from
    /// forward kinematics. The summary is kept.
    pub fn resample(&self, model: &dyn RobotModel, rate_hz: f64) -> Result<Trajectory, PlanError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(PlanError::setting(
                "rate_hz",
                rate_hz,
                "must be finite and > 0",
            ));
        }
        let act = model.pressure_actuation()?;
        let nq = model.nq();
        let nc = act.num_chambers();
        let mut out = Trajectory::new(model, Sampling::QuinticHermite);
        out.summary = self.summary.clone();
        if self.is_empty() {
            return Ok(out);
        }
        let t0 = self.t[0];
        let t_end = *self.t.last().unwrap_or(&t0);
        let h = 1.0 / rate_hz;
        let count = (t_end - t0) * rate_hz;
        if count.is_nan() || count >= MAX_RESAMPLED_SAMPLES as f64 {
            return Err(PlanError::setting(
                "rate_hz",
                rate_hz,
                &format!(
                    "gives {count:e} samples over the {:e} s trajectory; at most {MAX_RESAMPLED_SAMPLES} (the size limit)",
                    t_end - t0
                ),
            ));
        }
        let mut times: Vec<f64> = Vec::new();
        let mut j = 0usize;
        loop {
            let t = t0 + j as f64 * h;
            if t > t_end - 1e-9 * h.max(1.0) {
                break;
            }
            times.push(t);
            j += 1;
        }
        times.push(t_end);
        let mut data = model.create_data();
        let mut seg = 0usize;
        let mut prev_p: Option<(f64, Vec<f64>)> = None;
        for &t in &times {
            while seg + 2 < self.len() && t > self.t[seg + 1] {
                seg += 1;
            }
            let (mut q, mut qd, mut qdd) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
            if self.len() == 1 {
                q.copy_from_slice(&self.q[0]);
                qd.copy_from_slice(&self.qd[0]);
                qdd.copy_from_slice(&self.qdd[0]);
            } else {
                let (ta, tb) = (self.t[seg], self.t[seg + 1]);
                let dt = tb - ta;
                let s = ((t - ta) / dt).clamp(0.0, 1.0);
                for i in 0..nq {
                    let (y, v, a) = quintic(
                        dt,
                        s,
                        [self.q[seg][i], self.qd[seg][i], self.qdd[seg][i]],
                        [
                            self.q[seg + 1][i],
                            self.qd[seg + 1][i],
                            self.qdd[seg + 1][i],
                        ],
                    );
                    q[i] = y;
                    qd[i] = v;
                    qdd[i] = a;
                }
            }
            let tip = algorithms::forward_kinematics(model, &mut data, &q)?.position;
            let p = algorithms::pressures(model, &mut data, &q, &qd, &qdd)?
                .as_slice()
                .to_vec();
            let p_dot = match &prev_p {
                Some((tp, pp)) => (0..nc).map(|c| (p[c] - pp[c]) / (t - tp)).collect(),
                None => vec![0.0; nc],
            };
            prev_p = Some((t, p.clone()));
            out.push(t, q, qd, qdd, p, p_dot, [tip[0], tip[1], tip[2]]);
        }
        Ok(out)
    }
}

/// Quintic Hermite on an interval of length `dt` at fraction `s`: value, first and second time
/// derivatives from `(y, v, a)` at both ends.
pub(crate) fn quintic(dt: f64, s: f64, l: [f64; 3], r: [f64; 3]) -> (f64, f64, f64) {
    let c0 = l[0];
    let c1 = l[1] * dt;
    let c2 = 0.5 * l[2] * dt * dt;
    let y = r[0] - (c0 + c1 + c2);
    let v = r[1] * dt - (c1 + 2.0 * c2);
    let a = r[2] * dt * dt - 2.0 * c2;
    let c3 = 10.0 * y - 4.0 * v + 0.5 * a;
    let c4 = -15.0 * y + 7.0 * v - a;
    let c5 = 6.0 * y - 3.0 * v + 0.5 * a;
    let val = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))));
    let d1 = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)));
    let d2 = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5));
    (val, d1 / dt, d2 / (dt * dt))
}

#[cfg(test)]
mod tests {
    use super::quintic;

    #[test]
    fn quintic_matches_end_conditions_and_reproduces_cubics() {
        let dt = 0.1;
        // a cubic y = 1 + 2t - 3t^2 + 5t^3
        let f = |t: f64| {
            (
                1.0 + 2.0 * t - 3.0 * t * t + 5.0 * t.powi(3),
                2.0 - 6.0 * t + 15.0 * t * t,
                -6.0 + 30.0 * t,
            )
        };
        let (a, b) = (f(0.0), f(dt));
        for k in 0..=10 {
            let s = k as f64 / 10.0;
            let (y, v, acc) = quintic(dt, s, [a.0, a.1, a.2], [b.0, b.1, b.2]);
            let e = f(s * dt);
            assert!((y - e.0).abs() < 1e-12 && (v - e.1).abs() < 1e-10 && (acc - e.2).abs() < 1e-8);
        }
    }
}
