//! What is drawn, fixed for a robot: the *slots* (the world poses sampled at every time step:
//! the base, points along every soft segment's arc finely between its disks, the rigid frames,
//! the tool point) and the parts that hang on them (soft segments with their disks and
//! chambers, rigid links, joints, the tool). Built once from the compiled chain
//! ([`softplan_model::Chain`]) and, for radii, the soft-arm description.

use serde::Serialize;
use softplan_model::{JointKind, RobotModel};
use softplan_model::{RobotDescription, Segment};

/// Where a slot's pose comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum SlotSource {
    /// The chain's base.
    Base,
    /// Chain frame `frame` with its joint moved by the fraction `s` of its motion
    /// ([`softplan_model::algorithms::partial_frame_pose`]).
    Frame { frame: usize, s: f64 },
    /// The tool point.
    Tip,
}

/// One soft segment (a soft joint's run of constant-curvature sub-joints).
#[derive(Clone, Debug, Serialize)]
pub struct SoftPart {
    /// The soft joint's name (`joint0`).
    pub name: String,
    /// Its slots along the arc, bottom plate to top plate.
    pub slots: Vec<usize>,
    /// The slots of its disks (`N` of them, at arc fractions `(k - 1/2)/N`).
    pub disks: Vec<usize>,
    /// Outer radius of the disks \[m\].
    pub radius_m: f64,
    /// Radius drawn for the backbone (the spine) \[m\].
    pub spine_radius_m: f64,
}

/// One chamber, in pressure order.
#[derive(Clone, Debug, Serialize)]
pub struct ChamberPart {
    /// Name (`joint0.+u`).
    pub name: String,
    /// Index of its soft segment in [`Skeleton::soft`].
    pub segment: usize,
    /// Angle around the spine, from the segment frame's +x toward +y \[rad\].
    pub angle_rad: f64,
    /// Distance of its axis from the spine (the moment arm) \[m\].
    pub offset_m: f64,
    /// Radius of the tube drawn for it \[m\] (its bellows' area, `count` of them, capped so that
    /// neighbours do not overlap).
    pub tube_radius_m: f64,
    /// Its pressure range \[kPa\].
    pub range_kpa: [f64; 2],
}

/// A rigid piece between two slots.
#[derive(Clone, Debug, Serialize)]
pub struct LinkPart {
    /// A name for the legend of the page (`link0`).
    pub name: String,
    /// Start slot.
    pub from: usize,
    /// End slot.
    pub to: usize,
    /// Radius drawn \[m\].
    pub radius_m: f64,
}

/// A rigid joint (revolute or prismatic) at a slot.
#[derive(Clone, Debug, Serialize)]
pub struct JointPart {
    /// `revolute` or `prismatic`.
    pub kind: &'static str,
    /// The slot of the joint's frame.
    pub slot: usize,
    /// Its axis in that frame.
    pub axis: [f64; 3],
}

/// The drawn structure of a robot.
#[derive(Clone, Debug, Serialize)]
pub struct Skeleton {
    /// Number of slots (poses per time sample).
    pub slots: usize,
    /// Soft segments.
    pub soft: Vec<SoftPart>,
    /// Chambers, in the robot's pressure order.
    pub chambers: Vec<ChamberPart>,
    /// Rigid links.
    pub links: Vec<LinkPart>,
    /// Rigid joints.
    pub joints: Vec<JointPart>,
    /// The tool: from the last frame's slot to the tip slot.
    pub tool: [usize; 2],
    /// Radius drawn for rigid links and the tool \[m\].
    pub link_radius_m: f64,
    #[serde(skip)]
    pub(crate) sources: Vec<SlotSource>,
}

/// A run of constant-curvature frames of one soft joint: `(first frame, last frame, coord)`.
fn soft_runs(model: &dyn RobotModel) -> Vec<(usize, usize, usize)> {
    let mut runs: Vec<(usize, usize, usize)> = Vec::new();
    for (i, fr) in model.chain().frames().iter().enumerate() {
        if let JointKind::ConstantCurvature { coord, .. } = fr.joint {
            match runs.last_mut() {
                Some((_, last, c)) if *c == coord && *last + 1 == i => *last = i,
                _ => runs.push((i, i, coord)),
            }
        }
    }
    runs
}

/// Radii of the soft joints from the description, in chain order (none without one).
fn described_radii(description: Option<&RobotDescription>) -> Vec<(String, f64)> {
    description
        .map(|d| {
            d.segments
                .iter()
                .filter_map(|s| match s {
                    Segment::SoftJoint(j) => Some((j.name.clone(), j.radius)),
                    Segment::RigidLink(_) => None,
                })
                .collect()
        })
        .unwrap_or_default()
}

/// Names of the rigid links of the description, in order (none without one).
fn described_links(description: Option<&RobotDescription>) -> Vec<String> {
    description
        .map(|d| {
            d.segments
                .iter()
                .filter_map(|s| match s {
                    Segment::RigidLink(l) => Some(l.name.clone()),
                    Segment::SoftJoint(_) => None,
                })
                .collect()
        })
        .unwrap_or_default()
}

/// The chambers in pressure order, each on its soft segment (`soft` holds `(coord, part)`).
fn chamber_parts(
    chambers: &[softplan_model::Chamber],
    soft: &[(usize, SoftPart)],
) -> Vec<ChamberPart> {
    chambers
        .iter()
        .map(|c| {
            let segment = soft
                .iter()
                .position(|(coord, _)| *coord == c.coord)
                .unwrap_or(0);
            let n = chambers
                .iter()
                .filter(|o| o.coord == c.coord)
                .count()
                .max(2) as f64;
            let radius = soft.get(segment).map_or(c.moment_arm, |s| s.1.radius_m);
            let area = f64::from(c.count) * c.area;
            let tube = (area / std::f64::consts::PI)
                .sqrt()
                .min(0.9 * c.moment_arm * (std::f64::consts::PI / n).sin())
                .min((radius - c.moment_arm).max(0.3 * c.moment_arm));
            ChamberPart {
                name: c.name.clone(),
                segment,
                angle_rad: c.angle,
                offset_m: c.moment_arm,
                tube_radius_m: tube,
                range_kpa: [c.p_min / 1e3, c.p_max / 1e3],
            }
        })
        .collect()
}

/// The slots along a soft run (frames `first..=last`) after its bottom slot `bottom`: each
/// sub-joint in pieces proportional to its fraction; returns the run's slots and its disks'.
fn arc_slots(
    frames: &[softplan_model::Frame],
    first: usize,
    last: usize,
    bottom: usize,
    pieces_per_disk: u32,
    sources: &mut Vec<SlotSource>,
) -> (Vec<usize>, Vec<usize>) {
    let disks_n = last - first;
    let mut slots = vec![bottom];
    let mut disk_slots = Vec::new();
    for f in first..=last {
        let fraction = frames[f].joint.fraction();
        let pieces =
            ((fraction * disks_n as f64 * f64::from(pieces_per_disk)).round() as usize).max(1);
        for j in 1..=pieces {
            slots.push(sources.len());
            sources.push(SlotSource::Frame {
                frame: f,
                s: j as f64 / pieces as f64,
            });
        }
        if f < last {
            disk_slots.push(sources.len() - 1);
        }
    }
    (slots, disk_slots)
}

/// A soft run's name (its first frame's, up to `/`) and drawn radius: the description's,
/// else 1.25 times its largest chamber moment arm, else a tenth of its length \[m\].
fn segment_radius(
    frames: &[softplan_model::Frame],
    first: usize,
    coord: usize,
    radii: &[(String, f64)],
    chambers: &[softplan_model::Chamber],
) -> (String, f64) {
    let name = frames[first]
        .name
        .split('/')
        .next()
        .unwrap_or("segment")
        .to_string();
    let arm = chambers
        .iter()
        .filter(|c| c.coord == coord)
        .map(|c| c.moment_arm)
        .reduce(f64::max);
    let length = match frames[first].joint {
        JointKind::ConstantCurvature { length, .. } => length,
        _ => 0.0,
    };
    let radius = radii
        .iter()
        .find(|(n, _)| *n == name)
        .map(|r| r.1)
        .or_else(|| arm.map(|a| 1.25 * a))
        .unwrap_or(0.1 * length);
    (name, radius)
}

impl Skeleton {
    /// The structure of `model`, with each full sub-joint of a soft segment (the arc between
    /// two disks) sampled in `pieces_per_disk` pieces (the half sub-joints at the plates in
    /// half as many, at least one). The soft segments' radii and the rigid links' names come
    /// from `description` when the model was built from one (a robot file), else a radius from
    /// the chambers' moment arms and `link<i>`.
    pub fn new(
        model: &dyn RobotModel,
        description: Option<&RobotDescription>,
        pieces_per_disk: u32,
    ) -> Skeleton {
        let chain = model.chain();
        let frames = chain.frames();
        let runs = soft_runs(model);
        let radii = described_radii(description);
        let link_names = described_links(description);
        let chambers = model
            .actuation()
            .map(|a| a.chambers().to_vec())
            .unwrap_or_default();
        let mut sources = vec![SlotSource::Base];
        let mut soft = Vec::new();
        let mut links = Vec::new();
        let mut joints = Vec::new();
        // The slot the next rigid piece starts from.
        let mut anchor = 0usize;
        let mut frame = 0usize;
        let mut run_index = 0usize;
        let add_link = |links: &mut Vec<LinkPart>, from: usize, to: usize| {
            let name = link_names
                .get(links.len())
                .cloned()
                .unwrap_or_else(|| format!("link{}", links.len()));
            links.push(LinkPart {
                name,
                from,
                to,
                radius_m: 0.0,
            });
        };
        while frame < frames.len() {
            if let Some(&(first, last, coord)) = runs.get(run_index).filter(|r| r.0 == frame) {
                let bottom = sources.len();
                sources.push(SlotSource::Frame {
                    frame: first,
                    s: 0.0,
                });
                if frames[first].placement.p != [0.0; 3] {
                    add_link(&mut links, anchor, bottom);
                }
                let (slots, disk_slots) =
                    arc_slots(frames, first, last, bottom, pieces_per_disk, &mut sources);
                let (name, radius) = segment_radius(frames, first, coord, &radii, &chambers);
                anchor = *slots.last().unwrap_or(&bottom);
                soft.push((
                    coord,
                    SoftPart {
                        name,
                        slots,
                        disks: disk_slots,
                        radius_m: radius,
                        spine_radius_m: 0.08 * radius,
                    },
                ));
                frame = last + 1;
                run_index += 1;
                continue;
            }
            let slot = sources.len();
            sources.push(SlotSource::Frame { frame, s: 1.0 });
            let fr = &frames[frame];
            // A rigid frame: a link from the anchor when the placement moves the origin.
            if fr.placement.p != [0.0; 3] {
                add_link(&mut links, anchor, slot);
            }
            match fr.joint {
                JointKind::Revolute { axis, .. } => joints.push(JointPart {
                    kind: "revolute",
                    slot,
                    axis,
                }),
                JointKind::Prismatic { axis, .. } => joints.push(JointPart {
                    kind: "prismatic",
                    slot,
                    axis,
                }),
                _ => {}
            }
            anchor = slot;
            frame += 1;
        }
        let tip = sources.len();
        sources.push(SlotSource::Tip);
        let mean_soft = if soft.is_empty() {
            None
        } else {
            Some(soft.iter().map(|(_, s)| s.radius_m).sum::<f64>() / soft.len() as f64)
        };
        let link_radius = mean_soft.map_or(0.02, |r| 0.25 * r);
        for l in &mut links {
            l.radius_m = link_radius;
        }
        let chamber_parts = chamber_parts(&chambers, &soft);
        Skeleton {
            slots: sources.len(),
            soft: soft.into_iter().map(|(_, s)| s).collect(),
            chambers: chamber_parts,
            links,
            joints,
            tool: [anchor, tip],
            link_radius_m: link_radius,
            sources,
        }
    }

    /// The tip's slot.
    pub fn tip_slot(&self) -> usize {
        self.tool[1]
    }
}

/// A slot's world pose at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlotPose {
    /// Origin \[m\].
    pub p: [f64; 3],
    /// Rotation (columns: the slot frame's axes in the world).
    pub r: [[f64; 3]; 3],
}

impl SlotPose {
    /// A point given in the slot's frame, in the world \[m\].
    pub fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        std::array::from_fn(|i| {
            self.p[i] + self.r[i][0] * x[0] + self.r[i][1] * x[1] + self.r[i][2] * x[2]
        })
    }
    /// The rotation as a unit quaternion `[x, y, z, w]` with `w >= 0`.
    pub fn quaternion(&self) -> [f64; 4] {
        let m = nalgebra::Matrix3::from_fn(|i, j| self.r[i][j]);
        let q = nalgebra::UnitQuaternion::from_matrix(&m);
        let c = q.coords;
        let s = if c[3] < 0.0 { -1.0 } else { 1.0 };
        [s * c[0], s * c[1], s * c[2], s * c[3]]
    }
}

impl Skeleton {
    /// Every slot's world pose at `q` into `out` (cleared first): one forward-kinematics pass,
    /// then the poses inside the joints' motion from the model
    /// (`algorithms::partial_frame_pose`).
    pub fn poses(
        &self,
        model: &dyn RobotModel,
        data: &mut softplan_model::Data,
        q: &[f64],
        out: &mut Vec<SlotPose>,
    ) -> Result<(), softplan_model::ModelError> {
        use softplan_model::algorithms::{forward_kinematics, partial_frame_pose};
        let tip = forward_kinematics(model, data, q)?;
        let to = |r: nalgebra::Matrix3<f64>, p: nalgebra::Vector3<f64>| SlotPose {
            p: [p[0], p[1], p[2]],
            r: std::array::from_fn(|i| std::array::from_fn(|j| r[(i, j)])),
        };
        out.clear();
        for src in &self.sources {
            out.push(match *src {
                SlotSource::Base => {
                    let b = model.chain().base();
                    SlotPose { p: b.p, r: b.r }
                }
                SlotSource::Frame { frame, s } => {
                    let (r, p) = partial_frame_pose(model, data, q, frame, s)?;
                    to(r, p)
                }
                SlotSource::Tip => to(tip.rotation, tip.position),
            });
        }
        Ok(())
    }
}
