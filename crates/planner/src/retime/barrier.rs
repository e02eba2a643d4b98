//! The third-order (pressure-rate) part: a primal log-barrier interior-point method over the
//! profile `x_1..x_{N-1}` of the discretized problem
//!
//! ```text
//! minimize  T(x) = sum_i 2 ds_i / (sqrt(x_i) + sqrt(x_{i+1}))
//! subject to the rows of `rows.rs` (g_r(x) <= 0), 0 < x_i <= x_cap_i
//! ```
//!
//! Every row depends on at most four consecutive `x`, so the Newton system of the barrier
//! function `T + mu (sum -ln(-g_r) - sum ln x_i - sum ln(x_cap_i - x_i))` is banded (half-
//! bandwidth 3) and costs `O(N)` ([`softplan_dense::banded_cholesky_in_place`]). The Hessian is
//! `T`'s exact one (convex) plus the Gauss-Newton part of the barrier, `mu grad g grad g^T / g^2`
//! (the dropped curvature `-mu grad^2 g / g` vanishes relative to it where a row is active), so it
//! is positive definite and every Newton direction descends. The start is strictly feasible and a
//! backtracking line search keeps every iterate strictly feasible: the method may stop at any
//! time with a feasible profile. It centers at each `mu` (Newton decrement below
//! [`CENTERING_TOL`]` mu`), then divides `mu` by [`MU_FACTOR`], until the barrier's gap bound
//! `m mu` (`m` barrier terms) is below the tolerance times `T`.
//!
//! The problem is not convex (the rate rows multiply pressures, which are affine in `x`, by
//! `1 + kappa dt`, which is convex in `x`), so the result is a local optimum (a KKT point of the
//! discretized problem, to the tolerance), not a certified global one.

use softplan_dense::{banded_cholesky_in_place, banded_cholesky_solve};

use super::rows::Rows;

/// Centering stops when the Newton decrement `lambda^2 / 2` is below this times `mu`.
pub const CENTERING_TOL: f64 = 1e-2;
/// `mu` is divided by this after each centering.
pub const MU_FACTOR: f64 = 10.0;
/// Half-bandwidth of the Newton system.
const W: usize = 3;

/// How the barrier method went.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BarrierReport {
    /// Newton steps taken.
    pub newton_steps: usize,
    /// Values of `mu` centered at.
    pub centerings: usize,
    /// The gap bound `m mu` fell below the tolerance times the duration, with the last
    /// centering converged.
    pub converged: bool,
    /// The final gap bound `m mu` [s].
    pub gap_s: f64,
}

/// The barrier problem: rows, grid, caps, and the Newton system's storage.
struct Problem<'r, 'a> {
    rows: &'r mut Rows<'a>,
    s: &'r [f64],
    cap: &'r [f64],
    band: Vec<f64>,
    grad: Vec<f64>,
    step: Vec<f64>,
    /// Per window start: the rows' summed gradient and Gauss-Newton terms.
    window_grad: Vec<[f64; 4]>,
    window_hess: Vec<[[f64; 4]; 4]>,
}

impl Problem<'_, '_> {
    fn n(&self) -> usize {
        self.s.len() - 1
    }

    /// The barrier function at `x`, or `None` outside the strict interior.
    fn value(&mut self, x: &[f64], mu: f64) -> Option<f64> {
        let n = self.n();
        let mut b = 0.0;
        for v in 1..n {
            let (xv, c) = (x[v], self.cap[v]);
            if !(xv > 0.0 && xv < c) {
                return None;
            }
            b -= xv.ln();
            if c.is_finite() {
                b -= (c - xv).ln();
            }
        }
        self.rows.update_values(x);
        let xe = self.rows.point_x();
        if xe[1..xe.len() - 1].iter().any(|&v| v.is_nan() || v <= 0.0) {
            return None;
        }
        // The logarithms of products of a few slacks each (16 slacks of at most ~1e6 Pa and at
        // least ~1e-6 Pa stay far inside f64's range): a sixteenth of the logarithm calls.
        let mut ok = true;
        let (mut prod, mut k) = (1.0_f64, 0);
        self.rows.for_each_value(|r| {
            if r.g < 0.0 {
                prod *= -r.g;
                k += 1;
                if k == 16 {
                    b -= prod.ln();
                    prod = 1.0;
                    k = 0;
                }
            } else {
                ok = false;
            }
        });
        b -= prod.ln();
        let t = self.rows.duration();
        (ok && b.is_finite() && t.is_finite()).then_some(t + mu * b)
    }

    /// The Newton system at `x` into `band`, `grad`; the step into `step`. Returns `false` when
    /// the factorization fails (not expected: the matrix is positive definite).
    fn newton(&mut self, x: &[f64], mu: f64) -> bool {
        let n = self.n();
        let m = n - 1;
        self.band.iter_mut().for_each(|v| *v = 0.0);
        self.grad.iter_mut().for_each(|v| *v = 0.0);
        self.rows.update(x);
        let band = &mut self.band;
        let grad = &mut self.grad;
        let mut add = |v: usize, u: usize, val: f64| {
            // H[v][u], v >= u, global indices; only the interior 1..n-1.
            if u >= 1 && v < n {
                band[(v - 1) * (W + 1) + (v - u)] += val;
            }
        };
        // The duration: gradient and exact Hessian, term by term.
        self.rows.for_each_time(|t| {
            for p in 0..4 {
                let v = t.first + p;
                if v == 0 || v >= n {
                    continue;
                }
                grad[v - 1] += t.grad[p];
                for q in 0..=p {
                    add(v, t.first + q, t.hess[p][q]);
                }
            }
        });
        // The rows: mu grad g / (-g) and mu grad g grad g^T / g^2, summed per window of four
        // `x` first, then added to the band.
        let (wg, wh) = (&mut self.window_grad, &mut self.window_hess);
        wg.iter_mut().for_each(|v| *v = [0.0; 4]);
        wh.iter_mut().for_each(|v| *v = [[0.0; 4]; 4]);
        self.rows.for_each(|r| {
            let w = -1.0 / r.g;
            let (g, h) = (&mut wg[r.first], &mut wh[r.first]);
            for p in 0..4 {
                let gp = r.grad[p];
                if gp == 0.0 {
                    continue;
                }
                g[p] += w * gp;
                let wgp = w * w * gp;
                for q in 0..=p {
                    h[p][q] += wgp * r.grad[q];
                }
            }
        });
        for (v0, (g, h)) in wg.iter().zip(wh.iter()).enumerate() {
            for p in 0..4 {
                let v = v0 + p;
                if v == 0 || v >= n {
                    continue;
                }
                grad[v - 1] += mu * g[p];
                for q in 0..=p {
                    add(v, v0 + q, mu * h[p][q]);
                }
            }
        }
        // The bounds 0 < x < cap.
        for v in 1..n {
            let mut h = 1.0 / (x[v] * x[v]);
            grad[v - 1] -= mu / x[v];
            if self.cap[v].is_finite() {
                let gap = self.cap[v] - x[v];
                grad[v - 1] += mu / gap;
                h += 1.0 / (gap * gap);
            }
            add(v, v, mu * h);
        }
        if banded_cholesky_in_place(&mut self.band, m, W).is_err() {
            return false;
        }
        for j in 0..m {
            self.step[j] = -self.grad[j];
        }
        banded_cholesky_solve(&self.band, m, W, &mut self.step);
        true
    }

    /// One damped Newton step from `x` (with barrier value `phi`); returns the new point, its
    /// value and the Newton decrement `lambda^2`, or `None` when no step is accepted.
    fn step_from(&mut self, x: &[f64], phi: f64, mu: f64) -> Option<(Vec<f64>, f64, f64)> {
        if !self.newton(x, mu) {
            return None;
        }
        let n = self.n();
        let lambda2: f64 = -(0..n - 1).map(|j| self.grad[j] * self.step[j]).sum::<f64>();
        let mut alpha: f64 = 1.0;
        for v in 1..n {
            let d = self.step[v - 1];
            if d < 0.0 {
                alpha = alpha.min(0.995 * x[v] / -d);
            } else if d > 0.0 && self.cap[v].is_finite() {
                alpha = alpha.min(0.995 * (self.cap[v] - x[v]) / d);
            }
        }
        let mut y = x.to_vec();
        for _ in 0..60 {
            for v in 1..n {
                y[v] = x[v] + alpha * self.step[v - 1];
            }
            if let Some(val) = self.value(&y, mu)
                && val <= phi - 1e-4 * alpha * lambda2
            {
                return Some((y, val, lambda2));
            }
            alpha *= 0.5;
        }
        None
    }
}

/// Minimize the duration over the rows from the strictly feasible `x0` (`N + 1` values, zero
/// at both ends) (module documentation), with the barrier's first gap bound `gap0` [s] (`None`:
/// a tenth of the start's duration; a warm start near the optimum takes a small one). Returns
/// the last iterate (always strictly feasible) and the report.
pub fn minimize_time(
    rows: &mut Rows<'_>,
    (s, cap): (&[f64], &[f64]),
    x0: &[f64],
    gap0: Option<f64>,
    tol: f64,
    max_steps: usize,
) -> (Vec<f64>, BarrierReport) {
    let n = s.len() - 1;
    let terms = rows.count()
        + (1..n)
            .map(|v| 1 + usize::from(cap[v].is_finite()))
            .sum::<usize>();
    let mut p = Problem {
        rows,
        s,
        cap,
        band: vec![0.0; (n - 1) * (W + 1)],
        grad: vec![0.0; n - 1],
        step: vec![0.0; n - 1],
        window_grad: vec![[0.0; 4]; n + 1],
        window_hess: vec![[[0.0; 4]; 4]; n + 1],
    };
    let mut x = x0.to_vec();
    p.rows.update(&x);
    let t0 = p.rows.duration();
    let mut mu = gap0.unwrap_or(0.1 * t0) / terms as f64;
    let mut report = BarrierReport {
        newton_steps: 0,
        centerings: 0,
        converged: false,
        gap_s: terms as f64 * mu,
    };
    let Some(mut phi) = p.value(&x, mu) else {
        return (x, report);
    };
    loop {
        report.centerings += 1;
        let mut centered = false;
        while report.newton_steps < max_steps {
            report.newton_steps += 1;
            let Some((y, val, lambda2)) = p.step_from(&x, phi, mu) else {
                break;
            };
            x = y;
            phi = val;

            if 0.5 * lambda2 <= CENTERING_TOL * mu {
                centered = true;
                break;
            }
        }
        p.rows.update(&x);
        let t = p.rows.duration();
        report.gap_s = terms as f64 * mu;
        if centered && report.gap_s <= tol * t {
            report.converged = true;
            return (x, report);
        }
        if report.newton_steps >= max_steps || !centered {
            return (x, report);
        }
        mu /= MU_FACTOR;
        phi = match p.value(&x, mu) {
            Some(v) => v,
            None => return (x, report),
        };
    }
}
