//! Classic constrained test problems with known optima, used by the conformance suite, the
//! benchmarks, and anyone who wants to try a backend (like Pinocchio's sample models).
//!
//! Every problem provides the analytic gradient, dense Jacobians and the Hessian of the
//! Lagrangian; wrap it in [`Masked`] to hide capabilities (e.g. to exercise the
//! finite-difference fallbacks).
//!
//! | case | n | m_I | m_E | what it exercises |
//! | --- | --- | --- | --- | --- |
//! | `hs71` | 4 | 1 | 1 | active inequality + equality + bounds |
//! | `hs35` | 3 | 1 | 0 | active linear inequality, convex quadratic |
//! | `hs21` | 2 | 1 | 0 | active bound, inactive inequality |
//! | `hs76` | 4 | 3 | 0 | active linear inequality and active bound |
//! | `hs6` | 2 | 0 | 1 | nonlinear equality, unbounded variables |
//! | `hs7` | 2 | 0 | 1 | nonlinear equality, unbounded variables |
//! | `rosenbrock20` | 20 | 1 | 0 | tilted extended Rosenbrock with an active inequality |
//! | `random_qp200` | 30 | 200 | 0 | strictly convex QP, reference from clarabel |
//! | `planner_like` | 18 | 180 | 0 | planner-shaped: FK cost, pressure / rate limits |

use crate::{
    Constraints, Cost, Domain, EvalError, GaussNewtonHessian, Gradient, Jacobians,
    LagrangianHessian, Problem,
};

type F = fn(&[f64]) -> f64;
type V = fn(&[f64], &mut [f64]);
type H = fn(&[f64], f64, &[f64], &[f64], &mut [f64]);

/// A small problem given by plain functions (used for the Hock–Schittkowski set).
#[derive(Clone)]
pub struct FnProblem {
    n: usize,
    mi: usize,
    me: usize,
    lb: Vec<f64>,
    ub: Vec<f64>,
    f: F,
    df: V,
    g: V,
    jg: V,
    h: V,
    jh: V,
    hess: H,
}

impl std::fmt::Debug for FnProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FnProblem")
            .field("n", &self.n)
            .field("mi", &self.mi)
            .field("me", &self.me)
            .finish()
    }
}

impl Domain for FnProblem {
    fn dim(&self) -> usize {
        self.n
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
}
impl Cost for FnProblem {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok((self.f)(x))
    }
}
impl Constraints for FnProblem {
    fn num_ineq(&self) -> usize {
        self.mi
    }
    fn num_eq(&self) -> usize {
        self.me
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        (self.g)(x, g);
        Ok(())
    }
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        (self.h)(x, h);
        Ok(())
    }
}
impl Gradient for FnProblem {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        (self.df)(x, grad);
        Ok(())
    }
}
impl Jacobians for FnProblem {
    fn ineq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        (self.jg)(x, jac);
        Ok(())
    }
    fn eq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        (self.jh)(x, jac);
        Ok(())
    }
}
impl LagrangianHessian for FnProblem {
    fn lagrangian_hessian(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        mu: &[f64],
        hess: &mut [f64],
    ) -> Result<(), EvalError> {
        (self.hess)(x, sigma, lambda, mu, hess);
        Ok(())
    }
}
impl Problem for FnProblem {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
    fn as_lagrangian_hessian(&mut self) -> Option<&mut dyn LagrangianHessian> {
        Some(self)
    }
}

fn none(_: &[f64], _: &mut [f64]) {}

/// A test problem with its start point and known solution.
pub struct TestCase {
    /// Short name (`"hs71"`, ...).
    pub name: &'static str,
    /// The problem.
    pub problem: Box<dyn Problem + Send>,
    /// Start point (inside the bounds).
    pub x0: Vec<f64>,
    /// Known minimizer.
    pub x_star: Vec<f64>,
    /// Known optimal cost.
    pub f_star: f64,
}

impl std::fmt::Debug for TestCase {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TestCase")
            .field("name", &self.name)
            .field("x0", &self.x0)
            .field("x_star", &self.x_star)
            .field("f_star", &self.f_star)
            .finish()
    }
}

/// Every test case, in a fixed order.
pub fn all() -> Vec<TestCase> {
    vec![
        hs71(),
        hs35(),
        hs21(),
        hs76(),
        hs6(),
        hs7(),
        rosenbrock20(),
        random_qp200(),
        planner_like(),
    ]
}

/// The case named `name`.
pub fn by_name(name: &str) -> Option<TestCase> {
    all().into_iter().find(|c| c.name == name)
}

/// Hock–Schittkowski 71.
pub fn hs71() -> TestCase {
    let p = FnProblem {
        n: 4,
        mi: 1,
        me: 1,
        lb: vec![1.0; 4],
        ub: vec![5.0; 4],
        f: |x| x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2],
        df: |x, d| {
            d[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
            d[1] = x[0] * x[3];
            d[2] = x[0] * x[3] + 1.0;
            d[3] = x[0] * (x[0] + x[1] + x[2]);
        },
        g: |x, g| g[0] = 25.0 - x[0] * x[1] * x[2] * x[3],
        jg: |x, j| {
            j[0] = -x[1] * x[2] * x[3];
            j[1] = -x[0] * x[2] * x[3];
            j[2] = -x[0] * x[1] * x[3];
            j[3] = -x[0] * x[1] * x[2];
        },
        h: |x, h| h[0] = x.iter().map(|v| v * v).sum::<f64>() - 40.0,
        jh: |x, j| {
            for i in 0..4 {
                j[i] = 2.0 * x[i];
            }
        },
        hess: |x, s, l, m, hs| {
            let mut a = [[0.0; 4]; 4];
            a[0][0] = 2.0 * x[3];
            a[0][1] = x[3];
            a[0][2] = x[3];
            a[0][3] = 2.0 * x[0] + x[1] + x[2];
            a[1][3] = x[0];
            a[2][3] = x[0];
            let mut gq = [[0.0; 4]; 4];
            gq[0][1] = -x[2] * x[3];
            gq[0][2] = -x[1] * x[3];
            gq[0][3] = -x[1] * x[2];
            gq[1][2] = -x[0] * x[3];
            gq[1][3] = -x[0] * x[2];
            gq[2][3] = -x[0] * x[1];
            for i in 0..4 {
                for j in i..4 {
                    let v = s * a[i][j] + l[0] * gq[i][j] + if i == j { 2.0 * m[0] } else { 0.0 };
                    hs[i * 4 + j] = v;
                    hs[j * 4 + i] = v;
                }
            }
        },
    };
    TestCase {
        name: "hs71",
        problem: Box::new(p),
        x0: vec![1.0, 5.0, 5.0, 1.0],
        x_star: vec![1.0, 4.742_999_63, 3.821_149_98, 1.379_408_29],
        f_star: 17.014_017_289,
    }
}

/// Hock–Schittkowski 35.
pub fn hs35() -> TestCase {
    let p = FnProblem {
        n: 3,
        mi: 1,
        me: 0,
        lb: vec![0.0; 3],
        ub: vec![f64::INFINITY; 3],
        f: |x| {
            9.0 - 8.0 * x[0] - 6.0 * x[1] - 4.0 * x[2]
                + 2.0 * x[0] * x[0]
                + 2.0 * x[1] * x[1]
                + x[2] * x[2]
                + 2.0 * x[0] * x[1]
                + 2.0 * x[0] * x[2]
        },
        df: |x, d| {
            d[0] = -8.0 + 4.0 * x[0] + 2.0 * x[1] + 2.0 * x[2];
            d[1] = -6.0 + 4.0 * x[1] + 2.0 * x[0];
            d[2] = -4.0 + 2.0 * x[2] + 2.0 * x[0];
        },
        g: |x, g| g[0] = x[0] + x[1] + 2.0 * x[2] - 3.0,
        jg: |_, j| j.copy_from_slice(&[1.0, 1.0, 2.0]),
        h: none,
        jh: none,
        hess: |_, s, _, _, h| {
            let a = [4.0, 2.0, 2.0, 2.0, 4.0, 0.0, 2.0, 0.0, 2.0];
            for i in 0..9 {
                h[i] = s * a[i];
            }
        },
    };
    TestCase {
        name: "hs35",
        problem: Box::new(p),
        x0: vec![0.5; 3],
        x_star: vec![4.0 / 3.0, 7.0 / 9.0, 4.0 / 9.0],
        f_star: 1.0 / 9.0,
    }
}

/// Hock–Schittkowski 21 (start moved inside the bounds).
pub fn hs21() -> TestCase {
    let p = FnProblem {
        n: 2,
        mi: 1,
        me: 0,
        lb: vec![2.0, -50.0],
        ub: vec![50.0, 50.0],
        f: |x| 0.01 * x[0] * x[0] + x[1] * x[1] - 100.0,
        df: |x, d| {
            d[0] = 0.02 * x[0];
            d[1] = 2.0 * x[1];
        },
        g: |x, g| g[0] = 10.0 - 10.0 * x[0] + x[1],
        jg: |_, j| j.copy_from_slice(&[-10.0, 1.0]),
        h: none,
        jh: none,
        hess: |_, s, _, _, h| h.copy_from_slice(&[0.02 * s, 0.0, 0.0, 2.0 * s]),
    };
    TestCase {
        name: "hs21",
        problem: Box::new(p),
        x0: vec![3.0, -1.0],
        x_star: vec![2.0, 0.0],
        f_star: -99.96,
    }
}

/// Hock–Schittkowski 76.
pub fn hs76() -> TestCase {
    let p = FnProblem {
        n: 4,
        mi: 3,
        me: 0,
        lb: vec![0.0; 4],
        ub: vec![f64::INFINITY; 4],
        f: |x| {
            x[0] * x[0] + 0.5 * x[1] * x[1] + x[2] * x[2] + 0.5 * x[3] * x[3] - x[0] * x[2]
                + x[2] * x[3]
                - x[0]
                - 3.0 * x[1]
                + x[2]
                - x[3]
        },
        df: |x, d| {
            d[0] = 2.0 * x[0] - x[2] - 1.0;
            d[1] = x[1] - 3.0;
            d[2] = 2.0 * x[2] - x[0] + x[3] + 1.0;
            d[3] = x[3] + x[2] - 1.0;
        },
        g: |x, g| {
            g[0] = x[0] + 2.0 * x[1] + x[2] + x[3] - 5.0;
            g[1] = 3.0 * x[0] + x[1] + 2.0 * x[2] - x[3] - 4.0;
            g[2] = 1.5 - x[1] - 4.0 * x[2];
        },
        jg: |_, j| {
            j.copy_from_slice(&[
                1.0, 2.0, 1.0, 1.0, //
                3.0, 1.0, 2.0, -1.0, //
                0.0, -1.0, -4.0, 0.0,
            ])
        },
        h: none,
        jh: none,
        hess: |_, s, _, _, h| {
            let a = [
                2.0, 0.0, -1.0, 0.0, //
                0.0, 1.0, 0.0, 0.0, //
                -1.0, 0.0, 2.0, 1.0, //
                0.0, 0.0, 1.0, 1.0,
            ];
            for i in 0..16 {
                h[i] = s * a[i];
            }
        },
    };
    TestCase {
        name: "hs76",
        problem: Box::new(p),
        x0: vec![0.5; 4],
        x_star: vec![3.0 / 11.0, 23.0 / 11.0, 0.0, 6.0 / 11.0],
        f_star: -4.681_818_181_818_182,
    }
}

/// Hock–Schittkowski 6.
pub fn hs6() -> TestCase {
    let p = FnProblem {
        n: 2,
        mi: 0,
        me: 1,
        lb: vec![f64::NEG_INFINITY; 2],
        ub: vec![f64::INFINITY; 2],
        f: |x| (1.0 - x[0]) * (1.0 - x[0]),
        df: |x, d| {
            d[0] = -2.0 * (1.0 - x[0]);
            d[1] = 0.0;
        },
        g: none,
        jg: none,
        h: |x, h| h[0] = 10.0 * (x[1] - x[0] * x[0]),
        jh: |x, j| {
            j[0] = -20.0 * x[0];
            j[1] = 10.0;
        },
        hess: |_, s, _, m, h| h.copy_from_slice(&[2.0 * s - 20.0 * m[0], 0.0, 0.0, 0.0]),
    };
    TestCase {
        name: "hs6",
        problem: Box::new(p),
        x0: vec![-1.2, 1.0],
        x_star: vec![1.0, 1.0],
        f_star: 0.0,
    }
}

/// Hock–Schittkowski 7.
pub fn hs7() -> TestCase {
    let p = FnProblem {
        n: 2,
        mi: 0,
        me: 1,
        lb: vec![f64::NEG_INFINITY; 2],
        ub: vec![f64::INFINITY; 2],
        f: |x| (1.0 + x[0] * x[0]).ln() - x[1],
        df: |x, d| {
            d[0] = 2.0 * x[0] / (1.0 + x[0] * x[0]);
            d[1] = -1.0;
        },
        g: none,
        jg: none,
        h: |x, h| {
            let a = 1.0 + x[0] * x[0];
            h[0] = a * a + x[1] * x[1] - 4.0;
        },
        jh: |x, j| {
            j[0] = 4.0 * x[0] * (1.0 + x[0] * x[0]);
            j[1] = 2.0 * x[1];
        },
        hess: |x, s, _, m, h| {
            let a = 1.0 + x[0] * x[0];
            let f00 = (2.0 - 2.0 * x[0] * x[0]) / (a * a);
            h.copy_from_slice(&[
                s * f00 + m[0] * (4.0 + 12.0 * x[0] * x[0]),
                0.0,
                0.0,
                2.0 * m[0],
            ]);
        },
    };
    TestCase {
        name: "hs7",
        problem: Box::new(p),
        x0: vec![2.0, 2.0],
        x_star: vec![0.0, 3f64.sqrt()],
        f_star: -(3f64.sqrt()),
    }
}

const RB_N: usize = 20;

/// Extended Rosenbrock in 20 variables (Moré–Garbow–Hillstrom no. 21: ten independent 2-D
/// Rosenbrock valleys, so the minimizer is unique), tilted by `+Σxᵢ` and constrained by
/// `Σxᵢ >= 20`, so the minimizer stays `(1, …, 1)` but the inequality is active with
/// multiplier 1: `f(x) = Σₖ [100(x₂ₖ₊₁ − x₂ₖ²)² + (1 − x₂ₖ)²] + Σᵢ xᵢ`, `−2 <= x <= 2`,
/// start `(−1.2, 1, −1.2, 1, …)`.
pub fn rosenbrock20() -> TestCase {
    let p = FnProblem {
        n: RB_N,
        mi: 1,
        me: 0,
        lb: vec![-2.0; RB_N],
        ub: vec![2.0; RB_N],
        f: |x| {
            let mut f = x.iter().sum::<f64>();
            for i in (0..RB_N).step_by(2) {
                let a = x[i + 1] - x[i] * x[i];
                f += 100.0 * a * a + (1.0 - x[i]) * (1.0 - x[i]);
            }
            f
        },
        df: |x, d| {
            d.iter_mut().for_each(|v| *v = 1.0);
            for i in (0..RB_N).step_by(2) {
                let a = x[i + 1] - x[i] * x[i];
                d[i] += -400.0 * x[i] * a - 2.0 * (1.0 - x[i]);
                d[i + 1] += 200.0 * a;
            }
        },
        g: |x, g| g[0] = RB_N as f64 - x.iter().sum::<f64>(),
        jg: |_, j| j.iter_mut().for_each(|v| *v = -1.0),
        h: none,
        jh: none,
        hess: |x, s, _, _, h| {
            let n = RB_N;
            h.iter_mut().for_each(|v| *v = 0.0);
            for i in (0..n).step_by(2) {
                h[i * n + i] += s * (1200.0 * x[i] * x[i] - 400.0 * x[i + 1] + 2.0);
                h[i * n + i + 1] += s * (-400.0 * x[i]);
                h[(i + 1) * n + i] += s * (-400.0 * x[i]);
                h[(i + 1) * n + i + 1] += s * 200.0;
            }
        },
    };
    let x0 = (0..RB_N)
        .map(|i| if i % 2 == 0 { -1.2 } else { 1.0 })
        .collect();
    TestCase {
        name: "rosenbrock20",
        problem: Box::new(p),
        x0,
        x_star: vec![1.0; RB_N],
        f_star: RB_N as f64,
    }
}

/// A seeded SplitMix64 generator (no dependency on `rand`).
#[derive(Debug, Clone)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    /// Next raw 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// A strictly convex QP `min ½xᵀQx + qᵀx s.t. Ax <= b`, dense.
#[derive(Debug, Clone)]
pub struct ConvexQp {
    /// Variables.
    pub n: usize,
    /// Inequalities.
    pub m: usize,
    /// `n × n` row-major, symmetric positive definite.
    pub q_mat: Vec<f64>,
    /// Linear cost.
    pub q: Vec<f64>,
    /// `m × n` row-major.
    pub a: Vec<f64>,
    /// Right-hand side.
    pub b: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
}

impl ConvexQp {
    /// A random instance: `Q = MᵀM/n + ½I`, `q ~ 5·N(0,1)`, `A ~ N(0,1)/√n`,
    /// `b ~ 1 + U(0,1)` (so `x = 0` is strictly feasible and many constraints are active).
    pub fn random(n: usize, m: usize, seed: u64) -> Self {
        let mut r = SplitMix64(seed);
        let mm: Vec<f64> = (0..n * n).map(|_| r.normal()).collect();
        let mut q_mat = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                let mut s = 0.0;
                for k in 0..n {
                    s += mm[k * n + i] * mm[k * n + j];
                }
                q_mat[i * n + j] = s / n as f64 + if i == j { 0.5 } else { 0.0 };
            }
        }
        let q = (0..n).map(|_| 5.0 * r.normal()).collect();
        let sc = 1.0 / (n as f64).sqrt();
        let a = (0..m * n).map(|_| sc * r.normal()).collect();
        let b = (0..m).map(|_| 1.0 + r.uniform()).collect();
        Self {
            n,
            m,
            q_mat,
            q,
            a,
            b,
            lb: vec![f64::NEG_INFINITY; n],
            ub: vec![f64::INFINITY; n],
        }
    }

    /// Solves the QP with clarabel directly (the reference for the conformance suite).
    /// Returns `(x, cost)`.
    pub fn solve_with_clarabel(&self) -> (Vec<f64>, f64) {
        use clarabel::algebra::CscMatrix;
        use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT};
        let n = self.n;
        let (mut cp, mut rp, mut vp) = (vec![0], vec![], vec![]);
        for j in 0..n {
            for i in 0..=j {
                rp.push(i);
                vp.push(self.q_mat[i * n + j]);
            }
            cp.push(rp.len());
        }
        let p = CscMatrix::new(n, n, cp, rp, vp);
        let (mut ca, mut ra, mut va) = (vec![0], vec![], vec![]);
        for j in 0..n {
            for i in 0..self.m {
                ra.push(i);
                va.push(self.a[i * n + j]);
            }
            ca.push(ra.len());
        }
        let a = CscMatrix::new(self.m, n, ca, ra, va);
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: 1e-12,
            tol_gap_rel: 1e-12,
            tol_feas: 1e-12,
            ..DefaultSettings::default()
        };
        let cones = [NonnegativeConeT(self.m)];
        let mut s =
            DefaultSolver::new(&p, &self.q, &a, &self.b, &cones, settings).expect("valid QP data");
        s.solve();
        let x = s.solution.x.clone();
        let f = self.value(&x);
        (x, f)
    }

    fn value(&self, x: &[f64]) -> f64 {
        let n = self.n;
        let mut f = 0.0;
        for i in 0..n {
            let mut qx = 0.0;
            for j in 0..n {
                qx += self.q_mat[i * n + j] * x[j];
            }
            f += 0.5 * x[i] * qx + self.q[i] * x[i];
        }
        f
    }
}

impl Domain for ConvexQp {
    fn dim(&self) -> usize {
        self.n
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
}
impl Cost for ConvexQp {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        Ok(self.value(x))
    }
}
impl Constraints for ConvexQp {
    fn num_ineq(&self) -> usize {
        self.m
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        let n = self.n;
        for i in 0..self.m {
            let row = &self.a[i * n..(i + 1) * n];
            g[i] = row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>() - self.b[i];
        }
        Ok(())
    }
}
impl Gradient for ConvexQp {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        let n = self.n;
        for i in 0..n {
            let row = &self.q_mat[i * n..(i + 1) * n];
            grad[i] = row.iter().zip(x).map(|(a, b)| a * b).sum::<f64>() + self.q[i];
        }
        Ok(())
    }
}
impl Jacobians for ConvexQp {
    fn ineq_jacobian(&mut self, _x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        jac.copy_from_slice(&self.a);
        Ok(())
    }
}
impl LagrangianHessian for ConvexQp {
    fn lagrangian_hessian(
        &mut self,
        _x: &[f64],
        sigma: f64,
        _lambda: &[f64],
        _mu: &[f64],
        hess: &mut [f64],
    ) -> Result<(), EvalError> {
        for (h, q) in hess.iter_mut().zip(&self.q_mat) {
            *h = sigma * q;
        }
        Ok(())
    }
}
impl Problem for ConvexQp {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
    fn as_lagrangian_hessian(&mut self) -> Option<&mut dyn LagrangianHessian> {
        Some(self)
    }
}

/// The random QP case: 30 variables, 200 inequalities, seed 7, reference from clarabel.
pub fn random_qp200() -> TestCase {
    let qp = ConvexQp::random(30, 200, 7);
    let (x_star, f_star) = qp.solve_with_clarabel();
    TestCase {
        name: "random_qp200",
        x0: vec![0.0; qp.n],
        problem: Box::new(qp),
        x_star,
        f_star,
    }
}

/// Planner-shaped problem: 3 knots × 6 joint angles of a planar 6-link chain.
///
/// Cost: `Σₖ w_p‖p(qₖ) − tₖ‖² + w_s Σₖ‖qₖ − qₖ₋₁‖² + w_r‖q‖²` (p = forward kinematics of
/// the tip, `q₋₁` fixed). Constraints per knot: 15 "chamber pressures"
/// `πᶜ(qₖ) = Kᶜ·qₖ + aᶜ sin(qₖ,ⱼ₍c₎) + π⁰ᶜ` within `[π_min, π_max]` (30 inequalities) and their
/// rates `|πᶜ(qₖ) − πᶜ(qₖ₋₁)| <= r` (30 inequalities): 180 smooth nonlinear inequalities,
/// many active at the solution. Bounds `|q| <= 1.5`.
#[derive(Debug, Clone)]
pub struct PlannerLike {
    lengths: [f64; 6],
    targets: [[f64; 2]; 3],
    q_prev: [f64; 6],
    k: Vec<[f64; 6]>,
    a: Vec<f64>,
    joint: Vec<usize>,
    p0: Vec<f64>,
    p_min: f64,
    p_max: f64,
    rate: f64,
    w_p: f64,
    w_s: f64,
    w_r: f64,
    lb: Vec<f64>,
    ub: Vec<f64>,
    // scratch: pressures per knot (3 x 15), their gradients (3 x 15 x 6)
    pr: Vec<f64>,
    dpr: Vec<f64>,
}

const PL_KNOTS: usize = 3;
const PL_J: usize = 6;
const PL_C: usize = 15;

impl PlannerLike {
    /// The fixed instance used by the suite (seed 11).
    pub fn new() -> Self {
        let mut r = SplitMix64(11);
        let k = (0..PL_C)
            .map(|_| {
                let mut row = [0.0; 6];
                for v in row.iter_mut() {
                    *v = 0.8 * (2.0 * r.uniform() - 1.0);
                }
                row
            })
            .collect();
        let a = (0..PL_C)
            .map(|_| 0.05 * (2.0 * r.uniform() - 1.0))
            .collect();
        let joint = (0..PL_C).map(|c| c % PL_J).collect();
        let p0 = (0..PL_C).map(|_| 0.1 * (2.0 * r.uniform() - 1.0)).collect();
        Self {
            lengths: [0.3, 0.25, 0.2, 0.15, 0.1, 0.05],
            targets: [[1.0, 0.2], [0.97, 0.3], [0.93, 0.4]],
            q_prev: [0.0; 6],
            k,
            a,
            joint,
            p0,
            p_min: -0.2,
            p_max: 0.2,
            rate: 0.12,
            w_p: 10.0,
            w_s: 0.1,
            w_r: 0.05,
            lb: vec![-1.5; PL_KNOTS * PL_J],
            ub: vec![1.5; PL_KNOTS * PL_J],
            pr: vec![0.0; PL_KNOTS * PL_C],
            dpr: vec![0.0; PL_KNOTS * PL_C * PL_J],
        }
    }

    /// Tip position and its Jacobian (2 × 6, row-major) and the "tails" used by second
    /// derivatives: `tail_c[j] = Σ_{i>=j} lᵢ cos θᵢ`, `tail_s[j] = Σ_{i>=j} lᵢ sin θᵢ`.
    fn fk(&self, q: &[f64]) -> ([f64; 2], [f64; 6], [f64; 6]) {
        let mut th = 0.0;
        let mut c = [0.0; 6];
        let mut s = [0.0; 6];
        for i in 0..PL_J {
            th += q[i];
            c[i] = self.lengths[i] * th.cos();
            s[i] = self.lengths[i] * th.sin();
        }
        let mut tc = [0.0; 6];
        let mut ts = [0.0; 6];
        let (mut ac, mut as_) = (0.0, 0.0);
        for i in (0..PL_J).rev() {
            ac += c[i];
            as_ += s[i];
            tc[i] = ac;
            ts[i] = as_;
        }
        ([tc[0], ts[0]], tc, ts)
    }

    fn pressures(&mut self, x: &[f64]) {
        for kn in 0..PL_KNOTS {
            let q = &x[kn * PL_J..(kn + 1) * PL_J];
            for c in 0..PL_C {
                let j = self.joint[c];
                let mut p = self.p0[c] + self.a[c] * q[j].sin();
                for (kk, qq) in self.k[c].iter().zip(q) {
                    p += kk * qq;
                }
                self.pr[kn * PL_C + c] = p;
                let d = &mut self.dpr[(kn * PL_C + c) * PL_J..(kn * PL_C + c + 1) * PL_J];
                d.copy_from_slice(&self.k[c]);
                d[j] += self.a[c] * q[j].cos();
            }
        }
    }

    fn prev_pressure(&self, c: usize) -> f64 {
        let j = self.joint[c];
        let mut p = self.p0[c] + self.a[c] * self.q_prev[j].sin();
        for (kk, qq) in self.k[c].iter().zip(&self.q_prev) {
            p += kk * qq;
        }
        p
    }

    fn knot(x: &[f64], kn: usize) -> &[f64] {
        &x[kn * PL_J..(kn + 1) * PL_J]
    }

    fn prev_q<'s>(&'s self, x: &'s [f64], kn: usize) -> &'s [f64] {
        if kn == 0 {
            &self.q_prev
        } else {
            Self::knot(x, kn - 1)
        }
    }

    fn hess_cost(&self, x: &[f64], sigma: f64, gauss_newton: bool, h: &mut [f64]) {
        let n = PL_KNOTS * PL_J;
        h.iter_mut().for_each(|v| *v = 0.0);
        for kn in 0..PL_KNOTS {
            let q = Self::knot(x, kn);
            let (p, tc, ts) = self.fk(q);
            let ex = p[0] - self.targets[kn][0];
            let ey = p[1] - self.targets[kn][1];
            for a in 0..PL_J {
                for b in 0..PL_J {
                    // ∂px/∂q_a = -ts[a], ∂py/∂q_a = tc[a]
                    let mut v = ts[a] * ts[b] + tc[a] * tc[b];
                    if !gauss_newton {
                        let m = a.max(b);
                        v += -ex * tc[m] - ey * ts[m];
                    }
                    h[(kn * PL_J + a) * n + kn * PL_J + b] += sigma * 2.0 * self.w_p * v;
                }
            }
        }
        // smoothness: w_s Σ ||q_k - q_{k-1}||^2 and regularization w_r ||x||^2
        for kn in 0..PL_KNOTS {
            for j in 0..PL_J {
                let i = kn * PL_J + j;
                h[i * n + i] += sigma * 2.0 * (self.w_s + self.w_r);
                if kn > 0 {
                    let ip = i - PL_J;
                    h[ip * n + ip] += sigma * 2.0 * self.w_s;
                    h[i * n + ip] -= sigma * 2.0 * self.w_s;
                    h[ip * n + i] -= sigma * 2.0 * self.w_s;
                }
            }
        }
    }
}

impl Default for PlannerLike {
    fn default() -> Self {
        Self::new()
    }
}

impl Domain for PlannerLike {
    fn dim(&self) -> usize {
        PL_KNOTS * PL_J
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }
}
impl Cost for PlannerLike {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        let mut f = 0.0;
        for kn in 0..PL_KNOTS {
            let q = Self::knot(x, kn);
            let (p, _, _) = self.fk(q);
            let ex = p[0] - self.targets[kn][0];
            let ey = p[1] - self.targets[kn][1];
            f += self.w_p * (ex * ex + ey * ey);
            let qp = self.prev_q(x, kn);
            for j in 0..PL_J {
                let d = q[j] - qp[j];
                f += self.w_s * d * d + self.w_r * q[j] * q[j];
            }
        }
        Ok(f)
    }
}
impl Constraints for PlannerLike {
    fn num_ineq(&self) -> usize {
        PL_KNOTS * 4 * PL_C
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.pressures(x);
        for kn in 0..PL_KNOTS {
            let base = kn * 4 * PL_C;
            for c in 0..PL_C {
                let p = self.pr[kn * PL_C + c];
                let pp = if kn == 0 {
                    self.prev_pressure(c)
                } else {
                    self.pr[(kn - 1) * PL_C + c]
                };
                g[base + c] = p - self.p_max;
                g[base + PL_C + c] = self.p_min - p;
                g[base + 2 * PL_C + c] = (p - pp) - self.rate;
                g[base + 3 * PL_C + c] = -(p - pp) - self.rate;
            }
        }
        Ok(())
    }
}
impl Gradient for PlannerLike {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        grad.iter_mut().for_each(|v| *v = 0.0);
        for kn in 0..PL_KNOTS {
            let q = Self::knot(x, kn);
            let (p, tc, ts) = self.fk(q);
            let ex = p[0] - self.targets[kn][0];
            let ey = p[1] - self.targets[kn][1];
            for j in 0..PL_J {
                grad[kn * PL_J + j] += 2.0 * self.w_p * (-ex * ts[j] + ey * tc[j]);
                grad[kn * PL_J + j] += 2.0 * self.w_r * q[j];
            }
            let qp: Vec<f64> = self.prev_q(x, kn).to_vec();
            for j in 0..PL_J {
                let d = q[j] - qp[j];
                grad[kn * PL_J + j] += 2.0 * self.w_s * d;
                if kn > 0 {
                    grad[(kn - 1) * PL_J + j] -= 2.0 * self.w_s * d;
                }
            }
        }
        Ok(())
    }
}
impl Jacobians for PlannerLike {
    fn ineq_jacobian(&mut self, x: &[f64], jac: &mut [f64]) -> Result<(), EvalError> {
        let n = PL_KNOTS * PL_J;
        self.pressures(x);
        jac.iter_mut().for_each(|v| *v = 0.0);
        for kn in 0..PL_KNOTS {
            let base = kn * 4 * PL_C;
            for c in 0..PL_C {
                let d = &self.dpr[(kn * PL_C + c) * PL_J..(kn * PL_C + c + 1) * PL_J];
                for j in 0..PL_J {
                    let col = kn * PL_J + j;
                    jac[(base + c) * n + col] = d[j];
                    jac[(base + PL_C + c) * n + col] = -d[j];
                    jac[(base + 2 * PL_C + c) * n + col] = d[j];
                    jac[(base + 3 * PL_C + c) * n + col] = -d[j];
                }
                if kn > 0 {
                    let dp =
                        &self.dpr[((kn - 1) * PL_C + c) * PL_J..((kn - 1) * PL_C + c + 1) * PL_J];
                    for j in 0..PL_J {
                        let col = (kn - 1) * PL_J + j;
                        jac[(base + 2 * PL_C + c) * n + col] = -dp[j];
                        jac[(base + 3 * PL_C + c) * n + col] = dp[j];
                    }
                }
            }
        }
        Ok(())
    }
}
impl LagrangianHessian for PlannerLike {
    fn lagrangian_hessian(
        &mut self,
        x: &[f64],
        sigma: f64,
        lambda: &[f64],
        _mu: &[f64],
        hess: &mut [f64],
    ) -> Result<(), EvalError> {
        let n = PL_KNOTS * PL_J;
        self.hess_cost(x, sigma, false, hess);
        for kn in 0..PL_KNOTS {
            let base = kn * 4 * PL_C;
            for c in 0..PL_C {
                let j = self.joint[c];
                // ∇²π = -a sin(q_j) at (j, j)
                let curv = |q: &[f64]| -self.a[c] * q[j].sin();
                let ck = curv(Self::knot(x, kn));
                let w = lambda[base + c] - lambda[base + PL_C + c] + lambda[base + 2 * PL_C + c]
                    - lambda[base + 3 * PL_C + c];
                let i = kn * PL_J + j;
                hess[i * n + i] += w * ck;
                if kn > 0 {
                    let cp = curv(Self::knot(x, kn - 1));
                    let wr = -lambda[base + 2 * PL_C + c] + lambda[base + 3 * PL_C + c];
                    let ip = (kn - 1) * PL_J + j;
                    hess[ip * n + ip] += wr * cp;
                }
            }
        }
        Ok(())
    }
}
impl GaussNewtonHessian for PlannerLike {
    fn gauss_newton_hessian(&mut self, x: &[f64], hess: &mut [f64]) -> Result<(), EvalError> {
        self.hess_cost(x, 1.0, true, hess);
        Ok(())
    }
}
impl Problem for PlannerLike {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        Some(self)
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        Some(self)
    }
    fn as_lagrangian_hessian(&mut self) -> Option<&mut dyn LagrangianHessian> {
        Some(self)
    }
    fn as_gauss_newton_hessian(&mut self) -> Option<&mut dyn GaussNewtonHessian> {
        Some(self)
    }
}

/// The planner-like case (12 of its 180 inequalities are active at the solution).
pub fn planner_like() -> TestCase {
    TestCase {
        name: "planner_like",
        problem: Box::new(PlannerLike::new()),
        x0: vec![0.0; PL_KNOTS * PL_J],
        x_star: PLANNER_X_STAR.to_vec(),
        f_star: PLANNER_F_STAR,
    }
}

/// Reference minimizer of [`PlannerLike`] (from `examples/reference.rs`: `sqp`, exact
/// Hessian; `cobyla` and every gradient backend agree on the cost to 1e-9).
pub const PLANNER_X_STAR: [f64; 18] = [
    0.10848644039590495,
    0.05500743477798323,
    0.05708085279393007,
    0.07910693738978138,
    -0.0008790922837528636,
    -0.014058134908633658,
    0.21517402418760398,
    0.05114929103558513,
    0.045016044407934615,
    0.11877472479792578,
    -0.06360534408618601,
    -0.020894875995364454,
    0.3228665280518133,
    -0.023435109394736555,
    0.005791846174719589,
    0.074719236563208,
    -0.14136162845571545,
    -0.009266536687769207,
];
/// Reference optimal cost of [`PlannerLike`].
pub const PLANNER_F_STAR: f64 = 0.14837034592121723;

/// Hides capabilities of a problem (e.g. to test finite-difference fallbacks, or to run a
/// gradient-based backend on "derivative-free" data).
pub struct Masked<'a> {
    inner: &'a mut dyn Problem,
    /// Expose the gradient.
    pub gradient: bool,
    /// Expose the Jacobians.
    pub jacobians: bool,
    /// Expose the Hessians.
    pub hessians: bool,
}

impl<'a> Masked<'a> {
    /// Hides every derivative of `inner`.
    pub fn values_only(inner: &'a mut dyn Problem) -> Self {
        Self {
            inner,
            gradient: false,
            jacobians: false,
            hessians: false,
        }
    }
    /// Hides only the Hessians of `inner`.
    pub fn first_order(inner: &'a mut dyn Problem) -> Self {
        Self {
            inner,
            gradient: true,
            jacobians: true,
            hessians: false,
        }
    }
}

impl Domain for Masked<'_> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn bounds(&self) -> (&[f64], &[f64]) {
        self.inner.bounds()
    }
}
impl Cost for Masked<'_> {
    fn cost(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        self.inner.cost(x)
    }
}
impl Constraints for Masked<'_> {
    fn num_ineq(&self) -> usize {
        self.inner.num_ineq()
    }
    fn num_eq(&self) -> usize {
        self.inner.num_eq()
    }
    fn ineq(&mut self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.inner.ineq(x, g)
    }
    fn eq(&mut self, x: &[f64], h: &mut [f64]) -> Result<(), EvalError> {
        self.inner.eq(x, h)
    }
}
impl Problem for Masked<'_> {
    fn as_gradient(&mut self) -> Option<&mut dyn Gradient> {
        if self.gradient {
            self.inner.as_gradient()
        } else {
            None
        }
    }
    fn as_jacobians(&mut self) -> Option<&mut dyn Jacobians> {
        if self.jacobians {
            self.inner.as_jacobians()
        } else {
            None
        }
    }
    fn as_lagrangian_hessian(&mut self) -> Option<&mut dyn LagrangianHessian> {
        if self.hessians {
            self.inner.as_lagrangian_hessian()
        } else {
            None
        }
    }
    fn as_gauss_newton_hessian(&mut self) -> Option<&mut dyn GaussNewtonHessian> {
        if self.hessians {
            self.inner.as_gauss_newton_hessian()
        } else {
            None
        }
    }
    fn evaluate(&mut self, x: &[f64], g: &mut [f64], h: &mut [f64]) -> Result<f64, EvalError> {
        self.inner.evaluate(x, g, h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every analytic derivative agrees with central differences.
    #[test]
    fn derivatives_match_finite_differences() {
        for mut case in all() {
            let p = &mut case.problem;
            let n = p.dim();
            let (mi, me) = (p.num_ineq(), p.num_eq());
            // a point inside the bounds, off the start
            let (lb, ub) = p.bounds();
            let x: Vec<f64> = case
                .x0
                .iter()
                .enumerate()
                .map(|(i, v)| (v + 0.1 * (i as f64 + 1.0).sin()).clamp(lb[i] + 1e-3, ub[i] - 1e-3))
                .collect();
            let mut grad = vec![0.0; n];
            let mut jg = vec![0.0; mi * n];
            let mut jh = vec![0.0; me * n];
            p.evaluate_derivatives(&x, &mut grad, &mut jg, &mut jh)
                .unwrap();
            let lam: Vec<f64> = (0..mi).map(|i| 0.5 + (i % 3) as f64).collect();
            let mu: Vec<f64> = (0..me).map(|i| 0.7 - i as f64).collect();
            let mut hs = vec![0.0; n * n];
            p.as_lagrangian_hessian()
                .unwrap()
                .lagrangian_hessian(&x, 1.3, &lam, &mu, &mut hs)
                .unwrap();
            let eps = 1e-6;
            let mut g0 = vec![0.0; mi];
            let mut h0 = vec![0.0; me];
            let mut g1 = vec![0.0; mi];
            let mut h1 = vec![0.0; me];
            let mut grad_p = vec![0.0; n];
            let mut grad_m = vec![0.0; n];
            let mut jgp = vec![0.0; mi * n];
            let mut jgm = vec![0.0; mi * n];
            let mut jhp = vec![0.0; me * n];
            let mut jhm = vec![0.0; me * n];
            for j in 0..n {
                let mut xp = x.clone();
                let mut xm = x.clone();
                xp[j] += eps;
                xm[j] -= eps;
                let fp = p.evaluate(&xp, &mut g0, &mut h0).unwrap();
                let fm = p.evaluate(&xm, &mut g1, &mut h1).unwrap();
                let fd = (fp - fm) / (2.0 * eps);
                assert!(
                    (fd - grad[j]).abs() < 1e-5 * (1.0 + fd.abs()),
                    "{} grad {j}: {fd} vs {}",
                    case.name,
                    grad[j]
                );
                for i in 0..mi {
                    let fd = (g0[i] - g1[i]) / (2.0 * eps);
                    assert!(
                        (fd - jg[i * n + j]).abs() < 1e-5 * (1.0 + fd.abs()),
                        "{} jg {i},{j}",
                        case.name
                    );
                }
                for i in 0..me {
                    let fd = (h0[i] - h1[i]) / (2.0 * eps);
                    assert!(
                        (fd - jh[i * n + j]).abs() < 1e-5 * (1.0 + fd.abs()),
                        "{} jh {i},{j}",
                        case.name
                    );
                }
                // Hessian column j from gradients of the Lagrangian
                p.evaluate_derivatives(&xp, &mut grad_p, &mut jgp, &mut jhp)
                    .unwrap();
                p.evaluate_derivatives(&xm, &mut grad_m, &mut jgm, &mut jhm)
                    .unwrap();
                for a in 0..n {
                    let mut lp = 1.3 * grad_p[a];
                    let mut lm = 1.3 * grad_m[a];
                    for i in 0..mi {
                        lp += lam[i] * jgp[i * n + a];
                        lm += lam[i] * jgm[i * n + a];
                    }
                    for i in 0..me {
                        lp += mu[i] * jhp[i * n + a];
                        lm += mu[i] * jhm[i * n + a];
                    }
                    let fd = (lp - lm) / (2.0 * eps);
                    assert!(
                        (fd - hs[a * n + j]).abs() < 1e-4 * (1.0 + fd.abs()),
                        "{} hess {a},{j}: {fd} vs {}",
                        case.name,
                        hs[a * n + j]
                    );
                }
            }
        }
    }

    #[test]
    fn references_are_feasible() {
        for mut case in all() {
            let p = &mut case.problem;
            let mut g = vec![0.0; p.num_ineq()];
            let mut h = vec![0.0; p.num_eq()];
            let f = p.evaluate(&case.x_star, &mut g, &mut h).unwrap();
            assert!(
                (f - case.f_star).abs() < 1e-6 * (1.0 + f.abs()),
                "{}: {f} vs {}",
                case.name,
                case.f_star
            );
            assert!(g.iter().all(|v| *v < 1e-6), "{}: {g:?}", case.name);
            assert!(h.iter().all(|v| v.abs() < 1e-6), "{}: {h:?}", case.name);
        }
    }
}
