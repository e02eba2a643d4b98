//! Where the rate part's barrier method starts: a strictly feasible profile, either a smoothed
//! and slowed copy of the second-order optimum, or (after a grid refinement) the last grid's
//! solution carried to the new grid.

use super::law;
use super::rows::Rows;

/// The solution of the last grid, carried to the refined one.
pub struct Warm {
    /// The last grid.
    pub s: Vec<f64>,
    /// Its profile.
    pub x: Vec<f64>,
    /// The barrier's last gap bound [s].
    pub gap_s: f64,
}

/// The carried solution `w` on the grid `s`, slowed by the first of a few factors at which every
/// row holds strictly, with the barrier's restart gap (ten times the last one); `None` when
/// none works.
pub fn warm_start(
    rows: &mut Rows<'_>,
    w: &Warm,
    s: &[f64],
    cap: &[f64],
) -> Option<(Vec<f64>, f64)> {
    let n = s.len() - 1;
    let carried = law::law_at(&w.s, &w.x, s);
    for lambda in [0.995, 0.98, 0.95, 0.9, 0.8, 0.65, 0.5] {
        let x: Vec<f64> = (0..=n)
            .map(|i| {
                if i == 0 || i == n {
                    0.0
                } else {
                    lambda * carried[i]
                }
            })
            .collect();
        if strictly_feasible(rows, &x, cap) {
            return Some((x, 10.0 * w.gap_s));
        }
    }
    None
}

/// Every row strictly inside, the law positive, under the caps.
fn strictly_feasible(rows: &mut Rows<'_>, x: &[f64], cap: &[f64]) -> bool {
    let n = x.len() - 1;
    if !(1..n).all(|i| x[i] > 0.0 && x[i] < cap[i]) {
        return false;
    }
    rows.update_values(x);
    let mut ok = rows.point_x()[1..2 * n].iter().all(|&v| v > 0.0);
    rows.for_each_value(|r| ok &= r.g < 0.0);
    ok
}

/// A strictly feasible start for the barrier method: a smooth copy of the second-order profile
/// `x2`, slowed. Smooth: `sqrt(x)` eroded (each point the smallest of its five neighbours, so a
/// forced slow-down keeps its width), floored at a thousandth of its top and averaged twice over
/// five neighbours, so the cubic law through the points cannot swing below zero. Slowed: by the
/// largest factor `2^-k` at which every row holds strictly, bisected up a few steps, taken at 0.8
/// of the largest strictly feasible one found. If no factor works, the same search on the shape
/// `s (1 - s)` (a slow parabolic law whose acceleration is bounded everywhere).
pub fn feasible_start(rows: &mut Rows<'_>, x2: &[f64], cap: &[f64], s: &[f64]) -> Option<Vec<f64>> {
    let n = x2.len() - 1;
    let r: Vec<f64> = x2.iter().map(|v| v.max(0.0).sqrt()).collect();
    let window = |i: usize| (i.saturating_sub(2).max(1), (i + 2).min(n - 1));
    let eroded: Vec<f64> = (0..=n)
        .map(|i| {
            let (a, b) = window(i);
            r[a..=b].iter().fold(f64::INFINITY, |m, &v| m.min(v))
        })
        .collect();
    let top = eroded[1..n].iter().fold(0.0_f64, |m, &v| m.max(v));
    let mut smooth: Vec<f64> = eroded.iter().map(|&v| v.max(1e-3 * top)).collect();
    for _ in 0..2 {
        smooth = (0..=n)
            .map(|i| {
                let (a, b) = window(i);
                smooth[a..=b].iter().sum::<f64>() / (b + 1 - a) as f64
            })
            .collect();
    }
    let from_x2: Vec<f64> = (0..=n)
        .map(|i| {
            if i == 0 || i == n {
                0.0
            } else {
                smooth[i] * smooth[i]
            }
        })
        .collect();
    let parabola: Vec<f64> = s.iter().map(|&v| top * top * v * (1.0 - v)).collect();
    if top > 0.0
        && let Some(x) = slowed(rows, &from_x2, cap)
    {
        return Some(x);
    }
    slowed(rows, &parabola, cap)
}

/// `shape` slowed by the largest strictly feasible factor found (see [`feasible_start`]).
fn slowed(rows: &mut Rows<'_>, shape: &[f64], cap: &[f64]) -> Option<Vec<f64>> {
    let scaled = |lambda: f64| -> Vec<f64> { shape.iter().map(|&v| lambda * v).collect() };
    let mut feasible = |x: &[f64]| strictly_feasible(rows, x, cap);
    let mut lo = None;
    let mut hi = 1.0_f64;
    for k in 0..60 {
        let lambda = 0.5_f64.powi(k);
        if feasible(&scaled(lambda)) {
            lo = Some(lambda);
            break;
        }
        hi = lambda;
    }
    let mut lo = lo?;
    for _ in 0..6 {
        let mid = (lo * hi).sqrt();
        if feasible(&scaled(mid)) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let x = scaled(0.8 * lo);
    if feasible(&x) {
        Some(x)
    } else {
        Some(scaled(lo))
    }
}
