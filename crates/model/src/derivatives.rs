//! Analytic first-order derivatives of inverse dynamics, `d tau / d q` and `d tau / d qd`, in one
//! forward and one backward sweep over the chain (after Carpentier & Mansard, "Analytical
//! Derivatives of Rigid Body Dynamics Algorithms", RSS 2018), extended to constant-curvature
//! sub-joints whose motion subspace `S(q)` and velocity-product term `c_J = Sdot qd` depend on the
//! joint's own coordinates.
//!
//! # Formulation
//! The recursion of [`crate::rnea`] is differentiated exactly, in body coordinates, for all `2 nq`
//! directions at once (direction `k` is `d / d q_k`, direction `nq + k` is `d / d qd_k`). Frame
//! `i` with parent transform `X_i` (motion, parent -> child), sub-joint coordinates
//! `x_i = alpha_i q_c` (fraction `alpha_i`, 1 for rigid joints), rates `alpha_i qd_c`, and
//! `vp = X_i v_(i-1)`, `ap = X_i a_(i-1)`, `vJ = S_i alpha_i qd_c`:
//! ```text
//! v_i = vp + vJ
//! a_i = ap + S_i alpha_i qdd_c + c_J,i + v_i x vJ
//! f_i = I_i a_i + v_i x* I_i v_i
//! F_i = f_i + X_(i+1)^T F_(i+1),   tau_c += alpha_i S_i^T F_i
//! ```
//! Their tangents (`'` is the derivative along one direction):
//! ```text
//! v_i' = X_i v_(i-1)' + [own q] alpha (vp x S_col + dS_col vJ/alpha) + [own qd] alpha S_col
//! vJ'  =                [own q] alpha dS_col (alpha qd)            + [own qd] alpha S_col
//! a_i' = X_i a_(i-1)' + [own q] alpha (ap x S_col + dS_col (alpha qdd) + dc_J/dx_col)
//!                     + [own qd] alpha dc_J/dxd_col + v_i' x vJ + v_i x vJ'
//! f_i' = I_i a_i' + v_i' x* (I_i v_i) + v_i x* (I_i v_i')
//! F_i' = f_i' + X_(i+1)^T (F_(i+1)' + [own q of i+1] alpha S_col x* F_(i+1))
//! tau_c' += alpha S_i^T F_i' + [own q] alpha^2 dS_col^T F_i
//! ```
//! where "own q" marks the direction of a coordinate that frame `i`'s own joint moves, `S_col` the
//! column of that coordinate, and `dS_col = d S / d x_col` the derivative of the subspace with
//! respect to the sub-joint's own coordinate (zero for revolute and prismatic joints). The terms
//! `vp x S_col`, `ap x S_col` and `S_col x* F` are the derivatives of the placement itself
//! (`dX / dx_col = -(S_col x) X`): the body twist of a CC arc for a unit rate of its coordinate is
//! `S_col`, as for any joint.
//!
//! Sparsity: frame `i` depends only on the coordinates of the joints up to it, so the forward
//! sweep visits only those directions (coordinates sorted by their first frame); the backward
//! sweep carries every direction down to the root.
//!
//! # The constant-curvature local terms
//! `dS / dx` (both columns, both coordinates) and `d c_J / d(x, xd)` of one sub-joint come from
//! two forward-mode dual evaluations of that sub-joint's own local kinematics
//! ([`crate::cc::cc_joint_state`] at `Dual64` with a unit tangent on `u`, then on `v`): the dual
//! part of `S` is `dS / du`, that of `c_J` is `d c_J / du` (the second derivatives of `S` that
//! `c_J` needs come from the nested dual `cc_joint_state` already uses for `c_J`). Because
//! `c_J = sum_jk (dS_j / dx_k) xd_k xd_j` is bilinear in the rates, its rate derivatives follow
//! from the first derivatives of `S` without another evaluation:
//! `d c_J / d xd_m = sum_j dS_j/dx_m xd_j + sum_k dS_m/dx_k xd_k`. The series branch of the CC
//! coefficient functions is chosen on the real part, so all of this is exact and smooth at
//! `phi = 0`. The sub-joints of one soft joint take two distinct fractions, so each soft joint
//! costs at most two pairs of these local evaluations (a two-entry cache, as in the kinematics).
//! Nothing else in the chain uses dual numbers.

use num_dual::Dual64;

use crate::cc::cc_joint_state;
use crate::chain::{Chain, JointKind};
use crate::kinematics::Workspace;
use crate::spatial::{Inertia, V6, add6, cross_force, cross_motion, dot6, zero6};

/// Scratch of [`rnea_derivatives`], sized for one chain: per-frame tangents of the velocity,
/// acceleration and transmitted force for every direction, the CC local derivative terms, and the
/// direction ordering. Allocated once by [`crate::Data::new`].
///
/// Directions live in "slots": slot `2t` is `d/dq_k` and slot `2t + 1` is `d/dqd_k` for the
/// coordinate `k = order[t]`, coordinates sorted by their first frame, so the directions a frame
/// depends on are the leading slots `0..2 active[i]`. Tangents are stored structure-of-arrays:
/// component `c` of frame `i` for slot `t` at `(6 i + c) nd + t`, so each sweep step is a loop over
/// slots that the compiler vectorizes.
#[derive(Clone, Debug)]
pub(crate) struct DerivScratch {
    /// Number of coordinates.
    n: usize,
    /// `v_i'`.
    dv: Vec<f64>,
    /// `a_i'`.
    da: Vec<f64>,
    /// `f_i'`, then (during the backward sweep) `F_i'`.
    df: Vec<f64>,
    /// Per frame: `ds[k][j] = d S_j / d x_k` (local sub-joint coordinates; zero for rigid joints).
    ds: Vec<[[V6<f64>; 2]; 2]>,
    /// Per frame: `d c_J / d(x_0, x_1, xd_0, xd_1)` (local sub-joint coordinates).
    dcj: Vec<[V6<f64>; 4]>,
    /// Coordinates sorted by their first frame.
    order: Vec<usize>,
    /// Position of each coordinate in `order`.
    pos: Vec<usize>,
    /// Per frame: how many entries of `order` move a frame at or before it.
    active: Vec<usize>,
    /// `d tau / d(slot)`, row-major `n x 2n` (row = torque index).
    out: Vec<f64>,
}

impl DerivScratch {
    pub(crate) fn new(chain: &Chain, first: &[usize]) -> Self {
        let n = chain.nq();
        let nf = chain.frames.len();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&k| (first[k], k));
        let mut pos = vec![0; n];
        for (t, &k) in order.iter().enumerate() {
            pos[k] = t;
        }
        let active = (0..nf)
            .map(|i| order.iter().filter(|&&k| first[k] <= i).count())
            .collect();
        let len = nf * 6 * 2 * n;
        DerivScratch {
            n,
            dv: vec![0.0; len],
            da: vec![0.0; len],
            df: vec![0.0; len],
            ds: vec![[[zero6(); 2]; 2]; nf],
            dcj: vec![[zero6(); 4]; nf],
            order,
            pos,
            active,
            out: vec![0.0; 2 * n * n],
        }
    }
}

/// `I x` for a body's spatial inertia, with the fast path of a body centred on its frame.
#[inline]
fn inertia_apply(body: &Inertia, x: &V6<f64>) -> V6<f64> {
    if body.com == [0.0; 3] {
        let ic = &body.inertia_com;
        let m = body.mass;
        let n = crate::spatial::mv_f(ic, &[x[0], x[1], x[2]]);
        [n[0], n[1], n[2], x[3] * m, x[4] * m, x[5] * m]
    } else {
        body.apply(x)
    }
}

#[inline]
fn scale6(a: &V6<f64>, s: f64) -> V6<f64> {
    [a[0] * s, a[1] * s, a[2] * s, a[3] * s, a[4] * s, a[5] * s]
}

#[inline]
fn axpy6(y: &mut V6<f64>, s: f64, x: &V6<f64>) {
    for k in 0..6 {
        y[k] += s * x[k];
    }
}

/// The CC local derivative terms of one sub-joint at local coordinates `(u, v)`, rates
/// `(ud, vd)` and arc length `h`: `(dS/dx, dc_J/d(x, xd))` (see the module docs).
fn cc_local_derivatives(
    u: f64,
    v: f64,
    ud: f64,
    vd: f64,
    h: f64,
) -> ([[V6<f64>; 2]; 2], [V6<f64>; 4]) {
    let mut ds = [[zero6(); 2]; 2];
    let mut dcj = [zero6(); 4];
    for (k, (eu, ev)) in [(1.0, 0.0), (0.0, 1.0)].into_iter().enumerate() {
        let st = cc_joint_state(
            Dual64::new(u, eu),
            Dual64::new(v, ev),
            Dual64::from(ud),
            Dual64::from(vd),
            Dual64::from(h),
            true,
        );
        for j in 0..2 {
            for r in 0..6 {
                ds[k][j][r] = st.s[j][r].eps;
            }
        }
        for r in 0..6 {
            dcj[k][r] = st.c_j[r].eps;
        }
    }
    let xd = [ud, vd];
    for m in 0..2 {
        let mut t = zero6();
        for j in 0..2 {
            axpy6(&mut t, xd[j], &ds[m][j]);
            axpy6(&mut t, xd[j], &ds[j][m]);
        }
        dcj[2 + m] = t;
    }
    (ds, dcj)
}

/// Fill the CC local derivative terms of every CC frame at `(q, qd)`.
fn update_cc_terms(chain: &Chain, sc: &mut DerivScratch, q: &[f64], qd: &[f64]) {
    type Entry = (usize, f64, [[V6<f64>; 2]; 2], [V6<f64>; 4]);
    let mut cache: [Option<Entry>; 2] = [None, None];
    let mut next = 0;
    for (i, fr) in chain.frames.iter().enumerate() {
        let JointKind::ConstantCurvature {
            coord,
            fraction,
            length,
        } = &fr.joint
        else {
            continue;
        };
        let hit = cache
            .iter()
            .flatten()
            .find(|(c, f, _, _)| c == coord && f == fraction)
            .map(|(_, _, ds, dcj)| (*ds, *dcj));
        let (ds, dcj) = match hit {
            Some(x) => x,
            None => {
                let al = *fraction;
                let x = cc_local_derivatives(
                    al * q[*coord],
                    al * q[*coord + 1],
                    al * qd[*coord],
                    al * qd[*coord + 1],
                    al * *length,
                );
                cache[next] = Some((*coord, *fraction, x.0, x.1));
                next = 1 - next;
                x
            }
        };
        sc.ds[i] = ds;
        sc.dcj[i] = dcj;
    }
}

/// The joint of a frame as `(first coordinate, number of coordinates, fraction)`.
#[inline]
fn joint_info(joint: &JointKind) -> (usize, usize, f64) {
    match joint {
        JointKind::Fixed => (0, 0, 1.0),
        JointKind::Revolute { coord, .. } | JointKind::Prismatic { coord, .. } => (*coord, 1, 1.0),
        JointKind::ConstantCurvature {
            coord, fraction, ..
        } => (*coord, 2, *fraction),
    }
}

/// The six component rows (each `nd` slots long) of one frame's block.
#[inline]
fn rows(b: &[f64], nd: usize) -> [&[f64]; 6] {
    let (r0, b) = b.split_at(nd);
    let (r1, b) = b.split_at(nd);
    let (r2, b) = b.split_at(nd);
    let (r3, b) = b.split_at(nd);
    let (r4, b) = b.split_at(nd);
    [r0, r1, r2, r3, r4, &b[..nd]]
}

/// The six component rows of one frame's block, mutable.
#[inline]
fn rows_mut(b: &mut [f64], nd: usize) -> [&mut [f64]; 6] {
    let (r0, b) = b.split_at_mut(nd);
    let (r1, b) = b.split_at_mut(nd);
    let (r2, b) = b.split_at_mut(nd);
    let (r3, b) = b.split_at_mut(nd);
    let (r4, b) = b.split_at_mut(nd);
    [r0, r1, r2, r3, r4, &mut b[..nd]]
}

#[inline]
fn get(r: &[&mut [f64]; 6], t: usize) -> V6<f64> {
    [r[0][t], r[1][t], r[2][t], r[3][t], r[4][t], r[5][t]]
}

#[inline]
fn set(r: &mut [&mut [f64]; 6], t: usize, x: &V6<f64>) {
    for c in 0..6 {
        r[c][t] = x[c];
    }
}

/// `dst[.., t] = X src[.., t]` (motion, parent -> child, pose `(r, p)` of the child in the
/// parent) for the slots `0..m`.
#[inline]
fn motion_to_child_rows(
    r: &[[f64; 3]; 3],
    p: &[f64; 3],
    src: [&[f64]; 6],
    dst: &mut [&mut [f64]; 6],
    m: usize,
) {
    let [s0, s1, s2, s3, s4, s5] = src;
    let (s0, s1, s2, s3, s4, s5) = (&s0[..m], &s1[..m], &s2[..m], &s3[..m], &s4[..m], &s5[..m]);
    let [d0, d1, d2, d3, d4, d5] = dst;
    let (d0, d1, d2) = (&mut d0[..m], &mut d1[..m], &mut d2[..m]);
    let (d3, d4, d5) = (&mut d3[..m], &mut d4[..m], &mut d5[..m]);
    for t in 0..m {
        let (w0, w1, w2) = (s0[t], s1[t], s2[t]);
        // v - p x w
        let l0 = s3[t] - (p[1] * w2 - p[2] * w1);
        let l1 = s4[t] - (p[2] * w0 - p[0] * w2);
        let l2 = s5[t] - (p[0] * w1 - p[1] * w0);
        d0[t] = r[0][0] * w0 + r[1][0] * w1 + r[2][0] * w2;
        d1[t] = r[0][1] * w0 + r[1][1] * w1 + r[2][1] * w2;
        d2[t] = r[0][2] * w0 + r[1][2] * w1 + r[2][2] * w2;
        d3[t] = r[0][0] * l0 + r[1][0] * l1 + r[2][0] * l2;
        d4[t] = r[0][1] * l0 + r[1][1] * l1 + r[2][1] * l2;
        d5[t] = r[0][2] * l0 + r[1][2] * l1 + r[2][2] * l2;
    }
}

/// `dst[.., t] += X^T src[.., t]` (force, child -> parent) for the slots `0..m`.
#[inline]
fn force_to_parent_add_rows(
    r: &[[f64; 3]; 3],
    p: &[f64; 3],
    src: [&[f64]; 6],
    dst: &mut [&mut [f64]; 6],
    m: usize,
) {
    let [s0, s1, s2, s3, s4, s5] = src;
    let (s0, s1, s2, s3, s4, s5) = (&s0[..m], &s1[..m], &s2[..m], &s3[..m], &s4[..m], &s5[..m]);
    let [d0, d1, d2, d3, d4, d5] = dst;
    let (d0, d1, d2) = (&mut d0[..m], &mut d1[..m], &mut d2[..m]);
    let (d3, d4, d5) = (&mut d3[..m], &mut d4[..m], &mut d5[..m]);
    for t in 0..m {
        let (n0, n1, n2) = (s0[t], s1[t], s2[t]);
        let (f0, f1, f2) = (s3[t], s4[t], s5[t]);
        let g0 = r[0][0] * f0 + r[0][1] * f1 + r[0][2] * f2;
        let g1 = r[1][0] * f0 + r[1][1] * f1 + r[1][2] * f2;
        let g2 = r[2][0] * f0 + r[2][1] * f1 + r[2][2] * f2;
        let m0 = r[0][0] * n0 + r[0][1] * n1 + r[0][2] * n2;
        let m1 = r[1][0] * n0 + r[1][1] * n1 + r[1][2] * n2;
        let m2 = r[2][0] * n0 + r[2][1] * n1 + r[2][2] * n2;
        d0[t] += m0 + (p[1] * g2 - p[2] * g1);
        d1[t] += m1 + (p[2] * g0 - p[0] * g2);
        d2[t] += m2 + (p[0] * g1 - p[1] * g0);
        d3[t] += g0;
        d4[t] += g1;
        d5[t] += g2;
    }
}

/// `da[.., t] += dv[.., t] x vj` (motion cross product) for the slots `0..m`.
#[inline]
fn add_cross_vj_rows(dv: &[&mut [f64]; 6], da: &mut [&mut [f64]; 6], vj: &V6<f64>, m: usize) {
    let [s0, s1, s2, s3, s4, s5] = dv;
    let (s0, s1, s2, s3, s4, s5) = (&s0[..m], &s1[..m], &s2[..m], &s3[..m], &s4[..m], &s5[..m]);
    let [d0, d1, d2, d3, d4, d5] = da;
    let (d0, d1, d2) = (&mut d0[..m], &mut d1[..m], &mut d2[..m]);
    let (d3, d4, d5) = (&mut d3[..m], &mut d4[..m], &mut d5[..m]);
    let (a0, a1, a2, b0, b1, b2) = (vj[0], vj[1], vj[2], vj[3], vj[4], vj[5]);
    for t in 0..m {
        let (w0, w1, w2) = (s0[t], s1[t], s2[t]);
        let (l0, l1, l2) = (s3[t], s4[t], s5[t]);
        // [w x a; l x a + w x b]
        d0[t] += w1 * a2 - w2 * a1;
        d1[t] += w2 * a0 - w0 * a2;
        d2[t] += w0 * a1 - w1 * a0;
        d3[t] += (l1 * a2 - l2 * a1) + (w1 * b2 - w2 * b1);
        d4[t] += (l2 * a0 - l0 * a2) + (w2 * b0 - w0 * b2);
        d5[t] += (l0 * a1 - l1 * a0) + (w0 * b1 - w1 * b0);
    }
}

/// `df[.., t] = I da + dv x* h + v x* (I dv)` for the slots `0..m` (`h = I v`): the tangent of
/// a body force `I a + v x* I v`.
#[inline]
fn body_force_rows(
    body: &Inertia,
    v: &V6<f64>,
    h: &V6<f64>,
    dv: &[&mut [f64]; 6],
    da: &[&mut [f64]; 6],
    df: &mut [&mut [f64]; 6],
    m: usize,
) {
    let ic = &body.inertia_com;
    let c = body.com;
    let ms = body.mass;
    let [v0, v1, v2, v3, v4, v5] = *v;
    let [h0, h1, h2, h3, h4, h5] = *h;
    // I x = [Ic w + c x l; l], l = m (x_l + w x c)
    let apply = |w0: f64, w1: f64, w2: f64, x0: f64, x1: f64, x2: f64| {
        let l0 = ms * (x0 + (w1 * c[2] - w2 * c[1]));
        let l1 = ms * (x1 + (w2 * c[0] - w0 * c[2]));
        let l2 = ms * (x2 + (w0 * c[1] - w1 * c[0]));
        let n0 = ic[0][0] * w0 + ic[0][1] * w1 + ic[0][2] * w2 + (c[1] * l2 - c[2] * l1);
        let n1 = ic[1][0] * w0 + ic[1][1] * w1 + ic[1][2] * w2 + (c[2] * l0 - c[0] * l2);
        let n2 = ic[2][0] * w0 + ic[2][1] * w1 + ic[2][2] * w2 + (c[0] * l1 - c[1] * l0);
        [n0, n1, n2, l0, l1, l2]
    };
    for t in 0..m {
        let x = [dv[0][t], dv[1][t], dv[2][t], dv[3][t], dv[4][t], dv[5][t]];
        let y = [da[0][t], da[1][t], da[2][t], da[3][t], da[4][t], da[5][t]];
        let ia = apply(y[0], y[1], y[2], y[3], y[4], y[5]);
        let iv = apply(x[0], x[1], x[2], x[3], x[4], x[5]);
        // dv x* h = [w x hn + l x hf; w x hf]
        let e0 = (x[1] * h2 - x[2] * h1) + (x[4] * h5 - x[5] * h4);
        let e1 = (x[2] * h0 - x[0] * h2) + (x[5] * h3 - x[3] * h5);
        let e2 = (x[0] * h1 - x[1] * h0) + (x[3] * h4 - x[4] * h3);
        let e3 = x[1] * h5 - x[2] * h4;
        let e4 = x[2] * h3 - x[0] * h5;
        let e5 = x[0] * h4 - x[1] * h3;
        // v x* (I dv)
        let g0 = (v1 * iv[2] - v2 * iv[1]) + (v4 * iv[5] - v5 * iv[4]);
        let g1 = (v2 * iv[0] - v0 * iv[2]) + (v5 * iv[3] - v3 * iv[5]);
        let g2 = (v0 * iv[1] - v1 * iv[0]) + (v3 * iv[4] - v4 * iv[3]);
        let g3 = v1 * iv[5] - v2 * iv[4];
        let g4 = v2 * iv[3] - v0 * iv[5];
        let g5 = v0 * iv[4] - v1 * iv[3];
        df[0][t] = ia[0] + e0 + g0;
        df[1][t] = ia[1] + e1 + g1;
        df[2][t] = ia[2] + e2 + g2;
        df[3][t] = ia[3] + e3 + g3;
        df[4][t] = ia[4] + e4 + g4;
        df[5][t] = ia[5] + e5 + g5;
    }
}

/// `out[t] += alpha s . e[.., t]` for the slots `0..m`.
#[inline]
fn project_rows(s: &V6<f64>, alpha: f64, e: [&[f64]; 6], out: &mut [f64], m: usize) {
    let [e0, e1, e2, e3, e4, e5] = e;
    let (e0, e1, e2, e3, e4, e5) = (&e0[..m], &e1[..m], &e2[..m], &e3[..m], &e4[..m], &e5[..m]);
    let out = &mut out[..m];
    let a = scale6(s, alpha);
    for t in 0..m {
        out[t] += a[0] * e0[t]
            + a[1] * e1[t]
            + a[2] * e2[t]
            + a[3] * e3[t]
            + a[4] * e4[t]
            + a[5] * e5[t];
    }
}

/// `d tau / d q` and `d tau / d qd` of `tau = M qdd + C qd + G` (gravity included; no passive
/// terms) into `dtau_dq` and `dtau_dqd` (column-major `nq x nq`), from a workspace that holds the
/// kinematics at `(q, qd)` and the RNEA pass at `(q, qd, qdd)` with gravity (velocities,
/// accelerations and the accumulated forces `F_i` in `ws.f`). Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub(crate) fn rnea_derivatives(
    chain: &Chain,
    ws: &Workspace<f64>,
    sc: &mut DerivScratch,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    dtau_dq: &mut [f64],
    dtau_dqd: &mut [f64],
) {
    let n = sc.n;
    let nd = 2 * n;
    let blk = 6 * nd;
    let nf = chain.frames.len();
    update_cc_terms(chain, sc, q, qd);
    let g = &chain.root_accel;
    let a0: V6<f64> = [0.0, 0.0, 0.0, g[0], g[1], g[2]];

    // Forward sweep: tangents of v, a and the frame's own force f.
    for i in 0..nf {
        let fr = &chain.frames[i];
        let x = &ws.local[i];
        let (vparent, aparent) = if i == 0 {
            (zero6(), a0)
        } else {
            (ws.v[i - 1], ws.a[i - 1])
        };
        let vp = x.motion_to_child(&vparent);
        let ap = x.motion_to_child(&aparent);
        let v = ws.v[i];
        let s = &ws.s[i];
        let (c0, ndof, al) = joint_info(&fr.joint);
        let mut xd = [0.0; 2];
        let mut xdd = [0.0; 2];
        for col in 0..ndof {
            xd[col] = al * qd[c0 + col];
            xdd[col] = al * qdd[c0 + col];
        }
        let mut vj = zero6();
        for col in 0..ndof {
            axpy6(&mut vj, xd[col], &s[col]);
        }
        let m = 2 * sc.active[i];
        let inherited = if i == 0 { 0 } else { 2 * sc.active[i - 1] };
        let (dv_prev, dv_cur) = sc.dv.split_at_mut(i * blk);
        let (da_prev, da_cur) = sc.da.split_at_mut(i * blk);
        let mut dv = rows_mut(&mut dv_cur[..blk], nd);
        let mut da = rows_mut(&mut da_cur[..blk], nd);
        if inherited > 0 {
            let pv = rows(&dv_prev[(i - 1) * blk..], nd);
            let pa = rows(&da_prev[(i - 1) * blk..], nd);
            motion_to_child_rows(&x.r, &x.p, pv, &mut dv, inherited);
            motion_to_child_rows(&x.r, &x.p, pa, &mut da, inherited);
        }
        for t in inherited..m {
            for c in 0..6 {
                dv[c][t] = 0.0;
                da[c][t] = 0.0;
            }
        }
        // The joint's own coordinates: placement, subspace and c_J terms.
        let ds = &sc.ds[i];
        let dcj = &sc.dcj[i];
        let mut own_dvj = [(0usize, zero6()); 4];
        for col in 0..ndof {
            let tq = 2 * sc.pos[c0 + col];
            let mut dsx = zero6();
            let mut dsxx = zero6();
            for j in 0..ndof {
                axpy6(&mut dsx, xd[j], &ds[col][j]);
                axpy6(&mut dsxx, xdd[j], &ds[col][j]);
            }
            let sc_col = &s[col];
            // d/dq_k = alpha d/dx_col
            let mut e = get(&dv, tq);
            axpy6(&mut e, al, &add6(&cross_motion(&vp, sc_col), &dsx));
            set(&mut dv, tq, &e);
            let mut e = get(&da, tq);
            let t = add6(&add6(&cross_motion(&ap, sc_col), &dsxx), &dcj[col]);
            axpy6(&mut e, al, &t);
            set(&mut da, tq, &e);
            own_dvj[2 * col] = (tq, scale6(&dsx, al));
            // d/dqd_k
            let dvj = scale6(sc_col, al);
            let e = add6(&get(&dv, tq + 1), &dvj);
            set(&mut dv, tq + 1, &e);
            let mut e = get(&da, tq + 1);
            axpy6(&mut e, al, &dcj[2 + col]);
            set(&mut da, tq + 1, &e);
            own_dvj[2 * col + 1] = (tq + 1, dvj);
        }
        if ndof > 0 {
            add_cross_vj_rows(&dv, &mut da, &vj, m);
            for &(t, dvj) in own_dvj.iter().take(2 * ndof) {
                let e = add6(&get(&da, t), &cross_motion(&v, &dvj));
                set(&mut da, t, &e);
            }
        }
        let mut df = rows_mut(&mut sc.df[i * blk..(i + 1) * blk], nd);
        let body = &fr.body;
        if body.mass != 0.0 {
            let h = inertia_apply(body, &v);
            body_force_rows(body, &v, &h, &dv, &da, &mut df, m);
        } else {
            for r in df.iter_mut() {
                r[..m].iter_mut().for_each(|y| *y = 0.0);
            }
        }
        for r in df.iter_mut() {
            r[m..].iter_mut().for_each(|y| *y = 0.0);
        }
    }

    // Backward sweep: accumulate F_i', project onto the joints, carry to the parent.
    sc.out.iter_mut().for_each(|y| *y = 0.0);
    for i in (0..nf).rev() {
        let fr = &chain.frames[i];
        let x = &ws.local[i];
        let s = &ws.s[i];
        let f = ws.f[i];
        let (c0, ndof, al) = joint_info(&fr.joint);
        let ds = &sc.ds[i];
        let (df_prev, df_cur) = sc.df.split_at_mut(i * blk);
        let e = rows(&df_cur[..blk], nd);
        for j in 0..ndof {
            let row = &mut sc.out[(c0 + j) * nd..(c0 + j + 1) * nd];
            project_rows(&s[j], al, e, row, nd);
            // The subspace's own derivative: alpha^2 dS_j/dx_col . F for the q slot of each
            // own coordinate.
            for col in 0..ndof {
                row[2 * sc.pos[c0 + col]] += al * al * dot6(&ds[col][j], &f);
            }
        }
        if i > 0 {
            let mut parent = rows_mut(&mut df_prev[(i - 1) * blk..], nd);
            force_to_parent_add_rows(&x.r, &x.p, e, &mut parent, nd);
            // The placement's own derivative: X^T (alpha S_col x* F) on the q slot.
            for col in 0..ndof {
                let t = 2 * sc.pos[c0 + col];
                let fp = x.force_to_parent(&scale6(&cross_force(&s[col], &f), al));
                let y = add6(&get(&parent, t), &fp);
                set(&mut parent, t, &y);
            }
        }
    }
    for (t, &k) in sc.order.iter().enumerate() {
        for r in 0..n {
            dtau_dq[k * n + r] = sc.out[r * nd + 2 * t];
            dtau_dqd[k * n + r] = sc.out[r * nd + 2 * t + 1];
        }
    }
}
