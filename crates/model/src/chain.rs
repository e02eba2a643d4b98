//! The kinematic chain that every robot model compiles to: a serial chain of frames, each reached
//! from its parent through a fixed placement followed by one joint (fixed, revolute, prismatic, or a
//! constant-curvature sub-joint), each carrying a lumped rigid-body inertia.
//!
//! A soft joint of `N` disks becomes `N + 1` constant-curvature sub-joints that share the joint's
//! two coordinates with fractions `alpha = (1/(2N), 1/N, ..., 1/N, 1/(2N))` (model-spec §2.3);
//! sub-joint `k` moves with `alpha_k (u, v)`, and its generalized force is contracted with
//! `alpha_k`. Rigid joints have fraction 1.

use crate::spatial::{Inertia, Pose};

/// The joint between a frame and its parent (after the frame's fixed placement).
#[derive(Clone, Debug, PartialEq)]
pub enum JointKind {
    /// No motion.
    Fixed,
    /// Rotation about a unit `axis` (child coordinates) by `q[coord]` \[rad\].
    Revolute {
        /// Unit axis in the frame's coordinates.
        axis: [f64; 3],
        /// Index of the coordinate in `q`.
        coord: usize,
    },
    /// Translation along a unit `axis` (child coordinates) by `q[coord]` \[m\].
    Prismatic {
        /// Unit axis in the frame's coordinates.
        axis: [f64; 3],
        /// Index of the coordinate in `q`.
        coord: usize,
    },
    /// A constant-curvature sub-joint: the arc of length `fraction * length` with angles
    /// `fraction * (q[coord], q[coord + 1])`.
    ConstantCurvature {
        /// Index of `u` in `q`; `v` is `coord + 1`.
        coord: usize,
        /// Fraction of the soft joint this sub-joint spans (in `(0, 1]`).
        fraction: f64,
        /// Full length `h` of the soft joint \[m\].
        length: f64,
    },
}

impl JointKind {
    /// Number of coordinates this joint moves (0, 1 or 2).
    pub fn dofs(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute { .. } | JointKind::Prismatic { .. } => 1,
            JointKind::ConstantCurvature { .. } => 2,
        }
    }
    /// First coordinate index, if the joint moves.
    pub fn coord(&self) -> Option<usize> {
        match self {
            JointKind::Fixed => None,
            JointKind::Revolute { coord, .. }
            | JointKind::Prismatic { coord, .. }
            | JointKind::ConstantCurvature { coord, .. } => Some(*coord),
        }
    }
    /// The contraction fraction (1 for rigid joints).
    pub fn fraction(&self) -> f64 {
        match self {
            JointKind::ConstantCurvature { fraction, .. } => *fraction,
            _ => 1.0,
        }
    }
}

/// One frame of the chain.
#[derive(Clone, Debug)]
pub struct Frame {
    /// A name for reports (e.g. `joint0/disk3`, a URDF link name).
    pub name: String,
    /// Fixed placement of the joint's proximal side in the parent frame.
    pub placement: Pose<f64>,
    /// The joint.
    pub joint: JointKind,
    /// Lumped inertia carried by this frame (its own coordinates).
    pub body: Inertia,
}

/// A serial chain of frames: the Model part of the Model/Data split for all algorithms.
#[derive(Clone, Debug)]
pub struct Chain {
    pub(crate) frames: Vec<Frame>,
    pub(crate) nq: usize,
    /// Pose of the chain's root in the world.
    pub(crate) base: Pose<f64>,
    /// Pose of the tip (tool point) in the last frame.
    pub(crate) tip: Pose<f64>,
    /// Gravity in world coordinates \[m/s^2\].
    pub(crate) gravity: [f64; 3],
    /// Gravity as the base acceleration in root coordinates: `-R_base^T g`.
    pub(crate) root_accel: [f64; 3],
    /// Fingerprint of the structure a [`crate::Data`]'s scratch is laid out for (see
    /// [`layout_of`]).
    pub(crate) layout: u64,
}

/// A fingerprint (FNV-1a) of what a chain's `Data` scratch depends on: `nq`, the number of frames
/// and, per frame, its joint kind and first coordinate, and for a constant-curvature sub-joint its
/// fraction and length (the analytic derivatives share local terms between sub-joints with equal
/// ones). Chains with the same fingerprint can share a `Data`; placements, axes and inertias do
/// not enter.
fn layout_of(frames: &[Frame], nq: usize) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| {
        for b in x.to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    eat(nq as u64);
    eat(frames.len() as u64);
    for f in frames {
        match &f.joint {
            JointKind::Fixed => eat(0),
            JointKind::Revolute { coord, .. } => {
                eat(1);
                eat(*coord as u64);
            }
            JointKind::Prismatic { coord, .. } => {
                eat(2);
                eat(*coord as u64);
            }
            JointKind::ConstantCurvature {
                coord,
                fraction,
                length,
            } => {
                eat(3);
                eat(*coord as u64);
                eat(fraction.to_bits());
                eat(length.to_bits());
            }
        }
    }
    h
}

impl Chain {
    /// Build a chain. Coordinates must be numbered densely: every index in `0..nq` is moved by at
    /// least one joint, CC joints own `coord` and `coord + 1`.
    pub fn new(
        frames: Vec<Frame>,
        nq: usize,
        base: Pose<f64>,
        tip: Pose<f64>,
        gravity: [f64; 3],
    ) -> Self {
        let g = gravity;
        let r = base.r;
        // -R^T g
        let root_accel = [
            -(r[0][0] * g[0] + r[1][0] * g[1] + r[2][0] * g[2]),
            -(r[0][1] * g[0] + r[1][1] * g[1] + r[2][1] * g[2]),
            -(r[0][2] * g[0] + r[1][2] * g[1] + r[2][2] * g[2]),
        ];
        let layout = layout_of(&frames, nq);
        Chain {
            frames,
            nq,
            base,
            tip,
            gravity,
            root_accel,
            layout,
        }
    }
    /// Number of generalized coordinates (= number of velocities).
    pub fn nq(&self) -> usize {
        self.nq
    }
    /// The frames, root first.
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    /// Pose of the root in the world.
    pub fn base(&self) -> &Pose<f64> {
        &self.base
    }
    /// Pose of the tip in the last frame.
    pub fn tip(&self) -> &Pose<f64> {
        &self.tip
    }
    /// Gravity in world coordinates \[m/s^2\].
    pub fn gravity(&self) -> [f64; 3] {
        self.gravity
    }
    /// Total mass carried by the chain \[kg\].
    pub fn total_mass(&self) -> f64 {
        self.frames.iter().map(|f| f.body.mass).sum()
    }
}
