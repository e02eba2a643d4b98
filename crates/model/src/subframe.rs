//! Poses inside a joint's motion: the world pose of a chain frame whose joint has moved only a
//! fraction of its motion at `q`. For a constant-curvature sub-joint this is a point of the arc
//! between two disks (model-spec §1.2: the frame at arc fraction `sigma` is
//! `T(sigma u, sigma v, sigma h)`), which is how a viewer samples a soft segment's backbone
//! finely without a second copy of the CC formulas.

use nalgebra::{Matrix3, Vector3};

use crate::cc::cc_pose;
use crate::chain::JointKind;
use crate::data::Data;
use crate::error::ModelError;
use crate::model::RobotModel;
use crate::spatial::{Pose, axis_angle};

/// World pose `(rotation, origin)` of chain frame `frame` with its joint moved by the fraction
/// `s` (in `[0, 1]`) of its motion at `q`: the parent's world pose, then the frame's fixed
/// placement, then the joint at `s q` (a constant-curvature sub-joint: the arc
/// `T(s alpha u, s alpha v, s alpha h)`; a revolute joint: the rotation by `s q`; a prismatic
/// one: the translation by `s q`; a fixed joint: none). `s = 1` gives the frame's own pose
/// ([`crate::algorithms::frame_poses`]), `s = 0` its proximal side (for the first frame of a
/// soft joint, its bottom plate).
///
/// Reads the parent's world pose from `data`: call [`crate::algorithms::forward_kinematics`]
/// with the same `q` first. Errors: `q` of the wrong length, `frame` out of range, `s` not in
/// `[0, 1]`.
pub fn partial_frame_pose(
    model: &dyn RobotModel,
    data: &Data,
    q: &[f64],
    frame: usize,
    s: f64,
) -> Result<(Matrix3<f64>, Vector3<f64>), ModelError> {
    let chain = model.chain();
    if q.len() != chain.nq() {
        return Err(ModelError::DimensionMismatch {
            what: "q",
            expected: chain.nq(),
            got: q.len(),
        });
    }
    let frames = chain.frames();
    if frame >= frames.len() || data.ws.world.len() != frames.len() {
        return Err(ModelError::DimensionMismatch {
            what: "frame index (frames of the chain)",
            expected: frames.len(),
            got: frame + 1,
        });
    }
    if !(0.0..=1.0).contains(&s) {
        return Err(ModelError::InvalidParameter {
            source_name: "partial_frame_pose".into(),
            field: format!("s (fraction of frame {frame}'s joint motion)"),
            value: crate::serde_util::number(s),
            reason: "must be in [0, 1]".into(),
        });
    }
    let fr = &frames[frame];
    let joint = match &fr.joint {
        JointKind::Fixed => Pose::identity(),
        JointKind::Revolute { axis, coord } => Pose {
            r: axis_angle(axis, s * q[*coord]),
            p: [0.0; 3],
        },
        JointKind::Prismatic { axis, coord } => {
            let d = s * q[*coord];
            Pose {
                r: Pose::<f64>::identity().r,
                p: [axis[0] * d, axis[1] * d, axis[2] * d],
            }
        }
        JointKind::ConstantCurvature {
            coord,
            fraction,
            length,
        } => {
            let a = s * fraction;
            cc_pose(a * q[*coord], a * q[*coord + 1], a * length)
        }
    };
    let parent = if frame == 0 {
        *chain.base()
    } else {
        data.ws.world[frame - 1]
    };
    let w = parent.compose(&fr.placement).compose(&joint);
    Ok((
        Matrix3::from_fn(|i, j| w.r[i][j]),
        Vector3::new(w.p[0], w.p[1], w.p[2]),
    ))
}
