//! The finite-difference fallback for problems without analytic gradients or Jacobians.

use super::Abort;
use super::Evaluator;
use crate::FiniteDifference;

impl Evaluator<'_, '_> {
    /// Finite-difference gradient and/or Jacobians; steps stay inside the bounds.
    pub(super) fn finite_differences(
        &mut self,
        x: &[f64],
        f0: f64,
        g0: &[f64],
        h0: &[f64],
        mut grad: Option<&mut [f64]>,
        mut jac: Option<(&mut [f64], &mut [f64])>,
    ) -> Result<(), Abort> {
        let n = self.n;
        if grad.is_some() {
            self.fd_use.gradient = true;
        }
        let need_con = jac.is_some();
        if need_con {
            self.fd_use.jacobian = true;
        }
        let mut xs = std::mem::take(&mut self.xs);
        let mut gs = std::mem::take(&mut self.gs);
        let mut hs = std::mem::take(&mut self.hs);
        let mut gs2 = std::mem::take(&mut self.gs2);
        let mut hs2 = std::mem::take(&mut self.hs2);
        xs.copy_from_slice(x);
        let mut result = Ok(());
        for j in 0..n {
            let xj = x[j];
            let step = self.fd_step * xj.abs().max(1.0);
            let room_up = self.ub[j] - xj;
            let room_dn = xj - self.lb[j];
            let central =
                self.fd == FiniteDifference::Central && room_up >= step && room_dn >= step;
            if central {
                xs[j] = xj + step;
                let fp = if need_con {
                    self.eval(&xs, &mut gs, &mut hs)
                } else {
                    self.cost_only(&xs)
                };
                xs[j] = xj - step;
                let fm = match &fp {
                    Ok(_) if need_con => self.eval(&xs, &mut gs2, &mut hs2),
                    Ok(_) => self.cost_only(&xs),
                    Err(e) => Err(e.clone()),
                };
                xs[j] = xj;
                let (fp, fm) = match (fp, fm) {
                    (Ok(a), Ok(b)) => (a, b),
                    (Err(e), _) | (_, Err(e)) => {
                        result = Err(e);
                        break;
                    }
                };
                let d = 2.0 * step;
                if let Some(gr) = grad.as_deref_mut() {
                    gr[j] = (fp - fm) / d;
                }
                if let Some((jg, jh)) = jac.as_mut() {
                    for i in 0..self.mi {
                        jg[i * n + j] = (gs[i] - gs2[i]) / d;
                    }
                    for i in 0..self.me {
                        jh[i * n + j] = (hs[i] - hs2[i]) / d;
                    }
                }
            } else {
                let xp = if room_up >= step {
                    xj + step
                } else if room_dn >= step {
                    xj - step
                } else if room_up >= room_dn {
                    xj + room_up
                } else {
                    xj - room_dn
                };
                let d = xp - xj;
                if d == 0.0 {
                    // Fixed variable (lower == upper): the derivative does not matter.
                    if let Some(gr) = grad.as_deref_mut() {
                        gr[j] = 0.0;
                    }
                    if let Some((jg, jh)) = jac.as_mut() {
                        for i in 0..self.mi {
                            jg[i * n + j] = 0.0;
                        }
                        for i in 0..self.me {
                            jh[i * n + j] = 0.0;
                        }
                    }
                    continue;
                }
                xs[j] = xp;
                let fp = if need_con {
                    self.eval(&xs, &mut gs, &mut hs)
                } else {
                    self.cost_only(&xs)
                };
                xs[j] = xj;
                let fp = match fp {
                    Ok(v) => v,
                    Err(e) => {
                        result = Err(e);
                        break;
                    }
                };
                if let Some(gr) = grad.as_deref_mut() {
                    gr[j] = (fp - f0) / d;
                }
                if let Some((jg, jh)) = jac.as_mut() {
                    for i in 0..self.mi {
                        jg[i * n + j] = (gs[i] - g0[i]) / d;
                    }
                    for i in 0..self.me {
                        jh[i * n + j] = (hs[i] - h0[i]) / d;
                    }
                }
            }
        }
        self.xs = xs;
        self.gs = gs;
        self.hs = hs;
        self.gs2 = gs2;
        self.hs2 = hs2;
        result
    }
}
