//! The constraint rows of one horizon: their count and layout, the pressure box and rate rows of
//! both layouts ([`RowLayout`]), and the merged two-sided layout.

use super::{HorizonModel, HorizonProblem, Rate};
use crate::settings::RowLayout;

/// Points of the sub-step rate stencil (the derivative of the quartic through them).
pub(super) const RATE_POINTS: usize = 5;

/// The sub-step rate stencil of point `j` (0..=m) of a knot interval: `(point, coefficient)`
/// pairs over the interval's points `0..=m` (point 0 is the previous knot), the derivative at
/// point `j` of the polynomial through the (up to) five points nearest `j` inside the interval:
/// fourth order for `m >= 4` (error `O(h^4)`), the polynomial through all `m + 1` points for
/// smaller `m`. Never across a knot, where the pressure rate jumps. Unused entries have
/// coefficient 0.
pub(super) fn rate_stencil(m: usize, j: usize, h: f64) -> [(usize, f64); RATE_POINTS] {
    let width = (m + 1).min(RATE_POINTS);
    let first = j.saturating_sub(width / 2).min(m + 1 - width);
    let mut st = [(first, 0.0); RATE_POINTS];
    for (t, e) in st.iter_mut().enumerate().take(width) {
        let i = first + t;
        let xj = j as f64;
        let w = if i == j {
            (first..first + width)
                .filter(|&l| l != j)
                .map(|l| 1.0 / (xj - l as f64))
                .sum()
        } else {
            let num: f64 = (first..first + width)
                .filter(|&l| l != i && l != j)
                .map(|l| xj - l as f64)
                .product();
            let den: f64 = (first..first + width)
                .filter(|&l| l != i)
                .map(|l| i as f64 - l as f64)
                .product();
            num / den
        };
        *e = (i, w / h);
    }
    st
}

impl HorizonModel<'_> {
    /// Inequality rows per knot in the full (two rows per bound) layout.
    pub(super) fn full_rows_per_knot(&self) -> usize {
        let (nc, m) = (self.nc, self.substeps);
        match self.layout {
            RowLayout::Knots => 4 * nc + if m > 1 { 2 * nc * (m + 1) } else { 0 },
            RowLayout::Samples => 4 * nc * m,
        }
    }
}

impl HorizonProblem<'_> {
    /// Inequality rows per knot: for [`RowLayout::Knots`] `4 nc`, plus `2 nc (substeps + 1)`
    /// when `substeps > 1`; for [`RowLayout::Samples`] `4 nc substeps`; half of that when the
    /// two sides of each bound are merged into one row.
    pub fn rows_per_knot(&self) -> usize {
        let full = self.model.full_rows_per_knot();
        if self.model.merge { full / 2 } else { full }
    }

    /// Whether the two sides of each bound share one row, `max(upper, lower)`.
    pub fn merged_rows(&self) -> bool {
        self.model.merge
    }

    /// `g` in the merged layout from the full one: row `b nc + c` is the larger of the full rows
    /// `2 b nc + c` (upper side) and `2 b nc + nc + c` (lower side).
    pub(super) fn merge_values(nc: usize, full: &[f64], g: &mut [f64]) {
        for (i, v) in g.iter_mut().enumerate() {
            let (b, c) = (i / nc, i % nc);
            *v = full[2 * b * nc + c].max(full[2 * b * nc + nc + c]);
        }
    }

    /// Sample index of point `j` of interval `k` (`None`: the carried pressure).
    #[inline]
    pub(super) fn point_sample(&self, k: usize, j: usize) -> Option<usize> {
        let m = self.model.substeps;
        if j == 0 {
            if k == 0 { None } else { Some(k * m - 1) }
        } else {
            Some(k * m + j - 1)
        }
    }

    /// Pressure of chamber `c` at sample `smp - back` (`back` = 1 or `substeps`), or the carried
    /// one before the horizon.
    #[inline]
    pub(super) fn p_at(&self, smp: usize, back: usize, c: usize) -> f64 {
        if smp < back {
            self.state.p[c]
        } else {
            self.data.p[(smp - back) * self.model.nc + c]
        }
    }

    /// `(a, b, off_hi, off_lo)` of the rate rows over a spacing `h`: upper row
    /// `a p + b p_prev + off_hi`, lower row `-(a p + b p_prev) + off_lo`; `(a, b)` is also the
    /// rows' derivative.
    #[inline]
    pub(super) fn rate_coeffs(&self, c: usize, h: f64) -> (f64, f64, f64, f64) {
        let m = &self.model;
        match &m.rate {
            Rate::Lag => {
                let s = 1.0 / m.range[c];
                let (a, b) = m.chambers[c].lag_coefficients(h);
                (a * s, b * s, -m.p_hi[c] * s, m.p_lo[c] * s)
            }
            Rate::Box(rt) => {
                let a = 1.0 / (h * rt[c]);
                (a, -a, -1.0, -1.0)
            }
        }
    }

    pub(super) fn ineq_values(&mut self, g: &mut [f64]) {
        if self.model.merge {
            let mut full = std::mem::take(&mut self.data.gfull);
            self.ineq_full(&mut full);
            Self::merge_values(self.model.nc, &full, g);
            self.data.gfull = full;
        } else {
            self.ineq_full(g);
        }
    }

    /// The inequality rows in the full layout (both sides).
    pub(super) fn ineq_full(&self, g: &mut [f64]) {
        match self.model.layout {
            RowLayout::Knots => self.knot_rows(g),
            RowLayout::Samples => self.sample_rows(g),
        }
    }

    /// [`RowLayout::Knots`]: box and rate rows per knot, then the sub-step rate rows.
    fn knot_rows(&self, g: &mut [f64]) {
        let (nc, m) = (self.model.nc, self.model.substeps);
        let rows = self.model.full_rows_per_knot();
        for k in 0..self.model.nk {
            let base = k * rows;
            let ks = self.knot_sample(k);
            for c in 0..nc {
                let p = self.data.p[ks * nc + c];
                let s = 1.0 / self.model.range[c];
                g[base + c] = (p - self.model.p_hi[c]) * s;
                g[base + nc + c] = (self.model.p_lo[c] - p) * s;
                let (a, b, oh, ol) = self.rate_coeffs(c, self.model.dt);
                let pp = self.p_at(ks, m, c);
                g[base + 2 * nc + c] = a * p + b * pp + oh;
                g[base + 3 * nc + c] = -(a * p + b * pp) + ol;
                if m > 1 {
                    let pt = |j: usize| match self.point_sample(k, j) {
                        Some(i) => self.data.p[i * nc + c],
                        None => self.state.p[c],
                    };
                    for j in 0..=m {
                        let pd: f64 = self.model.rate_st[j].iter().map(|&(i, w)| w * pt(i)).sum();
                        let r = base + 4 * nc + 2 * nc * j;
                        let (hi, lo) = self.rate_rows(c, pt(j), pd);
                        g[r + c] = hi;
                        g[r + nc + c] = lo;
                    }
                }
            }
        }
    }

    /// [`RowLayout::Samples`]: box and rate rows per sample, the rate over `dt / substeps` (for
    /// the lag bound the chamber's lag command, [`softplan_model::Chamber::lag_command`]).
    fn sample_rows(&self, g: &mut [f64]) {
        let nc = self.model.nc;
        let h = self.model.dt / self.model.substeps as f64;
        for smp in 0..self.model.nk * self.model.substeps {
            let base = smp * 4 * nc;
            for c in 0..nc {
                let (lo, hi) = (self.model.p_lo[c], self.model.p_hi[c]);
                let s = 1.0 / self.model.range[c];
                let p = self.data.p[smp * nc + c];
                let pp = self.p_at(smp, 1, c);
                g[base + c] = (p - hi) * s;
                g[base + nc + c] = (lo - p) * s;
                let (up, down) = match &self.model.rate {
                    Rate::Lag => {
                        let u = self.model.chambers[c].lag_command(p, pp, h);
                        ((u - hi) * s, (lo - u) * s)
                    }
                    Rate::Box(_) => {
                        let (a, b, oh, ol) = self.rate_coeffs(c, h);
                        (a * p + b * pp + oh, -(a * p + b * pp) + ol)
                    }
                };
                g[base + 2 * nc + c] = up;
                g[base + 3 * nc + c] = down;
            }
        }
    }

    /// Upper and lower rate rows for pressure `p` and rate `pd` of chamber `c`.
    #[inline]
    pub(super) fn rate_rows(&self, c: usize, p: f64, pd: f64) -> (f64, f64) {
        let m = &self.model;
        match &m.rate {
            Rate::Lag => {
                let s = 1.0 / m.range[c];
                let u = m.chambers[c].lag_command_at_rate(p, pd);
                ((u - m.p_hi[c]) * s, (m.p_lo[c] - u) * s)
            }
            Rate::Box(r) => ((pd - r[c]) / r[c], (-r[c] - pd) / r[c]),
        }
    }

    /// `(d row / d p, d row / d pd)` of the upper rate row (the lower one is its negative).
    #[inline]
    pub(super) fn rate_row_weights(&self, c: usize) -> (f64, f64) {
        let m = &self.model;
        match &m.rate {
            Rate::Lag => {
                let s = 1.0 / m.range[c];
                (s, m.chambers[c].tau_p * s)
            }
            Rate::Box(r) => (0.0, 1.0 / r[c]),
        }
    }
}
