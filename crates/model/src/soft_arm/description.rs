//! The versioned TOML robot-description format of soft arms ([`RobotDescription`]: its units, frames
//! and format are in its docs).

use serde::{Deserialize, Serialize};

use crate::actuation::Bias;
use crate::error::ModelError;

/// The only format version this build reads.
pub const FORMAT_VERSION: u32 = 1;

fn default_gravity() -> [f64; 3] {
    [0.0, 0.0, -9.81]
}
fn default_bias() -> Bias {
    Bias::MidRange
}
fn default_count() -> u32 {
    1
}

/// A robot description file: the versioned TOML format for hybrid chains of constant-curvature
/// soft joints and rigid links.
///
/// # Units and frames
/// SI throughout: lengths in m, masses in kg, angles in rad, inertias in kg m^2, stiffness in
/// N m/rad, damping in N m s/rad, **pressures in Pa (gauge)**, areas in m^2, times in s. The world
/// frame has z up; `gravity` is a vector in it. Each segment's frame is the previous segment's
/// distal frame (for a soft joint, its top plate; for a rigid link, the end of its placement).
///
/// # Format (`format_version = 1`)
/// ```toml
/// format_version = 1
/// name = "my_arm"
/// gravity = [0.0, 0.0, -9.81]          # optional, world frame
/// [base]                                # optional: pose of the first segment's frame in the world
/// translation = [0.0, 0.0, 0.0]
/// [tool]                                # optional: tool point in the last frame
/// translation = [0.0, 0.0, 0.01]
/// [allocation]                          # optional: common-mode rule of the pressure allocation
/// mode = "mid-range"                    # or: mode = "fixed", pressure = 100000.0
///
/// [[segment]]
/// kind = "soft-joint"
/// name = "joint0"
/// length = 0.2                          # spine length h
/// mass = 2.653
/// radius = 0.125
/// disks = 5                             # N, midpoint rule
/// stiffness = [136.0, 136.0]            # per axis (u, v)
/// damping = [7.5, 7.5]
/// lower = [-0.87, -0.87]                # angle limits per axis
/// upper = [0.87, 0.87]
/// [[segment.chamber]]
/// name = "+u"
/// angle = 1.5707963267948966            # around the spine, from +x toward +y
/// moment_arm = 0.10
/// area = 1.9635e-3                      # one bellows
/// count = 2                             # bellows acting together (pairing)
/// p_min = 0.0
/// p_max = 310000.0
/// tau_p = 0.2                           # first-order pressure time constant
///
/// [[segment]]
/// kind = "rigid-link"
/// name = "link0"
/// mass = 3.881
/// com = [0.0, 0.0, 0.115]
/// inertia = [0.108, 0.108, 0.023, 0.0, 0.0, 0.0]   # ixx iyy izz ixy ixz iyz about the CoM
/// [segment.placement]                   # the next segment's frame in this one
/// translation = [-0.0197, 0.0197, 0.2783]
/// axis = [0.7071067811865476, 0.7071067811865476, 0.0]
/// angle = -0.7853981633974483           # or: rpy = [roll, pitch, yaw]
/// ```
/// Unknown keys are rejected; missing required keys are errors naming the key.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDescription {
    /// Must be [`FORMAT_VERSION`].
    pub format_version: u32,
    /// Robot name.
    pub name: String,
    /// Gravity in the world frame \[m/s^2\].
    #[serde(
        default = "default_gravity",
        deserialize_with = "crate::serde_util::array"
    )]
    pub gravity: [f64; 3],
    /// Pose of the first segment's frame in the world.
    #[serde(default)]
    pub base: Placement,
    /// Tool point (tip frame) in the last segment's distal frame.
    #[serde(default)]
    pub tool: Placement,
    /// Common-mode rule of the torque-to-pressure allocation.
    #[serde(default = "default_bias")]
    pub allocation: Bias,
    /// The segments, from the base outward.
    #[serde(rename = "segment", deserialize_with = "segments")]
    pub segments: Vec<Segment>,
}

/// One segment of the chain.
///
/// Read through a flat table (`RawSegment`) rather than serde's internally tagged enum, which
/// buffers the table and loses the position of a bad value: an error inside a segment then
/// names its key (`segment[0].disks`), not the `[[segment]]` header.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", try_from = "RawSegment")]
pub enum Segment {
    /// A constant-curvature soft joint with two angles `(u, v)`.
    SoftJoint(SoftJoint),
    /// A rigid body fixed to the previous frame, and the placement of the next frame.
    RigidLink(RigidLink),
}

/// `[[segment]]` tables: each read flat, then sorted out by kind; an error of that step names the
/// segment's index (the TOML parser places it at the first `[[segment]]` header).
fn segments<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Segment>, D::Error> {
    let raw = Vec::<RawSegment>::deserialize(d)?;
    raw.into_iter()
        .enumerate()
        .map(|(i, r)| {
            Segment::try_from(r)
                .map_err(|m| serde::de::Error::custom(format!("`segment[{i}]`: {m}")))
        })
        .collect()
}

/// The kind of a segment (`kind = "soft-joint"` or `"rigid-link"`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum SegmentKind {
    SoftJoint,
    RigidLink,
}

/// A `[[segment]]` table as written: every key of either kind, sorted out by [`Segment`]'s
/// `TryFrom`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSegment {
    kind: SegmentKind,
    name: String,
    length: Option<f64>,
    mass: Option<f64>,
    radius: Option<f64>,
    disks: Option<u32>,
    #[serde(default, deserialize_with = "crate::serde_util::option_array")]
    stiffness: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "crate::serde_util::option_array")]
    damping: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "crate::serde_util::option_array")]
    lower: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "crate::serde_util::option_array")]
    upper: Option<[f64; 2]>,
    chamber: Option<Vec<ChamberDesc>>,
    #[serde(default, deserialize_with = "crate::serde_util::option_array")]
    com: Option<[f64; 3]>,
    #[serde(default, deserialize_with = "crate::serde_util::option_array")]
    inertia: Option<[f64; 6]>,
    placement: Option<Placement>,
}

impl TryFrom<RawSegment> for Segment {
    type Error = String;

    fn try_from(r: RawSegment) -> Result<Self, String> {
        fn need<T>(x: Option<T>, key: &str, kind: &str, name: &str) -> Result<T, String> {
            x.ok_or_else(|| format!("missing field `{key}` (segment `{name}` of kind `{kind}`)"))
        }
        let refuse = |present: &[(&str, bool)], kind: &str, expected: &str| match present
            .iter()
            .find(|(_, p)| *p)
        {
            Some((key, _)) => Err(format!(
                "unknown field `{key}` in segment `{}` of kind `{kind}`, expected one of {expected}",
                r.name
            )),
            None => Ok(()),
        };
        match r.kind {
            SegmentKind::SoftJoint => {
                let k = "soft-joint";
                refuse(
                    &[
                        ("com", r.com.is_some()),
                        ("inertia", r.inertia.is_some()),
                        ("placement", r.placement.is_some()),
                    ],
                    k,
                    "`kind`, `name`, `length`, `mass`, `radius`, `disks`, `stiffness`, \
                     `damping`, `lower`, `upper`, `chamber`",
                )?;
                Ok(Segment::SoftJoint(SoftJoint {
                    length: need(r.length, "length", k, &r.name)?,
                    mass: need(r.mass, "mass", k, &r.name)?,
                    radius: need(r.radius, "radius", k, &r.name)?,
                    disks: need(r.disks, "disks", k, &r.name)?,
                    stiffness: need(r.stiffness, "stiffness", k, &r.name)?,
                    damping: need(r.damping, "damping", k, &r.name)?,
                    lower: need(r.lower, "lower", k, &r.name)?,
                    upper: need(r.upper, "upper", k, &r.name)?,
                    chambers: r.chamber.unwrap_or_default(),
                    name: r.name,
                }))
            }
            SegmentKind::RigidLink => {
                let k = "rigid-link";
                refuse(
                    &[
                        ("length", r.length.is_some()),
                        ("radius", r.radius.is_some()),
                        ("disks", r.disks.is_some()),
                        ("stiffness", r.stiffness.is_some()),
                        ("damping", r.damping.is_some()),
                        ("lower", r.lower.is_some()),
                        ("upper", r.upper.is_some()),
                        ("chamber", r.chamber.is_some()),
                    ],
                    k,
                    "`kind`, `name`, `mass`, `com`, `inertia`, `placement`",
                )?;
                Ok(Segment::RigidLink(RigidLink {
                    mass: need(r.mass, "mass", k, &r.name)?,
                    com: need(r.com, "com", k, &r.name)?,
                    inertia: need(r.inertia, "inertia", k, &r.name)?,
                    placement: r.placement.unwrap_or_default(),
                    name: r.name,
                }))
            }
        }
    }
}

/// A constant-curvature soft joint (model-spec §1-§3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoftJoint {
    /// Name (coordinates are `name.u`, `name.v`).
    pub name: String,
    /// Spine length `h` \[m\].
    pub length: f64,
    /// Mass of the soft segment \[kg\].
    pub mass: f64,
    /// Radius of the disks \[m\].
    pub radius: f64,
    /// Number of disks `N` (midpoint rule).
    pub disks: u32,
    /// Stiffness per axis `(u, v)` \[N m/rad\].
    #[serde(deserialize_with = "crate::serde_util::array")]
    pub stiffness: [f64; 2],
    /// Damping per axis `(u, v)` \[N m s/rad\].
    #[serde(deserialize_with = "crate::serde_util::array")]
    pub damping: [f64; 2],
    /// Lower angle limits `(u, v)` \[rad\].
    #[serde(deserialize_with = "crate::serde_util::array")]
    pub lower: [f64; 2],
    /// Upper angle limits `(u, v)` \[rad\].
    #[serde(deserialize_with = "crate::serde_util::array")]
    pub upper: [f64; 2],
    /// The pressure chambers.
    #[serde(rename = "chamber", default)]
    pub chambers: Vec<ChamberDesc>,
}

/// A chamber of a soft joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChamberDesc {
    /// Name, e.g. `+u`.
    pub name: String,
    /// Angle around the spine, from +x toward +y \[rad\].
    pub angle: f64,
    /// Distance from the spine \[m\].
    pub moment_arm: f64,
    /// Effective area of one bellows \[m^2\].
    pub area: f64,
    /// Bellows acting together.
    #[serde(default = "default_count")]
    pub count: u32,
    /// Lowest pressure \[Pa\].
    pub p_min: f64,
    /// Highest pressure \[Pa\].
    pub p_max: f64,
    /// Pressure time constant \[s\].
    pub tau_p: f64,
}

/// A rigid link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidLink {
    /// Name.
    pub name: String,
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the segment's frame \[m\].
    #[serde(deserialize_with = "crate::serde_util::array")]
    pub com: [f64; 3],
    /// Inertia about the centre of mass `[ixx, iyy, izz, ixy, ixz, iyz]` \[kg m^2\].
    #[serde(deserialize_with = "crate::serde_util::array")]
    pub inertia: [f64; 6],
    /// Pose of the next segment's frame in this one.
    #[serde(default)]
    pub placement: Placement,
}

/// A rigid placement: a translation and an optional rotation (axis-angle or roll-pitch-yaw).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    /// Translation \[m\].
    #[serde(default, deserialize_with = "crate::serde_util::array")]
    pub translation: [f64; 3],
    /// Rotation axis (any non-zero length; normalized), with `angle`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::serde_util::option_array"
    )]
    pub axis: Option<[f64; 3]>,
    /// Rotation angle about `axis` \[rad\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<f64>,
    /// Roll, pitch, yaw \[rad\], `R = Rz(yaw) Ry(pitch) Rx(roll)`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::serde_util::option_array"
    )]
    pub rpy: Option<[f64; 3]>,
}

impl RobotDescription {
    /// Parse from TOML text; `source_name` (a path or `<string>`) is used in errors.
    pub fn from_toml_str(text: &str, source_name: &str) -> Result<Self, ModelError> {
        toml::from_str(text).map_err(|e| ModelError::Parse {
            source_name: source_name.to_string(),
            message: crate::serde_util::toml_error_message(text, &e),
        })
    }
    /// Read and parse a TOML file.
    pub fn from_path(path: &std::path::Path) -> Result<Self, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }
    /// Serialize to TOML text (round-trips through [`Self::from_toml_str`]).
    pub fn to_toml_string(&self) -> Result<String, ModelError> {
        toml::to_string(self).map_err(|e| ModelError::Parse {
            source_name: self.name.clone(),
            message: format!("cannot serialize: {e}"),
        })
    }
}
