//! The composite-rigid-body algorithm (Pinocchio's `algorithm/crba.hpp`) on the expanded chain.

use crate::chain::Chain;
use crate::kinematics::Workspace;
use crate::spatial::{Inertia, Pose, V6};

/// Scratch of [`crba`]: one force accumulator per coordinate, the coordinates met so far, and the
/// half-assembled mass matrix (row-major `nq x nq`).
#[derive(Clone, Debug)]
pub(crate) struct CrbaScratch {
    w: Vec<V6<f64>>,
    seen: Vec<bool>,
    u: Vec<f64>,
}

impl CrbaScratch {
    pub(crate) fn new(chain: &Chain) -> Self {
        let n = chain.nq();
        CrbaScratch {
            w: vec![[0.0; 6]; n],
            seen: vec![false; n],
            u: vec![0.0; n * n],
        }
    }
}

/// Composite-rigid-body mass matrix of the expanded chain, contracted with the sub-joint fractions
/// (`M = A^T M_ex A`, model-spec §2.3), in world coordinates: one backward sweep.
///
/// Needs a kinematics pass with world poses (`update_kinematics(.., world = true)`). With `Ic_i`
/// the composite inertia of frames `i..n` and `S_i` the world-frame motion subspace, the pair of
/// frames `(i, j)`, `j` at or beyond `i`, adds `alpha_i alpha_j S_i^T Ic_j S_j` to `M[a_i, a_j]`
/// and its transpose to `M[a_j, a_i]`. Sweeping from the tip, the accumulator of coordinate `c`
/// holds `W_c = sum_{j >= i, c in j} alpha_j Ic_j S_j[c]`, so frame `i` adds
/// `alpha_i S_i[a]^T W_c` to `U[a, c]`; then `M = U + U^T - D` with `D` the `i = j` terms, which
/// are subtracted from `U` at half weight.
pub(crate) fn crba(chain: &Chain, ws: &Workspace<f64>, sc: &mut CrbaScratch, m: &mut [f64]) {
    let nq = chain.nq();
    sc.w.iter_mut().for_each(|w| *w = [0.0; 6]);
    sc.seen.iter_mut().for_each(|s| *s = false);
    sc.u.iter_mut().for_each(|x| *x = 0.0);
    // Composite inertia of the frames swept so far, about the world origin in world axes.
    let mut comp = CompositeInertia {
        mass: 0.0,
        h: [0.0; 3],
        io: [[0.0; 3]; 3],
    };
    for i in (0..chain.frames.len()).rev() {
        let fr = &chain.frames[i];
        let w = &ws.world[i];
        comp.add_body(w, &fr.body);
        let (mass, h, io) = (comp.mass, comp.h, comp.io);
        let Some(c0) = fr.joint.coord() else { continue };
        let dofs = fr.joint.dofs();
        let al = fr.joint.fraction();
        let mut sw = [[0.0; 6]; 2];
        let mut f = [[0.0; 6]; 2];
        for k in 0..dofs {
            let s = &ws.s[i][k];
            let om = crate::spatial::mv(&w.r, &[s[0], s[1], s[2]]);
            let vl = crate::spatial::mv(&w.r, &[s[3], s[4], s[5]]);
            let v = crate::spatial::add3(&vl, &crate::spatial::cross(&w.p, &om));
            sw[k] = [om[0], om[1], om[2], v[0], v[1], v[2]];
            // f = [Io om + h x v; m v - h x om] (Io symmetric, upper triangle stored)
            let iom = [
                io[0][0] * om[0] + io[0][1] * om[1] + io[0][2] * om[2],
                io[0][1] * om[0] + io[1][1] * om[1] + io[1][2] * om[2],
                io[0][2] * om[0] + io[1][2] * om[1] + io[2][2] * om[2],
            ];
            let hv = crate::spatial::cross(&h, &v);
            let ho = crate::spatial::cross(&h, &om);
            f[k] = [
                iom[0] + hv[0],
                iom[1] + hv[1],
                iom[2] + hv[2],
                mass * v[0] - ho[0],
                mass * v[1] - ho[1],
                mass * v[2] - ho[2],
            ];
        }
        for k in 0..dofs {
            let wc = &mut sc.w[c0 + k];
            for e in 0..6 {
                wc[e] += al * f[k][e];
            }
            sc.seen[c0 + k] = true;
        }
        for k in 0..dofs {
            let a = c0 + k;
            let row = &mut sc.u[a * nq..(a + 1) * nq];
            for c in 0..nq {
                if sc.seen[c] {
                    row[c] += al * crate::spatial::dot6(&sw[k], &sc.w[c]);
                }
            }
            for l in 0..dofs {
                row[c0 + l] -= 0.5 * al * al * crate::spatial::dot6(&sw[k], &f[l]);
            }
        }
    }
    for a in 0..nq {
        for b in a..nq {
            let x = sc.u[a * nq + b] + sc.u[b * nq + a];
            m[a * nq + b] = x;
            m[b * nq + a] = x;
        }
    }
}

/// The composite inertia of the frames swept so far, about the world origin in world axes: mass,
/// first moment `h = m c`, rotational inertia about the origin (upper triangle).
struct CompositeInertia {
    mass: f64,
    h: [f64; 3],
    io: [[f64; 3]; 3],
}

impl CompositeInertia {
    /// Add body `b` of the frame with world pose `w`.
    #[inline(always)]
    fn add_body(&mut self, w: &Pose<f64>, b: &Inertia) {
        if b.mass != 0.0 {
            let c = w.transform_point(&b.com);
            let cc = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
            let ic = &b.inertia_com;
            // R Ic R^T: for an axisymmetric diagonal inertia (the disks) it is
            // ixx 1 + (izz - ixx) z z^T with z the body's third axis in the world.
            let axisymmetric = ic[0][1] == 0.0
                && ic[0][2] == 0.0
                && ic[1][2] == 0.0
                && ic[1][0] == 0.0
                && ic[2][0] == 0.0
                && ic[2][1] == 0.0
                && ic[0][0] == ic[1][1];
            let ri = if axisymmetric {
                [[0.0; 3]; 3]
            } else {
                crate::spatial::mm(&w.r, ic)
            };
            let dz = ic[2][2] - ic[0][0];
            let z = [w.r[0][2], w.r[1][2], w.r[2][2]];
            // + m (|c|^2 1 - c c^T)
            for r in 0..3 {
                for s in r..3 {
                    let mut x = if axisymmetric {
                        let d = if r == s { ic[0][0] } else { 0.0 };
                        d + dz * z[r] * z[s]
                    } else {
                        ri[r][0] * w.r[s][0] + ri[r][1] * w.r[s][1] + ri[r][2] * w.r[s][2]
                    };
                    x -= b.mass * c[r] * c[s];
                    if r == s {
                        x += b.mass * cc;
                    }
                    self.io[r][s] += x;
                }
            }
            self.mass += b.mass;
            for k in 0..3 {
                self.h[k] += b.mass * c[k];
            }
        }
    }
}
