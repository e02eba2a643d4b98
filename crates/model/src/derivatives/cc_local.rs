//! The constant-curvature local terms of the derivatives (module docs of
//! [`crate::derivatives`], "The constant-curvature local terms"): `dS/dx` and `dc_J/d(x, xd)` of
//! each distinct CC sub-joint, from one evaluation of its motion subspace on [`Jet`]s.

use num_dual::Dual2_64;

use super::DerivScratch;
use crate::cc::{CcCoefficients, pose_from, subspace_from};
use crate::chain::{Chain, JointKind};
use crate::jet::Jet;
use crate::spatial::{V6, axpy6, zero6};

/// The CC local derivative terms of one sub-joint at local coordinates `(u, v)`, rates
/// `(ud, vd)` and arc length `h`: `(dS/dx, dc_J/d(x, xd))` (see the module docs). The motion
/// subspace of [`crate::cc::cc_motion_subspace`] (model-spec §1.4), evaluated once on [`Jet`]s;
/// the coefficient functions of `w = u^2 + v^2` enter through their first two derivatives in
/// `w` (one second-order dual evaluation of [`CcCoefficients`], which keeps the series branch).
#[allow(clippy::too_many_arguments)]
fn cc_local_derivatives(
    u: f64,
    v: f64,
    ud: f64,
    vd: f64,
    h: f64,
    ds: &mut [[V6<f64>; 2]; 2],
    dcj: &mut [V6<f64>; 4],
) {
    let w0 = u * u + v * v;
    let k = CcCoefficients::new(Dual2_64::new(w0, 1.0, 0.0));
    let (uj, vj) = (Jet::var(u, 0, ud), Jet::var(v, 1, vd));
    let w = uj * uj + vj * vj;
    let s = Jet::compose(&k.s, &w);
    let a = Jet::compose(&k.a, &w);
    let b = Jet::compose(&k.b, &w);
    let c1 = Jet::compose(&k.c1, &w);
    let c2 = Jet::compose(&k.c2, &w);
    let cos_phi = Jet::compose(&k.cos_phi, &w);
    let k = CcCoefficients {
        s,
        a,
        b,
        c1,
        c2,
        cos_phi,
    };
    let hj = Jet::cst(h);
    let pose = pose_from(&k, uj, vj, hj);
    let cols = subspace_from(&k, &pose, uj, vj, hj);
    let xd = [ud, vd];
    *dcj = [zero6(); 4];
    for (j, col) in cols.iter().enumerate() {
        for (e, x) in col.iter().enumerate() {
            for kk in 0..2 {
                ds[kk][j][e] = x.g[kk];
                dcj[kk][e] += x.gt[kk] * xd[j];
            }
        }
    }
    for m in 0..2 {
        let mut t = zero6();
        for j in 0..2 {
            axpy6(&mut t, xd[j], &ds[m][j]);
            axpy6(&mut t, xd[j], &ds[j][m]);
        }
        dcj[2 + m] = t;
    }
}

/// Fill the CC local derivative terms of every slot (one per distinct CC sub-joint) at
/// `(q, qd)`, in place.
pub(super) fn update_cc_terms(chain: &Chain, sc: &mut DerivScratch, q: &[f64], qd: &[f64]) {
    for (k, &i) in sc.slots.iter().enumerate() {
        let JointKind::ConstantCurvature {
            coord,
            fraction: al,
            length,
        } = chain.frames[i].joint
        else {
            continue;
        };
        cc_local_derivatives(
            al * q[coord],
            al * q[coord + 1],
            al * qd[coord],
            al * qd[coord + 1],
            al * length,
            &mut sc.ds[k],
            &mut sc.dcj[k],
        );
    }
}
