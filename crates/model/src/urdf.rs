//! Rigid serial chains from URDF: a [`UrdfChain`] is a [`RobotModel`] compiled from the path of a
//! URDF kinematic tree between its root link and a tip link.
//!
//! # What is read
//! - Joints of type `revolute`, `continuous` (limits `±inf`), `prismatic` and `fixed`. `floating`,
//!   `planar` and `spherical` joints are rejected anywhere in the tree, as are mimic joints on the
//!   chain's path.
//! - Each link's `<inertial>`: `origin` (xyz, rpy: the pose of the inertial frame in the link
//!   frame), `mass` and `inertia` (about the centre of mass, in the inertial frame's axes). A link
//!   without `<inertial>` is massless.
//! - Joint `origin` (the pose of the child link frame in the parent link frame at `q = 0`), `axis`
//!   (in the child frame; normalized) and `limit` (`lower`/`upper`; equal limits, which is what an
//!   omitted `<limit>` reads as before URDF 1.2, mean "unlimited").
//!
//! Visuals, collisions, materials, effort and velocity limits, and `<dynamics>` (friction and
//! damping) are ignored: the model has no passive elements and no actuation.
//!
//! # How the chain is built
//! The chain is the path from the root link (the one link that is no joint's child) to the tip
//! link. The tip is the one named, or by default the deepest common ancestor of the leaf links
//! that have the most moving joints on their root path: the last link of a serial arm, or the link
//! that a gripper's fingers hang from.
//!
//! Every moving joint on the path becomes one [`Frame`] whose `placement` is the joint origin
//! (fixed joints between two moving joints fold into it) and whose body is the child link. Links
//! that hang off the path, through fixed joints or through moving joints of side branches (a
//! gripper's fingers, locked at their zero position), are lumped into the inertia of the moving
//! body they are rigidly attached to, as Pinocchio and RBDL do with fixed joints. Links rigidly
//! attached to the root before the first moving joint do not move and are dropped. A tip named
//! in the middle of an arm makes the links beyond it a locked branch of the tip's body. The root
//! link's
//! frame is the world frame; gravity is `(0, 0, -9.81)` m/s^2.
//!
//! Units are SI (m, kg, kg m^2, rad); URDF uses the same.

use std::collections::HashMap;
use std::path::Path;

use urdf_rs::JointType;

use crate::chain::{Chain, Frame, JointKind};
use crate::error::ModelError;
use crate::model::{JointLimits, RobotModel};
use crate::soft_arm::SoftArm;
use crate::spatial::{Inertia, Pose, rpy};

/// Gravity of URDF chains in the root (world) frame \[m/s^2\].
pub const URDF_GRAVITY: [f64; 3] = [0.0, 0.0, -9.81];

/// A rigid serial chain read from URDF (see the [module docs](self) for what is read and how the
/// chain is built).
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

/// One URDF element's context for errors.
struct Src<'a> {
    source: &'a str,
}

impl Src<'_> {
    fn invalid(
        &self,
        field: impl Into<String>,
        value: impl crate::serde_util::ErrorValue,
        reason: impl Into<String>,
    ) -> ModelError {
        ModelError::InvalidParameter {
            source_name: self.source.to_string(),
            field: field.into(),
            value: value.error_text(),
            reason: reason.into(),
        }
    }
    fn unsupported(&self, what: String) -> ModelError {
        ModelError::Unsupported {
            source_name: self.source.to_string(),
            what,
        }
    }
    fn finite3(&self, field: &str, v: &[f64; 3]) -> Result<(), ModelError> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(self.invalid(field, fmt3(v), "must be finite numbers"))
        }
    }
    fn pose(&self, field: &str, o: &urdf_rs::Pose) -> Result<Pose<f64>, ModelError> {
        self.finite3(&format!("{field}.xyz"), &o.xyz.0)?;
        self.finite3(&format!("{field}.rpy"), &o.rpy.0)?;
        Ok(Pose {
            r: rpy(o.rpy[0], o.rpy[1], o.rpy[2]),
            p: o.xyz.0,
        })
    }
}

fn fmt3(v: &[f64; 3]) -> String {
    // As URDF writes them (`0 0 1`), huge or tiny ones in scientific notation.
    let n = |x: f64| {
        if x == x.trunc() && x.abs() < 1e16 {
            format!("{x}")
        } else {
            crate::serde_util::number(x)
        }
    };
    format!("\"{} {} {}\"", n(v[0]), n(v[1]), n(v[2]))
}

/// The validated inertia of a link, in the link frame.
fn link_inertia(src: &Src<'_>, link: &urdf_rs::Link) -> Result<Inertia, ModelError> {
    let f = |k: &str| format!("link[{}].inertial.{k}", link.name);
    let inl = &link.inertial;
    let m = inl.mass.value;
    if !m.is_finite() {
        return Err(src.invalid(f("mass"), m, "must be a finite number"));
    }
    if m < 0.0 {
        return Err(src.invalid(f("mass"), m, "must not be negative"));
    }
    let i = &inl.inertia;
    let raw = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    let shown = format!(
        "ixx={} ixy={} ixz={} iyy={} iyz={} izz={}",
        i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz
    );
    if raw.iter().any(|x| !x.is_finite()) {
        return Err(src.invalid(f("inertia"), shown, "must be finite numbers"));
    }
    let ic = [
        [i.ixx, i.ixy, i.ixz],
        [i.ixy, i.iyy, i.iyz],
        [i.ixz, i.iyz, i.izz],
    ];
    let eig = nalgebra::Matrix3::from_fn(|r, c| ic[r][c]).symmetric_eigenvalues();
    let (lo, hi) = (eig.min(), eig.amax());
    if lo < -1e-12 * (1.0 + hi) {
        return Err(src.invalid(
            f("inertia"),
            shown,
            format!("inertia must be positive semi-definite (smallest eigenvalue {lo:.6e})"),
        ));
    }
    let origin = src.pose(&f("origin"), &inl.origin)?;
    let local = Inertia {
        mass: m,
        com: [0.0; 3],
        inertia_com: ic,
    };
    Ok(local.transformed(&origin))
}

fn joint_type_name(t: &JointType) -> &'static str {
    match t {
        JointType::Revolute => "revolute",
        JointType::Continuous => "continuous",
        JointType::Prismatic => "prismatic",
        JointType::Fixed => "fixed",
        JointType::Floating => "floating",
        JointType::Planar => "planar",
        JointType::Spherical => "spherical",
    }
}

fn is_moving(t: &JointType) -> bool {
    matches!(
        t,
        JointType::Revolute | JointType::Continuous | JointType::Prismatic
    )
}

impl UrdfChain {
    /// Read a URDF file; `tip` names the tip link (default: see the [module docs](self)).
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

    /// Build from a parsed `urdf_rs::Robot`.
    pub fn from_robot(
        robot: &urdf_rs::Robot,
        source_name: &str,
        tip: Option<&str>,
    ) -> Result<Self, ModelError> {
        let src = Src {
            source: source_name,
        };
        if robot.links.is_empty() {
            return Err(src.invalid("robot", "no <link>", "a URDF needs at least one link"));
        }
        // Links and their inertias.
        let mut link_index: HashMap<&str, usize> = HashMap::new();
        let mut inertias = Vec::with_capacity(robot.links.len());
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(src.invalid(
                    format!("link[{}]", l.name),
                    &l.name,
                    "link name is used twice",
                ));
            }
            inertias.push(link_inertia(&src, l)?);
        }
        // Joints: validate, and record each link's parent joint.
        let nl = robot.links.len();
        let mut parent_joint: Vec<Option<usize>> = vec![None; nl];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); nl];
        let mut origins = Vec::with_capacity(robot.joints.len());
        let mut joint_parent = Vec::with_capacity(robot.joints.len());
        let mut joint_names = std::collections::HashSet::new();
        for (ji, j) in robot.joints.iter().enumerate() {
            let f = |k: &str| format!("joint[{}].{k}", j.name);
            if !joint_names.insert(j.name.as_str()) {
                return Err(src.invalid(
                    format!("joint[{}]", j.name),
                    &j.name,
                    "joint name is used twice (ambiguous coordinate names and CSV columns)",
                ));
            }
            if !is_moving(&j.joint_type) && j.joint_type != JointType::Fixed {
                return Err(src.unsupported(format!(
                    "joint `{}` has type `{}`, which is not supported: only revolute, \
                     continuous, prismatic and fixed joints are",
                    j.name,
                    joint_type_name(&j.joint_type)
                )));
            }
            let lookup = |which: &str, name: &str| {
                link_index
                    .get(name)
                    .copied()
                    .ok_or_else(|| src.invalid(f(which), name, "names no <link> of this robot"))
            };
            let p = lookup("parent", &j.parent.link)?;
            let c = lookup("child", &j.child.link)?;
            if let Some(other) = parent_joint[c] {
                return Err(src.invalid(
                    f("child"),
                    &j.child.link,
                    format!(
                        "link is already the child of joint `{}` (a kinematic tree gives each \
                         link one parent)",
                        robot.joints[other].name
                    ),
                ));
            }
            parent_joint[c] = Some(ji);
            children[p].push(ji);
            origins.push(src.pose(&f("origin"), &j.origin)?);
            joint_parent.push(p);
            if is_moving(&j.joint_type) {
                let a = j.axis.xyz.0;
                src.finite3(&f("axis.xyz"), &a)?;
                let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
                if n < 1e-12 {
                    return Err(src.invalid(f("axis.xyz"), fmt3(&a), "axis must be non-zero"));
                }
                if j.joint_type != JointType::Continuous {
                    let (lo, hi) = (j.limit.lower, j.limit.upper);
                    if lo.is_nan() {
                        return Err(src.invalid(f("limit.lower"), lo, "must be a number"));
                    }
                    if hi.is_nan() {
                        return Err(src.invalid(f("limit.upper"), hi, "must be a number"));
                    }
                    if lo > hi {
                        return Err(src.invalid(
                            f("limit.lower"),
                            lo,
                            format!("lower limit must not exceed the upper limit {hi}"),
                        ));
                    }
                }
            }
        }
        // The root.
        let roots: Vec<usize> = (0..nl).filter(|&i| parent_joint[i].is_none()).collect();
        let root = match roots.as_slice() {
            [r] => *r,
            [] => {
                return Err(src.invalid(
                    "robot",
                    "every link has a parent",
                    "the joints form a cycle: a kinematic tree needs one root link",
                ));
            }
            many => {
                let names: Vec<&str> = many.iter().map(|&i| robot.links[i].name.as_str()).collect();
                return Err(src.invalid(
                    "robot",
                    format!("root links {names:?}"),
                    "the links are not connected: a kinematic tree needs exactly one root link",
                ));
            }
        };
        // Breadth-first order from the root; links not reached lie on a cycle.
        let mut order = vec![root];
        let mut k = 0;
        while k < order.len() {
            let l = order[k];
            for &ji in &children[l] {
                order.push(link_index[robot.joints[ji].child.link.as_str()]);
            }
            k += 1;
        }
        if order.len() != nl {
            let mut reached = vec![false; nl];
            for &l in &order {
                reached[l] = true;
            }
            let bad = (0..nl).find(|&i| !reached[i]).unwrap_or(0);
            return Err(src.invalid(
                format!("link[{}]", robot.links[bad].name),
                &robot.links[bad].name,
                "link is not reachable from the root (the joints form a cycle)",
            ));
        }
        // Moving joints on each link's root path.
        let mut moving_depth = vec![0usize; nl];
        let mut depth = vec![0usize; nl];
        for &l in &order[1..] {
            let ji = parent_joint[l].unwrap_or(0);
            let p = joint_parent[ji];
            depth[l] = depth[p] + 1;
            moving_depth[l] =
                moving_depth[p] + usize::from(is_moving(&robot.joints[ji].joint_type));
        }
        let parent_link = |l: usize| parent_joint[l].map(|ji| joint_parent[ji]);
        // The tip.
        let tip_idx = match tip {
            Some(name) => link_index
                .get(name)
                .copied()
                .ok_or_else(|| src.invalid("tip", name, "names no <link> of this robot"))?,
            None => {
                let leaves: Vec<usize> = (0..nl).filter(|&i| children[i].is_empty()).collect();
                let best = leaves.iter().map(|&i| moving_depth[i]).max().unwrap_or(0);
                let mut tips = leaves.into_iter().filter(|&i| moving_depth[i] == best);
                let mut t = tips.next().unwrap_or(root);
                for other in tips {
                    // Deepest common ancestor of t and other.
                    let mut a = t;
                    let mut b = other;
                    while depth[a] > depth[b] {
                        a = parent_link(a).unwrap_or(root);
                    }
                    while depth[b] > depth[a] {
                        b = parent_link(b).unwrap_or(root);
                    }
                    while a != b {
                        a = parent_link(a).unwrap_or(root);
                        b = parent_link(b).unwrap_or(root);
                    }
                    t = a;
                }
                t
            }
        };
        // The path root -> tip, as joints, and the frame index of each moving joint on it.
        let mut path = Vec::new();
        let mut l = tip_idx;
        while let Some(ji) = parent_joint[l] {
            path.push(ji);
            l = joint_parent[ji];
        }
        path.reverse();
        let dof = path
            .iter()
            .filter(|&&ji| is_moving(&robot.joints[ji].joint_type))
            .count();
        if dof > crate::limits::MAX_DOF {
            return Err(src.invalid(
                "robot",
                format!("{dof} moving joints"),
                format!(
                    "more than {} coordinates (the size limit)",
                    crate::limits::MAX_DOF
                ),
            ));
        }
        let mut frame_of_joint: Vec<Option<usize>> = vec![None; robot.joints.len()];
        let mut names = Vec::new();
        let (mut lower, mut upper) = (Vec::new(), Vec::new());
        let mut kinds = Vec::new();
        for &ji in &path {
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
            let coord = names.len();
            frame_of_joint[ji] = Some(coord);
            names.push(j.name.clone());
            let a = j.axis.xyz.0;
            let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
            let axis = [a[0] / n, a[1] / n, a[2] / n];
            let (lo, hi) = match j.joint_type {
                JointType::Continuous => (f64::NEG_INFINITY, f64::INFINITY),
                _ if j.limit.lower == j.limit.upper => (f64::NEG_INFINITY, f64::INFINITY),
                _ => (j.limit.lower, j.limit.upper),
            };
            lower.push(lo);
            upper.push(hi);
            kinds.push((
                robot.links[link_index[j.child.link.as_str()]].name.clone(),
                match j.joint_type {
                    JointType::Prismatic => JointKind::Prismatic { axis, coord },
                    _ => JointKind::Revolute { axis, coord },
                },
            ));
        }
        let nq = names.len();
        if nq == 0 {
            return Err(src.invalid(
                "tip",
                &robot.links[tip_idx].name,
                format!(
                    "no moving joint between the root link `{}` and the tip",
                    robot.links[root].name
                ),
            ));
        }
        let mut frames: Vec<Frame> = kinds
            .into_iter()
            .map(|(name, joint)| Frame {
                name,
                placement: Pose::identity(),
                joint,
                body: Inertia::ZERO,
            })
            .collect();
        // Each link's carrier frame (None: the ground) and pose in it, in breadth-first order.
        let mut carrier: Vec<Option<usize>> = vec![None; nl];
        let mut pose_in: Vec<Pose<f64>> = vec![Pose::identity(); nl];
        let mut lumped = Vec::new();
        for &l in &order {
            if let Some(ji) = parent_joint[l] {
                let p = joint_parent[ji];
                let through = pose_in[p].compose(&origins[ji]);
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
                let body = inertias[l].transformed(&pose_in[l]);
                frames[fi].body = frames[fi].body.combine(&body);
                if frames[fi].name != robot.links[l].name && body.mass > 0.0 {
                    lumped.push(robot.links[l].name.clone());
                }
            }
        }
        let tip_pose = pose_in[tip_idx];
        let chain = Chain::new(frames, nq, Pose::identity(), tip_pose, URDF_GRAVITY);
        Ok(UrdfChain {
            name: robot.name.clone(),
            chain,
            names,
            limits: JointLimits { lower, upper },
            root_link: robot.links[root].name.clone(),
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

/// Load a robot model from a description file, by extension: `.toml` gives a [`SoftArm`],
/// `.urdf` a [`UrdfChain`] (with the tip link `tip`, ignored for TOML); anything else is
/// [`ModelError::UnknownFormat`].
pub fn load_robot(path: &Path, tip: Option<&str>) -> Result<Box<dyn RobotModel>, ModelError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("toml") => Ok(Box::new(SoftArm::from_path(path)?)),
        Some("urdf") => Ok(Box::new(UrdfChain::from_path(path, tip)?)),
        _ => Err(ModelError::UnknownFormat {
            path: path.to_path_buf(),
        }),
    }
}
