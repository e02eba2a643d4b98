//! The second-order part: TOPP-RA (Pham & Pham, "A new approach to time-optimal path
//! parameterization based on reachability analysis", IEEE T-RO 2018) over the path grid, with the
//! chamber pressure box and the joint-velocity limits.
//!
//! Discretization (TOPP-RA's interpolation scheme, `toppra`'s default): the state is
//! `x_i = sd^2` at grid point `s_i`, the control `u_i = sdd` is constant on `[s_i, s_{i+1}]`, so
//! `x_{i+1} = x_i + 2 ds_i u_i`, and stage `i` imposes the rows of both ends of its interval on
//! `(x_i, u_i)`: `lo <= a_i u + b_i x + c_i <= hi` and `lo <= a_{i+1} u + b_{i+1} (x + 2 ds_i u)
//! + c_{i+1} <= hi` per chamber, `0 <= x <= x_cap_i`. The backward pass computes the controllable sets
//! `K_i = [lo_i, hi_i]` (the `x_i` from which the rest at `s_N` stays reachable), starting from
//! `K_N = {0}`; the forward pass then takes the largest `u_i` that keeps `x_{i+1}` in `K_{i+1}`.
//! For constraints linear in `(u, x)` this is the time-optimal profile of the discretized
//! problem (the paper's Theorem 2). Each stage is a two-variable LP, solved exactly by
//! eliminating `u`: every pair of a lower and an upper bound on `u` gives one bound on `x`.
//!
//! The damping term `d sd = d sqrt(x)` is not linear in `x`; it enters as its tangent at a
//! linearization profile (`b + d / (2 sqrt(x_lin))`, `c + d sqrt(x_lin) / 2`, exact at `x_lin`),
//! and [`second_order`] iterates TOPP-RA with the tangent at its own last profile until the
//! profile stops changing: the fixed point is feasible (the constraints are exact at it) and
//! stationary for the true problem (value and slope of the tangent agree).

use super::coefficients::Coefficients;

/// Relative change of `sqrt(x)` between two damping iterations below which they stop.
const DAMPING_TOL: f64 = 1e-9;
/// Damping iterations at most.
const DAMPING_ITERATIONS: usize = 60;

/// The constraint that limits the path acceleration of a grid interval in the forward pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Limit {
    /// Nothing below `+inf` (cannot happen on a bounded path; kept for completeness).
    Free,
    /// Chamber `c`'s pressure at its upper bound (with the margin).
    PressureMax(usize),
    /// Chamber `c`'s pressure at its lower bound.
    PressureMin(usize),
    /// The controllable set of the next point (braking for a later limit, or its velocity cap).
    Reachability,
}

/// A time law on the grid: `x_i = sd^2` at the points, `u_i = sdd` on the intervals.
#[derive(Clone, Debug, PartialEq)]
pub struct Profile {
    /// `sd^2` at the `N + 1` points [1/s^2].
    pub x: Vec<f64>,
    /// `sdd` on the `N` intervals [1/s^2].
    pub u: Vec<f64>,
    /// What limited each interval (the forward pass's active constraint).
    pub limit: Vec<Limit>,
}

impl Profile {
    /// A profile from its point values `x` (with `x_0 = x_N = 0`), `u` from the grid.
    pub fn from_x(x: Vec<f64>, s: &[f64]) -> Self {
        let u = (0..s.len() - 1)
            .map(|i| (x[i + 1] - x[i]) / (2.0 * (s[i + 1] - s[i])))
            .collect();
        let limit = vec![Limit::Free; s.len() - 1];
        Profile { x, u, limit }
    }

    /// Duration of the time law, `sum 2 ds_i / (sqrt(x_i) + sqrt(x_{i+1}))` [s] (exact for a
    /// constant `sdd` per interval).
    pub fn duration(&self, s: &[f64]) -> f64 {
        (0..s.len() - 1)
            .map(|i| interval_time(s[i + 1] - s[i], self.x[i], self.x[i + 1]))
            .sum()
    }
}

/// The time to cross an interval of length `ds` from `sd^2 = x0` to `x1` at constant `sdd` [s].
pub fn interval_time(ds: f64, x0: f64, x1: f64) -> f64 {
    2.0 * ds / (x0.max(0.0).sqrt() + x1.max(0.0).sqrt())
}

/// The pressure bounds and velocity caps of the second-order problem.
pub struct Bounds<'a> {
    /// Lower pressure bound per chamber (with the margin) [Pa].
    pub lo: &'a [f64],
    /// Upper pressure bound per chamber [Pa].
    pub hi: &'a [f64],
    /// `sd^2` cap per point (joint-velocity limits; `+inf` for none) [1/s^2].
    pub x_cap: &'a [f64],
}

/// Why TOPP-RA found no profile: the first grid point (from the end) whose controllable set is
/// empty, or the start when rest at `s_0` is not controllable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Infeasible {
    /// The grid point.
    pub point: usize,
}

/// Coefficients with the damping linearized: `b + d / (2 r)` and `c + d r / 2` at
/// `r = sqrt(x_lin)` (unchanged where `x_lin = 0`).
pub fn linearized(coef: &Coefficients, x_lin: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let nc = coef.nc;
    let mut b = coef.b.clone();
    let mut c = coef.c.clone();
    for (i, &x) in x_lin.iter().enumerate() {
        if x > 0.0 {
            let r = x.sqrt();
            for ch in 0..nc {
                let k = i * nc + ch;
                b[k] += coef.d[k] / (2.0 * r);
                c[k] += 0.5 * coef.d[k] * r;
            }
        }
    }
    (b, c)
}

/// One bound on `u` at a stage, linear in `x`: `u <= slope x + icpt` (upper) or `>=` (lower).
#[derive(Clone, Copy, Debug)]
struct Line {
    slope: f64,
    icpt: f64,
    limit: Limit,
}

/// The bounds on `u` at point `i` as lines in `x`, and the pure bounds on `x` (rows without
/// `u`), for the transition into `next = K_{i+1}`.
struct Stage {
    lower: Vec<Line>,
    upper: Vec<Line>,
    x_lo: f64,
    x_hi: f64,
}

impl Stage {
    fn new(nc: usize) -> Self {
        Stage {
            lower: Vec::with_capacity(2 * nc + 1),
            upper: Vec::with_capacity(2 * nc + 1),
            x_lo: 0.0,
            x_hi: f64::INFINITY,
        }
    }

    /// Fill with the rows of point `i` (linearized `b`, `c`) and the transition into `next`.
    #[allow(clippy::too_many_arguments)]
    fn fill(
        &mut self,
        coef: &Coefficients,
        bounds: &Bounds<'_>,
        b: &[f64],
        c: &[f64],
        i: usize,
        ds: f64,
        next: (f64, f64),
    ) {
        self.lower.clear();
        self.upper.clear();
        self.x_lo = 0.0;
        self.x_hi = bounds.x_cap[i];
        let nc = coef.nc;
        // Interpolation scheme: point i's rows at (x, u), and point i+1's at (x + 2 ds u, u).
        for (j, shift) in [(i, 0.0), (i + 1, 2.0 * ds)] {
            for ch in 0..nc {
                let k = j * nc + ch;
                let (a, bx) = (coef.a[k] + shift * b[k], b[k]);
                let range = bounds.hi[ch] - bounds.lo[ch];
                let (up, dn) = (bounds.hi[ch] - c[k], bounds.lo[ch] - c[k]);
                self.push_row(a, bx, (dn, up), range, ch);
            }
        }
        let inv = 1.0 / (2.0 * ds);
        self.upper.push(Line {
            slope: -inv,
            icpt: next.1 * inv,
            limit: Limit::Reachability,
        });
        self.lower.push(Line {
            slope: -inv,
            icpt: next.0 * inv,
            limit: Limit::Reachability,
        });
    }

    /// The row `dn <= a u + bx x <= up` of chamber `ch` (range `range`) as bounds on `u`, or on
    /// `x` alone when `a` vanishes.
    fn push_row(&mut self, a: f64, bx: f64, (dn, up): (f64, f64), range: f64, ch: usize) {
        if a.abs() <= 1e-12 * range {
            if bx > 0.0 {
                self.x_hi = self.x_hi.min(up / bx);
                self.x_lo = self.x_lo.max(dn / bx);
            } else if bx < 0.0 {
                self.x_hi = self.x_hi.min(dn / bx);
                self.x_lo = self.x_lo.max(up / bx);
            } else if up < 0.0 || dn > 0.0 {
                self.x_hi = -1.0;
            }
            return;
        }
        let line = |icpt: f64, limit: Limit| Line {
            slope: -bx / a,
            icpt,
            limit,
        };
        let (hi_line, lo_line) = (
            line(up / a, Limit::PressureMax(ch)),
            line(dn / a, Limit::PressureMin(ch)),
        );
        if a > 0.0 {
            self.upper.push(hi_line);
            self.lower.push(lo_line);
        } else {
            self.upper.push(lo_line);
            self.lower.push(hi_line);
        }
    }

    /// The `x` for which some `u` meets every bound: `[lo, hi]` (empty when `lo > hi`).
    fn feasible_x(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (self.x_lo, self.x_hi);
        for l in &self.lower {
            for u in &self.upper {
                // l.slope x + l.icpt <= u.slope x + u.icpt
                let ds = l.slope - u.slope;
                let di = u.icpt - l.icpt;
                if ds > 0.0 {
                    hi = hi.min(di / ds);
                } else if ds < 0.0 {
                    lo = lo.max(di / ds);
                } else if di < 0.0 {
                    hi = f64::NEG_INFINITY;
                }
            }
        }
        (lo, hi)
    }

    /// The largest `u` at `x` and the bound that sets it; the smallest as well.
    fn u_range(&self, x: f64) -> (f64, f64, Limit) {
        let mut hi = f64::INFINITY;
        let mut which = Limit::Free;
        for u in &self.upper {
            let v = u.slope * x + u.icpt;
            if v < hi {
                hi = v;
                which = u.limit;
            }
        }
        let lo = self
            .lower
            .iter()
            .map(|l| l.slope * x + l.icpt)
            .fold(f64::NEG_INFINITY, f64::max);
        (lo, hi, which)
    }
}

/// TOPP-RA with the damping linearized at `x_lin` (module documentation).
pub fn topp_ra(
    coef: &Coefficients,
    bounds: &Bounds<'_>,
    x_lin: &[f64],
) -> Result<Profile, Infeasible> {
    let n = coef.points() - 1;
    let s = &coef.s;
    let (b, c) = linearized(coef, x_lin);
    let mut stage = Stage::new(coef.nc);
    // Backward pass: controllable sets.
    let mut k_lo = vec![0.0; n + 1];
    let mut k_hi = vec![0.0; n + 1];
    for i in (0..n).rev() {
        stage.fill(
            coef,
            bounds,
            &b,
            &c,
            i,
            s[i + 1] - s[i],
            (k_lo[i + 1], k_hi[i + 1]),
        );
        let (lo, hi) = stage.feasible_x();
        let lo = lo.max(0.0);
        if lo.is_nan() || hi.is_nan() || lo > hi {
            return Err(Infeasible { point: i });
        }
        k_lo[i] = lo;
        k_hi[i] = hi;
    }
    if k_lo[0] > 0.0 {
        return Err(Infeasible { point: 0 });
    }
    // Forward pass: the largest control that stays controllable.
    let mut x = vec![0.0; n + 1];
    let mut u = vec![0.0; n];
    let mut limit = vec![Limit::Free; n];
    for i in 0..n {
        let ds = s[i + 1] - s[i];
        stage.fill(coef, bounds, &b, &c, i, ds, (k_lo[i + 1], k_hi[i + 1]));
        let (lo, hi, which) = stage.u_range(x[i]);
        // Round-off can leave hi a hair below lo at an active pair; take the larger.
        let ui = hi.max(lo.min(hi + 1e-12 * (1.0 + hi.abs())));
        let next = (x[i] + 2.0 * ds * ui).clamp(k_lo[i + 1], k_hi[i + 1]);
        x[i + 1] = if i + 1 == n { 0.0 } else { next };
        u[i] = (x[i + 1] - x[i]) / (2.0 * ds);
        limit[i] = which;
    }
    Ok(Profile { x, u, limit })
}

/// The second-order optimum with the damping's tangent iterated to its fixed point: the profile,
/// the iterations, and whether the profile stopped changing (by [`DAMPING_TOL`]).
pub fn second_order(
    coef: &Coefficients,
    bounds: &Bounds<'_>,
) -> Result<(Profile, usize, bool), Infeasible> {
    let damped = coef.d.iter().any(|&d| d != 0.0);
    let mut x_lin = vec![0.0; coef.points()];
    let mut profile = topp_ra(coef, bounds, &x_lin)?;
    if !damped {
        return Ok((profile, 1, true));
    }
    for it in 2..=DAMPING_ITERATIONS {
        x_lin.clone_from(&profile.x);
        let next = topp_ra(coef, bounds, &x_lin)?;
        let scale = next.x.iter().fold(0.0_f64, |m, v| m.max(v.sqrt()));
        let change = next
            .x
            .iter()
            .zip(&profile.x)
            .fold(0.0_f64, |m, (a, b)| m.max((a.sqrt() - b.sqrt()).abs()));
        profile = next;
        if change <= DAMPING_TOL * scale {
            return Ok((profile, it, true));
        }
    }
    Ok((profile, DAMPING_ITERATIONS, false))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-chamber "path" with constant coefficients: `p = a sdd + c`, `|p - c| <= a U`,
    /// i.e. `|sdd| <= U`: the bang-bang time law over s in [0, 1] takes `2 / sqrt(U)`.
    fn constant(n: usize, u_max: f64) -> (Coefficients, Vec<f64>, Vec<f64>, Vec<f64>) {
        let s: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
        let coef = Coefficients {
            nc: 1,
            nq: 1,
            s,
            a: vec![1e5; n + 1],
            b: vec![0.0; n + 1],
            c: vec![1.5e5; n + 1],
            d: vec![0.0; n + 1],
            dq: vec![1.0; n + 1],
        };
        let lo = vec![1.5e5 - 1e5 * u_max];
        let hi = vec![1.5e5 + 1e5 * u_max];
        (coef, lo, hi, vec![f64::INFINITY; n + 1])
    }

    #[test]
    fn bang_bang_on_a_double_integrator_takes_the_analytic_time() {
        for n in [10, 100, 1000] {
            let (coef, lo, hi, cap) = constant(n, 2.0);
            let b = Bounds {
                lo: &lo,
                hi: &hi,
                x_cap: &cap,
            };
            let (p, it, ok) = second_order(&coef, &b).unwrap();
            assert!(ok && it == 1);
            let t = p.duration(&coef.s);
            // Accelerate at 2 to s = 1/2, brake at 2: T = 2 sqrt(2 * 0.5 / 2) = sqrt(2).
            assert!((t - 2.0_f64.sqrt()).abs() < 1e-12, "n {n}: {t}");
            assert!(p.u[0] > 1.999 && p.u[n - 1] < -1.999);
            assert_eq!(p.limit[0], Limit::PressureMax(0));
            assert_eq!(p.limit[n - 1], Limit::Reachability);
        }
    }

    #[test]
    fn a_velocity_cap_gives_the_trapezoid() {
        let n = 1600;
        let (coef, lo, hi, mut cap) = constant(n, 2.0);
        // sd <= 0.5: accelerate over s = 1/16, cruise, brake over 1/16.
        cap.iter_mut().for_each(|c| *c = 0.25);
        let b = Bounds {
            lo: &lo,
            hi: &hi,
            x_cap: &cap,
        };
        let (p, _, _) = second_order(&coef, &b).unwrap();
        let t = p.duration(&coef.s);
        let expect = 2.0 * 0.25 + (1.0 - 2.0 / 16.0) / 0.5;
        assert!((t - expect).abs() < 1e-9 * expect, "{t} vs {expect}");
        assert!(p.x.iter().all(|&x| x <= 0.25 + 1e-15));
    }

    #[test]
    fn static_pressures_outside_the_limits_are_infeasible() {
        let (mut coef, lo, hi, cap) = constant(20, 2.0);
        // Point 7 holds a pressure above the limit whatever the time law.
        coef.c[7] = 4e5;
        coef.a[7] = 0.0;
        let b = Bounds {
            lo: &lo,
            hi: &hi,
            x_cap: &cap,
        };
        assert_eq!(
            second_order(&coef, &b).unwrap_err(),
            Infeasible { point: 7 }
        );
    }
}
