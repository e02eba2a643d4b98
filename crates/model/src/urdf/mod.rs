//! Rigid serial chains from URDF: [`UrdfChain`] (what is read and how the chain is built are in
//! its docs), built in four steps: `parse.rs`, `walk.rs`, `frames.rs`.

mod frames;
mod parse;
mod walk;

use std::path::Path;

use self::frames::{coordinates, lump};
use self::parse::{Src, parse};
use self::walk::{path_to, tip_link, walk};
use crate::chain::Chain;
use crate::error::ModelError;
use crate::model::{JointLimits, RobotModel};
use crate::spatial::Pose;

/// Gravity of URDF chains in the root (world) frame \[m/s^2\].
pub const URDF_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// A rigid serial chain read from URDF: a [`RobotModel`] compiled from the path of a URDF
/// kinematic tree between its root link and a tip link.
///
/// # What is read
/// - Joints of type `revolute`, `continuous` (limits `±inf`), `prismatic` and `fixed`. `floating`,
///   `planar` and `spherical` joints are rejected anywhere in the tree, as are mimic joints on the
///   chain's path.
/// - Each link's `<inertial>`: `origin` (xyz, rpy: the pose of the inertial frame in the link
///   frame), `mass` and `inertia` (about the centre of mass, in the inertial frame's axes). A link
///   without `<inertial>` is massless.
/// - Joint `origin` (the pose of the child link frame in the parent link frame at `q = 0`), `axis`
///   (in the child frame; normalized) and `limit` (`lower`/`upper`; equal limits, which is what an
///   omitted `<limit>` reads as before URDF 1.2, mean "unlimited").
///
/// Visuals, collisions, materials, effort and velocity limits, and `<dynamics>` (friction and
/// damping) are ignored: the model has no passive elements and no actuation.
///
/// # How the chain is built
/// The chain is the path from the root link (the one link that is no joint's child) to the tip
/// link. The tip is the one named, or by default the deepest common ancestor of the leaf links
/// that have the most moving joints on their root path: the last link of a serial arm, or the link
/// that a gripper's fingers hang from.
///
/// Every moving joint on the path becomes one [`Frame`](crate::Frame) whose `placement` is the
/// joint origin (fixed joints between two moving joints fold into it) and whose body is the child
/// link. Links
/// that hang off the path, through fixed joints or through moving joints of side branches (a
/// gripper's fingers, locked at their zero position), are lumped into the inertia of the moving
/// body they are rigidly attached to, as Pinocchio and RBDL do with fixed joints. Links rigidly
/// attached to the root before the first moving joint do not move and are dropped. A tip named
/// in the middle of an arm makes the links beyond it a locked branch of the tip's body. The root
/// link's frame is the world frame; gravity is `(0, 0, -9.81)` m/s^2.
///
/// Units are SI (m, kg, kg m^2, rad); URDF uses the same.
#[derive(Clone, Debug)]
pub struct UrdfChain {
    name: String,
    chain: Chain,
    names: Vec<String>,
    limits: JointLimits,
    root_link: String,
    tip_link: String,
    lumped: Vec<String>,
}

impl UrdfChain {
    /// Read a URDF file; `tip` names the tip link (default: see [`UrdfChain`]).
    pub fn from_path(path: &Path, tip: Option<&str>) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        Self::from_str(&text, &path.display().to_string(), tip)
    }

    /// Parse URDF text; `source_name` (a path or `<string>`) is used in errors.
    pub fn from_str(text: &str, source_name: &str, tip: Option<&str>) -> Result<Self, ModelError> {
        let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::Parse {
            source_name: source_name.to_string(),
            message: format!("invalid URDF: {e}"),
        })?;
        Self::from_robot(&robot, source_name, tip)
    }

    /// Build from a parsed `urdf_rs::Robot`, in four steps: check every link and joint
    /// (`parse`), walk the tree from its root and choose the tip (`walk`), the coordinates and
    /// limits of the moving joints on the root-to-tip path (`coordinates`), and the lumping of
    /// every link's inertia into the moving body it is rigidly attached to (`lump`).
    pub fn from_robot(
        robot: &urdf_rs::Robot,
        source_name: &str,
        tip: Option<&str>,
    ) -> Result<Self, ModelError> {
        let src = Src {
            source: source_name,
        };
        let tree = parse(robot, &src)?;
        let walk = walk(&tree, &src)?;
        let tip_idx = tip_link(&tree, &walk, tip, &src)?;
        let path = path_to(&tree, tip_idx);
        let mut c = coordinates(&tree, &walk, &path, tip_idx, &src)?;
        let (tip_pose, lumped) = lump(&tree, &walk, &c.frame_of_joint, &mut c.frames, tip_idx);
        let nq = c.names.len();
        let chain = Chain::new(c.frames, nq, Pose::identity(), tip_pose, URDF_GRAVITY);
        Ok(UrdfChain {
            name: robot.name.clone(),
            chain,
            names: c.names,
            limits: JointLimits {
                lower: c.lower,
                upper: c.upper,
            },
            root_link: robot.links[walk.root].name.clone(),
            tip_link: robot.links[tip_idx].name.clone(),
            lumped,
        })
    }

    /// The root link (its frame is the world frame).
    pub fn root_link(&self) -> &str {
        &self.root_link
    }
    /// The tip link (the tip pose is its frame's origin and axes).
    pub fn tip_link(&self) -> &str {
        &self.tip_link
    }
    /// Links with mass that were lumped into a moving body they are rigidly attached to (links
    /// through fixed joints and locked side branches), in breadth-first order.
    pub fn lumped_links(&self) -> &[String] {
        &self.lumped
    }
}

impl RobotModel for UrdfChain {
    fn name(&self) -> &str {
        &self.name
    }
    fn chain(&self) -> &Chain {
        &self.chain
    }
    fn coordinate_names(&self) -> &[String] {
        &self.names
    }
    fn limits(&self) -> &JointLimits {
        &self.limits
    }
}
