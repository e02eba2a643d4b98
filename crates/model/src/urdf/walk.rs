//! The second step of building a [`super::UrdfChain`]: the walk of the checked [`Tree`] from its
//! one root link (breadth first; a cycle or a second root is an error), the tip link (named, or
//! the default of the module docs) and the joint path from the root to it.

use super::parse::{Src, Tree, is_moving};
use crate::error::ModelError;

/// The tree walked from its root.
pub(super) struct Walk {
    /// The root link (the one link that is no joint's child).
    pub(super) root: usize,
    /// Every link, breadth first from the root.
    pub(super) order: Vec<usize>,
    /// Per link: joints on its root path.
    depth: Vec<usize>,
    /// Per link: moving joints on its root path.
    moving_depth: Vec<usize>,
}

/// Find the one root and walk the tree from it, breadth first; every link must be reached.
pub(super) fn walk(tree: &Tree<'_>, src: &Src<'_>) -> Result<Walk, ModelError> {
    let robot = tree.robot;
    let nl = robot.links.len();
    let roots: Vec<usize> = (0..nl)
        .filter(|&i| tree.parent_joint[i].is_none())
        .collect();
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
        for &ji in &tree.children[l] {
            order.push(tree.child_link(ji));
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
        let ji = tree.parent_joint[l].unwrap_or(0);
        let p = tree.joint_parent[ji];
        depth[l] = depth[p] + 1;
        moving_depth[l] = moving_depth[p] + usize::from(is_moving(&robot.joints[ji].joint_type));
    }
    Ok(Walk {
        root,
        order,
        depth,
        moving_depth,
    })
}

/// The tip link: the one named, or by default the deepest common ancestor of the leaf links with
/// the most moving joints on their root path.
pub(super) fn tip_link(
    tree: &Tree<'_>,
    walk: &Walk,
    tip: Option<&str>,
    src: &Src<'_>,
) -> Result<usize, ModelError> {
    if let Some(name) = tip {
        return tree
            .link_index
            .get(name)
            .copied()
            .ok_or_else(|| src.invalid("tip", name, "names no <link> of this robot"));
    }
    let nl = tree.robot.links.len();
    let (root, depth) = (walk.root, &walk.depth);
    let up = |l: usize| tree.parent_link(l).unwrap_or(root);
    let leaves: Vec<usize> = (0..nl).filter(|&i| tree.children[i].is_empty()).collect();
    let best = leaves
        .iter()
        .map(|&i| walk.moving_depth[i])
        .max()
        .unwrap_or(0);
    let mut tips = leaves.into_iter().filter(|&i| walk.moving_depth[i] == best);
    let mut t = tips.next().unwrap_or(root);
    for other in tips {
        // Deepest common ancestor of t and other.
        let mut a = t;
        let mut b = other;
        while depth[a] > depth[b] {
            a = up(a);
        }
        while depth[b] > depth[a] {
            b = up(b);
        }
        while a != b {
            a = up(a);
            b = up(b);
        }
        t = a;
    }
    Ok(t)
}

/// The joints from the root to link `tip`, root first.
pub(super) fn path_to(tree: &Tree<'_>, tip: usize) -> Vec<usize> {
    let mut path = Vec::new();
    let mut l = tip;
    while let Some(ji) = tree.parent_joint[l] {
        path.push(ji);
        l = tree.joint_parent[ji];
    }
    path.reverse();
    path
}
