//! The retimed trajectory: the time law of a grid profile, sampled at the control rate.
//!
//! Two laws. With the pressure limits only (TOPP-RA's profile) the path acceleration is constant
//! on each interval: from the interval's start time `t_i`, `s = s_i + sqrt(x_i) tau +
//! u_i tau^2 / 2`, `sd = sqrt(x_i) + u_i tau`, `sdd = u_i` (exact; the interval takes
//! `2 ds_i / (sqrt(x_i) + sqrt(x_{i+1}))`). With a rate bound the acceleration is continuous:
//! `x(s)` is the cubic Hermite through the `x_i` with slopes `2 u_i` at the points (`u_i` the
//! rows' point accelerations, `rows.rs`), `sd = sqrt(x)`, `sdd = x'(s) / 2`, and time is
//! `t(s) = int ds / sqrt(x(s))`, by Gauss-Legendre quadrature per interval (with `s - s_0 = ds
//! r^2` at a rest end, where `x` vanishes like `s`), inverted by a safeguarded Newton iteration.
//! A speed factor `f` slows either law uniformly: `s_f(t) = s(f t)`, `sd_f = f sd`,
//! `sdd_f = f^2 sdd`; the slowed motion is stretched by a further factor between `1 - h f / T`
//! and 1 to last a whole number of control periods `h`.
//!
//! Samples are taken every control period, the last at the end of the motion, so all of them lie
//! on the control rate's grid. With a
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
use crate::trajectory::resample::MAX_RESAMPLED_SAMPLES;
use crate::trajectory::{Sampling, Trajectory};

/// Gauss-Legendre nodes and weights on [0, 1] (10 points).
const GAUSS: [(f64, f64); 10] = {
    const X: [f64; 5] = [
        0.148_874_338_981_631_2,
        0.433_395_394_129_247_2,
        0.679_409_568_299_024_4,
        0.865_063_366_688_984_5,
        0.973_906_528_517_171_7,
    ];
    const W: [f64; 5] = [
        0.295_524_224_714_752_9,
        0.269_266_719_309_996_4,
        0.219_086_362_515_982,
        0.149_451_349_150_580_6,
        0.066_671_344_308_688_1,
    ];
    let mut out = [(0.0, 0.0); 10];
    let mut k = 0;
    while k < 5 {
        out[2 * k] = (0.5 * (1.0 - X[k]), 0.5 * W[k]);
        out[2 * k + 1] = (0.5 * (1.0 + X[k]), 0.5 * W[k]);
        k += 1;
    }
    out
};

/// The time law `s(t)` of a profile on a grid (module documentation).
pub struct TimeLaw<'a> {
    s: &'a [f64],
    profile: &'a Profile,
    /// Point slopes `dx/ds = 2 u_i` of the continuous law; `None` for the constant-`u` law.
    slopes: Option<Vec<f64>>,
    /// Start time of each interval, and the end [s].
    t: Vec<f64>,
}

impl<'a> TimeLaw<'a> {
    /// The constant-acceleration law of `profile` (TOPP-RA's) on the grid `s`.
    pub fn piecewise_constant(s: &'a [f64], profile: &'a Profile) -> Self {
        Self::with(s, profile, None)
    }

    /// The continuous law of `profile` on `s` with the point accelerations `u` (one per point).
    pub fn continuous(s: &'a [f64], profile: &'a Profile, u: &[f64]) -> Self {
        Self::with(s, profile, Some(u.iter().map(|v| 2.0 * v).collect()))
    }

    fn with(s: &'a [f64], profile: &'a Profile, slopes: Option<Vec<f64>>) -> Self {
        let mut law = TimeLaw {
            s,
            profile,
            slopes,
            t: Vec::with_capacity(s.len()),
        };
        law.t.push(0.0);
        for i in 0..s.len() - 1 {
            let dt = match law.slopes {
                None => interval_time(s[i + 1] - s[i], profile.x[i], profile.x[i + 1]),
                Some(_) => law.elapsed(i, s[i + 1] - s[i]),
            };
            let last = law.t[i];
            law.t.push(last + dt);
        }
        law
    }

    /// Duration of the motion [s].
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// The grid points' times [s].
    pub fn times(&self) -> &[f64] {
        &self.t
    }

    /// The continuous law's `(x, dx/ds)` at `sigma` into interval `i`.
    fn hermite(&self, i: usize, sigma: f64) -> (f64, f64) {
        let m = self.slopes.as_deref().unwrap_or(&[]);
        let h = self.s[i + 1] - self.s[i];
        let w = sigma / h;
        let (x0, x1) = (self.profile.x[i], self.profile.x[i + 1]);
        let (m0, m1) = (m[i] * h, m[i + 1] * h);
        let (w2, w3) = (w * w, w * w * w);
        let x = (2.0 * w3 - 3.0 * w2 + 1.0) * x0
            + (w3 - 2.0 * w2 + w) * m0
            + (-2.0 * w3 + 3.0 * w2) * x1
            + (w3 - w2) * m1;
        let dx = ((6.0 * w2 - 6.0 * w) * x0
            + (3.0 * w2 - 4.0 * w + 1.0) * m0
            + (-6.0 * w2 + 6.0 * w) * x1
            + (3.0 * w2 - 2.0 * w) * m1)
            / h;
        (x.max(0.0), dx)
    }

    /// Time to go from the start of interval `i` to `sigma` into it, on the continuous law.
    fn elapsed(&self, i: usize, sigma: f64) -> f64 {
        let inv = |v: f64| 1.0 / self.hermite(i, v).0.max(f64::MIN_POSITIVE).sqrt();
        if self.profile.x[i] <= 0.0 {
            // x ~ s near a rest start: v = sigma r^2.
            GAUSS
                .iter()
                .map(|&(r, w)| w * 2.0 * sigma * r * inv(sigma * r * r))
                .sum()
        } else if self.profile.x[i + 1] <= 0.0 {
            // x ~ (h - s) near a rest end: the rest of the interval is subtracted from its whole.
            let h = self.s[i + 1] - self.s[i];
            let tail = |from: f64| -> f64 {
                let l = h - from;
                GAUSS
                    .iter()
                    .map(|&(r, w)| w * 2.0 * l * r * inv(h - l * r * r))
                    .sum()
            };
            tail(0.0) - tail(sigma)
        } else {
            GAUSS.iter().map(|&(r, w)| w * sigma * inv(sigma * r)).sum()
        }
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
        if self.slopes.is_none() {
            let (r, u) = (self.profile.x[i].max(0.0).sqrt(), self.profile.u[i]);
            let sd = (r + u * tau).max(0.0);
            let s = (self.s[i] + r * tau + 0.5 * u * tau * tau).clamp(self.s[i], self.s[i + 1]);
            return (s, sd, u);
        }
        // Safeguarded Newton on elapsed(sigma) = tau over [0, h].
        let h = self.s[i + 1] - self.s[i];
        let (mut lo, mut hi) = (0.0, h);
        let mut sigma = h * (tau / (self.t[i + 1] - self.t[i])).clamp(0.0, 1.0);
        for _ in 0..60 {
            let err = self.elapsed(i, sigma) - tau;
            if err.abs() <= 1e-13 * (1.0 + tau) {
                break;
            }
            if err > 0.0 {
                hi = sigma;
            } else {
                lo = sigma;
            }
            let next = sigma - err * self.hermite(i, sigma).0.sqrt();
            sigma = if next > lo && next < hi {
                next
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= 1e-15 * h {
                break;
            }
        }
        let (x, dx) = self.hermite(i, sigma);
        (self.s[i] + sigma, x.sqrt(), 0.5 * dx)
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
    /// The sample times of a motion of `duration` [s] at factor 1 and the motion time each
    /// stands for (`None` for the rest frames). The slowed motion `duration / f` is stretched a
    /// little more, to a whole number of control periods, so that every sample lies on the
    /// control rate's grid (and resampling at that rate reproduces the samples).
    fn times(&self, duration: f64) -> Result<Vec<(f64, Option<f64>)>, PlanError> {
        let (f, h) = (self.speed_factor, self.period_s);
        let count = (duration / f / h - 1e-9).ceil().max(1.0);
        if count.is_nan() || count >= MAX_RESAMPLED_SAMPLES as f64 {
            return Err(PlanError::setting(
                "control_rate_hz",
                1.0 / h,
                &format!(
                    "gives {count:e} samples over the {:e} s motion; at most {MAX_RESAMPLED_SAMPLES} (the size limit)",
                    duration / f
                ),
            ));
        }
        let periods = count as usize;
        let motion_per_period = duration / periods as f64;
        let offset = usize::from(self.rest_frames);
        let mut out = Vec::with_capacity(periods + 3);
        if self.rest_frames {
            out.push((0.0, None));
        }
        for k in 0..=periods {
            let tm = if k == periods {
                duration
            } else {
                k as f64 * motion_per_period
            };
            out.push(((offset + k) as f64 * h, Some(tm)));
        }
        if self.rest_frames {
            out.push(((offset + periods + 1) as f64 * h, None));
        }
        Ok(out)
    }

    /// The factor the law is slowed by in time: the speed factor, and the stretch to whole
    /// control periods (`duration / (periods h)`).
    fn time_factor(&self, duration: f64) -> f64 {
        let h = self.period_s;
        let periods = (duration / self.speed_factor / h - 1e-9).ceil().max(1.0);
        duration / (periods * h)
    }

    /// The trajectory of `law` (module documentation).
    pub fn sample(&self, law: &TimeLaw<'_>) -> Result<Trajectory, PlanError> {
        let model = self.model;
        let nq = model.nq();
        let nc = model.pressure_actuation()?.num_chambers();
        let f = self.time_factor(law.duration());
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
