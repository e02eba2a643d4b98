//! The first step of building a [`super::UrdfChain`]: every link and joint of a parsed URDF
//! checked (names, inertias, joint types, parent and child links, origins, axes, limits), as a
//! [`Tree`] of indices. Errors name the element and field (`link[arm].inertial.mass`,
//! `joint[elbow].limit.lower`) and the value.

use std::collections::{HashMap, HashSet};

use urdf_rs::JointType;

use crate::error::ModelError;
use crate::serde_util::{ErrorValue, number};
use crate::spatial::{Inertia, Pose, rpy};

/// One URDF source's context for errors.
pub(super) struct Src<'a> {
    pub(super) source: &'a str,
}

impl Src<'_> {
    /// [`ModelError::InvalidParameter`] for `field` = `value`.
    pub(super) fn invalid(
        &self,
        field: impl Into<String>,
        value: impl ErrorValue,
        reason: impl Into<String>,
    ) -> ModelError {
        ModelError::InvalidParameter {
            source_name: self.source.to_string(),
            field: field.into(),
            value: value.error_text(),
            reason: reason.into(),
        }
    }
    /// [`ModelError::Unsupported`] naming `what`.
    pub(super) fn unsupported(&self, what: String) -> ModelError {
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
            number(x)
        }
    };
    format!("\"{} {} {}\"", n(v[0]), n(v[1]), n(v[2]))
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

/// Whether a joint of this type moves (revolute, continuous, prismatic).
pub(super) fn is_moving(t: &JointType) -> bool {
    matches!(
        t,
        JointType::Revolute | JointType::Continuous | JointType::Prismatic
    )
}

/// The checked kinematic tree of a URDF, by index into `robot.links` and `robot.joints`.
pub(super) struct Tree<'r> {
    pub(super) robot: &'r urdf_rs::Robot,
    /// Link index by name.
    pub(super) link_index: HashMap<&'r str, usize>,
    /// Per link: its inertia in the link frame.
    pub(super) inertias: Vec<Inertia>,
    /// Per link: the joint it is the child of (`None`: a root).
    pub(super) parent_joint: Vec<Option<usize>>,
    /// Per link: the joints it is the parent of.
    pub(super) children: Vec<Vec<usize>>,
    /// Per joint: its origin (the child link frame in the parent link frame at `q = 0`).
    pub(super) origins: Vec<Pose<f64>>,
    /// Per joint: its parent link.
    pub(super) joint_parent: Vec<usize>,
}

impl Tree<'_> {
    /// The parent link of link `l` (`None` for a root).
    pub(super) fn parent_link(&self, l: usize) -> Option<usize> {
        self.parent_joint[l].map(|ji| self.joint_parent[ji])
    }
    /// The child link of joint `ji`.
    pub(super) fn child_link(&self, ji: usize) -> usize {
        self.link_index[self.robot.joints[ji].child.link.as_str()]
    }
}

/// Check every link (unique names, inertias) and every joint (unique names, supported types,
/// parent and child links that exist, one parent per link, origins, axes, limits).
pub(super) fn parse<'r>(robot: &'r urdf_rs::Robot, src: &Src<'_>) -> Result<Tree<'r>, ModelError> {
    if robot.links.is_empty() {
        return Err(src.invalid("robot", "no <link>", "a URDF needs at least one link"));
    }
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
        inertias.push(link_inertia(src, l)?);
    }
    let nl = robot.links.len();
    let mut tree = Tree {
        robot,
        link_index,
        inertias,
        parent_joint: vec![None; nl],
        children: vec![Vec::new(); nl],
        origins: Vec::with_capacity(robot.joints.len()),
        joint_parent: Vec::with_capacity(robot.joints.len()),
    };
    let mut joint_names = HashSet::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        if !joint_names.insert(j.name.as_str()) {
            return Err(src.invalid(
                format!("joint[{}]", j.name),
                &j.name,
                "joint name is used twice (ambiguous coordinate names and CSV columns)",
            ));
        }
        add_joint(&mut tree, ji, j, src)?;
    }
    Ok(tree)
}

/// Check joint `ji` and record it in the tree.
fn add_joint(
    tree: &mut Tree<'_>,
    ji: usize,
    j: &urdf_rs::Joint,
    src: &Src<'_>,
) -> Result<(), ModelError> {
    let f = |k: &str| format!("joint[{}].{k}", j.name);
    if !is_moving(&j.joint_type) && j.joint_type != JointType::Fixed {
        return Err(src.unsupported(format!(
            "joint `{}` has type `{}`, which is not supported: only revolute, \
             continuous, prismatic and fixed joints are",
            j.name,
            joint_type_name(&j.joint_type)
        )));
    }
    let lookup = |which: &str, name: &str| {
        tree.link_index
            .get(name)
            .copied()
            .ok_or_else(|| src.invalid(f(which), name, "names no <link> of this robot"))
    };
    let p = lookup("parent", &j.parent.link)?;
    let c = lookup("child", &j.child.link)?;
    if let Some(other) = tree.parent_joint[c] {
        return Err(src.invalid(
            f("child"),
            &j.child.link,
            format!(
                "link is already the child of joint `{}` (a kinematic tree gives each \
                 link one parent)",
                tree.robot.joints[other].name
            ),
        ));
    }
    tree.parent_joint[c] = Some(ji);
    tree.children[p].push(ji);
    tree.origins.push(src.pose(&f("origin"), &j.origin)?);
    tree.joint_parent.push(p);
    if is_moving(&j.joint_type) {
        axis_and_limits(j, src)?;
    }
    Ok(())
}

/// A moving joint's axis (finite, non-zero) and, unless continuous, its limits (numbers,
/// `lower <= upper`).
fn axis_and_limits(j: &urdf_rs::Joint, src: &Src<'_>) -> Result<(), ModelError> {
    let f = |k: &str| format!("joint[{}].{k}", j.name);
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
    Ok(())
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
