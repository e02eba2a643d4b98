//! The last steps of building a [`super::UrdfChain`]: the coordinates on the root-to-tip path
//! (one frame per moving joint, with its axis and limits), then the lumping of every link's
//! inertia into the moving frame it is rigidly attached to.

use urdf_rs::JointType;

use super::parse::{Src, Tree, is_moving};
use super::walk::Walk;
use crate::chain::{Frame, JointKind};
use crate::error::ModelError;
use crate::limits::MAX_DOF;
use crate::spatial::{Inertia, Pose};

/// The coordinates of the chain: one per moving joint on the path.
pub(super) struct Coordinates {
    /// Per joint of the robot: the frame (= coordinate) it became, if it is on the path and moves.
    pub(super) frame_of_joint: Vec<Option<usize>>,
    /// Coordinate names (the joints' names).
    pub(super) names: Vec<String>,
    /// Lower limits \[rad or m\] (`-inf` for continuous joints and equal limits).
    pub(super) lower: Vec<f64>,
    /// Upper limits \[rad or m\].
    pub(super) upper: Vec<f64>,
    /// The frames, one per coordinate, with their joints; placements and bodies are filled by
    /// [`lump`].
    pub(super) frames: Vec<Frame>,
}

/// The coordinates of the moving joints on `path` (root first): at most [`MAX_DOF`], no mimic
/// joint, at least one.
pub(super) fn coordinates(
    tree: &Tree<'_>,
    walk: &Walk,
    path: &[usize],
    tip: usize,
    src: &Src<'_>,
) -> Result<Coordinates, ModelError> {
    let robot = tree.robot;
    let dof = path
        .iter()
        .filter(|&&ji| is_moving(&robot.joints[ji].joint_type))
        .count();
    if dof > MAX_DOF {
        return Err(src.invalid(
            "robot",
            format!("{dof} moving joints"),
            format!("more than {MAX_DOF} coordinates (the size limit)"),
        ));
    }
    let mut c = Coordinates {
        frame_of_joint: vec![None; robot.joints.len()],
        names: Vec::new(),
        lower: Vec::new(),
        upper: Vec::new(),
        frames: Vec::new(),
    };
    for &ji in path {
        let j = &robot.joints[ji];
        if !is_moving(&j.joint_type) {
            continue;
        }
        if let Some(m) = &j.mimic {
            return Err(src.unsupported(format!(
                "joint `{}` mimics joint `{}`: mimic joints on the chain are not supported",
                j.name, m.joint
            )));
        }
        let coord = c.names.len();
        c.frame_of_joint[ji] = Some(coord);
        c.names.push(j.name.clone());
        let a = j.axis.xyz.0;
        let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let axis = [a[0] / n, a[1] / n, a[2] / n];
        let (lo, hi) = match j.joint_type {
            JointType::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
            _ if j.limit.lower == j.limit.upper => (f64::NEG_INFINITY, f64::INFINITY),
            _ => (j.limit.lower, j.limit.upper),
        };
        c.lower.push(lo);
        c.upper.push(hi);
        c.frames.push(Frame {
            name: robot.links[tree.child_link(ji)].name.clone(),
            placement: Pose::identity(),
            joint: match j.joint_type {
                JointType::Prismatic => JointKind::Prismatic { axis, coord },
                _ => JointKind::Revolute { axis, coord },
            },
            body: Inertia::ZERO,
        });
    }
    if c.names.is_empty() {
        return Err(src.invalid(
            "tip",
            &robot.links[tip].name,
            format!(
                "no moving joint between the root link `{}` and the tip",
                robot.links[walk.root].name
            ),
        ));
    }
    Ok(c)
}

/// Place every frame (its joint origin, with the fixed joints before it folded in) and lump every
/// link's inertia into the frame that carries it (links before the first moving joint stay with
/// the ground and are dropped). Returns the tip's pose in its carrier frame and the lumped links
/// with mass (other than the frames' own), in breadth-first order.
pub(super) fn lump(
    tree: &Tree<'_>,
    walk: &Walk,
    frame_of_joint: &[Option<usize>],
    frames: &mut [Frame],
    tip: usize,
) -> (Pose<f64>, Vec<String>) {
    let nl = tree.robot.links.len();
    // Each link's carrier frame (None: the ground) and pose in it, in breadth-first order.
    let mut carrier: Vec<Option<usize>> = vec![None; nl];
    let mut pose_in: Vec<Pose<f64>> = vec![Pose::identity(); nl];
    let mut lumped = Vec::new();
    for &l in &walk.order {
        if let Some(ji) = tree.parent_joint[l] {
            let p = tree.joint_parent[ji];
            let through = pose_in[p].compose(&tree.origins[ji]);
            match frame_of_joint[ji] {
                Some(fi) => {
                    frames[fi].placement = through;
                    carrier[l] = Some(fi);
                    pose_in[l] = Pose::identity();
                }
                None => {
                    carrier[l] = carrier[p];
                    pose_in[l] = through;
                }
            }
        }
        if let Some(fi) = carrier[l] {
            let body = tree.inertias[l].transformed(&pose_in[l]);
            frames[fi].body = frames[fi].body.combine(&body);
            if frames[fi].name != tree.robot.links[l].name && body.mass > 0.0 {
                lumped.push(tree.robot.links[l].name.clone());
            }
        }
    }
    (pose_in[tip], lumped)
}
