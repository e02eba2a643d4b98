//! The constraint rows of the discretized retiming problem over the profile `x_i = sd^2` at the
//! grid points (`x_0 = x_N = 0`, rest at both ends), each `g(x) <= 0` in Pa, with its gradient
//! in the (at most three) consecutive `x` it depends on.
//!
//! The time law is TOPP-RA's: `sdd = u_i = (x_{i+1} - x_i) / (2 ds_i)` on interval `i`, which it
//! crosses in `dt_i = 2 ds_i / (sqrt(x_i) + sqrt(x_{i+1}))`. The pressure at point `i` (the
//! start of interval `i`) is `P_i = a_i u_i + b_i x_i + c_i + d_i sqrt(x_i)`; at the last point
//! `P_N = a_N u_{N-1} + c_N`. Before the motion and after it the arm rests at its static
//! pressures `c_0` and `c_N`, one control period `h` away. With the margin `m` (a fraction of
//! each chamber's range), `H = p_max - m`, `L = p_min + m`:
//!
//! - pressure box: `L <= P_i <= H` (pressure limits only, and the constant box);
//! - lag bound: the implicit-Euler form of `p + tau_p p_dot` within `[L, H]` between
//!   consecutive pressures, `(H - P_{i+1}) (1 + kappa dt_i) >= H - P_i` and
//!   `(P_{i+1} - L) (1 + kappa dt_i) >= P_i - L`, with the start step `c_0 -> P_0` and the end
//!   step `P_N -> c_N` over `h`. `kappa = ln(1 + h / tau_p) / h` (a little below `1/tau_p`) makes
//!   any chain of steps no looser than the checker's one step over `h`: the headroom
//!   `H - p` may shrink by at most `1/(1 + h/tau_p)` per control period. The lag bound keeps
//!   every pressure inside `[L, H]`, so no box rows are needed with it;
//! - constant box: `|P_{i+1} - P_i| <= R dt_i`, start and end steps `|P_0 - c_0|, |c_N - P_N|
//!   <= R h`.

use super::coefficients::Coefficients;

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

/// One row: its bound, chamber, the interval it is reported on, the first `x` index of its
/// gradient, its value `g` [Pa] and gradient (entries for `x_first`, `x_first+1`, `x_first+2`).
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
    /// `dg/dx` at `first..first + 3` [Pa s^2].
    pub grad: [f64; 3],
}

/// The rows of one problem, with the scratch of one evaluation.
pub struct Rows<'a> {
    coef: &'a Coefficients,
    kind: RateRows,
    /// `H`, `L` and `p_max - p_min` per chamber [Pa].
    hi: Vec<f64>,
    lo: Vec<f64>,
    range: Vec<f64>,
    /// `kappa` per chamber [1/s] (lag) or the rate `R` [Pa/s] (box).
    rate: Vec<f64>,
    /// The control period [s].
    h: f64,
    p: Vec<f64>,
    dp: Vec<[f64; 2]>,
    dt: Vec<f64>,
    ddt: Vec<[f64; 2]>,
}

impl<'a> Rows<'a> {
    /// The rows for the bounds `lo`, `hi` (with the margin), range per chamber, and `rate` (lag:
    /// `kappa` [1/s]; box: `R` [Pa/s]; ignored for `RateRows::None`) with control period `h`.
    pub fn new(
        coef: &'a Coefficients,
        kind: RateRows,
        bounds: (&[f64], &[f64], &[f64]),
        rate: &[f64],
        h: f64,
    ) -> Self {
        let n = coef.points();
        Rows {
            coef,
            kind,
            lo: bounds.0.to_vec(),
            hi: bounds.1.to_vec(),
            range: bounds.2.to_vec(),
            rate: rate.to_vec(),
            h,
            p: vec![0.0; n * coef.nc],
            dp: vec![[0.0; 2]; n * coef.nc],
            dt: vec![0.0; n - 1],
            ddt: vec![[0.0; 2]; n - 1],
        }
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
        let (np, nc) = (self.coef.points(), self.coef.nc);
        match self.kind {
            RateRows::None => 2 * nc * np,
            RateRows::Lag => 2 * nc * (np + 1),
            RateRows::Box => 2 * nc * np + 2 * nc * (np + 1),
        }
    }

    /// The interval times `dt_i` of the last [`Rows::update`] [s].
    pub fn interval_times(&self) -> &[f64] {
        &self.dt
    }

    /// Their gradients `(d dt_i / d x_i, d dt_i / d x_{i+1})` (zero for the fixed ends).
    pub fn interval_time_gradients(&self) -> &[[f64; 2]] {
        &self.ddt
    }

    /// Pressures, their gradients and the interval times at the profile `x` (`N + 1` values).
    pub fn update(&mut self, x: &[f64]) {
        let coef = self.coef;
        let (n, nc, s) = (coef.points() - 1, coef.nc, &coef.s);
        for i in 0..n {
            let ds = s[i + 1] - s[i];
            let (r0, r1) = (x[i].max(0.0).sqrt(), x[i + 1].max(0.0).sqrt());
            let sum = r0 + r1;
            self.dt[i] = 2.0 * ds / sum;
            let g = |r: f64, fixed: bool| {
                if fixed || r == 0.0 {
                    0.0
                } else {
                    -ds / (sum * sum * r)
                }
            };
            self.ddt[i] = [g(r0, i == 0), g(r1, i + 1 == n)];
            let u = (x[i + 1] - x[i]) / (2.0 * ds);
            for c in 0..nc {
                let k = i * nc + c;
                let (a, b, d) = (coef.a[k], coef.b[k], coef.d[k]);
                self.p[k] = a * u + b * x[i] + coef.c[k] + d * r0;
                let damp = if i == 0 || r0 == 0.0 { 0.0 } else { d / (2.0 * r0) };
                let d0 = if i == 0 { 0.0 } else { -a / (2.0 * ds) + b + damp };
                let d1 = if i + 1 == n { 0.0 } else { a / (2.0 * ds) };
                self.dp[k] = [d0, d1];
            }
        }
        // The last point, with the last interval's acceleration (x_N = 0).
        let ds = s[n] - s[n - 1];
        let u = (x[n] - x[n - 1]) / (2.0 * ds);
        for c in 0..nc {
            let k = n * nc + c;
            self.p[k] = coef.a[k] * u + coef.c[k];
            let d0 = if n == 1 { 0.0 } else { -coef.a[k] / (2.0 * ds) };
            self.dp[k] = [d0, 0.0];
        }
    }

    /// The first `x` index of point `i`'s pressure gradient (`i`, or `N - 1` for the last).
    fn first(&self, i: usize) -> usize {
        let n = self.coef.points() - 1;
        if i == n { n - 1 } else { i }
    }

    /// Point `i`'s pressure gradient of chamber `c`, placed relative to `base` (3 entries).
    fn grad_p(&self, i: usize, c: usize, base: usize) -> [f64; 3] {
        let mut out = [0.0; 3];
        let off = self.first(i) - base;
        let d = self.dp[i * self.coef.nc + c];
        out[off] += d[0];
        out[off + 1] += d[1];
        out
    }

    /// Every row at the last [`Rows::update`], in a fixed order.
    pub fn for_each(&self, mut f: impl FnMut(Row)) {
        let (n, nc) = (self.coef.points() - 1, self.coef.nc);
        if self.kind != RateRows::Lag {
            for i in 0..=n {
                for c in 0..nc {
                    let p = self.p[i * nc + c];
                    let gp = self.grad_p(i, c, self.first(i));
                    let interval = i.min(n - 1);
                    let row = |bound, g, grad| Row {
                        bound,
                        chamber: c,
                        interval,
                        first: self.first(i),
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
            for i in 0..n {
                self.interval_rows(i, c, &mut f);
            }
        }
    }

    /// The start step `c_0 -> P_0` and end step `P_N -> c_N` of chamber `c`, over `h`.
    fn end_steps(&self, c: usize, f: &mut impl FnMut(Row)) {
        let (n, nc) = (self.coef.points() - 1, self.coef.nc);
        let (c0, cn) = (self.coef.c[c], self.coef.c[n * nc + c]);
        let (p0, pn) = (self.p[c], self.p[n * nc + c]);
        let (g0, gn) = (self.grad_p(0, c, 0), self.grad_p(n, c, n - 1));
        let (hi, lo) = (self.hi[c], self.lo[c]);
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
            f(row(Bound::CommandMax, 0, 0, (hi - c0) - (hi - p0) * e, scale(g0, e)));
            f(row(Bound::CommandMin, 0, 0, (c0 - lo) - (p0 - lo) * e, scale(g0, -e)));
            f(row(Bound::CommandMax, n - 1, n - 1, (hi - pn) - (hi - cn) * e, neg(gn)));
            f(row(Bound::CommandMin, n - 1, n - 1, (pn - lo) - (cn - lo) * e, gn));
        } else {
            let rh = self.rate[c] * self.h;
            f(row(Bound::RateMax, 0, 0, (p0 - c0) - rh, g0));
            f(row(Bound::RateMin, 0, 0, (c0 - p0) - rh, neg(g0)));
            f(row(Bound::RateMax, n - 1, n - 1, (cn - pn) - rh, neg(gn)));
            f(row(Bound::RateMin, n - 1, n - 1, (pn - cn) - rh, gn));
        }
    }

    /// The rate rows of interval `i` (from `P_i` to `P_{i+1}` in `dt_i`), chamber `c`.
    fn interval_rows(&self, i: usize, c: usize, f: &mut impl FnMut(Row)) {
        let nc = self.coef.nc;
        let (pa, pb) = (self.p[i * nc + c], self.p[(i + 1) * nc + c]);
        let (ga, gb) = (self.grad_p(i, c, i), self.grad_p(i + 1, c, i));
        let gdt = [self.ddt[i][0], self.ddt[i][1], 0.0];
        let dt = self.dt[i];
        let row = |bound, g, grad| Row {
            bound,
            chamber: c,
            interval: i,
            first: i,
            g,
            grad,
        };
        let comb = |x: [f64; 3], kx: f64, y: [f64; 3], ky: f64, z: [f64; 3], kz: f64| {
            [0, 1, 2].map(|j| kx * x[j] + ky * y[j] + kz * z[j])
        };
        if self.kind == RateRows::Lag {
            let k = self.rate[c];
            let e = 1.0 + k * dt;
            let (hi, lo) = (self.hi[c], self.lo[c]);
            let g_up = (hi - pa) - (hi - pb) * e;
            let d_up = comb(ga, -1.0, gb, e, gdt, -(hi - pb) * k);
            f(row(Bound::CommandMax, g_up, d_up));
            let g_lo = (pa - lo) - (pb - lo) * e;
            let d_lo = comb(ga, 1.0, gb, -e, gdt, -(pb - lo) * k);
            f(row(Bound::CommandMin, g_lo, d_lo));
        } else {
            let r = self.rate[c];
            let up = comb(gb, 1.0, ga, -1.0, gdt, -r);
            f(row(Bound::RateMax, (pb - pa) - r * dt, up));
            let dn = comb(ga, 1.0, gb, -1.0, gdt, -r);
            f(row(Bound::RateMin, (pa - pb) - r * dt, dn));
        }
    }
}

fn neg(v: [f64; 3]) -> [f64; 3] {
    v.map(|x| -x)
}

fn scale(v: [f64; 3], k: f64) -> [f64; 3] {
    v.map(|x| k * x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two chambers with varying coefficients (damping included) on a 6-interval grid.
    fn coef() -> Coefficients {
        let n = 6;
        let s: Vec<f64> = (0..=n).map(|i| (i as f64 / n as f64).powf(1.3)).collect();
        let f = |i: usize, c: usize, k: f64| k * (1.0 + 0.3 * (i as f64 + 2.0 * c as f64).sin());
        let mut a = vec![0.0; 2 * (n + 1)];
        let (mut b, mut cc, mut d) = (a.clone(), a.clone(), a.clone());
        for i in 0..=n {
            for c in 0..2 {
                a[i * 2 + c] = f(i, c, if c == 0 { 4e4 } else { -3e4 });
                b[i * 2 + c] = f(i, c, 2e4);
                cc[i * 2 + c] = f(i, c, 1.5e5);
                d[i * 2 + c] = f(i, c, 5e3);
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
            dq: vec![1.0; n + 1],
        }
    }

    #[test]
    fn gradients_match_central_differences_for_every_kind() {
        let coef = coef();
        let x: Vec<f64> = (0..=6)
            .map(|i| if i == 0 || i == 6 { 0.0 } else { 0.2 + 0.05 * i as f64 })
            .collect();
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
            for v in 1..6 {
                let e = 1e-7;
                let mut value = |dx: f64| {
                    let mut y = x.clone();
                    y[v] += dx;
                    rows.update(&y);
                    let mut g = Vec::new();
                    rows.for_each(|r| g.push(r.g));
                    g
                };
                let (gp, gm) = (value(e), value(-e));
                for (k, r) in base.iter().enumerate() {
                    let fd = (gp[k] - gm[k]) / (2.0 * e);
                    let an = if (r.first..r.first + 3).contains(&v) {
                        r.grad[v - r.first]
                    } else {
                        0.0
                    };
                    assert!(
                        (fd - an).abs() <= 1e-6 * (1.0 + fd.abs()),
                        "{kind:?} row {k} {:?} x{v}: fd {fd} vs {an}",
                        r.bound
                    );
                }
            }
        }
    }
}
