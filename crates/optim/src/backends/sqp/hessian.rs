//! The QP Hessian: the damped BFGS model, and for exact / Gauss–Newton Hessians the
//! convexification that keeps the QP strictly convex without spoiling Newton steps.

use softplan_dense::{cholesky_in_place, dot, mat_vec};

use super::kkt::{lagrangian_gradient, mult_threshold};
use super::state::{SqpState, Stop};
use crate::eval::{Abort, Evaluator};
use crate::{HessianMode, Status};

impl SqpState {
    /// Exact / Gauss–Newton mode: evaluates the problem's Hessian at `x` and convexifies it
    /// into the QP Hessian (BFGS mode keeps its model).
    pub(super) fn update_hessian_model(
        &mut self,
        ev: &mut Evaluator<'_, '_>,
        it: usize,
    ) -> Result<(), Stop> {
        let r = match self.settings.hessian {
            HessianMode::Bfgs => return Ok(()),
            HessianMode::Exact => {
                let (x, lam, mu, hs) = (&self.x, &self.lambda, &self.mu, &mut self.problem_hessian);
                ev.problem()
                    .as_lagrangian_hessian()
                    .map(|p| p.lagrangian_hessian(x, 1.0, lam, mu, hs))
            }
            HessianMode::GaussNewton => {
                let (x, hs) = (&self.x, &mut self.problem_hessian);
                ev.problem()
                    .as_gauss_newton_hessian()
                    .map(|p| p.gauss_newton_hessian(x, hs))
            }
        };
        ev.count_hessian();
        match r {
            Some(Ok(())) if self.problem_hessian.iter().all(|v| v.is_finite()) => {}
            Some(Err(e)) => {
                return Err(self.hessian_failed(ev, format!("Hessian evaluation failed: {e}"), it));
            }
            _ => return Err(self.hessian_failed(ev, "Hessian is not finite".into(), it)),
        }
        self.convexify_hessian();
        Ok(())
    }

    /// Records a failed Hessian evaluation and ends the solve.
    fn hessian_failed(&self, ev: &mut Evaluator<'_, '_>, message: String, it: usize) -> Stop {
        let _ = ev.fail::<()>(Abort::Evaluation(message));
        self.done(Status::EvaluationFailed, it - 1, "stopped")
    }

    /// Exact / Gauss-Newton mode: makes the Hessian in `self.problem_hessian` positive
    /// definite for the QP without spoiling Newton steps. If it is indefinite, curvature
    /// `ρ JₐᵀJₐ` along the predicted active constraints is added first (this leaves the
    /// equality-constrained QP step unchanged and is positive definite whenever the reduced
    /// Hessian is, by Finsler's lemma); only if that fails is a multiple of the identity added.
    fn convexify_hessian(&mut self) {
        let n = self.n;
        symmetrize(&mut self.problem_hessian, n);
        self.scratch
            .hess_scratch
            .copy_from_slice(&self.problem_hessian);
        if cholesky_in_place(&mut self.scratch.hess_scratch, n).is_ok() {
            self.qp_hessian.copy_from_slice(&self.problem_hessian);
            return;
        }
        let scale = (0..n)
            .map(|i| self.problem_hessian[i * n + i].abs())
            .fold(0.0, f64::max)
            .max(1e-8);
        let (rows, bound_active, jnorm) = self.predicted_active_set();
        if !rows.is_empty() || self.me > 0 || !bound_active.is_empty() {
            let mut rho = scale / jnorm.max(1e-12);
            for _ in 0..3 {
                self.add_active_curvature(&rows, &bound_active, rho);
                self.scratch.hess_scratch.copy_from_slice(&self.qp_hessian);
                if cholesky_in_place(&mut self.scratch.hess_scratch, n).is_ok() {
                    return;
                }
                rho *= 10.0;
            }
        }
        // Indefinite on the predicted null space too (e.g. near a saddle): flip and floor the
        // eigenvalues ("absolute-value" modification), which keeps Newton scaling.
        self.qp_hessian.copy_from_slice(&self.problem_hessian);
        if !eigen_modify(&mut self.qp_hessian, n, &mut self.scratch.hess_scratch) {
            self.qp_hessian.copy_from_slice(&self.problem_hessian);
            regularize(&mut self.qp_hessian, n, &mut self.scratch.hess_scratch);
        }
    }

    /// The predicted active set for the convexification: active inequality rows, active
    /// bounds, and the largest squared row norm `‖∇cᵢ‖²` over them and the equalities (at
    /// least 1 when a bound is active).
    fn predicted_active_set(&self) -> (Vec<usize>, Vec<usize>, f64) {
        let n = self.n;
        // the active rows: all equalities, active inequalities, active bounds
        let mut rows: Vec<usize> = Vec::new();
        for i in 0..self.mi {
            if self.ineq_active(i, &self.lambda) {
                rows.push(i);
            }
        }
        let mut jnorm = 0.0f64;
        for &i in &rows {
            jnorm = jnorm.max(dot(
                &self.jg[i * n..(i + 1) * n],
                &self.jg[i * n..(i + 1) * n],
            ));
        }
        for i in 0..self.me {
            jnorm = jnorm.max(dot(
                &self.jh[i * n..(i + 1) * n],
                &self.jh[i * n..(i + 1) * n],
            ));
        }
        let zb_thr = mult_threshold(&self.z_bound);
        let (lb, ub) = (&self.lb, &self.ub);
        let bound_active: Vec<usize> = (0..n)
            .filter(|&j| self.z_bound[j].abs() > zb_thr || self.x[j] <= lb[j] || self.x[j] >= ub[j])
            .collect();
        if !bound_active.is_empty() {
            jnorm = jnorm.max(1.0);
        }
        (rows, bound_active, jnorm)
    }

    /// `qp_hessian = H + ρ (Σ ∇gᵢ∇gᵢᵀ + Σ ∇hⱼ∇hⱼᵀ + Σ eⱼeⱼᵀ)` over the active inequality
    /// `rows`, all equalities and the active bounds.
    fn add_active_curvature(&mut self, rows: &[usize], bound_active: &[usize], rho: f64) {
        let n = self.n;
        self.qp_hessian.copy_from_slice(&self.problem_hessian);
        for &i in rows {
            add_outer(&mut self.qp_hessian, &self.jg[i * n..(i + 1) * n], rho);
        }
        for i in 0..self.me {
            add_outer(&mut self.qp_hessian, &self.jh[i * n..(i + 1) * n], rho);
        }
        for &j in bound_active {
            self.qp_hessian[j * n + j] += rho;
        }
    }

    /// BFGS mode, after a step: the damped update with `s = x+ − x` and
    /// `y = ∇L(x+) − ∇L(x)`, both with the new multipliers (Shanno–Phua scaling of the
    /// initial identity on the first update; a failed update resets the model).
    pub(super) fn update_bfgs(&mut self) {
        let n = self.n;
        let w = &mut self.scratch;
        for j in 0..n {
            w.bfgs_s[j] = self.x_trial[j] - self.x[j];
        }
        lagrangian_gradient(
            &self.grad_trial,
            &self.jg_trial,
            &self.jh_trial,
            &self.lam_qp,
            &self.mu_qp,
            &mut w.bfgs_y,
        );
        lagrangian_gradient(
            &self.grad,
            &self.jg,
            &self.jh,
            &self.lam_qp,
            &self.mu_qp,
            &mut w.lag_grad_old,
        );
        for j in 0..n {
            w.bfgs_y[j] -= w.lag_grad_old[j];
        }
        if self.first_update && self.settings.bfgs_initial_scaling {
            let sy = dot(&w.bfgs_s, &w.bfgs_y);
            let yy = dot(&w.bfgs_y, &w.bfgs_y);
            if sy > 0.0 && yy > 0.0 {
                let scale = yy / sy;
                self.qp_hessian.iter_mut().for_each(|v| *v = 0.0);
                for i in 0..n {
                    self.qp_hessian[i * n + i] = scale;
                }
                self.first_update = false;
            }
        }
        if !bfgs_update(
            &mut self.qp_hessian,
            &w.bfgs_s,
            &w.bfgs_y,
            self.settings.bfgs_damping,
            &mut w.bfgs_bs,
            &mut w.bfgs_r,
        ) {
            self.reset_hessian();
        }
    }

    /// The QP Hessian becomes the identity.
    pub(super) fn reset_hessian(&mut self) {
        let n = self.n;
        self.qp_hessian.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..n {
            self.qp_hessian[i * n + i] = 1.0;
        }
    }
}

/// `b += ρ r rᵀ` (n×n row-major), skipping zero entries of `r`.
fn add_outer(b: &mut [f64], r: &[f64], rho: f64) {
    let n = r.len();
    for a in 0..n {
        if r[a] != 0.0 {
            for c in 0..n {
                b[a * n + c] += rho * r[a] * r[c];
            }
        }
    }
}

/// Replaces `h` (n×n row-major) by `(h + hᵀ) / 2`.
fn symmetrize(h: &mut [f64], n: usize) {
    for i in 0..n {
        for j in i + 1..n {
            let v = 0.5 * (h[i * n + j] + h[j * n + i]);
            h[i * n + j] = v;
            h[j * n + i] = v;
        }
    }
}

/// Makes `h` (symmetric) positive definite by adding `δI` with the smallest δ of a geometric
/// sequence that passes Cholesky. Returns δ.
fn regularize(h: &mut [f64], n: usize, scratch: &mut [f64]) -> f64 {
    symmetrize(h, n);
    let scale = (0..n)
        .map(|i| h[i * n + i].abs())
        .fold(0.0, f64::max)
        .max(1.0);
    let mut delta = 0.0;
    loop {
        scratch.copy_from_slice(h);
        for i in 0..n {
            scratch[i * n + i] += delta;
        }
        if cholesky_in_place(scratch, n).is_ok() {
            for i in 0..n {
                h[i * n + i] += delta;
            }
            return delta;
        }
        delta = if delta == 0.0 {
            1e-8 * scale
        } else {
            delta * 10.0
        };
        if delta > 1e12 * scale {
            // give up: use a scaled identity
            h.iter_mut().for_each(|v| *v = 0.0);
            for i in 0..n {
                h[i * n + i] = scale;
            }
            return f64::INFINITY;
        }
    }
}

/// Replaces symmetric `h` by `V max(|Λ|, ε) Vᵀ` (cyclic Jacobi eigen-decomposition,
/// `ε = 1e-8 · max |λ|`). `v` is n×n scratch. Returns `false` if Jacobi did not converge.
fn eigen_modify(h: &mut [f64], n: usize, v: &mut [f64]) -> bool {
    v.iter_mut().for_each(|x| *x = 0.0);
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    let norm: f64 = h.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
    let mut converged = false;
    for _sweep in 0..50 {
        let mut off = 0.0;
        for p in 0..n {
            for q in p + 1..n {
                off += h[p * n + q] * h[p * n + q];
            }
        }
        if off.sqrt() <= 1e-15 * norm {
            converged = true;
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = h[p * n + q];
                if apq.abs() <= 1e-300 {
                    continue;
                }
                let theta = (h[q * n + q] - h[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let akp = h[k * n + p];
                    let akq = h[k * n + q];
                    h[k * n + p] = c * akp - s * akq;
                    h[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let apk = h[p * n + k];
                    let aqk = h[q * n + k];
                    h[p * n + k] = c * apk - s * aqk;
                    h[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let vkp = v[k * n + p];
                    let vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    if !converged {
        return false;
    }
    let lam: Vec<f64> = (0..n).map(|i| h[i * n + i]).collect();
    let lmax = lam.iter().fold(0.0f64, |m, l| m.max(l.abs())).max(1e-12);
    let lam: Vec<f64> = lam.iter().map(|l| l.abs().max(1e-8 * lmax)).collect();
    for i in 0..n {
        for j in 0..n {
            let mut s = 0.0;
            for k in 0..n {
                s += v[i * n + k] * lam[k] * v[j * n + k];
            }
            h[i * n + j] = s;
        }
    }
    true
}

/// Damped BFGS update of `b` (n×n row-major) with step `s` and gradient change `y`.
fn bfgs_update(
    b: &mut [f64],
    s: &[f64],
    y: &[f64],
    theta_min: f64,
    bs: &mut [f64],
    r: &mut [f64],
) -> bool {
    let n = s.len();
    mat_vec(b, s, bs);
    let sbs = dot(s, bs);
    let sy = dot(s, y);
    if sbs.is_nan() || sbs <= 0.0 || !sbs.is_finite() {
        return false;
    }
    let theta = if sy >= theta_min * sbs {
        1.0
    } else {
        (1.0 - theta_min) * sbs / (sbs - sy)
    };
    for i in 0..n {
        r[i] = theta * y[i] + (1.0 - theta) * bs[i];
    }
    let sr = dot(s, r);
    if sr.is_nan() || sr <= 0.0 || !sr.is_finite() {
        return false;
    }
    for i in 0..n {
        for j in 0..n {
            b[i * n + j] += -bs[i] * bs[j] / sbs + r[i] * r[j] / sr;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_detects_indefinite() {
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        assert!(cholesky_in_place(&mut a, 2).is_err());
        let mut b = vec![4.0, 2.0, 2.0, 3.0];
        assert!(cholesky_in_place(&mut b, 2).is_ok());
        assert!((b[0] - 2.0).abs() < 1e-15);
    }

    #[test]
    fn regularize_makes_pd() {
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        let mut w = vec![0.0; 4];
        let d = regularize(&mut a, 2, &mut w);
        assert!(d > 0.0 && d.is_finite());
        let mut c = a.clone();
        assert!(cholesky_in_place(&mut c, 2).is_ok());
    }

    #[test]
    fn eigen_modify_flips_negative_eigenvalues() {
        // eigenvalues 3 and -1
        let mut a = vec![1.0, 2.0, 2.0, 1.0];
        let mut w = vec![0.0; 4];
        assert!(eigen_modify(&mut a, 2, &mut w));
        // |Λ| = diag(3, 1) in the same eigenbasis: [[2, 1], [1, 2]]
        for (got, want) in a.iter().zip([2.0, 1.0, 1.0, 2.0]) {
            assert!((got - want).abs() < 1e-12, "{a:?}");
        }
    }

    #[test]
    fn damped_bfgs_keeps_pd() {
        let mut b = vec![1.0, 0.0, 0.0, 1.0];
        let s = [1.0, 0.0];
        let y = [-1.0, 0.5]; // negative curvature: damping must keep B PD
        let mut w1 = vec![0.0; 2];
        let mut w2 = vec![0.0; 2];
        assert!(bfgs_update(&mut b, &s, &y, 0.2, &mut w1, &mut w2));
        let mut c = b.clone();
        assert!(cholesky_in_place(&mut c, 2).is_ok());
    }
}
