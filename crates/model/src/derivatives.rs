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
//! sweep visits only those directions (coordinates sorted by their first frame). In the backward
//! sweep a direction is carried frame by frame only down to its coordinate's first frame; below
//! it no frame depends on the direction, so its force derivative is one world-frame vector, which
//! the frames there project with their world-frame subspace `alpha S_i^0`.
//!
//! # The constant-curvature local terms
//! `dS / dx` (both columns, both coordinates) and `d c_J / d(x, xd)` of one sub-joint come from
//! two hyper-dual evaluations of that sub-joint's own motion subspace
//! ([`crate::cc::cc_motion_subspace`] at `HyperDual64`, at `x + eps1 xd + eps2 e_k` for `k = u`,
//! then `v`): `eps2` is `dS / dx_k`, `eps1` is `Sdot`, and `eps1eps2` is `d Sdot / dx_k`, so
//! `d c_J / dx_k = sum_j (d Sdot_j / dx_k) xd_j` (`c_J = sum_j Sdot_j xd_j`). Because
//! `c_J = sum_jk (dS_j / dx_k) xd_k xd_j` is bilinear in the rates, its rate derivatives follow
//! from the first derivatives of `S` without another evaluation:
//! `d c_J / d xd_m = sum_j dS_j/dx_m xd_j + sum_k dS_m/dx_k xd_k`. The series branch of the CC
//! coefficient functions is chosen on the real part, so all of this is exact and smooth at
//! `phi = 0`. The sub-joints of one soft joint take two distinct fractions, so each soft joint
//! costs at most two pairs of these local evaluations (a two-entry cache, as in the kinematics).
//! Nothing else in the chain uses dual numbers.

use num_dual::HyperDual64;

use crate::cc::cc_motion_subspace;
use crate::chain::{Chain, JointKind};
use crate::kinematics::Workspace;
use crate::spatial::{Inertia, V6, add6, cross_force, cross_motion, dot6, zero6};

/// Scratch of [`rnea_derivatives`], sized for one chain: per-frame, per-direction tangents of the
/// velocity, acceleration and transmitted force, the CC local derivative terms, and the
/// direction ordering. Allocated once by [`crate::Data::new`].
#[derive(Clone, Debug)]
pub(crate) struct DerivScratch {
    /// Number of coordinates.
    n: usize,
    /// `v_i'` at `i * 2n + d`.
    dv: Vec<V6<f64>>,
    /// `a_i'` at `i * 2n + d`.
    da: Vec<V6<f64>>,
    /// `f_i'`, then (during the backward sweep) `F_i'`, at `i * 2n + d`.
    df: Vec<V6<f64>>,
    /// Per frame: `ds[k][j] = d S_j / d x_k` (local sub-joint coordinates; zero for rigid joints).
    ds: Vec<[[V6<f64>; 2]; 2]>,
    /// Per frame: `d c_J / d(x_0, x_1, xd_0, xd_1)` (local sub-joint coordinates).
    dcj: Vec<[V6<f64>; 4]>,
    /// Coordinates sorted by their first frame.
    order: Vec<usize>,
    /// Per frame: how many entries of `order` move a frame at or before it.
    active: Vec<usize>,
    /// First frame moving each coordinate.
    first: Vec<usize>,
    /// `d tau / d(q, qd)` being assembled, column-major `n x 2n`.
    out: Vec<f64>,
    /// Per direction: the world-frame force derivative below the coordinate's first frame.
    wpre: Vec<V6<f64>>,
}

impl DerivScratch {
    pub(crate) fn new(chain: &Chain, first: &[usize]) -> Self {
        let n = chain.nq();
        let nf = chain.frames.len();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&k| (first[k], k));
        let active = (0..nf)
            .map(|i| order.iter().filter(|&&k| first[k] <= i).count())
            .collect();
        DerivScratch {
            n,
            dv: vec![zero6(); nf * 2 * n],
            da: vec![zero6(); nf * 2 * n],
            df: vec![zero6(); nf * 2 * n],
            ds: vec![[[zero6(); 2]; 2]; nf],
            dcj: vec![[zero6(); 4]; nf],
            order,
            active,
            first: first.to_vec(),
            out: vec![0.0; 2 * n * n],
            wpre: vec![zero6(); 2 * n],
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

/// Motion transform child -> parent for the pose `w` of the child in the parent:
/// `[R m_w; R m_v + p x R m_w]`.
#[inline]
fn motion_to_parent(w: &crate::spatial::Pose<f64>, m: &V6<f64>) -> V6<f64> {
    let r = &w.r;
    let a = [
        r[0][0] * m[0] + r[0][1] * m[1] + r[0][2] * m[2],
        r[1][0] * m[0] + r[1][1] * m[1] + r[1][2] * m[2],
        r[2][0] * m[0] + r[2][1] * m[1] + r[2][2] * m[2],
    ];
    let p = &w.p;
    [
        a[0],
        a[1],
        a[2],
        r[0][0] * m[3] + r[0][1] * m[4] + r[0][2] * m[5] + (p[1] * a[2] - p[2] * a[1]),
        r[1][0] * m[3] + r[1][1] * m[4] + r[1][2] * m[5] + (p[2] * a[0] - p[0] * a[2]),
        r[2][0] * m[3] + r[2][1] * m[4] + r[2][2] * m[5] + (p[0] * a[1] - p[1] * a[0]),
    ]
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
    let xd = [ud, vd];
    for (k, (eu, ev)) in [(1.0, 0.0), (0.0, 1.0)].into_iter().enumerate() {
        // S at q + eps1 xd + eps2 e_k: eps2 is dS/dx_k, eps1 is Sdot, eps1eps2 is dSdot/dx_k.
        let st = cc_motion_subspace(
            HyperDual64::new(u, ud, eu, 0.0),
            HyperDual64::new(v, vd, ev, 0.0),
            HyperDual64::from(h),
        );
        for j in 0..2 {
            for r in 0..6 {
                ds[k][j][r] = st[j][r].eps2;
                dcj[k][r] += st[j][r].eps1eps2 * xd[j];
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

/// `d tau / d q` and `d tau / d qd` of `tau = M qdd + C qd + G` (gravity included; no passive
/// terms) into `dtau_dq` and `dtau_dqd` (column-major `nq x nq`), from a workspace that holds the
/// kinematics at `(q, qd)` with world poses and the RNEA pass at `(q, qd, qdd)` with gravity
/// (velocities, accelerations and the accumulated forces `F_i` in `ws.f`). Allocates nothing.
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
        // Joint rates and accelerations in sub-joint coordinates.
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
        let body = &fr.body;
        let massive = body.mass != 0.0;
        let h = if massive {
            inertia_apply(body, &v)
        } else {
            zero6()
        };
        let ds = &sc.ds[i];
        let dcj = &sc.dcj[i];
        let base = i * nd;
        let pbase = base.wrapping_sub(nd);
        for idx in 0..sc.active[i] {
            let k = sc.order[idx];
            let inherited = sc.first[k] < i;
            let own = ndof > 0 && k >= c0 && k < c0 + ndof;
            for kind in 0..2 {
                let d = kind * n + k;
                let (mut dv, mut da) = if inherited {
                    (
                        x.motion_to_child(&sc.dv[pbase + d]),
                        x.motion_to_child(&sc.da[pbase + d]),
                    )
                } else {
                    (zero6(), zero6())
                };
                let mut dvj = zero6();
                if own {
                    let col = k - c0;
                    if kind == 0 {
                        // d/dq_k = alpha d/dx_col: the placement turns, S and c_J change.
                        let mut dsx = zero6();
                        let mut dsxx = zero6();
                        for j in 0..ndof {
                            axpy6(&mut dsx, xd[j], &ds[col][j]);
                            axpy6(&mut dsxx, xdd[j], &ds[col][j]);
                        }
                        let sc_col = &s[col];
                        dvj = scale6(&dsx, al);
                        let t = add6(&cross_motion(&vp, sc_col), &dsx);
                        axpy6(&mut dv, al, &t);
                        let t = add6(&add6(&cross_motion(&ap, sc_col), &dsxx), &dcj[col]);
                        axpy6(&mut da, al, &t);
                    } else {
                        dvj = scale6(&s[col], al);
                        dv = add6(&dv, &dvj);
                        axpy6(&mut da, al, &dcj[2 + col]);
                    }
                }
                if ndof > 0 {
                    da = add6(&da, &cross_motion(&dv, &vj));
                    if own {
                        da = add6(&da, &cross_motion(&v, &dvj));
                    }
                }
                sc.dv[base + d] = dv;
                sc.da[base + d] = da;
                sc.df[base + d] = if massive {
                    let ida = inertia_apply(body, &da);
                    let idv = inertia_apply(body, &dv);
                    add6(&add6(&ida, &cross_force(&dv, &h)), &cross_force(&v, &idv))
                } else {
                    zero6()
                };
            }
        }
        for idx in sc.active[i]..n {
            let k = sc.order[idx];
            sc.df[base + k] = zero6();
            sc.df[base + n + k] = zero6();
        }
    }

    // Backward sweep: accumulate F_i', project onto the joints, carry to the parent.
    sc.out.iter_mut().for_each(|x| *x = 0.0);
    for i in (0..nf).rev() {
        let fr = &chain.frames[i];
        let x = &ws.local[i];
        let s = &ws.s[i];
        let f = ws.f[i];
        let (c0, ndof, al) = joint_info(&fr.joint);
        let ds = &sc.ds[i];
        let base = i * nd;
        // Placement derivative of the force sent to the parent, per own coordinate.
        let mut sf = [zero6(); 2];
        let mut dsf = [[0.0; 2]; 2];
        for col in 0..ndof {
            sf[col] = scale6(&cross_force(&s[col], &f), al);
            for j in 0..ndof {
                dsf[col][j] = al * al * dot6(&ds[col][j], &f);
            }
        }
        // Directions whose coordinates move frame i or a later frame only (first frame > i):
        // their force derivative is the same world vector at every frame before their first
        // frame (no frame there depends on them), so they are projected with the world-frame
        // subspace instead of being carried frame by frame.
        let act = sc.active[i];
        if ndof > 0 && act < n {
            let w = &ws.world[i];
            for j in 0..ndof {
                let sw = motion_to_parent(w, &s[j]);
                for idx in act..n {
                    let k = sc.order[idx];
                    for d in [k, n + k] {
                        sc.out[d * n + c0 + j] += al * dot6(&sw, &sc.wpre[d]);
                    }
                }
            }
        }
        for idx in 0..act {
            let k = sc.order[idx];
            let own_q = ndof > 0 && k >= c0 && k < c0 + ndof;
            let col = k.wrapping_sub(c0);
            let starts_here = i > 0 && sc.first[k] == i;
            for d in [k, n + k] {
                let e = sc.df[base + d];
                let own_q = own_q && d < n;
                let ocol = d * n + c0;
                for j in 0..ndof {
                    let mut t = al * dot6(&s[j], &e);
                    if own_q {
                        t += dsf[col][j];
                    }
                    sc.out[ocol + j] += t;
                }
                if i > 0 {
                    let e2 = if own_q { add6(&e, &sf[col]) } else { e };
                    let fp = x.force_to_parent(&e2);
                    if starts_here {
                        // Frame i - 1 is the last frame before this coordinate's first frame:
                        // nothing there adds to the derivative, go to world coordinates.
                        sc.wpre[d] = ws.world[i - 1].force_to_parent(&fp);
                    } else {
                        let slot = &mut sc.df[base - nd + d];
                        *slot = add6(slot, &fp);
                    }
                }
            }
        }
    }
    dtau_dq.copy_from_slice(&sc.out[..n * n]);
    dtau_dqd.copy_from_slice(&sc.out[n * n..]);
}
