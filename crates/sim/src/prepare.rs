//! The reference of a run sampled at every joint tick, with the feedforward pressures (the
//! controller model's inverse dynamics through the allocation, lag compensated) and the reference
//! tip.

use softplan_model::{Data, RobotModel, algorithms};

use crate::error::{SimError, actuation_of};
use crate::reference::{Reference, ReferenceTrajectory, hermite};
use crate::settings::SimulationSettings;

/// The reference sampled at every joint tick.
#[derive(Clone, Debug)]
pub(crate) struct Prepared {
    pub(crate) n: usize,
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) p_ff: Option<Vec<f64>>,
    pub(crate) tip: Vec<[f64; 3]>,
    pub(crate) span_end: usize,
}

/// Sample the reference at `n` joint ticks `t = j dt` (relative to its start), with the
/// feedforward pressures and the reference tip.
pub(crate) fn prepare(
    model: &dyn RobotModel,
    reference: &Reference,
    settings: &SimulationSettings,
    n: usize,
    dt: f64,
    lag_scale: f64,
) -> Result<Prepared, SimError> {
    let act = actuation_of(model, "preparing the simulation")?;
    let ticks = Ticks {
        n,
        dt,
        nq: model.nq(),
        nc: act.num_chambers(),
    };
    let mut data = model.create_data();
    let end = reference.end().to_vec();
    let samples = sample(reference, &ticks, &end);

    // Static pressures at the final point (hold and step feedforward).
    let p_end = algorithms::static_pressures(model, &mut data, &end)
        .map_err(SimError::model(
            "computing the final point's static pressures",
        ))?
        .as_slice()
        .to_vec();

    let ff = &settings.controller.feedforward;
    let p_ff = if ff.enabled {
        let (mut out, rate) =
            planned_or_model_pressures(model, &mut data, reference, &samples, &ticks, &p_end)?;
        for j in 0..n {
            for (i, ch) in act.chambers().iter().enumerate() {
                let x = &mut out[j * ticks.nc + i];
                if ff.lag_compensation {
                    *x += lag_scale * ch.tau_p * rate[j * ticks.nc + i];
                }
                *x = x.clamp(ch.p_min, ch.p_max);
            }
        }
        Some(out)
    } else {
        None
    };

    let tip = reference_tips(model, &mut data, &samples.q, &ticks)?;
    Ok(Prepared {
        n,
        q: samples.q,
        qd: samples.qd,
        p_ff,
        tip,
        span_end: samples.span_end,
    })
}

/// The joint ticks: how many, their period \[s\], and the sizes of a row.
struct Ticks {
    n: usize,
    dt: f64,
    nq: usize,
    nc: usize,
}

/// The reference's joint samples at the ticks (row-major, one row per tick), before the
/// feedforward.
struct Samples {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    /// Planned pressures and rates at the ticks (when the reference carries them); a NaN first
    /// entry of a tick's row marks a hold after the end (the static pressures replace it).
    p_plan: Option<(Vec<f64>, Vec<f64>)>,
    /// The last tick within the reference's span.
    span_end: usize,
}

/// `(q, qd, qdd)` (and the planned pressures) of `reference` at every tick; after the end it
/// holds `end` at rest.
fn sample(reference: &Reference, ticks: &Ticks, end: &[f64]) -> Samples {
    let (n, nq) = (ticks.n, ticks.nq);
    let mut s = Samples {
        q: vec![0.0; n * nq],
        qd: vec![0.0; n * nq],
        qdd: vec![0.0; n * nq],
        p_plan: None,
        span_end: 0,
    };
    match reference {
        Reference::Step { to, .. } => {
            for j in 0..n {
                s.q[j * nq..(j + 1) * nq].copy_from_slice(to);
            }
        }
        Reference::Trajectory(r) => sample_trajectory(r, ticks, end, &mut s),
    }
    s
}

/// A sampled trajectory at the ticks: cubic Hermite between knots (accelerations interpolated
/// linearly when the reference has them), planned pressures linearly with the backward-difference
/// rate of the interval.
fn sample_trajectory(r: &ReferenceTrajectory, ticks: &Ticks, end: &[f64], s: &mut Samples) {
    let Ticks { n, dt, nq, nc } = *ticks;
    let t0 = r.t[0];
    let acc = r.accelerations();
    let planned = r.planned_pressures();
    let rates = r.planned_p_dot();
    let mut pp = planned.map(|_| (vec![0.0; n * nc], vec![0.0; n * nc]));
    let mut k = 0; // interval [t_k, t_{k+1}]
    let last = r.len() - 1;
    for j in 0..n {
        let t = t0 + j as f64 * dt;
        let row = j * nq..(j + 1) * nq;
        if t >= r.t[last] - 1e-12 || last == 0 {
            s.q[row.clone()].copy_from_slice(end);
            if t <= r.t[last] + 1e-9 {
                s.span_end = j;
                s.qd[row.clone()].copy_from_slice(&r.qd[last]);
                if let Some(a) = acc {
                    s.qdd[row].copy_from_slice(&a[last]);
                }
                if let (Some(pp), Some(p)) = (pp.as_mut(), planned) {
                    pp.0[j * nc..(j + 1) * nc].copy_from_slice(&p[last]);
                    if let Some(rt) = rates {
                        pp.1[j * nc..(j + 1) * nc].copy_from_slice(&rt[last]);
                    } else if last > 0 {
                        let h = r.t[last] - r.t[last - 1];
                        for i in 0..nc {
                            pp.1[j * nc + i] = (p[last][i] - p[last - 1][i]) / h;
                        }
                    }
                }
            } else if let Some(pp) = pp.as_mut() {
                // Hold: flagged by NaN, replaced by the static pressures.
                pp.0[j * nc] = f64::NAN;
            }
            continue;
        }
        s.span_end = j;
        while k + 1 < last && t >= r.t[k + 1] {
            k += 1;
        }
        let h = r.t[k + 1] - r.t[k];
        let u = ((t - r.t[k]) / h).clamp(0.0, 1.0);
        for i in 0..nq {
            let (a, b, c) = hermite(r.q[k][i], r.qd[k][i], r.q[k + 1][i], r.qd[k + 1][i], h, u);
            s.q[j * nq + i] = a;
            s.qd[j * nq + i] = b;
            s.qdd[j * nq + i] = match acc {
                Some(ac) => ac[k][i] + u * (ac[k + 1][i] - ac[k][i]),
                None => c,
            };
        }
        if let (Some(pp), Some(p)) = (pp.as_mut(), planned) {
            // Rate on (t_k, t_{k+1}] is knot k+1's backward difference; at t_k exactly
            // it is knot k's.
            let on_knot = u <= 1e-12;
            for i in 0..nc {
                pp.0[j * nc + i] = p[k][i] + u * (p[k + 1][i] - p[k][i]);
                pp.1[j * nc + i] = match (rates, on_knot) {
                    (Some(rt), true) => rt[k][i],
                    (Some(rt), false) => rt[k + 1][i],
                    (None, _) => (p[k + 1][i] - p[k][i]) / h,
                };
            }
        }
    }
    s.p_plan = pp;
}

/// The feedforward's pressures and rates at the ticks, before the lag compensation: the planned
/// ones when the reference carries them (static `p_end` while holding), `p_end` for a step, else
/// the controller model's inverse dynamics of the samples with central-difference rates.
fn planned_or_model_pressures(
    model: &dyn RobotModel,
    data: &mut Data,
    reference: &Reference,
    samples: &Samples,
    ticks: &Ticks,
    p_end: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), SimError> {
    let Ticks { n, dt, nq, nc } = *ticks;
    let mut out = vec![0.0; n * nc];
    let mut rate = vec![0.0; n * nc];
    match (&samples.p_plan, reference) {
        (Some((p, pdot)), _) => {
            out.copy_from_slice(p);
            rate.copy_from_slice(pdot);
            for j in 0..n {
                if out[j * nc].is_nan() {
                    out[j * nc..(j + 1) * nc].copy_from_slice(p_end);
                    rate[j * nc..(j + 1) * nc].iter_mut().for_each(|x| *x = 0.0);
                }
            }
        }
        (None, Reference::Step { .. }) => {
            for j in 0..n {
                out[j * nc..(j + 1) * nc].copy_from_slice(p_end);
            }
        }
        (None, Reference::Trajectory(_)) => {
            // The controller model's inverse dynamics of the resampled reference.
            for j in 0..n {
                let row = j * nq..(j + 1) * nq;
                let p = algorithms::pressures(
                    model,
                    data,
                    &samples.q[row.clone()],
                    &samples.qd[row.clone()],
                    &samples.qdd[row],
                )
                .map_err(SimError::model(format!("feedforward at joint tick {j}")))?;
                out[j * nc..(j + 1) * nc].copy_from_slice(p.as_slice());
            }
            // Central differences (one-sided at the ends).
            for j in 0..n {
                let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
                if b > a {
                    for i in 0..nc {
                        rate[j * nc + i] =
                            (out[b * nc + i] - out[a * nc + i]) / ((b - a) as f64 * dt);
                    }
                }
            }
            for j in (samples.span_end + 1)..n {
                rate[j * nc..(j + 1) * nc].iter_mut().for_each(|x| *x = 0.0);
            }
        }
    }
    Ok((out, rate))
}

/// The reference tip `fk(q)` at every tick \[m\].
fn reference_tips(
    model: &dyn RobotModel,
    data: &mut Data,
    q: &[f64],
    ticks: &Ticks,
) -> Result<Vec<[f64; 3]>, SimError> {
    let nq = ticks.nq;
    let mut tip = Vec::with_capacity(ticks.n);
    for j in 0..ticks.n {
        let t = algorithms::forward_kinematics(model, data, &q[j * nq..(j + 1) * nq])
            .map_err(SimError::model(format!("reference tip at joint tick {j}")))?;
        tip.push([t.position[0], t.position[1], t.position[2]]);
    }
    Ok(tip)
}
