//! The constraint rows of one horizon: their count and layout, the pressure and rate rows, the
//! merged two-sided layout, and their Jacobian.

use super::{HorizonProblem, Rate};

/// Points of the sub-step rate stencil (the derivative of the quartic through them).
pub(super) const RATE_POINTS: usize = 5;

impl HorizonProblem<'_> {
    /// Inequality rows per knot: `4 nc`, plus `2 nc (substeps + 1)` when `substeps > 1`; half of
    /// that when the two sides of each bound are merged into one row.
    pub fn rows_per_knot(&self) -> usize {
        let full = self.full_rows_per_knot();
        if self.c.merge { full / 2 } else { full }
    }

    pub(super) fn full_rows_per_knot(&self) -> usize {
        4 * self.c.nc
            + if self.c.m > 1 {
                2 * self.c.nc * (self.c.m + 1)
            } else {
                0
            }
    }

    /// Whether the two sides of each bound share one row, `max(upper, lower)`.
    pub fn merged_rows(&self) -> bool {
        self.c.merge
    }

    /// `g` in the merged layout from the full one: row `b nc + c` is the larger of the full rows
    /// `2 b nc + c` (upper side) and `2 b nc + nc + c` (lower side).
    pub(super) fn merge_values(nc: usize, full: &[f64], g: &mut [f64]) {
        for (i, v) in g.iter_mut().enumerate() {
            let (b, c) = (i / nc, i % nc);
            *v = full[2 * b * nc + c].max(full[2 * b * nc + nc + c]);
        }
    }

    /// The sub-step rate stencil of point `j` (0..=m) of a segment: `(point, coefficient)` pairs
    /// over the segment's points `0..=m` (point 0 is the previous knot), the derivative at point
    /// `j` of the polynomial through the (up to) five points nearest `j` inside the segment:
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

    /// Sample index of point `j` of segment `k` (`None`: the carried pressure).
    #[inline]
    pub(super) fn point_sample(&self, k: usize, j: usize) -> Option<usize> {
        if j == 0 {
            if k == 0 { None } else { Some(k * self.c.m - 1) }
        } else {
            Some(k * self.c.m + j - 1)
        }
    }
    /// `X_k - X_{k-1}` of coordinate `i` at the cached `x` (the R term).
    #[inline]
    pub(super) fn x_diff(&self, k: usize, i: usize) -> f64 {
        let nq = self.c.nq;
        let prev = if k == 0 {
            self.state.x[0][i]
        } else {
            self.d.cx[(k - 1) * nq + i]
        };
        self.d.cx[k * nq + i] - prev
    }

    /// Pressure of chamber `c` at sample `smp - back` (`back` = 1 or `m`), or the carried one
    /// before the horizon.
    #[inline]
    pub(super) fn p_at(&self, smp: usize, back: usize, c: usize) -> f64 {
        if smp < back {
            self.state.p[c]
        } else {
            self.d.sp[(smp - back) * self.c.nc + c]
        }
    }

    /// `(a, b, off_hi, off_lo)` of the rate rows over a spacing `h`: upper row
    /// `a p + b p_prev + off_hi`, lower row `-(a p + b p_prev) + off_lo`.
    #[inline]
    pub(super) fn rate_coeffs(&self, c: usize, h: f64) -> (f64, f64, f64, f64) {
        match &self.c.rate {
            Rate::Lag => {
                let s = 1.0 / self.c.range[c];
                let r = self.c.tau_p[c] / h;
                (
                    (1.0 + r) * s,
                    -r * s,
                    -self.c.p_hi[c] * s,
                    self.c.p_lo[c] * s,
                )
            }
            Rate::Box(rt) => {
                let a = 1.0 / (h * rt[c]);
                (a, -a, -1.0, -1.0)
            }
        }
    }

    pub(super) fn ineq_values(&mut self, g: &mut [f64]) {
        if self.c.merge {
            let mut full = std::mem::take(&mut self.d.gfull);
            self.ineq_full(&mut full);
            Self::merge_values(self.c.nc, &full, g);
            self.d.gfull = full;
        } else {
            self.ineq_full(g);
        }
    }

    /// The inequality rows in the full layout (both sides).
    pub(super) fn ineq_full(&self, g: &mut [f64]) {
        let (nc, m) = (self.c.nc, self.c.m);
        let rows = self.full_rows_per_knot();
        for k in 0..self.c.nk {
            let base = k * rows;
            let ks = self.knot_sample(k);
            for c in 0..nc {
                let p = self.d.sp[ks * nc + c];
                let s = 1.0 / self.c.range[c];
                g[base + c] = (p - self.c.p_hi[c]) * s;
                g[base + nc + c] = (self.c.p_lo[c] - p) * s;
                let (a, b, oh, ol) = self.rate_coeffs(c, self.c.dt);
                let pp = self.p_at(ks, m, c);
                g[base + 2 * nc + c] = a * p + b * pp + oh;
                g[base + 3 * nc + c] = -(a * p + b * pp) + ol;
                if m > 1 {
                    let pt = |j: usize| match self.point_sample(k, j) {
                        Some(i) => self.d.sp[i * nc + c],
                        None => self.state.p[c],
                    };
                    for j in 0..=m {
                        let pd: f64 = self.c.rate_st[j].iter().map(|&(i, w)| w * pt(i)).sum();
                        let r = base + 4 * nc + 2 * nc * j;
                        let (hi, lo) = self.rate_rows(c, pt(j), pd);
                        g[r + c] = hi;
                        g[r + nc + c] = lo;
                    }
                }
            }
        }
    }

    /// Upper and lower rate rows for pressure `p` and rate `pd` of chamber `c`.
    #[inline]
    pub(super) fn rate_rows(&self, c: usize, p: f64, pd: f64) -> (f64, f64) {
        match &self.c.rate {
            Rate::Lag => {
                let s = 1.0 / self.c.range[c];
                let u = p + self.c.tau_p[c] * pd;
                ((u - self.c.p_hi[c]) * s, (self.c.p_lo[c] - u) * s)
            }
            Rate::Box(r) => ((pd - r[c]) / r[c], (-r[c] - pd) / r[c]),
        }
    }

    /// `(d row / d p, d row / d pd)` of the upper rate row (the lower one is its negative).
    #[inline]
    pub(super) fn rate_row_weights(&self, c: usize) -> (f64, f64) {
        match &self.c.rate {
            Rate::Lag => {
                let s = 1.0 / self.c.range[c];
                (s, self.c.tau_p[c] * s)
            }
            Rate::Box(r) => (0.0, 1.0 / r[c]),
        }
    }
}
