//! The pressure-driven continuum arm: a [`RobotModel`] built from a [`RobotDescription`].

use std::path::Path;

use crate::actuation::{Chamber, PressureActuation};
use crate::chain::{Chain, Frame, JointKind};
use crate::description::{
    Ctx, FORMAT_VERSION, MAX_BIAS_PA, MAX_DISKS, MAX_DOF, MAX_FRAMES, RobotDescription, Segment,
    VACUUM_GAUGE_PA,
};
use crate::error::ModelError;
use crate::model::{JointLimits, PassiveElements, RobotModel};
use crate::serde_util::number;
use crate::spatial::{Inertia, Pose};

/// The default robot shipped with softplan: the BYU 3-joint bellows arm of model-spec §4.
pub const DEFAULT_ROBOT_TOML: &str = include_str!("../../../robots/bellows_arm.toml");

/// A hybrid chain of constant-curvature soft joints and rigid links, pressure driven.
#[derive(Clone, Debug)]
pub struct SoftArm {
    description: RobotDescription,
    chain: Chain,
    names: Vec<String>,
    limits: JointLimits,
    passive: PassiveElements,
    actuation: Option<PressureActuation>,
}

impl SoftArm {
    /// The shipped default robot (`robots/bellows_arm.toml`).
    pub fn default_robot() -> Self {
        // The shipped file is tested; failure here would be a build defect.
        match Self::from_toml_str(DEFAULT_ROBOT_TOML, "robots/bellows_arm.toml") {
            Ok(arm) => arm,
            Err(e) => unreachable!("the shipped default robot is invalid: {e}"),
        }
    }

    /// Parse and build from TOML text.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ModelError> {
        let d = RobotDescription::from_toml_str(text, source_name)?;
        Self::from_description(d, source_name)
    }

    /// Read, parse and build from a TOML file.
    pub fn from_path(path: &Path) -> Result<Self, ModelError> {
        let d = RobotDescription::from_path(path)?;
        Self::from_description(d, &path.display().to_string())
    }

    /// The description this model was built from.
    pub fn description(&self) -> &RobotDescription {
        &self.description
    }

    /// Length along the backbone from the base to the tool point \[m\]: spine lengths plus link
    /// offsets plus the tool offset.
    pub fn backbone_length(&self) -> f64 {
        let norm = |t: &[f64; 3]| (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
        let mut l = norm(&self.description.tool.translation);
        for s in &self.description.segments {
            l += match s {
                Segment::SoftJoint(j) => j.length,
                Segment::RigidLink(r) => norm(&r.placement.translation),
            };
        }
        l
    }

    /// Validate a description and build the model; errors name `source_name`, the field and the
    /// value.
    pub fn from_description(d: RobotDescription, source_name: &str) -> Result<Self, ModelError> {
        let ctx = Ctx {
            source: source_name,
        };
        if d.format_version != FORMAT_VERSION {
            return Err(ctx.invalid(
                "format_version",
                d.format_version,
                format!("this build reads format_version = {FORMAT_VERSION}"),
            ));
        }
        ctx.finite_vec("gravity", &d.gravity)?;
        let base = d.base.to_pose(&ctx, "base")?;
        let tool = d.tool.to_pose(&ctx, "tool")?;
        if d.segments.is_empty() {
            return Err(ctx.invalid("segment", "[]", "at least one segment is required"));
        }
        if let crate::actuation::Bias::Fixed { pressure } = d.allocation {
            ctx.finite("allocation.pressure", pressure)?;
            if pressure.abs() > MAX_BIAS_PA {
                return Err(ctx.invalid(
                    "allocation.pressure",
                    pressure,
                    format!("a bias beyond {MAX_BIAS_PA:e} Pa in magnitude is not a chamber pressure (units are Pa)"),
                ));
            }
        }
        let mut segment_names = std::collections::HashSet::new();

        let mut frames: Vec<Frame> = Vec::new();
        let mut pending = Pose::identity();
        let mut nq = 0;
        let mut names = Vec::new();
        let (mut lower, mut upper, mut stiff, mut damp) = (vec![], vec![], vec![], vec![]);
        let mut chambers = Vec::new();
        for (si, seg) in d.segments.iter().enumerate() {
            match seg {
                Segment::SoftJoint(j) => {
                    let f = |k: &str| format!("segment[{si}].{k}");
                    let h = ctx.positive(&f("length"), j.length)?;
                    let m = ctx.positive(&f("mass"), j.mass)?;
                    let r = ctx.positive(&f("radius"), j.radius)?;
                    if j.disks == 0 {
                        return Err(ctx.invalid(f("disks"), j.disks, "must be at least 1"));
                    }
                    if j.disks > MAX_DISKS {
                        return Err(ctx.invalid(
                            f("disks"),
                            j.disks,
                            format!("must be at most {MAX_DISKS} (the size limit)"),
                        ));
                    }
                    if !segment_names.insert(j.name.as_str()) {
                        return Err(ctx.invalid(
                            f("name"),
                            &j.name,
                            "is used by another segment (coordinate and chamber names would be ambiguous)",
                        ));
                    }
                    if nq + 2 > MAX_DOF {
                        return Err(ctx.invalid(
                            "segment",
                            format!("{} segments", d.segments.len()),
                            format!("more than {MAX_DOF} coordinates (the size limit)"),
                        ));
                    }
                    if frames.len() + j.disks as usize + 1 > MAX_FRAMES {
                        return Err(ctx.invalid(
                            f("disks"),
                            j.disks,
                            format!("the arm would have more than {MAX_FRAMES} chain frames (the size limit)"),
                        ));
                    }
                    for a in 0..2 {
                        ctx.non_negative(&format!("{}[{a}]", f("stiffness")), j.stiffness[a])?;
                        ctx.non_negative(&format!("{}[{a}]", f("damping")), j.damping[a])?;
                        ctx.finite(&format!("{}[{a}]", f("lower")), j.lower[a])?;
                        ctx.finite(&format!("{}[{a}]", f("upper")), j.upper[a])?;
                        if j.lower[a] >= j.upper[a] {
                            return Err(ctx.invalid(
                                format!("{}[{a}]", f("lower")),
                                j.lower[a],
                                format!(
                                    "lower limit must be below the upper limit {}",
                                    number(j.upper[a])
                                ),
                            ));
                        }
                        for (name, x) in [("lower", j.lower[a]), ("upper", j.upper[a])] {
                            if x.abs() >= std::f64::consts::PI {
                                return Err(ctx.invalid(
                                    format!("{}[{a}]", f(name)),
                                    x,
                                    "constant-curvature angles must stay below pi in magnitude",
                                ));
                            }
                        }
                    }
                    let coord = nq;
                    nq += 2;
                    names.push(format!("{}.u", j.name));
                    names.push(format!("{}.v", j.name));
                    lower.extend_from_slice(&j.lower);
                    upper.extend_from_slice(&j.upper);
                    stiff.extend_from_slice(&j.stiffness);
                    damp.extend_from_slice(&j.damping);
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
                    for k in 0..=n {
                        let fraction = if k == 0 || k == n {
                            0.5 / n as f64
                        } else {
                            1.0 / n as f64
                        };
                        frames.push(Frame {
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
                    pending = Pose::identity();
                    let mut chamber_names = std::collections::HashSet::new();
                    for (ci, c) in j.chambers.iter().enumerate() {
                        let g = |k: &str| format!("segment[{si}].chamber[{ci}].{k}");
                        if !chamber_names.insert(c.name.as_str()) {
                            return Err(ctx.invalid(
                                g("name"),
                                &c.name,
                                format!(
                                    "is used by another chamber of `{}` (ambiguous CSV columns)",
                                    j.name
                                ),
                            ));
                        }
                        ctx.finite(&g("angle"), c.angle)?;
                        ctx.positive(&g("moment_arm"), c.moment_arm)?;
                        ctx.positive(&g("area"), c.area)?;
                        ctx.positive(&g("tau_p"), c.tau_p)?;
                        ctx.finite(&g("p_min"), c.p_min)?;
                        ctx.finite(&g("p_max"), c.p_max)?;
                        if c.count == 0 {
                            return Err(ctx.invalid(g("count"), 0, "must be at least 1"));
                        }
                        if c.p_min < VACUUM_GAUGE_PA {
                            return Err(ctx.invalid(
                                g("p_min"),
                                c.p_min,
                                format!("is below vacuum ({VACUUM_GAUGE_PA} Pa gauge)"),
                            ));
                        }
                        if c.p_max.abs() > MAX_BIAS_PA {
                            return Err(ctx.invalid(
                                g("p_max"),
                                c.p_max,
                                format!("is beyond {MAX_BIAS_PA:e} Pa (units are Pa)"),
                            ));
                        }
                        if c.p_min >= c.p_max {
                            return Err(ctx.invalid(
                                g("p_min"),
                                c.p_min,
                                format!("must be below p_max = {}", number(c.p_max)),
                            ));
                        }
                        chambers.push(Chamber {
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
                Segment::RigidLink(l) => {
                    let f = |k: &str| format!("segment[{si}].{k}");
                    if !segment_names.insert(l.name.as_str()) {
                        return Err(ctx.invalid(
                            f("name"),
                            &l.name,
                            "is used by another segment (frame names would be ambiguous)",
                        ));
                    }
                    if frames.len() + 1 > MAX_FRAMES {
                        return Err(ctx.invalid(
                            "segment",
                            format!("{} segments", d.segments.len()),
                            format!("the arm would have more than {MAX_FRAMES} chain frames (the size limit)"),
                        ));
                    }
                    let m = ctx.non_negative(&f("mass"), l.mass)?;
                    ctx.finite_vec(&f("com"), &l.com)?;
                    ctx.finite_vec(&f("inertia"), &l.inertia)?;
                    let ic = inertia_matrix(&l.inertia);
                    check_inertia(&ctx, &f("inertia"), &l.inertia, &ic)?;
                    let body = Inertia {
                        mass: m,
                        com: l.com,
                        inertia_com: ic,
                    };
                    // The body sits in the current frame (after any pending placement).
                    if frames.is_empty() || pending != Pose::identity() {
                        frames.push(Frame {
                            name: format!("{}/base", l.name),
                            placement: pending,
                            joint: JointKind::Fixed,
                            body: Inertia::ZERO,
                        });
                    }
                    let last = frames.last_mut().map(|fr| &mut fr.body);
                    if let Some(b) = last {
                        *b = b.combine(&body);
                    }
                    pending = l.placement.to_pose(&ctx, &f("placement"))?;
                }
            }
        }
        if nq == 0 {
            return Err(ctx.invalid(
                "segment",
                "no soft-joint",
                "a soft arm needs at least one soft joint (use URDF for rigid chains)",
            ));
        }
        let tip = pending.compose(&tool);
        let chain = Chain::new(frames, nq, base, tip, d.gravity);
        let actuation = if chambers.is_empty() {
            None
        } else {
            Some(PressureActuation::new(nq, chambers, d.allocation)?)
        };
        Ok(SoftArm {
            chain,
            names,
            limits: JointLimits { lower, upper },
            passive: PassiveElements {
                stiffness: stiff,
                damping: damp,
                rest: vec![0.0; nq],
            },
            actuation,
            description: d,
        })
    }
}

/// `[ixx, iyy, izz, ixy, ixz, iyz]` to a symmetric matrix.
pub(crate) fn inertia_matrix(i: &[f64; 6]) -> [[f64; 3]; 3] {
    [[i[0], i[3], i[4]], [i[3], i[1], i[5]], [i[4], i[5], i[2]]]
}

/// A rotational inertia must be symmetric positive semi-definite (checked by its eigenvalues:
/// leading minors alone pass indefinite matrices whose minors vanish) and satisfy the triangle
/// inequalities of its principal moments (checked on the diagonal).
pub(crate) fn check_inertia(
    ctx: &Ctx<'_>,
    field: &str,
    raw: &[f64; 6],
    m: &[[f64; 3]; 3],
) -> Result<(), ModelError> {
    let eig = nalgebra::Matrix3::from_fn(|r, c| m[r][c]).symmetric_eigenvalues();
    let tol = -1e-12 * (1.0 + eig.amax());
    let all_zero = raw.iter().all(|&x| x == 0.0);
    if !all_zero && eig.min() < tol {
        return Err(ctx.invalid(field, raw, "inertia must be positive semi-definite"));
    }
    let (a, b, c) = (m[0][0], m[1][1], m[2][2]);
    if !all_zero && (a + b < c - 1e-12 || a + c < b - 1e-12 || b + c < a - 1e-12) {
        return Err(ctx.invalid(
            field,
            raw,
            "principal moments violate the triangle inequality",
        ));
    }
    Ok(())
}

impl RobotModel for SoftArm {
    fn name(&self) -> &str {
        &self.description.name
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
    fn passive(&self) -> Option<&PassiveElements> {
        Some(&self.passive)
    }
    fn actuation(&self) -> Option<&PressureActuation> {
        self.actuation.as_ref()
    }
    fn robot_description(&self) -> Option<&RobotDescription> {
        Some(&self.description)
    }
}
