//! The geometric path of a trajectory, `q(s)` for `s` in `[0, 1]`, with its derivatives `q'(s)`
//! and `q''(s)`: what the retiming keeps while it changes the time law `s(t)`.
//!
//! Construction: the input's motion between its samples is the quintic Hermite through each
//! sample's `(q, qd, qdd)` (the same interpolation as [`crate::Trajectory::resample`]), sampled
//! at sub-steps so the path has at least [`MIN_PATH_POINTS`] points; points closer than
//! [`STILL_RAD`] to the last kept one are dropped (the arm holds still there, which is no path);
//! `s` is the chord length in joint space (Euclidean over the coordinates, in rad) normalized to
//! 1, and `q(s)` is the not-a-knot cubic spline through the points (C2, so `q''` is continuous and
//! the pressures along the path are too). With `s` close to arc length, `|q'(s)|` is close to the
//! path length everywhere, so the path has no parameter singularity (a rest point of the input is
//! no stop of the path).

use crate::error::PlanError;
use crate::spline::spline_derivatives;
use crate::trajectory::Trajectory;
use crate::trajectory::resample::quintic;

/// The path has at least this many points (the input's samples and sub-steps between them).
pub const MIN_PATH_POINTS: usize = 400;
/// Points of the input closer than this to the previous kept point [rad] are dropped.
pub const STILL_RAD: f64 = 1e-9;

/// `q(s)` on `[0, 1]`: a cubic spline through path points (module documentation).
#[derive(Clone, Debug)]
pub struct Path {
    /// Parameter of each path point (chord length / total), from 0 to 1.
    s: Vec<f64>,
    /// Joint angles of each point [rad].
    q: Vec<Vec<f64>>,
    /// Spline slopes `dq/ds` at each point [rad].
    slope: Vec<Vec<f64>>,
    /// The input time of each point [s] (to name a path position in messages).
    t_input: Vec<f64>,
    /// Total chord length [rad].
    length_rad: f64,
}

impl Path {
    /// The path of `traj` (at least 2 samples, finite values, sizes as `nq`).
    pub fn from_trajectory(traj: &Trajectory, nq: usize) -> Result<Self, PlanError> {
        let n = traj.len();
        if n < 2 {
            return Err(PlanError::task(
                "trajectory",
                n,
                "has fewer than 2 samples: there is no path to retime",
            ));
        }
        for (name, rows) in [("q", &traj.q), ("qd", &traj.qd), ("qdd", &traj.qdd)] {
            if rows.len() != n || rows.iter().any(|r| r.len() != nq) {
                return Err(PlanError::task(
                    name,
                    rows.len(),
                    &format!("needs {n} rows of {nq} values (one per sample and coordinate)"),
                ));
            }
            if let Some(j) = rows.iter().position(|r| r.iter().any(|x| !x.is_finite())) {
                return Err(PlanError::task(
                    format!("{name}[{j}]"),
                    &rows[j][..],
                    "must be finite",
                ));
            }
        }
        let increasing = |w: &[f64]| w[1].partial_cmp(&w[0]) == Some(std::cmp::Ordering::Greater);
        if !traj.t.windows(2).all(increasing) || traj.t.iter().any(|t| !t.is_finite()) {
            return Err(PlanError::task(
                "t",
                &traj.t[..],
                "sample times must be finite and increase strictly",
            ));
        }
        let (t_pts, q_pts) = dense_points(traj);
        Self::through(&t_pts, &q_pts)
    }

    /// The spline through points `q_pts` (at input times `t_pts`), dropping still points.
    fn through(t_pts: &[f64], q_pts: &[Vec<f64>]) -> Result<Self, PlanError> {
        let mut s = vec![0.0];
        let mut q = vec![q_pts[0].clone()];
        let mut t_input = vec![t_pts[0]];
        for (t, p) in t_pts.iter().zip(q_pts).skip(1) {
            let last = q.last().map_or(&q_pts[0], |v| v);
            let d = p
                .iter()
                .zip(last)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            if d > STILL_RAD {
                s.push(s.last().copied().unwrap_or(0.0) + d);
                q.push(p.clone());
                t_input.push(*t);
            }
        }
        let length_rad = s.last().copied().unwrap_or(0.0);
        if q.len() < 2 {
            return Err(PlanError::task(
                "q",
                length_rad,
                "the trajectory does not move (path length 0 rad): there is no path to retime",
            ));
        }
        for x in &mut s {
            *x /= length_rad;
        }
        let last = s.len() - 1;
        s[last] = 1.0;
        let (slope, _) = spline_derivatives(&s, &q);
        Ok(Path {
            s,
            q,
            slope,
            t_input,
            length_rad,
        })
    }

    /// Number of coordinates.
    pub fn nq(&self) -> usize {
        self.q[0].len()
    }

    /// Total chord length of the path in joint space [rad] (`|q'(s)|` is about this).
    pub fn length_rad(&self) -> f64 {
        self.length_rad
    }

    /// The input's time at path position `s` [s] (linear between path points).
    pub fn input_time(&self, s: f64) -> f64 {
        let k = self.interval(s);
        let h = self.s[k + 1] - self.s[k];
        let w = ((s - self.s[k]) / h).clamp(0.0, 1.0);
        self.t_input[k] + w * (self.t_input[k + 1] - self.t_input[k])
    }

    /// The path point interval holding `s` (clamped to the ends).
    fn interval(&self, s: f64) -> usize {
        let n = self.s.len();
        match self.s.binary_search_by(|x| x.total_cmp(&s)) {
            Ok(k) => k.min(n - 2),
            Err(k) => k.saturating_sub(1).min(n - 2),
        }
    }

    /// `q(s)`, `q'(s)` and `q''(s)` into the three slices (`nq` each); `s` is clamped to
    /// `[0, 1]`.
    pub fn eval(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        let s = s.clamp(0.0, 1.0);
        let k = self.interval(s);
        let h = self.s[k + 1] - self.s[k];
        let u = (s - self.s[k]) / h;
        // Cubic Hermite basis and its derivatives in u.
        let (u2, u3) = (u * u, u * u * u);
        let b = [
            2.0 * u3 - 3.0 * u2 + 1.0,
            u3 - 2.0 * u2 + u,
            -2.0 * u3 + 3.0 * u2,
            u3 - u2,
        ];
        let d1 = [
            6.0 * u2 - 6.0 * u,
            3.0 * u2 - 4.0 * u + 1.0,
            -6.0 * u2 + 6.0 * u,
            3.0 * u2 - 2.0 * u,
        ];
        let d2 = [
            12.0 * u - 6.0,
            6.0 * u - 4.0,
            -12.0 * u + 6.0,
            6.0 * u - 2.0,
        ];
        for i in 0..q.len() {
            let (y0, y1) = (self.q[k][i], self.q[k + 1][i]);
            let (m0, m1) = (self.slope[k][i] * h, self.slope[k + 1][i] * h);
            let c = [y0, m0, y1, m1];
            q[i] = (0..4).map(|j| b[j] * c[j]).sum();
            dq[i] = (0..4).map(|j| d1[j] * c[j]).sum::<f64>() / h;
            ddq[i] = (0..4).map(|j| d2[j] * c[j]).sum::<f64>() / (h * h);
        }
    }
}

/// The input's samples and quintic-Hermite sub-steps between them: `(times, angles)`.
fn dense_points(traj: &Trajectory) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = traj.len();
    let sub = MIN_PATH_POINTS.div_ceil(n - 1).max(1);
    let nq = traj.q[0].len();
    let mut t = Vec::with_capacity((n - 1) * sub + 1);
    let mut q = Vec::with_capacity((n - 1) * sub + 1);
    t.push(traj.t[0]);
    q.push(traj.q[0].clone());
    for j in 0..n - 1 {
        let dt = traj.t[j + 1] - traj.t[j];
        for k in 1..=sub {
            let w = k as f64 / sub as f64;
            let p: Vec<f64> = if k == sub {
                traj.q[j + 1].clone()
            } else {
                (0..nq)
                    .map(|i| {
                        quintic(
                            dt,
                            w,
                            [traj.q[j][i], traj.qd[j][i], traj.qdd[j][i]],
                            [traj.q[j + 1][i], traj.qd[j + 1][i], traj.qdd[j + 1][i]],
                        )
                        .0
                    })
                    .collect()
            };
            t.push(traj.t[j] + w * dt);
            q.push(p);
        }
    }
    (t, q)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A helix-like path in 3 coordinates, sampled with exact derivatives of its time law.
    fn samples(n: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
        let t: Vec<f64> = (0..n).map(|j| j as f64 / (n - 1) as f64).collect();
        let q = t
            .iter()
            .map(|&x| vec![x.sin(), (2.0 * x).cos() - 1.0, 0.3 * x])
            .collect();
        (t, q)
    }

    #[test]
    fn derivatives_match_finite_differences_and_the_parameter_is_near_arc_length() {
        let (t, q) = samples(300);
        let p = Path::through(&t, &q).unwrap();
        let nq = p.nq();
        let (mut a, mut b, mut c) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let (mut ap, mut bp, mut cp) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let (mut am, mut bm, mut cm) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let e = 1e-5;
        for k in 1..20 {
            let s = k as f64 / 20.0 + 0.0123;
            p.eval(s, &mut a, &mut b, &mut c);
            p.eval(s + e, &mut ap, &mut bp, &mut cp);
            p.eval(s - e, &mut am, &mut bm, &mut cm);
            for i in 0..nq {
                let fd1 = (ap[i] - am[i]) / (2.0 * e);
                let fd2 = (bp[i] - bm[i]) / (2.0 * e);
                assert!(
                    (fd1 - b[i]).abs() < 1e-7,
                    "q' s {s} i {i}: {fd1} vs {}",
                    b[i]
                );
                assert!(
                    (fd2 - c[i]).abs() < 1e-5,
                    "q'' s {s} i {i}: {fd2} vs {}",
                    c[i]
                );
            }
            let speed = b.iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((speed / p.length_rad() - 1.0).abs() < 1e-3, "|q'| {speed}");
        }
        // The ends are the first and last points.
        p.eval(0.0, &mut a, &mut b, &mut c);
        assert_eq!(a, q[0]);
        p.eval(1.0, &mut a, &mut b, &mut c);
        assert!((a[0] - q[299][0]).abs() < 1e-15);
    }

    #[test]
    fn still_points_are_dropped_and_a_still_trajectory_is_refused() {
        let (mut t, mut q) = samples(50);
        // Hold still at the start for three samples.
        for k in 0..3 {
            t.insert(0, -1.0 - k as f64);
            q.insert(0, q[0].clone());
        }
        let p = Path::through(&t, &q).unwrap();
        assert_eq!(p.s.len(), 50);
        assert!(p.input_time(0.0) < 0.0 && p.input_time(1.0) == 1.0);
        let still = vec![vec![0.2, 0.1]; 5];
        let e = Path::through(&[0.0, 1.0, 2.0, 3.0, 4.0], &still).unwrap_err();
        assert!(e.to_string().contains("does not move"), "{e}");
    }
}
