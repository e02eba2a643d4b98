//! The kinematics recursion over any [`Scalar`]: per-frame scratch ([`Workspace`]), local poses,
//! motion subspaces `S(q)` (constant-curvature sub-joints included), velocity-product terms `c_J`
//! and world poses (Pinocchio's `algorithm/kinematics.hpp`).

use crate::cc::cc_joint_state;
use crate::chain::{Chain, JointKind};
use crate::scalar::Scalar;
use crate::spatial::{Pose, V3, V6, lift3, lift33, zero6};

/// Scratch for one scalar type: per-frame local poses, motion subspaces, velocity-product terms,
/// velocities, accelerations, forces and world poses. Created once per chain; reused.
#[derive(Clone, Debug)]
pub(crate) struct Workspace<T> {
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
    pub(crate) fn new(chain: &Chain) -> Self {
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
pub(crate) fn joint_motion<T: Scalar>(joint: &JointKind, s: &[V6<T>; 2], x: &[T]) -> Option<V6<T>> {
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

/// Tip pose in the world after a kinematics pass with `world = true`.
pub(crate) fn tip_pose<T: Scalar>(chain: &Chain, ws: &Workspace<T>) -> Pose<T> {
    let last = ws
        .world
        .last()
        .copied()
        .unwrap_or_else(|| lift_pose(&chain.base));
    last.compose(&lift_pose(&chain.tip))
}
