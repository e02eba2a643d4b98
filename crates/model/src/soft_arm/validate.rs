//! The checks of a soft-arm description (the "validate" half of [`super::SoftArm::from_description`]):
//! every field in the order the errors are reported, each error naming the source, the dotted
//! field and the value. What passes compiles without further checks ([`super::compile`]).

use std::collections::HashSet;

use super::description::{
    ChamberDesc, FORMAT_VERSION, Placement, RigidLink, RobotDescription, Segment, SoftJoint,
};
use crate::actuation::Bias;
use crate::error::ModelError;
use crate::limits::{
    MAX_BIAS_PA, MAX_DISKS, MAX_DOF, MAX_FRAMES, MAX_MAGNITUDE, MIN_POSITIVE, VACUUM_GAUGE_PA,
};
use crate::serde_util::{ErrorValue, number};
use crate::spatial::{Pose, axis_angle, rpy};

/// Where a description came from (a path or `<string>`), for the errors of its checks.
pub(crate) struct Ctx<'a> {
    /// The source name every error names.
    pub(crate) source: &'a str,
}

impl Ctx<'_> {
    /// [`ModelError::InvalidParameter`] for `field` = `value`.
    pub(crate) fn invalid(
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
    /// `x` finite and within [`MAX_MAGNITUDE`].
    pub(crate) fn finite(&self, field: &str, x: f64) -> Result<f64, ModelError> {
        if !x.is_finite() {
            Err(self.invalid(field, x, "must be a finite number"))
        } else if x.abs() > MAX_MAGNITUDE {
            Err(self.invalid(
                field,
                x,
                format!("is beyond {MAX_MAGNITUDE:e} in magnitude (the size limit; units are SI)"),
            ))
        } else {
            Ok(x)
        }
    }
    /// `x` finite and at least [`MIN_POSITIVE`].
    pub(crate) fn positive(&self, field: &str, x: f64) -> Result<f64, ModelError> {
        self.finite(field, x)?;
        if x <= 0.0 {
            Err(self.invalid(field, x, "must be positive"))
        } else if x < MIN_POSITIVE {
            Err(self.invalid(
                field,
                x,
                format!("is below {MIN_POSITIVE:e} (the size limit; units are SI)"),
            ))
        } else {
            Ok(x)
        }
    }
    /// `x` finite and not negative.
    pub(crate) fn non_negative(&self, field: &str, x: f64) -> Result<f64, ModelError> {
        self.finite(field, x)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(field, x, "must not be negative"))
        }
    }
    /// Every entry finite (errors name `field[i]`).
    pub(crate) fn finite_vec(&self, field: &str, v: &[f64]) -> Result<(), ModelError> {
        for (i, &x) in v.iter().enumerate() {
            self.finite(&format!("{field}[{i}]"), x)?;
        }
        Ok(())
    }
}

impl Placement {
    /// Validate and convert to a pose.
    pub(crate) fn to_pose(&self, ctx: &Ctx<'_>, field: &str) -> Result<Pose<f64>, ModelError> {
        ctx.finite_vec(&format!("{field}.translation"), &self.translation)?;
        let r = match (self.axis, self.angle, self.rpy) {
            (None, None, None) => axis_angle(&[0.0, 0.0, 1.0], 0.0),
            (Some(axis), Some(angle), None) => {
                ctx.finite_vec(&format!("{field}.axis"), &axis)?;
                ctx.finite(&format!("{field}.angle"), angle)?;
                let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
                if n < 1e-12 {
                    return Err(ctx.invalid(
                        format!("{field}.axis"),
                        format!("{axis:?}"),
                        "rotation axis must be non-zero",
                    ));
                }
                axis_angle(&axis, angle)
            }
            (None, None, Some(r)) => {
                ctx.finite_vec(&format!("{field}.rpy"), &r)?;
                rpy(r[0], r[1], r[2])
            }
            (Some(_), None, _) | (None, Some(_), _) => {
                return Err(ctx.invalid(
                    format!("{field}.axis/angle"),
                    "one of them",
                    "`axis` and `angle` must be given together",
                ));
            }
            (_, _, Some(_)) => {
                return Err(ctx.invalid(
                    format!("{field}.rpy"),
                    "both forms",
                    "give either `axis` + `angle` or `rpy`, not both",
                ));
            }
        };
        Ok(Pose {
            r,
            p: self.translation,
        })
    }
}

/// The placements of a valid description as poses: what [`validate`] checked and
/// [`super::compile`] builds from.
pub(super) struct Poses {
    /// Pose of the first segment's frame in the world.
    pub(super) base: Pose<f64>,
    /// Tool point in the last segment's distal frame.
    pub(super) tool: Pose<f64>,
    /// Per segment: a rigid link's placement of the next frame (identity for soft joints).
    pub(super) placements: Vec<Pose<f64>>,
}

/// The chain sizes so far while the segments are checked in order (the size limits are
/// checked against them as the arm grows, as the compiled chain would grow).
struct Sizes {
    nq: usize,
    frames: usize,
    /// Whether the placement waiting for the next segment is the identity.
    pending_identity: bool,
}

/// Check a description; the poses of its placements when it is valid. The first error found is
/// returned, in this order: the header (format version, gravity, base, tool, segments, allocation
/// bias), then each segment in turn, then the arm as a whole (at least one soft joint).
pub(super) fn validate(d: &RobotDescription, ctx: &Ctx<'_>) -> Result<Poses, ModelError> {
    let (base, tool) = header(d, ctx)?;
    let mut sizes = Sizes {
        nq: 0,
        frames: 0,
        pending_identity: true,
    };
    let mut segment_names = HashSet::new();
    let mut placements = Vec::with_capacity(d.segments.len());
    for (si, seg) in d.segments.iter().enumerate() {
        let placement = match seg {
            Segment::SoftJoint(j) => {
                soft_joint(ctx, si, j, d.segments.len(), &mut segment_names, &mut sizes)?;
                Pose::identity()
            }
            Segment::RigidLink(l) => {
                rigid_link(ctx, si, l, d.segments.len(), &mut segment_names, &mut sizes)?
            }
        };
        placements.push(placement);
    }
    if sizes.nq == 0 {
        return Err(ctx.invalid(
            "segment",
            "no soft-joint",
            "a soft arm needs at least one soft joint (use URDF for rigid chains)",
        ));
    }
    Ok(Poses {
        base,
        tool,
        placements,
    })
}

/// The description's header: format version, gravity, base and tool placements, at least one
/// segment, a fixed allocation bias in range. Returns the base and tool poses.
fn header(d: &RobotDescription, ctx: &Ctx<'_>) -> Result<(Pose<f64>, Pose<f64>), ModelError> {
    if d.format_version != FORMAT_VERSION {
        return Err(ctx.invalid(
            "format_version",
            d.format_version,
            format!("this build reads format_version = {FORMAT_VERSION}"),
        ));
    }
    ctx.finite_vec("gravity", &d.gravity)?;
    let base = d.base.to_pose(ctx, "base")?;
    let tool = d.tool.to_pose(ctx, "tool")?;
    if d.segments.is_empty() {
        return Err(ctx.invalid("segment", "[]", "at least one segment is required"));
    }
    if let Bias::Fixed { pressure } = d.allocation {
        ctx.finite("allocation.pressure", pressure)?;
        if pressure.abs() > MAX_BIAS_PA {
            return Err(ctx.invalid(
                "allocation.pressure",
                pressure,
                format!("a bias beyond {MAX_BIAS_PA:e} Pa in magnitude is not a chamber pressure (units are Pa)"),
            ));
        }
    }
    Ok((base, tool))
}

/// Segment `si`, a soft joint: its geometry, size limits, name, passive elements and limits per
/// axis, then its chambers.
fn soft_joint<'d>(
    ctx: &Ctx<'_>,
    si: usize,
    j: &'d SoftJoint,
    segments: usize,
    segment_names: &mut HashSet<&'d str>,
    sizes: &mut Sizes,
) -> Result<(), ModelError> {
    let f = |k: &str| format!("segment[{si}].{k}");
    ctx.positive(&f("length"), j.length)?;
    ctx.positive(&f("mass"), j.mass)?;
    ctx.positive(&f("radius"), j.radius)?;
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
    if sizes.nq + 2 > MAX_DOF {
        return Err(ctx.invalid(
            "segment",
            format!("{segments} segments"),
            format!("more than {MAX_DOF} coordinates (the size limit)"),
        ));
    }
    if sizes.frames + j.disks as usize + 1 > MAX_FRAMES {
        return Err(ctx.invalid(
            f("disks"),
            j.disks,
            format!("the arm would have more than {MAX_FRAMES} chain frames (the size limit)"),
        ));
    }
    for a in 0..2 {
        axis_limits(ctx, si, j, a)?;
    }
    sizes.nq += 2;
    sizes.frames += j.disks as usize + 1;
    sizes.pending_identity = true;
    let mut chamber_names = HashSet::new();
    for (ci, c) in j.chambers.iter().enumerate() {
        chamber(ctx, si, ci, c, &j.name, &mut chamber_names)?;
    }
    Ok(())
}

/// Axis `a` of soft joint `si`: stiffness and damping not negative, finite limits below pi in
/// magnitude with `lower < upper`.
fn axis_limits(ctx: &Ctx<'_>, si: usize, j: &SoftJoint, a: usize) -> Result<(), ModelError> {
    let f = |k: &str| format!("segment[{si}].{k}");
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
    Ok(())
}

/// Chamber `ci` of soft joint `si` (named `joint`): a unique name, its geometry and time constant
/// positive, a pressure range above vacuum and below [`MAX_BIAS_PA`].
fn chamber<'d>(
    ctx: &Ctx<'_>,
    si: usize,
    ci: usize,
    c: &'d ChamberDesc,
    joint: &str,
    chamber_names: &mut HashSet<&'d str>,
) -> Result<(), ModelError> {
    let g = |k: &str| format!("segment[{si}].chamber[{ci}].{k}");
    if !chamber_names.insert(c.name.as_str()) {
        return Err(ctx.invalid(
            g("name"),
            &c.name,
            format!("is used by another chamber of `{joint}` (ambiguous CSV columns)"),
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
    Ok(())
}

/// Segment `si`, a rigid link: a unique name, the frame limit, its mass, centre of mass and
/// inertia, then its placement of the next frame (returned as a pose).
fn rigid_link<'d>(
    ctx: &Ctx<'_>,
    si: usize,
    l: &'d RigidLink,
    segments: usize,
    segment_names: &mut HashSet<&'d str>,
    sizes: &mut Sizes,
) -> Result<Pose<f64>, ModelError> {
    let f = |k: &str| format!("segment[{si}].{k}");
    if !segment_names.insert(l.name.as_str()) {
        return Err(ctx.invalid(
            f("name"),
            &l.name,
            "is used by another segment (frame names would be ambiguous)",
        ));
    }
    if sizes.frames + 1 > MAX_FRAMES {
        return Err(ctx.invalid(
            "segment",
            format!("{segments} segments"),
            format!("the arm would have more than {MAX_FRAMES} chain frames (the size limit)"),
        ));
    }
    ctx.non_negative(&f("mass"), l.mass)?;
    ctx.finite_vec(&f("com"), &l.com)?;
    ctx.finite_vec(&f("inertia"), &l.inertia)?;
    check_inertia(ctx, &f("inertia"), &l.inertia, &inertia_matrix(&l.inertia))?;
    // The body sits in the current frame: a fixed frame is added first when there is none yet
    // or a placement is pending.
    if sizes.frames == 0 || !sizes.pending_identity {
        sizes.frames += 1;
    }
    let placement = l.placement.to_pose(ctx, &f("placement"))?;
    sizes.pending_identity = placement == Pose::identity();
    Ok(placement)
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
