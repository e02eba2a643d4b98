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
    // Two-entry cache of CC sub-joint states keyed by (coord, fraction): the sub-joints of a soft
    // joint take only two distinct fractions.
    let mut cache: [Option<(usize, f64, crate::cc::CcJointState<T>)>; 2] = [None, None];
    for (i, fr) in chain.frames.iter().enumerate() {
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
        let mut parent: Pose<T> = lift_pose(&chain.base);
        for i in 0..chain.frames.len() {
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
    let n = chain.frames.len();
    let z = T::zero();
    let mut v_parent: V6<T> = zero6();
    let mut a_parent: V6<T> = if gravity {
        let g = &chain.root_accel;
        [z, z, z, T::cst(g[0]), T::cst(g[1]), T::cst(g[2])]
    } else {
        zero6()
    };
    for i in 0..n {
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
    for i in (0..n).rev() {
        let fr = &chain.frames[i];
        let f = ws.f[i];
        project_force(&fr.joint, &ws.s[i], &f, tau);
        if i > 0 {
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
