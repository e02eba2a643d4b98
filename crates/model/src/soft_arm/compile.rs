//! Compiling a checked soft-arm description into its chain, coordinates, limits, passive elements
//! and chambers (the "compile" half of [`super::SoftArm::from_description`]): each soft joint
//! becomes `N + 1` constant-curvature sub-joints carrying `N` disks (model-spec §2.3), each rigid
//! link a body in the current frame (after a fixed frame when a placement is pending).

use super::description::{RigidLink, RobotDescription, Segment, SoftJoint};
use super::validate::{Poses, inertia_matrix};
use crate::actuation::{Chamber, PressureActuation};
use crate::chain::{Chain, Frame, JointKind};
use crate::error::ModelError;
use crate::model::{JointLimits, PassiveElements};
use crate::spatial::{Inertia, Pose};

/// What a description compiles to.
pub(super) struct Compiled {
    pub(super) chain: Chain,
    pub(super) names: Vec<String>,
    pub(super) limits: JointLimits,
    pub(super) passive: PassiveElements,
    pub(super) actuation: Option<PressureActuation>,
}

/// The arm being built, segment by segment.
#[derive(Default)]
struct Builder {
    frames: Vec<Frame>,
    /// The placement waiting for the next segment's first frame.
    pending: Option<Pose<f64>>,
    nq: usize,
    names: Vec<String>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    chambers: Vec<Chamber>,
}

impl Builder {
    fn pending(&self) -> Pose<f64> {
        self.pending.unwrap_or_else(Pose::identity)
    }

    /// A soft joint: two coordinates, `N` disks on `N + 1` sub-joints (fractions `1/(2N)` at the
    /// ends, `1/N` between), and its chambers.
    fn soft_joint(&mut self, j: &SoftJoint) {
        let coord = self.nq;
        self.nq += 2;
        self.names.push(format!("{}.u", j.name));
        self.names.push(format!("{}.v", j.name));
        self.lower.extend_from_slice(&j.lower);
        self.upper.extend_from_slice(&j.upper);
        self.stiffness.extend_from_slice(&j.stiffness);
        self.damping.extend_from_slice(&j.damping);
        let (h, m, r) = (j.length, j.mass, j.radius);
        let n = j.disks as usize;
        let mu = m / n as f64;
        let dl = h / n as f64;
        let ixx = mu * (3.0 * r * r + dl * dl) / 12.0;
        let izz = mu * r * r / 2.0;
        let disk = Inertia {
            mass: mu,
            com: [0.0; 3],
            inertia_com: [[ixx, 0.0, 0.0], [0.0, ixx, 0.0], [0.0, 0.0, izz]],
        };
        let pending = self.pending();
        for k in 0..=n {
            let fraction = if k == 0 || k == n {
                0.5 / n as f64
            } else {
                1.0 / n as f64
            };
            self.frames.push(Frame {
                name: if k < n {
                    format!("{}/disk{}", j.name, k + 1)
                } else {
                    format!("{}/top", j.name)
                },
                placement: if k == 0 { pending } else { Pose::identity() },
                joint: JointKind::ConstantCurvature {
                    coord,
                    fraction,
                    length: h,
                },
                body: if k < n { disk } else { Inertia::ZERO },
            });
        }
        self.pending = None;
        for c in &j.chambers {
            self.chambers.push(Chamber {
                name: format!("{}.{}", j.name, c.name),
                coord,
                angle: c.angle,
                moment_arm: c.moment_arm,
                area: c.area,
                count: c.count,
                p_min: c.p_min,
                p_max: c.p_max,
                tau_p: c.tau_p,
            });
        }
    }

    /// A rigid link: its body lumped into the current frame (a fixed frame first when there is
    /// none yet or a placement is pending), then its placement pending for the next segment.
    fn rigid_link(&mut self, l: &RigidLink, placement: Pose<f64>) {
        let body = Inertia {
            mass: l.mass,
            com: l.com,
            inertia_com: inertia_matrix(&l.inertia),
        };
        let pending = self.pending();
        if self.frames.is_empty() || pending != Pose::identity() {
            self.frames.push(Frame {
                name: format!("{}/base", l.name),
                placement: pending,
                joint: JointKind::Fixed,
                body: Inertia::ZERO,
            });
        }
        if let Some(b) = self.frames.last_mut().map(|fr| &mut fr.body) {
            *b = b.combine(&body);
        }
        self.pending = Some(placement);
    }
}

/// Compile a description that [`super::validate::validate`] accepted (`poses` are its placements).
/// The one error left is the actuation's ([`PressureActuation::new`]).
pub(super) fn compile(d: &RobotDescription, poses: &Poses) -> Result<Compiled, ModelError> {
    let mut b = Builder::default();
    for (seg, placement) in d.segments.iter().zip(&poses.placements) {
        match seg {
            Segment::SoftJoint(j) => b.soft_joint(j),
            Segment::RigidLink(l) => b.rigid_link(l, *placement),
        }
    }
    let nq = b.nq;
    let tip = b.pending().compose(&poses.tool);
    let chain = Chain::new(b.frames, nq, poses.base, tip, d.gravity);
    let actuation = if b.chambers.is_empty() {
        None
    } else {
        Some(PressureActuation::new(nq, b.chambers, d.allocation)?)
    };
    Ok(Compiled {
        chain,
        names: b.names,
        limits: JointLimits {
            lower: b.lower,
            upper: b.upper,
        },
        passive: PassiveElements {
            stiffness: b.stiffness,
            damping: b.damping,
            rest: vec![0.0; nq],
        },
        actuation,
    })
}
