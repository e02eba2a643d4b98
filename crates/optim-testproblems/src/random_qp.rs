//! Random strictly convex QPs (seeded), with a clarabel reference solution.

use softplan_dense::dot;
use softplan_optim::{
    Constraints, Cost, Domain, EvalError, Gradient, Jacobians, LagrangianHessian, Problem,
};

use crate::TestCase;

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
            g[i] = dot(row, x) - self.b[i];
        }
        Ok(())
    }
}
impl Gradient for ConvexQp {
    fn gradient(&mut self, x: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        let n = self.n;
        for i in 0..n {
            let row = &self.q_mat[i * n..(i + 1) * n];
            grad[i] = dot(row, x) + self.q[i];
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
