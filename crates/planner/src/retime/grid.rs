//! The path grid `0 = s_0 < s_1 < ... < s_N = 1` the retiming discretizes on.
//!
//! Two refinements of a uniform `r = i / N`. Towards both ends, with a pressure-rate bound: the
//! quintic smoothstep `sigma = 10 r^3 - 15 r^4 + 6 r^5`, since a rate-limited start from rest
//! moves as `s ~ t^3` (the pressure, and with it the path acceleration, can only ramp up) and
//! under that law points `s ~ r^3` are equally spaced in time. And where the path bends: the
//! points equidistribute the monitor `m(s) = 1 + |q''(s)| / (K0 L^2)` (`L` the path length, so
//! `|q''| / L^2` is the joint-space curvature, [`K0`] rad^-1), `s = C^-1(sigma)` with `C` the
//! normalized integral of `m`. A plan's joint path can turn sharply where its timing nearly
//! stopped; the pressures needed there change within a small part of the path, and a uniform
//! grid would step over them.

use super::path::Path;

/// How the grid points are spread.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridKind {
    /// Equally spaced in `s`.
    Uniform,
    /// Refined towards both ends (module documentation).
    EndRefined,
}

/// Curvature scale of the monitor [1/rad].
pub const K0: f64 = 2.0;

/// The grid of `n` intervals (`n + 1` points) of `kind`, without a monitor.
pub fn grid(n: usize, kind: GridKind) -> Vec<f64> {
    (0..=n)
        .map(|i| {
            let r = i as f64 / n as f64;
            match kind {
                GridKind::Uniform => r,
                GridKind::EndRefined => r * r * r * (10.0 + r * (-15.0 + 6.0 * r)),
            }
        })
        .collect()
}

/// The grid of `n` intervals of `kind` equidistributing the monitor sampled as `m` on a uniform
/// grid of `m.len()` points over `[0, 1]` (module documentation).
pub fn monitored(n: usize, kind: GridKind, m: &[f64]) -> Vec<f64> {
    let k = m.len() - 1;
    // Cumulative trapezoid of m, normalized.
    let mut cum = vec![0.0; k + 1];
    for j in 0..k {
        cum[j + 1] = cum[j] + 0.5 * (m[j] + m[j + 1]);
    }
    let total = cum[k];
    let mut out = grid(n, kind);
    let mut j = 0;
    for (i, v) in out.iter_mut().enumerate() {
        if i == 0 || i == n {
            continue;
        }
        let target = *v * total;
        while j + 1 < k && cum[j + 1] < target {
            j += 1;
        }
        // Invert the piecewise-quadratic C on [j, j + 1] linearly (m is fine-sampled).
        let w = ((target - cum[j]) / (cum[j + 1] - cum[j])).clamp(0.0, 1.0);
        *v = (j as f64 + w) / k as f64;
    }
    out
}

/// The grid of `n` intervals of `kind` along `path`: [`monitored`] by its curvature.
pub fn along(path: &Path, n: usize, kind: GridKind) -> Vec<f64> {
    let k = (4 * n).max(4000);
    let nq = path.nq();
    let scale = K0 * path.length_rad().powi(2);
    let (mut q, mut dq, mut ddq) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
    let m: Vec<f64> = (0..=k)
        .map(|j| {
            path.eval(j as f64 / k as f64, &mut q, &mut dq, &mut ddq);
            1.0 + ddq.iter().map(|v| v * v).sum::<f64>().sqrt() / scale
        })
        .collect();
    monitored(n, kind, &m)
}

/// `s` with intervals split in two: each interval holding one of the times `at`, with its
/// neighbours on both sides, and each interval longer than `max_dt` [s] (`times` are the grid
/// points' times). Without any such interval, every interval is split.
pub fn refined_around(s: &[f64], times: &[f64], at: &[f64], max_dt: f64) -> Vec<f64> {
    let n = s.len() - 1;
    let mut mark: Vec<bool> = times.windows(2).map(|w| w[1] - w[0] > max_dt).collect();
    for &t in at {
        if !(t > 0.0 && t < times[n]) {
            continue;
        }
        let i = times
            .partition_point(|&x| x <= t)
            .saturating_sub(1)
            .min(n - 1);
        for m in &mut mark[i.saturating_sub(1)..=(i + 1).min(n - 1)] {
            *m = true;
        }
    }
    if !mark.iter().any(|&m| m) {
        mark.iter_mut().for_each(|m| *m = true);
    }
    let mut out = Vec::with_capacity(2 * s.len());
    for i in 0..n {
        out.push(s[i]);
        if mark[i] {
            out.push(0.5 * (s[i] + s[i + 1]));
        }
    }
    out.push(s[n]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grids_run_from_0_to_1_strictly_increasing() {
        for kind in [GridKind::Uniform, GridKind::EndRefined] {
            let s = grid(50, kind);
            assert_eq!((s[0], s[50]), (0.0, 1.0));
            assert!(s.windows(2).all(|w| w[1] > w[0]));
        }
        // A monitor with a bump puts more points under it.
        let m: Vec<f64> = (0..=1000)
            .map(|j| if (450..=550).contains(&j) { 11.0 } else { 1.0 })
            .collect();
        let s = monitored(100, GridKind::Uniform, &m);
        assert_eq!((s[0], s[100]), (0.0, 1.0));
        assert!(s.windows(2).all(|w| w[1] > w[0]));
        let inside = s.iter().filter(|&&x| (0.45..0.55).contains(&x)).count();
        assert!(
            (50..=56).contains(&inside),
            "{inside} points under the bump"
        );
        // Refinement splits the interval of a time and its neighbours.
        let s = [0.0, 0.25, 0.5, 0.75, 1.0];
        let t = [0.0, 1.0, 2.0, 3.0, 4.0];
        let inf = f64::INFINITY;
        assert_eq!(
            refined_around(&s, &t, &[2.5], inf),
            [0.0, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0]
        );
        assert_eq!(refined_around(&s, &t, &[9.0], inf).len(), 9);
        // And an interval that lasts too long.
        let t = [0.0, 1.0, 2.0, 5.0, 6.0];
        assert_eq!(
            refined_around(&s, &t, &[], 2.0),
            [0.0, 0.25, 0.5, 0.625, 0.75, 1.0]
        );
        // Near the ends the refined grid goes as r^3.
        let s = grid(1000, GridKind::EndRefined);
        assert!((s[1] / 1e-9 - 10.0).abs() < 0.02);
        assert!((1.0 - s[999] - s[1]).abs() < 1e-12);
    }
}
