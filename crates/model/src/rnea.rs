//! The recursive Newton-Euler algorithm over any [`Scalar`] (Pinocchio's `algorithm/rnea.hpp`):
//! the forward sweep of velocities and accelerations, body forces, the backward sweep that
//! projects them onto the joints, and the partial sweeps the derivative passes use.

use crate::chain::{Chain, JointKind};
#[cfg(test)]
use crate::kinematics::update_kinematics;
use crate::kinematics::{Workspace, joint_motion};
use crate::scalar::Scalar;
use crate::spatial::{Inertia, V6, add6, cross_force, cross_motion, zero6};

/// Add `alpha S^T f` of one frame to `tau`.
#[inline]
fn project_force<T: Scalar>(joint: &JointKind, s: &[V6<T>; 2], f: &V6<T>, tau: &mut [T]) {
    match joint {
        JointKind::Fixed => {}
        JointKind::Revolute { coord, .. } | JointKind::Prismatic { coord, .. } => {
            tau[*coord] += crate::spatial::dot6(&s[0], f);
        }
        JointKind::ConstantCurvature {
            coord, fraction, ..
        } => {
            let al = T::cst(*fraction);
            tau[*coord] += crate::spatial::dot6(&s[0], f) * al;
            tau[*coord + 1] += crate::spatial::dot6(&s[1], f) * al;
        }
    }
}

/// Recursive Newton-Euler on a chain whose kinematics were updated (with `qd` if `qd` is given):
/// `tau = M(q) qdd + C(q, qd) qd + G(q)` when `gravity`, else without `G`. `tau` is overwritten.
pub(crate) fn rnea_pass<T: Scalar>(
    chain: &Chain,
    ws: &mut Workspace<T>,
    qd: Option<&[T]>,
    qdd: Option<&[T]>,
    gravity: bool,
    tau: &mut [T],
) {
    let z = T::zero();
    let a0: V6<T> = if gravity {
        let g = &chain.root_accel;
        [z, z, z, T::cst(g[0]), T::cst(g[1]), T::cst(g[2])]
    } else {
        zero6()
    };
    rnea_pass_from(chain, ws, qd, qdd, tau, 0, zero6(), a0);
}

/// [`rnea_pass`] over the frames `start..` only, given the velocity `v0` and acceleration `a0` of
/// frame `start - 1` (of the base for `start = 0`, with gravity in `a0`): `tau` gets the
/// contributions of those frames, and `ws.f[start]` holds the total force that frame `start`
/// transmits to its parent side (so the caller can carry it down the frames before `start`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn rnea_pass_from<T: Scalar>(
    chain: &Chain,
    ws: &mut Workspace<T>,
    qd: Option<&[T]>,
    qdd: Option<&[T]>,
    tau: &mut [T],
    start: usize,
    v0: V6<T>,
    a0: V6<T>,
) {
    let n = chain.frames.len();
    let z = T::zero();
    let mut v_parent: V6<T> = v0;
    let mut a_parent: V6<T> = a0;
    for i in start..n {
        let fr = &chain.frames[i];
        let x = &ws.local[i];
        let mut v = x.motion_to_child(&v_parent);
        let mut a = x.motion_to_child(&a_parent);
        if let Some(qd) = qd
            && let Some(vj) = joint_motion(&fr.joint, &ws.s[i], qd)
        {
            v = add6(&v, &vj);
            a = add6(&a, &add6(&ws.c_j[i], &cross_motion(&v, &vj)));
        }
        if let Some(qdd) = qdd
            && let Some(aj) = joint_motion(&fr.joint, &ws.s[i], qdd)
        {
            a = add6(&a, &aj);
        }
        let f = body_force(&fr.body, &v, &a, qd.is_some());
        ws.v[i] = v;
        ws.a[i] = a;
        ws.f[i] = f;
        v_parent = v;
        a_parent = a;
    }
    for t in tau.iter_mut() {
        *t = z;
    }
    for i in (start..n).rev() {
        let fr = &chain.frames[i];
        let f = ws.f[i];
        project_force(&fr.joint, &ws.s[i], &f, tau);
        if i > start {
            let fp = ws.local[i].force_to_parent(&f);
            ws.f[i - 1] = add6(&ws.f[i - 1], &fp);
        }
    }
}

#[inline]
fn body_force<T: Scalar>(body: &Inertia, v: &V6<T>, a: &V6<T>, moving: bool) -> V6<T> {
    if body.mass == 0.0 {
        return zero6();
    }
    if body.com == [0.0; 3] {
        // A body centred on its frame (the disks): I [w; v] = [Ic w; m v].
        let m = T::cst(body.mass);
        let ic = &body.inertia_com;
        let apply = |x: &V6<T>| -> V6<T> {
            let w = [x[0], x[1], x[2]];
            let n = crate::spatial::mv_f(ic, &w);
            [n[0], n[1], n[2], x[3] * m, x[4] * m, x[5] * m]
        };
        let ia = apply(a);
        return if moving {
            add6(&ia, &cross_force(v, &apply(v)))
        } else {
            ia
        };
    }
    let ia = body.apply(a);
    if moving {
        add6(&ia, &cross_force(v, &body.apply(v)))
    } else {
        ia
    }
}

/// Full RNEA for any scalar: kinematics at `(q, qd)` and `tau = M qdd + C qd + G` (gravity when
/// `gravity`). Zero `qd` / `qdd` may be given as `None`. The plain dual-number reference of the
/// crate's unit tests.
#[cfg(test)]
pub(crate) fn rnea_generic<T: Scalar>(
    chain: &Chain,
    ws: &mut Workspace<T>,
    q: &[T],
    qd: Option<&[T]>,
    qdd: Option<&[T]>,
    gravity: bool,
    tau: &mut [T],
) {
    update_kinematics(chain, ws, q, qd, false);
    rnea_pass(chain, ws, qd, qdd, gravity, tau);
}

#[cfg(feature = "dual-reference")]
/// Carry a force (or its derivative) `e`, expressed in frame `start - 1`, down to the root
/// through the frames `0..start` of an updated f64 workspace, adding `alpha S^T e` of each of them
/// to `tau`: when only the frames `start..` depend on a direction, the frames before add nothing
/// else to its derivative.
pub(crate) fn carry_to_root(
    chain: &Chain,
    ws: &Workspace<f64>,
    start: usize,
    mut e: V6<f64>,
    tau: &mut [f64],
) {
    for i in (0..start).rev() {
        project_force(&chain.frames[i].joint, &ws.s[i], &e, tau);
        if i > 0 {
            e = ws.local[i].force_to_parent(&e);
        }
    }
}

#[cfg(feature = "dual-reference")]
/// For each coordinate, the first frame whose joint moves it (0 if none does).
pub(crate) fn first_frames(chain: &Chain) -> Vec<usize> {
    let mut first = vec![usize::MAX; chain.nq()];
    for (i, fr) in chain.frames.iter().enumerate() {
        if let Some(c) = fr.joint.coord() {
            for k in c..c + fr.joint.dofs() {
                first[k] = first[k].min(i);
            }
        }
    }
    first
        .iter()
        .map(|&f| if f == usize::MAX { 0 } else { f })
        .collect()
}
