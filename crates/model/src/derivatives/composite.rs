//! The world-frame inertia of a body (or of a composite of bodies) together with its
//! velocity-residual operator `B` (the force tangent of a velocity residual, see the module docs
//! of [`crate::derivatives`]): the 22 numbers the backward sweep accumulates.

use crate::spatial::{Inertia, M3, Pose, V3, V6, cross, dot3};

/// A body's (or a composite's) world-frame inertia and velocity-residual operator: mass `m`,
/// first moment `c = m com`, rotational inertia `ib` about the world origin, the symmetric block
/// `bs` of `B`, and the momentum `h = [h_n; h_f]` (module docs).
#[derive(Clone, Copy, Debug)]
pub(super) struct Composite {
    pub(super) m: f64,
    pub(super) c: V3<f64>,
    pub(super) ib: M3<f64>,
    pub(super) bs: M3<f64>,
    pub(super) hn: V3<f64>,
    pub(super) hf: V3<f64>,
}

impl Composite {
    pub(super) const ZERO: Composite = Composite {
        m: 0.0,
        c: [0.0; 3],
        ib: [[0.0; 3]; 3],
        bs: [[0.0; 3]; 3],
        hn: [0.0; 3],
        hf: [0.0; 3],
    };

    #[inline]
    pub(super) fn add(&mut self, o: &Composite) {
        self.m += o.m;
        for r in 0..3 {
            self.c[r] += o.c[r];
            self.hn[r] += o.hn[r];
            self.hf[r] += o.hf[r];
            for s in 0..3 {
                self.ib[r][s] += o.ib[r][s];
                self.bs[r][s] += o.bs[r][s];
            }
        }
    }

    /// `Y x = [ib w + c x l; m l - c x w]`.
    #[inline]
    pub(super) fn y(&self, x: &V6<f64>) -> V6<f64> {
        let w = [x[0], x[1], x[2]];
        let l = [x[3], x[4], x[5]];
        let cl = cross(&self.c, &l);
        let cw = cross(&self.c, &w);
        let ib = &self.ib;
        [
            ib[0][0] * w[0] + ib[0][1] * w[1] + ib[0][2] * w[2] + cl[0],
            ib[1][0] * w[0] + ib[1][1] * w[1] + ib[1][2] * w[2] + cl[1],
            ib[2][0] * w[0] + ib[2][1] * w[1] + ib[2][2] * w[2] + cl[2],
            self.m * l[0] - cw[0],
            self.m * l[1] - cw[1],
            self.m * l[2] - cw[2],
        ]
    }

    /// `Y x + B y` in one pass, `B y = [bs y_w - h_n x y_w; -2 h_f x y_w]` (only the angular part
    /// of `y` enters).
    #[inline]
    pub(super) fn y_plus_b(&self, x: &V6<f64>, y: &V6<f64>) -> V6<f64> {
        let w = [x[0], x[1], x[2]];
        let l = [x[3], x[4], x[5]];
        let yw = [y[0], y[1], y[2]];
        let cl = cross(&self.c, &l);
        let cw = cross(&self.c, &w);
        let hw = cross(&self.hn, &yw);
        let fw = cross(&self.hf, &yw);
        let ib = &self.ib;
        let bs = &self.bs;
        let mut r = [0.0; 6];
        for e in 0..3 {
            r[e] = ib[e][0] * w[0]
                + ib[e][1] * w[1]
                + ib[e][2] * w[2]
                + bs[e][0] * yw[0]
                + bs[e][1] * yw[1]
                + bs[e][2] * yw[2]
                + (cl[e] - hw[e]);
            r[3 + e] = self.m * l[e] - cw[e] - 2.0 * fw[e];
        }
        r
    }

    /// The angular part of `B^T y = [bs y_w + h_n x y_w + 2 h_f x y_l; 0]`.
    #[inline]
    pub(super) fn bt(&self, y: &V6<f64>) -> V3<f64> {
        let w = [y[0], y[1], y[2]];
        let l = [y[3], y[4], y[5]];
        let hw = cross(&self.hn, &w);
        let fl = cross(&self.hf, &l);
        let bs = &self.bs;
        [
            bs[0][0] * w[0] + bs[0][1] * w[1] + bs[0][2] * w[2] + hw[0] + 2.0 * fl[0],
            bs[1][0] * w[0] + bs[1][1] * w[1] + bs[1][2] * w[2] + hw[1] + 2.0 * fl[1],
            bs[2][0] * w[0] + bs[2][1] * w[1] + bs[2][2] * w[2] + hw[2] + 2.0 * fl[2],
        ]
    }
}

/// The world-frame inertia and `B` operator of one body with world pose `w` and world velocity
/// `v` (module docs).
#[inline]
pub(super) fn world_body(body: &Inertia, w: &Pose<f64>, v: &V6<f64>) -> Composite {
    let m = body.mass;
    let com = w.transform_point(&body.com);
    let c = [m * com[0], m * com[1], m * com[2]];
    let ic = &body.inertia_com;
    let r = &w.r;
    // R Ic R^T; for an axisymmetric diagonal inertia (the disks) ixx 1 + (izz - ixx) z z^T with z
    // the body's third axis in the world.
    let axisymmetric = ic[0][1] == 0.0
        && ic[0][2] == 0.0
        && ic[1][2] == 0.0
        && ic[1][0] == 0.0
        && ic[2][0] == 0.0
        && ic[2][1] == 0.0
        && ic[0][0] == ic[1][1];
    let mut ric = [[0.0; 3]; 3];
    if axisymmetric {
        let dz = ic[2][2] - ic[0][0];
        let z = [r[0][2], r[1][2], r[2][2]];
        for a in 0..3 {
            for b in a..3 {
                ric[a][b] = dz * z[a] * z[b];
            }
            ric[a][a] += ic[0][0];
        }
    } else {
        let mut ri = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                ri[a][b] = r[a][0] * ic[0][b] + r[a][1] * ic[1][b] + r[a][2] * ic[2][b];
            }
        }
        for a in 0..3 {
            for b in a..3 {
                ric[a][b] = ri[a][0] * r[b][0] + ri[a][1] * r[b][1] + ri[a][2] * r[b][2];
            }
        }
    }
    let cc = dot3(&com, &com);
    let mut ib = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            let mut x = ric[a][b] - m * com[a] * com[b];
            if a == b {
                x += m * cc;
            }
            ib[a][b] = x;
            ib[b][a] = x;
        }
    }
    let om = [v[0], v[1], v[2]];
    let l = [v[3], v[4], v[5]];
    let cl = cross(&c, &l);
    let co = cross(&c, &om);
    let hn = [
        ib[0][0] * om[0] + ib[0][1] * om[1] + ib[0][2] * om[2] + cl[0],
        ib[1][0] * om[0] + ib[1][1] * om[1] + ib[1][2] * om[2] + cl[1],
        ib[2][0] * om[0] + ib[2][1] * om[1] + ib[2][2] * om[2] + cl[2],
    ];
    let hf = [m * l[0] - co[0], m * l[1] - co[1], m * l[2] - co[2]];
    // P = [w]x ib (column b: w x ib e_b), bs = P + P^T - l c^T - c l^T + 2 (c . l) 1.
    let mut p = [[0.0; 3]; 3];
    for b in 0..3 {
        let col = cross(&om, &[ib[0][b], ib[1][b], ib[2][b]]);
        p[0][b] = col[0];
        p[1][b] = col[1];
        p[2][b] = col[2];
    }
    let cdl = 2.0 * dot3(&c, &l);
    let mut bs = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in a..3 {
            let mut x = p[a][b] + p[b][a] - l[a] * c[b] - c[a] * l[b];
            if a == b {
                x += cdl;
            }
            bs[a][b] = x;
            bs[b][a] = x;
        }
    }
    Composite {
        m,
        c,
        ib,
        bs,
        hn,
        hf,
    }
}
