//! The retimed trajectory: the time law of a grid profile, sampled at the control rate.
//!
//! On interval `i` the path acceleration is constant, so from the interval's start time `t_i`
//! the law is `s = s_i + sqrt(x_i) tau + u_i tau^2 / 2`, `sd = sqrt(x_i) + u_i tau`,
//! `sdd = u_i` (exact: it crosses the interval in `2 ds_i / (sqrt(x_i) + sqrt(x_{i+1}))`). A
//! speed factor `f` slows it uniformly: `s_f(t) = s(f t)`, `sd_f = f sd`, `sdd_f = f^2 sdd`.
//!
//! Samples are taken every control period `h` and at the end of the motion. With a
//! pressure-rate bound the motion is framed by two samples at rest (`qd = qdd = 0`, the static
//! pressures) one period before its start and one after its end: the start and end steps of the
//! rate rows (`rows.rs`) happen across them, so the checker sees exactly the steps the retiming
//! bounded. Every sample's `(q, qd, qdd)` comes from the path and the law
//! (`qd = q' sd`, `qdd = q' sdd + q'' sd^2`); pressures from the model's inverse dynamics, rates
//! by backward differences, tips from forward kinematics, as in every trajectory.

use softplan_model::{RobotModel, algorithms};

use super::path::Path;
use super::toppra::{Profile, interval_time};
use crate::error::PlanError;
use crate::trajectory::{MAX_RESAMPLED_SAMPLES, Sampling, Trajectory};

/// The time law `s(t)` of a profile on a grid.
pub struct TimeLaw<'a> {
    s: &'a [f64],
    profile: &'a Profile,
    /// Start time of each interval, and the end [s].
    t: Vec<f64>,
}

impl<'a> TimeLaw<'a> {
    /// The law of `profile` on the grid `s`.
    pub fn new(s: &'a [f64], profile: &'a Profile) -> Self {
        let mut t = Vec::with_capacity(s.len());
        t.push(0.0);
        for i in 0..s.len() - 1 {
            let dt = interval_time(s[i + 1] - s[i], profile.x[i], profile.x[i + 1]);
            t.push(t[i] + dt);
        }
        TimeLaw { s, profile, t }
    }

    /// Duration of the motion [s].
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// The grid points' times [s].
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// `(s, sd, sdd)` at time `t` (clamped to the motion).
    pub fn state(&self, t: f64) -> (f64, f64, f64) {
        let n = self.s.len() - 1;
        let t = t.clamp(0.0, self.duration());
        let i = match self.t.binary_search_by(|x| x.total_cmp(&t)) {
            Ok(k) => k.min(n - 1),
            Err(k) => k.saturating_sub(1).min(n - 1),
        };
        let tau = t - self.t[i];
        let (r, u) = (self.profile.x[i].max(0.0).sqrt(), self.profile.u[i]);
        let sd = (r + u * tau).max(0.0);
        let s = (self.s[i] + r * tau + 0.5 * u * tau * tau).clamp(self.s[i], self.s[i + 1]);
        (s, sd, u)
    }
}

/// How to sample a law into a trajectory.
pub struct Sampler<'a> {
    /// The robot.
    pub model: &'a dyn RobotModel,
    /// The path.
    pub path: &'a Path,
    /// The speed factor `f` in (0, 1].
    pub speed_factor: f64,
    /// The control period `h` [s].
    pub period_s: f64,
    /// Frame the motion with a rest sample before and after it (with a rate bound).
    pub rest_frames: bool,
}

impl Sampler<'_> {
    /// The sample times of a motion of `duration` [s] at factor 1, and the motion time each
    /// stands for (`None` for the rest frames): `(t, Some(motion time) | None, at_end)`.
    fn times(&self, duration: f64) -> Result<Vec<(f64, Option<f64>)>, PlanError> {
        let (f, h) = (self.speed_factor, self.period_s);
        let end = duration / f;
        let count = end / h;
        if !(count < MAX_RESAMPLED_SAMPLES as f64) {
            return Err(PlanError::setting(
                "control_rate_hz",
                1.0 / h,
                &format!(
                    "gives {count:e} samples over the {end:e} s motion; at most {MAX_RESAMPLED_SAMPLES} (the size limit)"
                ),
            ));
        }
        let offset = if self.rest_frames { h } else { 0.0 };
        let mut out = Vec::with_capacity(count as usize + 4);
        if self.rest_frames {
            out.push((0.0, None));
        }
        let mut k = 0usize;
        while (k as f64) * h < end - 1e-9 * h {
            let tm = k as f64 * h;
            out.push((offset + tm, Some(tm * f)));
            k += 1;
        }
        out.push((offset + end, Some(duration)));
        if self.rest_frames {
            out.push((offset + end + h, None));
        }
        Ok(out)
    }

    /// The trajectory of `law` (module documentation).
    pub fn sample(&self, law: &TimeLaw<'_>) -> Result<Trajectory, PlanError> {
        let model = self.model;
        let nq = model.nq();
        let nc = model.pressure_actuation()?.num_chambers();
        let f = self.speed_factor;
        let mut out = Trajectory::new(model, Sampling::Retimed);
        let mut data = model.create_data();
        let (mut q, mut dq, mut ddq) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let mut prev: Option<(f64, Vec<f64>)> = None;
        for (t, motion) in self.times(law.duration())? {
            let (s, sd, sdd) = match motion {
                Some(tm) => {
                    let (s, sd, sdd) = law.state(tm);
                    (s, f * sd, f * f * sdd)
                }
                None => (if t == 0.0 { 0.0 } else { 1.0 }, 0.0, 0.0),
            };
            self.path.eval(s, &mut q, &mut dq, &mut ddq);
            let qd: Vec<f64> = dq.iter().map(|v| v * sd).collect();
            let qdd: Vec<f64> = (0..nq).map(|j| dq[j] * sdd + ddq[j] * sd * sd).collect();
            let tip = algorithms::forward_kinematics(model, &mut data, &q)?.position;
            let p = algorithms::pressures(model, &mut data, &q, &qd, &qdd)?
                .as_slice()
                .to_vec();
            let p_dot = match &prev {
                Some((tp, pp)) => (0..nc).map(|c| (p[c] - pp[c]) / (t - tp)).collect(),
                None => vec![0.0; nc],
            };
            prev = Some((t, p.clone()));
            out.push(t, q.clone(), qd, qdd, p, p_dot, [tip[0], tip[1], tip[2]]);
        }
        Ok(out)
    }
}
