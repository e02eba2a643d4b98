//! The constraint rows of the discretized rate-bounded retiming problem over the profile
//! `x_i = sd^2` at the grid points (`x_0 = x_N = 0`, rest at both ends), each `g(x) <= 0` in Pa,
//! with its gradient in the (at most four) consecutive `x` it depends on; and the duration with
//! its derivatives.
//!
//! The time law is continuous in its acceleration: `x(s)` is the cubic Hermite through the `x_i`
//! with slopes `2 u_i`, where `u_i = x'(s_i) / 2` is the three-point derivative of `x` (one-sided
//! at the ends: `u_0 = x_1 / (2 ds_0)`, `u_N = -x_{N-1} / (2 ds_{N-1})`); `sd = sqrt(x)`,
//! `sdd = x'(s) / 2` (`output.rs` samples this law). The pressures are continuous in time, so a
//! checker differencing them at the control rate sees their true rate. The law is evaluated at
//! the grid points and the interval midpoints (`x_mid = (x_i + x_{i+1}) / 2 + ds (u_i -
//! u_{i+1}) / 4`, `u_mid = 3 (x_{i+1} - x_i) / (4 ds) - (u_i + u_{i+1}) / 4`): between two
//! points alone a cubic can swing (an odd-even pattern of the `x_i` leaves every `u_i` unchanged),
//! the midpoints see the swing. At each evaluation point `e` the pressure is
//! `P_e = a_e u_e + b_e x_e + c_e + d_e sqrt(x_e)`, and the law takes about
//! `dt_e = 2 (s_{e+1} - s_e) / (sqrt(x_e) + sqrt(x_{e+1}))` to the next one. Before the motion and
//! after it the arm rests at its static pressures `c_0` and `c_N`, one control period `h` away.
//! With the margin `m` (a fraction of each chamber's range), `H = p_max - m`, `L = p_min + m`:
//!
//! - pressure box: `L <= P_e <= H` (the constant box has them; the lag bound implies them);
//! - lag bound: the implicit-Euler form of `p + tau_p p_dot` within `[L, H]` between
//!   consecutive points, `(H - P_{e+1}) (1 + kappa dt_e) >= H - P_e` and
//!   `(P_{e+1} - L) (1 + kappa dt_e) >= P_e - L`, with the start step `c_0 -> P_0` and the end
//!   step `P_2N -> c_N` over `h`. `kappa = ln(1 + h / tau_p) / h` (a little below `1/tau_p`) makes
//!   any chain of steps no looser than the checker's one step over `h`: the headroom `H - p` may
//!   shrink by at most `1/(1 + h/tau_p)` per control period. Starting inside `[L, H]`, the lag
//!   bound keeps every pressure inside, so no box rows are needed with it;
//! - constant box: `|P_{e+1} - P_e| <= R dt_e`, start and end steps `|P_0 - c_0|,
//!   |c_N - P_2N| <= R h`.

use super::coefficients::Coefficients;
use super::law::stencil;

/// Which pressure-rate rows the problem has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RateRows {
    /// None: the pressure box only.
    None,
    /// The lag-implied bound.
    Lag,
    /// The constant box.
    Box,
}

/// The bound a row belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Bound {
    /// `P <= H`.
    PressureMax,
    /// `P >= L`.
    PressureMin,
    /// Lag command at its upper bound.
    CommandMax,
    /// Lag command at its lower bound.
    CommandMin,
    /// Constant box, rising.
    RateMax,
    /// Constant box, falling.
    RateMin,
}

/// One row: its bound, chamber, the grid interval it is reported on, the first `x` index of its
/// gradient, its value `g` [Pa] and gradient (entries for `x_first..x_first + 4`).
#[derive(Clone, Copy, Debug)]
pub struct Row {
    /// The bound.
    pub bound: Bound,
    /// The chamber.
    pub chamber: usize,
    /// The grid interval the row is reported on.
    pub interval: usize,
    /// The first `x` index of `grad`.
    pub first: usize,
    /// `g(x)` [Pa]; feasible when `< 0` (strictly, for the barrier).
    pub g: f64,
    /// `dg/dx` at `first..first + 4` [Pa s^2].
    pub grad: [f64; 4],
}

/// The derivatives of one term `dt_e` of the duration: gradient and Hessian in
/// `x_first..x_first + 4`.
#[derive(Clone, Copy, Debug)]
pub struct TimeTerm {
    /// The first `x` index.
    pub first: usize,
    /// Its gradient.
    pub grad: [f64; 4],
    /// Its Hessian (symmetric, row-major 4 x 4).
    pub hess: [[f64; 4]; 4],
}

/// The rows of one problem, with the scratch of one evaluation. The coefficients are those of
/// the evaluation points: grid point `i` is `e = 2 i`, the midpoint of interval `i` is
/// `e = 2 i + 1`.
pub struct Rows<'a> {
    coef: &'a Coefficients,
    /// Grid intervals `N`.
    n: usize,
    kind: RateRows,
    /// `H`, `L` and `p_max - p_min` per chamber [Pa].
    hi: Vec<f64>,
    lo: Vec<f64>,
    range: Vec<f64>,
    /// `kappa` per chamber [1/s] (lag) or the rate `R` [Pa/s] (box).
    rate: Vec<f64>,
    /// The control period [s].
    h: f64,
    /// Per evaluation point: the first `x` index of its stencil, and `x_e`, `u_e` as weights
    /// on `x_first..x_first + 4`.
    first: Vec<usize>,
    wx: Vec<[f64; 4]>,
    wu: Vec<[f64; 4]>,
    /// The same weights with the entries of the fixed ends `x_0`, `x_N` zeroed: the gradient's.
    gx: Vec<[f64; 4]>,
    gu: Vec<[f64; 4]>,
    /// `x` with three zeros after it (every stencil reads four entries).
    padded: Vec<f64>,
    /// Scratch: `x_e`, the pressures and their gradients (in the point's stencil).
    xe: Vec<f64>,
    p: Vec<f64>,
    dp: Vec<[f64; 4]>,
    /// Per pair of consecutive points `(e, e + 1)`: the window start, the two points' offsets in
    /// it, and `x_e`, `x_{e+1}` as weights in the window (fixed ends masked).
    base: Vec<usize>,
    offsets: Vec<(usize, usize)>,
    wpair: Vec<([f64; 4], [f64; 4])>,
    /// Scratch: `dt_e` and its gradient in the pair's window.
    dt: Vec<f64>,
    gdt: Vec<[f64; 4]>,
}

impl<'a> Rows<'a> {
    /// The rows for the bounds `(lo, hi, range)` per chamber (with the margin) and `rate` (lag:
    /// `kappa` [1/s]; box: `R` [Pa/s]; ignored for `RateRows::None`) at control period `h`;
    /// `coef` holds the `2 N + 1` evaluation points.
    pub fn new(
        coef: &'a Coefficients,
        kind: RateRows,
        bounds: (&[f64], &[f64], &[f64]),
        rate: &[f64],
        h: f64,
    ) -> Self {
        let ne = coef.points();
        let n = (ne - 1) / 2;
        let nodes: Vec<f64> = (0..=n).map(|i| coef.s[2 * i]).collect();
        let mut first = Vec::with_capacity(ne);
        let mut wx = Vec::with_capacity(ne);
        let mut wu = Vec::with_capacity(ne);
        for e in 0..ne {
            let (f, x, u) = stencil(&nodes, e);
            first.push(f);
            wx.push(x);
            wu.push(u);
        }
        let mut rows = Rows {
            coef,
            n,
            kind,
            lo: bounds.0.to_vec(),
            hi: bounds.1.to_vec(),
            range: bounds.2.to_vec(),
            rate: rate.to_vec(),
            h,
            gx: Vec::with_capacity(ne),
            gu: Vec::with_capacity(ne),
            padded: vec![0.0; n + 4],
            first,
            wx,
            wu,
            xe: vec![0.0; ne],
            p: vec![0.0; ne * coef.nc],
            dp: vec![[0.0; 4]; ne * coef.nc],
            base: Vec::with_capacity(ne - 1),
            offsets: Vec::with_capacity(ne - 1),
            wpair: Vec::with_capacity(ne - 1),
            dt: vec![0.0; ne - 1],
            gdt: vec![[0.0; 4]; ne - 1],
        };
        for e in 0..ne {
            let f = rows.first[e];
            let mask = |w: &[f64; 4]| {
                let mut m = *w;
                for (j, v) in m.iter_mut().enumerate() {
                    if f + j == 0 || f + j >= n {
                        *v = 0.0;
                    }
                }
                m
            };
            let (gx, gu) = (mask(&rows.wx[e]), mask(&rows.wu[e]));
            rows.gx.push(gx);
            rows.gu.push(gu);
        }
        for e in 0..ne - 1 {
            let base = rows.first[e].min(rows.first[e + 1]);
            rows.base.push(base);
            rows.offsets
                .push((rows.first[e] - base, rows.first[e + 1] - base));
            let pair = (
                rows.place(e, &rows.wx[e], base),
                rows.place(e + 1, &rows.wx[e + 1], base),
            );
            rows.wpair.push(pair);
        }
        rows
    }

    /// Number of chambers.
    pub fn chambers(&self) -> usize {
        self.coef.nc
    }

    /// Chamber `c`'s range `p_max - p_min` [Pa].
    pub fn range(&self, c: usize) -> f64 {
        self.range[c]
    }

    /// Number of rows.
    pub fn count(&self) -> usize {
        let (ne, nc) = (self.coef.points(), self.coef.nc);
        match self.kind {
            RateRows::None => 2 * nc * ne,
            RateRows::Lag => 2 * nc * (ne + 1),
            RateRows::Box => 2 * nc * ne + 2 * nc * (ne + 1),
        }
    }

    /// The evaluation points' `x_e` of the last [`Rows::update`] (all must be `> 0` inside).
    pub fn point_x(&self) -> &[f64] {
        &self.xe
    }

    /// Pressures, their gradients and the times at the profile `x` (`N + 1` values).
    pub fn update(&mut self, x: &[f64]) {
        self.update_with::<true>(x);
    }

    /// Pressures and times at the profile `x`, without gradients (for [`Rows::for_each_value`]).
    pub fn update_values(&mut self, x: &[f64]) {
        self.update_with::<false>(x);
    }

    fn update_with<const GRAD: bool>(&mut self, x: &[f64]) {
        let coef = self.coef;
        let (ne, nc) = (coef.points(), coef.nc);
        self.padded[..x.len()].copy_from_slice(x);
        for e in 0..ne {
            let f = self.first[e];
            let v = &self.padded[f..f + 4];
            let (wx, wu) = (&self.wx[e], &self.wu[e]);
            let xe = (wx[0] * v[0] + wx[1] * v[1] + wx[2] * v[2] + wx[3] * v[3]).max(0.0);
            let ue = wu[0] * v[0] + wu[1] * v[1] + wu[2] * v[2] + wu[3] * v[3];
            self.xe[e] = xe;
            let r = xe.sqrt();
            let half_inv_r = if r > 0.0 { 0.5 / r } else { 0.0 };
            let (gx, gu) = (self.gx[e], self.gu[e]);
            for c in 0..nc {
                let k = e * nc + c;
                let (a, b, d) = (coef.a[k], coef.b[k], coef.d[k]);
                self.p[k] = a * ue + b * xe + coef.c[k] + d * r;
                if GRAD {
                    let dx = b + d * half_inv_r;
                    self.dp[k] = [
                        a * gu[0] + dx * gx[0],
                        a * gu[1] + dx * gx[1],
                        a * gu[2] + dx * gx[2],
                        a * gu[3] + dx * gx[3],
                    ];
                }
            }
        }
        for e in 0..ne - 1 {
            let ds = coef.s[e + 1] - coef.s[e];
            let (r0, r1) = (self.xe[e].sqrt(), self.xe[e + 1].sqrt());
            let sum = r0 + r1;
            self.dt[e] = 2.0 * ds / sum;
            if GRAD {
                let g = |r: f64| if r > 0.0 { -ds / (sum * sum * r) } else { 0.0 };
                let (g0, g1) = (g(r0), g(r1));
                let (wa, wb) = &self.wpair[e];
                self.gdt[e] = [
                    g0 * wa[0] + g1 * wb[0],
                    g0 * wa[1] + g1 * wb[1],
                    g0 * wa[2] + g1 * wb[2],
                    g0 * wa[3] + g1 * wb[3],
                ];
            }
        }
    }

    /// Point `e`'s weights `w` placed relative to `base`, masked to the free `x`.
    fn place(&self, e: usize, w: &[f64; 4], base: usize) -> [f64; 4] {
        let mut out = [0.0; 4];
        let off = self.first[e] - base;
        for j in 0..4 - off {
            let v = self.first[e] + j;
            if v != 0 && v < self.n {
                out[off + j] = w[j];
            }
        }
        out
    }

    /// Point `e`'s pressure gradient of chamber `c` shifted by `off` entries.
    #[inline]
    fn shifted(&self, e: usize, c: usize, off: usize) -> [f64; 4] {
        let g = &self.dp[e * self.coef.nc + c];
        if off == 0 {
            *g
        } else {
            [0.0, g[0], g[1], g[2]]
        }
    }

    /// Every term of the duration at the last [`Rows::update`].
    pub fn for_each_time(&self, mut f: impl FnMut(TimeTerm)) {
        for e in 0..self.dt.len() {
            let base = self.base[e];
            let (wa, wb) = self.wpair[e];
            let ds = self.coef.s[e + 1] - self.coef.s[e];
            let (r0, r1) = (self.xe[e].sqrt(), self.xe[e + 1].sqrt());
            let sum = r0 + r1;
            // d2 dt / dx_e^2 etc. of dt = 2 ds / (sqrt(x_e) + sqrt(x_{e+1})).
            let h2 = |r: f64| {
                if r > 0.0 {
                    ds * (1.0 / (sum.powi(3) * r * r) + 0.5 / (sum * sum * r.powi(3)))
                } else {
                    0.0
                }
            };
            let hab = if r0 > 0.0 && r1 > 0.0 {
                ds / (sum.powi(3) * r0 * r1)
            } else {
                0.0
            };
            let (haa, hbb) = (h2(r0), h2(r1));
            let mut hess = [[0.0; 4]; 4];
            for p in 0..4 {
                for q in 0..4 {
                    hess[p][q] = haa * wa[p] * wa[q]
                        + hbb * wb[p] * wb[q]
                        + hab * (wa[p] * wb[q] + wb[p] * wa[q]);
                }
            }
            f(TimeTerm {
                first: base,
                grad: self.gdt[e],
                hess,
            });
        }
    }

    /// The terms `dt_e` of the last [`Rows::update`] [s].
    #[cfg(test)]
    fn interval_times_for_test(&self) -> Vec<f64> {
        self.dt.clone()
    }

    /// The duration `sum dt_e` at the last [`Rows::update`] [s].
    pub fn duration(&self) -> f64 {
        self.dt.iter().sum()
    }

    /// Every row at the last [`Rows::update`], in a fixed order.
    pub fn for_each(&self, f: impl FnMut(Row)) {
        self.rows_with::<true>(f);
    }

    /// Every row's value at the last [`Rows::update_values`] (or [`Rows::update`]), in the order
    /// of [`Rows::for_each`]; the rows' gradients are zero.
    pub fn for_each_value(&self, f: impl FnMut(Row)) {
        self.rows_with::<false>(f);
    }

    fn rows_with<const GRAD: bool>(&self, mut f: impl FnMut(Row)) {
        let (ne, nc) = (self.coef.points(), self.coef.nc);
        if self.kind != RateRows::Lag {
            for e in 0..ne {
                for c in 0..nc {
                    let p = self.p[e * nc + c];
                    let first = self.first[e];
                    let gp = self.shifted(e, c, 0);
                    let row = |bound, g, grad| Row {
                        bound,
                        chamber: c,
                        interval: (e / 2).min(self.n - 1),
                        first,
                        g,
                        grad,
                    };
                    f(row(Bound::PressureMax, p - self.hi[c], gp));
                    f(row(Bound::PressureMin, self.lo[c] - p, neg(gp)));
                }
            }
        }
        if self.kind == RateRows::None {
            return;
        }
        for c in 0..nc {
            self.end_steps(c, &mut f);
            for e in 0..ne - 1 {
                self.step_rows::<GRAD>(e, c, &mut f);
            }
        }
    }

    /// The start step `c_0 -> P_0` and end step `P_2N -> c_N` of chamber `c`, over `h`.
    fn end_steps(&self, c: usize, f: &mut impl FnMut(Row)) {
        let (ne, nc) = (self.coef.points(), self.coef.nc);
        let last = ne - 1;
        let (c0, cn) = (self.coef.c[c], self.coef.c[last * nc + c]);
        let (p0, pn) = (self.p[c], self.p[last * nc + c]);
        let (f0, fnl) = (self.first[0], self.first[last]);
        let (g0, gn) = (self.shifted(0, c, 0), self.shifted(last, c, 0));
        let (hi, lo) = (self.hi[c], self.lo[c]);
        let n = self.n;
        let row = |bound, interval, first, g, grad| Row {
            bound,
            chamber: c,
            interval,
            first,
            g,
            grad,
        };
        if self.kind == RateRows::Lag {
            let e = 1.0 + self.rate[c] * self.h;
            f(row(
                Bound::CommandMax,
                0,
                f0,
                (hi - c0) - (hi - p0) * e,
                scale(g0, e),
            ));
            f(row(
                Bound::CommandMin,
                0,
                f0,
                (c0 - lo) - (p0 - lo) * e,
                scale(g0, -e),
            ));
            f(row(
                Bound::CommandMax,
                n - 1,
                fnl,
                (hi - pn) - (hi - cn) * e,
                neg(gn),
            ));
            f(row(
                Bound::CommandMin,
                n - 1,
                fnl,
                (pn - lo) - (cn - lo) * e,
                gn,
            ));
        } else {
            let rh = self.rate[c] * self.h;
            f(row(Bound::RateMax, 0, f0, (p0 - c0) - rh, g0));
            f(row(Bound::RateMin, 0, f0, (c0 - p0) - rh, neg(g0)));
            f(row(Bound::RateMax, n - 1, fnl, (cn - pn) - rh, neg(gn)));
            f(row(Bound::RateMin, n - 1, fnl, (pn - cn) - rh, gn));
        }
    }

    /// The rate rows from point `e` to `e + 1` (in `dt_e`), chamber `c`.
    fn step_rows<const GRAD: bool>(&self, e: usize, c: usize, f: &mut impl FnMut(Row)) {
        let nc = self.coef.nc;
        let (pa, pb) = (self.p[e * nc + c], self.p[(e + 1) * nc + c]);
        let base = self.base[e];
        let (oa, ob) = self.offsets[e];
        let (ga, gb, gdt) = if GRAD {
            (
                self.shifted(e, c, oa),
                self.shifted(e + 1, c, ob),
                self.gdt[e],
            )
        } else {
            ([0.0; 4], [0.0; 4], [0.0; 4])
        };
        let dt = self.dt[e];
        let row = |bound, g, grad| Row {
            bound,
            chamber: c,
            interval: e / 2,
            first: base,
            g,
            grad,
        };
        if self.kind == RateRows::Lag {
            let k = self.rate[c];
            let en = 1.0 + k * dt;
            let (hi, lo) = (self.hi[c], self.lo[c]);
            let g_up = (hi - pa) - (hi - pb) * en;
            f(row(
                Bound::CommandMax,
                g_up,
                comb(ga, -1.0, gb, en, gdt, -(hi - pb) * k),
            ));
            let g_lo = (pa - lo) - (pb - lo) * en;
            f(row(
                Bound::CommandMin,
                g_lo,
                comb(ga, 1.0, gb, -en, gdt, -(pb - lo) * k),
            ));
        } else {
            let r = self.rate[c];
            f(row(
                Bound::RateMax,
                (pb - pa) - r * dt,
                comb(gb, 1.0, ga, -1.0, gdt, -r),
            ));
            f(row(
                Bound::RateMin,
                (pa - pb) - r * dt,
                comb(ga, 1.0, gb, -1.0, gdt, -r),
            ));
        }
    }
}

#[inline(always)]
fn neg(v: [f64; 4]) -> [f64; 4] {
    [-v[0], -v[1], -v[2], -v[3]]
}

#[inline(always)]
fn scale(v: [f64; 4], k: f64) -> [f64; 4] {
    [k * v[0], k * v[1], k * v[2], k * v[3]]
}

/// `kx x + ky y + kz z`.
#[inline(always)]
fn comb(x: [f64; 4], kx: f64, y: [f64; 4], ky: f64, z: [f64; 4], kz: f64) -> [f64; 4] {
    [
        kx * x[0] + ky * y[0] + kz * z[0],
        kx * x[1] + ky * y[1] + kz * z[1],
        kx * x[2] + ky * y[2] + kz * z[2],
        kx * x[3] + ky * y[3] + kz * z[3],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::retime::law::{evaluation_grid, point_accelerations};

    /// Two chambers with varying coefficients (damping included) on the evaluation points of a
    /// 6-interval grid.
    fn coef() -> Coefficients {
        let n = 6;
        let nodes: Vec<f64> = (0..=n).map(|i| (i as f64 / n as f64).powf(1.3)).collect();
        let s = evaluation_grid(&nodes);
        let ne = s.len();
        let f = |e: usize, c: usize, k: f64| k * (1.0 + 0.3 * (e as f64 + 2.0 * c as f64).sin());
        let mut a = vec![0.0; 2 * ne];
        let (mut b, mut cc, mut d) = (a.clone(), a.clone(), a.clone());
        for e in 0..ne {
            for c in 0..2 {
                a[e * 2 + c] = f(e, c, if c == 0 { 4e4 } else { -3e4 });
                b[e * 2 + c] = f(e, c, 2e4);
                cc[e * 2 + c] = f(e, c, 1.5e5);
                d[e * 2 + c] = f(e, c, 5e3);
            }
        }
        Coefficients {
            nc: 2,
            nq: 1,
            s,
            a,
            b,
            c: cc,
            d,
            dq: vec![1.0; ne],
        }
    }

    #[test]
    fn midpoints_are_the_hermite_law_and_gradients_match_central_differences() {
        let coef = coef();
        let x: Vec<f64> = (0..=6)
            .map(|i| {
                if i == 0 || i == 6 {
                    0.0
                } else {
                    0.2 + 0.05 * i as f64
                }
            })
            .collect();
        let nodes: Vec<f64> = (0..=6).map(|i| coef.s[2 * i]).collect();
        // The midpoint stencil against the cubic Hermite with slopes 2 u_i.
        let u = point_accelerations(&nodes, &x);
        for i in 0..6 {
            let (f, wx, wu) = stencil(&nodes, 2 * i + 1);
            let val = |w: &[f64; 4]| {
                (0..4)
                    .map(|k| w[k] * x.get(f + k).copied().unwrap_or(0.0))
                    .sum::<f64>()
            };
            let h = nodes[i + 1] - nodes[i];
            let xm = 0.5 * (x[i] + x[i + 1]) + h * (2.0 * u[i] - 2.0 * u[i + 1]) / 8.0;
            let dxm = 1.5 * (x[i + 1] - x[i]) / h - 0.25 * (2.0 * u[i] + 2.0 * u[i + 1]);
            assert!((val(&wx) - xm).abs() < 1e-12 && (val(&wu) - 0.5 * dxm).abs() < 1e-9);
        }
        let (lo, hi, range) = ([3e3, 3e3], [3.07e5, 3.07e5], [3.1e5, 3.1e5]);
        for (kind, rate) in [
            (RateRows::None, [0.0, 0.0]),
            (RateRows::Lag, [4.9, 2.0]),
            (RateRows::Box, [1e6, 4e5]),
        ] {
            let mut rows = Rows::new(&coef, kind, (&lo, &hi, &range), &rate, 0.005);
            rows.update(&x);
            let mut base = Vec::new();
            rows.for_each(|r| base.push(r));
            assert_eq!(base.len(), rows.count());
            let mut times = Vec::new();
            rows.for_each_time(|t| times.push(t));
            for v in 1..6 {
                let e = 1e-7;
                let mut value = |dx: f64| {
                    let mut y = x.clone();
                    y[v] += dx;
                    rows.update(&y);
                    let mut g = Vec::new();
                    rows.for_each(|r| g.push(r.g));
                    let mut t = Vec::new();
                    let dts = rows.interval_times_for_test();
                    rows.for_each_time(|r| t.push((0.0, r.grad, r.first)));
                    for (k, v) in dts.iter().enumerate() {
                        t[k].0 = *v;
                    }
                    (g, t)
                };
                let ((gp, tp), (gm, tm)) = (value(e), value(-e));
                let entry = |first: usize, g: &[f64; 4]| {
                    if (first..first + 4).contains(&v) {
                        g[v - first]
                    } else {
                        0.0
                    }
                };
                for (k, r) in base.iter().enumerate() {
                    let fd = (gp[k] - gm[k]) / (2.0 * e);
                    let an = entry(r.first, &r.grad);
                    assert!(
                        (fd - an).abs() <= 1e-6 * (1.0 + fd.abs()),
                        "{kind:?} row {k} {:?} x{v}: fd {fd} vs {an}",
                        r.bound
                    );
                }
                for (k, t) in times.iter().enumerate() {
                    let fd = (tp[k].0 - tm[k].0) / (2.0 * e);
                    assert!((fd - entry(t.first, &t.grad)).abs() <= 1e-6 * (1.0 + fd.abs()));
                    // The Hessian row of v: central differences of the gradient.
                    if (t.first..t.first + 4).contains(&v) {
                        for q in 0..4 {
                            let fd2 = (tp[k].1[q] - tm[k].1[q]) / (2.0 * e);
                            let an2 = t.hess[v - t.first][q];
                            assert!(
                                (fd2 - an2).abs() <= 1e-5 * (1.0 + fd2.abs()),
                                "term {k} x{v} q{q}: {fd2} vs {an2}"
                            );
                        }
                    }
                }
            }
        }
    }
}
