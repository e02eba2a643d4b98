//! Random strictly convex QPs built around a chosen optimum (for QP solvers, not the NLP
//! backends): the minimizer, the active set and the multipliers are drawn first, and the data
//! is made to satisfy the KKT conditions there, so the optimum is known exactly (KKT conditions
//! are sufficient for a strictly convex QP, and the minimizer is unique).

use crate::SplitMix64;

/// `min ½xᵀGx + cᵀx s.t. Ex = e, Ax <= b, l <= x <= u` (row-major, dense) with its known
/// minimizer and multipliers (stationarity `Gx + c + Eᵀμ + Aᵀλ + z = 0`, `z = λ_u − λ_l`).
#[derive(Debug, Clone)]
pub struct KnownQp {
    /// Variables.
    pub n: usize,
    /// Equalities.
    pub me: usize,
    /// Inequality rows.
    pub mi: usize,
    /// `G`, `n × n`, symmetric positive definite.
    pub g: Vec<f64>,
    /// `c`.
    pub c: Vec<f64>,
    /// `E`, `me × n`.
    pub e: Vec<f64>,
    /// `e`.
    pub e_rhs: Vec<f64>,
    /// `A`, `mi × n`.
    pub a: Vec<f64>,
    /// `b`.
    pub b: Vec<f64>,
    /// `l` (`−∞` where unbounded).
    pub lower: Vec<f64>,
    /// `u` (`+∞` where unbounded).
    pub upper: Vec<f64>,
    /// The minimizer.
    pub x_star: Vec<f64>,
    /// Its multipliers (unique only without degeneracy).
    pub mu_star: Vec<f64>,
    /// Inequality multipliers.
    pub lambda_star: Vec<f64>,
    /// Bound multipliers.
    pub z_star: Vec<f64>,
    /// The optimal cost.
    pub f_star: f64,
}

/// How [`KnownQp::random`] shapes the active set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// Active rows have positive multipliers; fewer active rows than variables.
    Regular,
    /// Degenerate: weakly active rows (zero multiplier), duplicated active rows, and more
    /// rows through the minimizer than variables.
    Degenerate,
}

impl KnownQp {
    /// A random instance with `n` variables, `me < n` equalities and `mi` rows, of which
    /// about a third are active at the minimizer; a quarter of the variables sit at a bound.
    /// `G = MᵀM/n + I/2`, rows `N(0,1)/√n`. The slack of inactive rows is `U(0.1, 1.1)`.
    pub fn random(n: usize, me: usize, mi: usize, seed: u64, shape: Shape) -> Self {
        assert!(me < n, "KnownQp::random needs me < n");
        let mut r = SplitMix64(seed);
        let mm: Vec<f64> = (0..n * n).map(|_| r.normal()).collect();
        let mut g = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                let s: f64 = (0..n).map(|k| mm[k * n + i] * mm[k * n + j]).sum();
                g[i * n + j] = s / n as f64 + if i == j { 0.5 } else { 0.0 };
            }
        }
        let x_star: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let sc = 1.0 / (n as f64).sqrt();
        let e: Vec<f64> = (0..me * n).map(|_| sc * r.normal()).collect();
        let e_rhs: Vec<f64> = (0..me)
            .map(|k| dot(&e[k * n..(k + 1) * n], &x_star))
            .collect();
        let mu_star: Vec<f64> = (0..me).map(|_| r.normal()).collect();
        let mut lower = vec![f64::NEG_INFINITY; n];
        let mut upper = vec![f64::INFINITY; n];
        let mut z_star = vec![0.0; n];
        for j in 0..n {
            let u = r.uniform();
            if u < 0.125 {
                upper[j] = x_star[j];
                lower[j] = x_star[j] - 1.0 - r.uniform();
                z_star[j] = 0.1 + r.uniform();
            } else if u < 0.25 {
                lower[j] = x_star[j];
                upper[j] = x_star[j] + 1.0 + r.uniform();
                z_star[j] = -0.1 - r.uniform();
            } else if u < 0.5 {
                lower[j] = x_star[j] - 0.5 - r.uniform();
                upper[j] = x_star[j] + 0.5 + r.uniform();
            }
        }
        let at_bound = z_star.iter().filter(|&&z| z != 0.0).count();
        let mut a: Vec<f64> = (0..mi * n).map(|_| sc * r.normal()).collect();
        let mut b = vec![0.0; mi];
        let mut lambda_star = vec![0.0; mi];
        // active rows: at most n − me − (bounds at their value) in the regular shape, so the
        // active normals are (generically) independent and the multipliers unique
        let max_active = match shape {
            Shape::Regular => (n - me).saturating_sub(at_bound),
            Shape::Degenerate => mi,
        };
        let mut n_active = 0;
        for i in 0..mi {
            let ai = dot(&a[i * n..(i + 1) * n], &x_star);
            let active = n_active < max_active && r.uniform() < 0.34;
            if active {
                n_active += 1;
                b[i] = ai;
                lambda_star[i] = match shape {
                    Shape::Regular => 0.1 + r.uniform(),
                    Shape::Degenerate if r.uniform() < 0.3 => 0.0,
                    Shape::Degenerate => 0.1 + r.uniform(),
                };
            } else {
                b[i] = ai + 0.1 + r.uniform();
            }
        }
        if shape == Shape::Degenerate && mi >= 2 {
            // a duplicate of an active row, and (if there is room) more rows through x* than n
            if let Some(k) = (0..mi - 1).find(|&k| b[k] == dot(&a[k * n..(k + 1) * n], &x_star)) {
                let (head, tail) = a.split_at_mut((k + 1) * n);
                tail[..n].copy_from_slice(&head[k * n..]);
                b[k + 1] = b[k];
                lambda_star[k + 1] = 0.0;
            }
        }
        // c from stationarity at x*
        let mut c = vec![0.0; n];
        for j in 0..n {
            let mut s = dot(&g[j * n..(j + 1) * n], &x_star) + z_star[j];
            for k in 0..me {
                s += e[k * n + j] * mu_star[k];
            }
            for i in 0..mi {
                s += a[i * n + j] * lambda_star[i];
            }
            c[j] = -s;
        }
        let mut f_star = dot(&c, &x_star);
        for i in 0..n {
            f_star += 0.5 * x_star[i] * dot(&g[i * n..(i + 1) * n], &x_star);
        }
        Self {
            n,
            me,
            mi,
            g,
            c,
            e,
            e_rhs,
            a,
            b,
            lower,
            upper,
            x_star,
            mu_star,
            lambda_star,
            z_star,
            f_star,
        }
    }

    /// The cost `½xᵀGx + cᵀx`.
    pub fn value(&self, x: &[f64]) -> f64 {
        let n = self.n;
        (0..n)
            .map(|i| x[i] * (0.5 * dot(&self.g[i * n..(i + 1) * n], x) + self.c[i]))
            .sum()
    }

    /// The KKT residuals at `(x, μ, λ, z)`: `(stationarity ∞-norm, worst violation, worst
    /// complementarity, most negative multiplier or 0)`. `z` follows the sign convention
    /// above; a nonzero `z_j` must sit at the matching bound.
    pub fn kkt(&self, x: &[f64], mu: &[f64], lambda: &[f64], z: &[f64]) -> [f64; 4] {
        let n = self.n;
        let mut stat = 0.0f64;
        for j in 0..n {
            let mut s = dot(&self.g[j * n..(j + 1) * n], x) + self.c[j] + z[j];
            for k in 0..self.me {
                s += self.e[k * n + j] * mu[k];
            }
            for i in 0..self.mi {
                s += self.a[i * n + j] * lambda[i];
            }
            stat = stat.max(s.abs());
        }
        let (mut viol, mut compl, mut neg) = (0.0f64, 0.0f64, 0.0f64);
        for k in 0..self.me {
            viol = viol.max((dot(&self.e[k * n..(k + 1) * n], x) - self.e_rhs[k]).abs());
        }
        for i in 0..self.mi {
            let s = self.b[i] - dot(&self.a[i * n..(i + 1) * n], x);
            viol = viol.max(-s);
            compl = compl.max((lambda[i] * s).abs());
            neg = neg.min(lambda[i]);
        }
        for j in 0..n {
            viol = viol.max(x[j] - self.upper[j]).max(self.lower[j] - x[j]);
            if z[j] > 0.0 {
                compl = compl.max(z[j] * (self.upper[j] - x[j]).abs());
            } else if z[j] < 0.0 {
                compl = compl.max(-z[j] * (x[j] - self.lower[j]).abs());
            }
        }
        [stat, viol, compl, neg]
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
