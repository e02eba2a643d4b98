//! A second-order jet over the two coordinates of a constant-curvature sub-joint along a rate:
//! the small forward-mode AD type that evaluates the sub-joint's motion subspace once and gives
//! `dS/dx`, `Sdot` and `d Sdot / dx` together (used by the analytic derivatives,
//! `crate::derivatives`, through the one copy of the CC formulas in [`crate::cc`]).

use num_dual::Dual2_64;

use crate::cc::CcArith;

/// A second-order jet of a function `F(x)` of the sub-joint's two coordinates along the rate
/// `xd`: the value, the gradient `dF/dx_k`, the rate derivative `dF/dt = grad F . xd`, and its
/// gradient `d(dF/dt)/dx_k = (Hess F xd)_k` (one evaluation gives `dS/dx`, `Sdot` and
/// `d Sdot / dx`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Jet {
    /// The value `F`.
    pub(crate) re: f64,
    /// The gradient `dF/dx_k`.
    pub(crate) g: [f64; 2],
    /// The rate derivative `dF/dt = grad F . xd`.
    pub(crate) t: f64,
    /// Its gradient `d(dF/dt)/dx_k`.
    pub(crate) gt: [f64; 2],
}

impl Jet {
    #[inline]
    pub(crate) fn cst(x: f64) -> Jet {
        Jet {
            re: x,
            g: [0.0; 2],
            t: 0.0,
            gt: [0.0; 2],
        }
    }
    /// Coordinate `k` at value `x` with rate `xd`.
    #[inline]
    pub(crate) fn var(x: f64, k: usize, xd: f64) -> Jet {
        let mut g = [0.0; 2];
        g[k] = 1.0;
        Jet {
            re: x,
            g,
            t: xd,
            gt: [0.0; 2],
        }
    }
    /// `f(w)` for the jet `w`, from `f`, `f'` and `f''` at `w.re` (the chain rule).
    #[inline]
    pub(crate) fn compose(f: &Dual2_64, w: &Jet) -> Jet {
        let (d1, d2) = (f.v1, f.v2);
        Jet {
            re: f.re,
            g: [d1 * w.g[0], d1 * w.g[1]],
            t: d1 * w.t,
            gt: [
                d1 * w.gt[0] + d2 * w.g[0] * w.t,
                d1 * w.gt[1] + d2 * w.g[1] * w.t,
            ],
        }
    }
}

impl std::ops::Mul for Jet {
    type Output = Jet;
    #[inline]
    fn mul(self, b: Jet) -> Jet {
        let a = self;
        Jet {
            re: a.re * b.re,
            g: [a.re * b.g[0] + a.g[0] * b.re, a.re * b.g[1] + a.g[1] * b.re],
            t: a.re * b.t + a.t * b.re,
            gt: [
                a.re * b.gt[0] + a.gt[0] * b.re + a.g[0] * b.t + a.t * b.g[0],
                a.re * b.gt[1] + a.gt[1] * b.re + a.g[1] * b.t + a.t * b.g[1],
            ],
        }
    }
}

impl std::ops::Neg for Jet {
    type Output = Jet;
    #[inline]
    fn neg(self) -> Jet {
        Jet {
            re: -self.re,
            g: [-self.g[0], -self.g[1]],
            t: -self.t,
            gt: [-self.gt[0], -self.gt[1]],
        }
    }
}

impl CcArith for Jet {
    #[inline]
    fn unit() -> Jet {
        Jet::cst(1.0)
    }
}

impl std::ops::Add for Jet {
    type Output = Jet;
    #[inline]
    fn add(self, b: Jet) -> Jet {
        Jet {
            re: self.re + b.re,
            g: [self.g[0] + b.g[0], self.g[1] + b.g[1]],
            t: self.t + b.t,
            gt: [self.gt[0] + b.gt[0], self.gt[1] + b.gt[1]],
        }
    }
}

impl std::ops::Sub for Jet {
    type Output = Jet;
    #[inline]
    fn sub(self, b: Jet) -> Jet {
        Jet {
            re: self.re - b.re,
            g: [self.g[0] - b.g[0], self.g[1] - b.g[1]],
            t: self.t - b.t,
            gt: [self.gt[0] - b.gt[0], self.gt[1] - b.gt[1]],
        }
    }
}
