//! Generic per-frame scratch and the core recursions (kinematics, RNEA) over any [`Scalar`].

use crate::cc::cc_joint_state;
use crate::chain::{Chain, JointKind};
use crate::scalar::Scalar;
use crate::spatial::{
    Inertia, Pose, V3, V6, add6, cross_force, cross_motion, lift3, lift33, zero6,
};

/// Scratch for one scalar type: per-frame local poses, motion subspaces, velocity-product terms,
/// velocities, accelerations, forces and world poses. Created once per chain; reused.
#[derive(Clone, Debug)]
pub struct Workspace<T> {
    pub(crate) local: Vec<Pose<T>>,
    pub(crate) s: Vec<[V6<T>; 2]>,
    pub(crate) c_j: Vec<V6<T>>,
    pub(crate) v: Vec<V6<T>>,
    pub(crate) a: Vec<V6<T>>,
    pub(crate) f: Vec<V6<T>>,
    pub(crate) world: Vec<Pose<T>>,
}

impl<T: Scalar> Workspace<T> {
    /// Scratch sized for `chain`.
    pub fn new(chain: &Chain) -> Self {
        let n = chain.frames.len();
        Workspace {
            local: vec![Pose::identity(); n],
            s: vec![[zero6(); 2]; n],
            c_j: vec![zero6(); n],
            v: vec![zero6(); n],
            a: vec![zero6(); n],
            f: vec![zero6(); n],
            world: vec![Pose::identity(); n],
        }
    }
}

#[inline]
fn lift_pose<T: Scalar>(p: &Pose<f64>) -> Pose<T> {
    Pose {
        r: lift33(&p.r),
        p: lift3(&p.p),
    }
}

#[inline]
fn is_identity(p: &Pose<f64>) -> bool {
    p.p == [0.0; 3] && p.r == [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
}

/// Generic Rodrigues rotation about a unit axis.
#[inline]
fn rot_axis<T: Scalar>(axis: &[f64; 3], q: T) -> [[T; 3]; 3] {
    let (s, c) = q.sin_cos();
    let t = T::one() - c;
    let (x, y, z) = (axis[0], axis[1], axis[2]);
    [
        [t * (x * x) + c, t * (x * y) - s * z, t * (x * z) + s * y],
        [t * (x * y) + s * z, t * (y * y) + c, t * (y * z) - s * x],
        [t * (x * z) - s * y, t * (y * z) + s * x, t * (z * z) + c],
    ]
}

/// Kinematics pass: local poses and motion subspaces of every frame at `q`; with `qd`, also the
/// velocity-product terms `c_J`; with `world`, the world poses.
pub(crate) fn update_kinematics<T: Scalar>(
    chain: &Chain,
    ws: &mut Workspace<T>,
    q: &[T],
    qd: Option<&[T]>,
    world: bool,
) {
    update_kinematics_from(chain, ws, q, qd, world, 0);
}

/// [`update_kinematics`] of the frames `start..` only (the others keep what they hold; world
/// poses are composed onto frame `start - 1`'s).
pub(crate) fn update_kinematics_from<T: Scalar>(
    chain: &Chain,
    ws: &mut Workspace<T>,
    q: &[T],
    qd: Option<&[T]>,
    world: bool,
    start: usize,
) {
    // Two-entry cache of CC sub-joint states keyed by (coord, fraction): the sub-joints of a soft
    // joint take only two distinct fractions.
    let mut cache: [Option<(usize, f64, crate::cc::CcJointState<T>)>; 2] = [None, None];
    for (i, fr) in chain.frames.iter().enumerate().skip(start) {
        let z = T::zero();
        let (jpose, s, c_j) = match &fr.joint {
            JointKind::Fixed => (Pose::identity(), [zero6(); 2], zero6()),
            JointKind::Revolute { axis, coord } => {
                let r = rot_axis(axis, q[*coord]);
                let a: V3<T> = lift3(axis);
                (
                    Pose { r, p: [z; 3] },
                    [[a[0], a[1], a[2], z, z, z], zero6()],
                    zero6(),
                )
            }
            JointKind::Prismatic { axis, coord } => {
                let a: V3<T> = lift3(axis);
                let d = q[*coord];
                (
                    Pose {
                        r: crate::spatial::eye3(),
                        p: [a[0] * d, a[1] * d, a[2] * d],
                    },
                    [[z, z, z, a[0], a[1], a[2]], zero6()],
                    zero6(),
                )
            }
            JointKind::ConstantCurvature {
                coord,
                fraction,
                length,
            } => {
                let hit = cache
                    .iter()
                    .flatten()
                    .find(|(c, f, _)| c == coord && f == fraction)
                    .map(|(_, _, st)| *st);
                let st = match hit {
                    Some(st) => st,
                    None => {
                        let al = T::cst(*fraction);
                        let (ud, vd) = match qd {
                            Some(qd) => (qd[*coord] * al, qd[*coord + 1] * al),
                            None => (z, z),
                        };
                        let st = cc_joint_state(
                            q[*coord] * al,
                            q[*coord + 1] * al,
                            ud,
                            vd,
                            T::cst(*fraction * *length),
                            qd.is_some(),
                        );
                        // Replace the entry of another coordinate first, else the older one.
                        let slot = match &cache {
                            [Some((c, _, _)), _] if c != coord => 0,
                            [_, Some((c, _, _))] if c != coord => 1,
                            [None, _] => 0,
                            [_, None] => 1,
                            _ => 0,
                        };
                        cache[slot] = Some((*coord, *fraction, st));
                        st
                    }
                };
                (st.pose, st.s, st.c_j)
            }
        };
        ws.local[i] = if is_identity(&fr.placement) {
            jpose
        } else {
            lift_pose::<T>(&fr.placement).compose(&jpose)
        };
        ws.s[i] = s;
        ws.c_j[i] = c_j;
    }
    if world {
        let mut parent: Pose<T> = if start == 0 {
            lift_pose(&chain.base)
        } else {
            ws.world[start - 1]
        };
        for i in start..chain.frames.len() {
            let w = parent.compose(&ws.local[i]);
            ws.world[i] = w;
            parent = w;
        }
    }
}

/// The joint's contribution `S (alpha x)` for a coordinate vector `x` (velocity or acceleration).
#[inline]
fn joint_motion<T: Scalar>(joint: &JointKind, s: &[V6<T>; 2], x: &[T]) -> Option<V6<T>> {
    match joint {
        JointKind::Fixed => None,
        JointKind::Revolute { coord, .. } | JointKind::Prismatic { coord, .. } => {
            let q = x[*coord];
            let mut r = s[0];
            for e in r.iter_mut() {
                *e *= q;
            }
            Some(r)
        }
        JointKind::ConstantCurvature {
            coord, fraction, ..
        } => {
            let al = T::cst(*fraction);
            let (a, b) = (x[*coord] * al, x[*coord + 1] * al);
            let mut r = [T::zero(); 6];
            for k in 0..6 {
                r[k] = s[0][k] * a + s[1][k] * b;
            }
            Some(r)
        }
    }
}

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

/// Tip pose in the world after a kinematics pass with `world = true`.
pub(crate) fn tip_pose<T: Scalar>(chain: &Chain, ws: &Workspace<T>) -> Pose<T> {
    let last = ws
        .world
        .last()
        .copied()
        .unwrap_or_else(|| lift_pose(&chain.base));
    last.compose(&lift_pose(&chain.tip))
}

/// Tip position in the world at `q`, for any scalar (dual numbers give exact tip Jacobians).
pub fn tip_position_generic<T: Scalar>(chain: &Chain, ws: &mut Workspace<T>, q: &[T]) -> V3<T> {
    update_kinematics(chain, ws, q, None, true);
    tip_pose(chain, ws).p
}

/// Full RNEA for any scalar: kinematics at `(q, qd)` and `tau = M qdd + C qd + G` (gravity when
/// `gravity`). Zero `qd` / `qdd` may be given as `None`.
pub fn rnea_generic<T: Scalar>(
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
    // Composite inertia of the frames swept so far, about the world origin in world axes:
    // mass, first moment h = m c, rotational inertia about the origin.
    let mut mass = 0.0;
    let mut h = [0.0; 3];
    let mut io = [[0.0; 3]; 3];
    for i in (0..chain.frames.len()).rev() {
        let fr = &chain.frames[i];
        let w = &ws.world[i];
        let b = &fr.body;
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
                    io[r][s] += x;
                }
            }
            mass += b.mass;
            for k in 0..3 {
                h[k] += b.mass * c[k];
            }
        }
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
