//! A planner-shaped problem: forward-kinematics cost, pressure and rate limits.

use softplan_optim::{
    Constraints, Cost, Domain, EvalError, GaussNewtonHessian, Gradient, Jacobians,
    LagrangianHessian, Problem,
};

use crate::TestCase;
use crate::random_qp::SplitMix64;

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

/// Reference minimizer of [`PlannerLike`] (from `crates/optim/tools/reference.rs`: `sqp`, exact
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
