//! [`RobotInfo`]: the facts of a robot model as one serde view (name, sizes, coordinates with
//! their limits, bodies and masses, backbone length, passive elements, chambers with their
//! pressure ranges, the actuation matrices, the unactuated torque directions). The one view that
//! `softplan model info --json` prints and Python's `Robot.info()` returns, with one set of keys
//! and the unit in the key where it could be ambiguous.

use serde::Serialize;

use crate::algorithms::forward_kinematics;
use crate::chain::JointKind;
use crate::error::ModelError;
use crate::model::RobotModel;

/// One coordinate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CoordinateInfo {
    /// Its name (e.g. `joint0.u`).
    pub name: String,
    /// Lower position limit \[rad, or m for a prismatic joint\] (`-inf` when unlimited).
    pub lower: f64,
    /// Upper position limit \[rad or m\] (`+inf` when unlimited).
    pub upper: f64,
}

/// One chain frame that carries mass.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodyInfo {
    /// The frame's name (`joint0/disk1`, a URDF link name).
    pub name: String,
    /// Its (lumped) mass \[kg\].
    pub mass_kg: f64,
}

/// The passive spring and damper per coordinate, `tau = K (q - q_rest) + D qd`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PassiveInfo {
    /// Stiffness `K` per coordinate \[N m/rad\].
    pub stiffness: Vec<f64>,
    /// Damping `D` per coordinate \[N m s/rad\].
    pub damping: Vec<f64>,
    /// Rest configuration `q_rest` \[rad\].
    pub rest: Vec<f64>,
}

/// One pressure chamber.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChamberInfo {
    /// Its name (`joint0.+u`).
    pub name: String,
    /// The soft joint's `u` coordinate (`v` is the next).
    pub coord: usize,
    /// Angle around the spine, from +x toward +y \[rad\].
    pub angle_rad: f64,
    /// Distance of its axis from the spine \[m\].
    pub moment_arm_m: f64,
    /// Effective area of one bellows \[m^2\].
    pub area_m2: f64,
    /// Bellows acting together.
    pub count: u32,
    /// Lowest commandable gauge pressure \[Pa\].
    pub p_min_pa: f64,
    /// Highest commandable gauge pressure \[Pa\].
    pub p_max_pa: f64,
    /// Pressure time constant \[s\].
    pub tau_p_s: f64,
    /// Torque per kPa on the joint's `(u, v)` \[N m/kPa\].
    pub torque_per_kpa_nm: [f64; 2],
}

/// The pressure actuation's matrices, as rows.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ActuationInfo {
    /// `K_prs` (nq x chambers) \[N m/Pa\]: `tau = K_prs p`.
    pub pressure_to_torque: Vec<Vec<f64>>,
    /// The allocation matrix `K_prs^+` (chambers x nq) \[Pa/(N m)\]: `p = p_offset + K_prs^+ tau`.
    pub allocation_matrix: Vec<Vec<f64>>,
    /// The common-mode bias pressures of the allocation \[Pa\].
    pub bias_pressures_pa: Vec<f64>,
}

/// The facts of a robot model as one serde view: the one view that `softplan model info --json`
/// prints and Python's `Robot.info()` returns, with one set of keys and the unit in the key where
/// it could be ambiguous.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RobotInfo {
    /// The robot's name.
    pub name: String,
    /// Number of coordinates (= velocities).
    pub nq: usize,
    /// The coordinates in `q` order, with their limits.
    pub coordinates: Vec<CoordinateInfo>,
    /// Number of chain frames (a soft joint of `N` disks has `N + 1`).
    pub frames: usize,
    /// Total moving mass \[kg\].
    pub total_mass_kg: f64,
    /// The frames that carry mass, root first.
    pub bodies: Vec<BodyInfo>,
    /// Length along the backbone from the base to the tip: constant-curvature arc lengths plus
    /// every fixed offset (placements and the tool) \[m\].
    pub backbone_length_m: f64,
    /// Tip position at `q = 0` in the world \[m\].
    pub tip_at_zero_m: [f64; 3],
    /// Spring and damping, if the robot has any.
    pub passive: Option<PassiveInfo>,
    /// The pressure chambers (empty for a robot without pressure actuation).
    pub chambers: Vec<ChamberInfo>,
    /// The actuation's matrices, if the robot is pressure driven.
    pub actuation: Option<ActuationInfo>,
    /// Torque directions no pressures can produce (unit vectors over the coordinates; empty for
    /// a fully actuated robot). A robot without chambers is unactuated in every direction.
    pub unactuated_directions: Vec<Vec<f64>>,
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

impl RobotInfo {
    /// The facts of `model` (one forward-kinematics pass for the tip at `q = 0`).
    pub fn new(model: &dyn RobotModel) -> Result<Self, ModelError> {
        let chain = model.chain();
        let nq = model.nq();
        let lim = model.limits();
        let mut data = model.create_data();
        let tip = forward_kinematics(model, &mut data, &vec![0.0; nq])?;
        let norm = |p: &[f64; 3]| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        let mut length = norm(&chain.tip().p);
        for f in chain.frames() {
            length += norm(&f.placement.p);
            if let JointKind::ConstantCurvature {
                fraction,
                length: h,
                ..
            } = f.joint
            {
                length += fraction * h;
            }
        }
        let act = model.actuation();
        Ok(RobotInfo {
            name: model.name().to_string(),
            nq,
            coordinates: model
                .coordinate_names()
                .iter()
                .enumerate()
                .map(|(i, n)| CoordinateInfo {
                    name: n.clone(),
                    lower: lim.lower[i],
                    upper: lim.upper[i],
                })
                .collect(),
            frames: chain.frames().len(),
            total_mass_kg: chain.total_mass(),
            bodies: chain
                .frames()
                .iter()
                .filter(|f| f.body.mass > 0.0)
                .map(|f| BodyInfo {
                    name: f.name.clone(),
                    mass_kg: f.body.mass,
                })
                .collect(),
            backbone_length_m: length,
            tip_at_zero_m: [tip.position[0], tip.position[1], tip.position[2]],
            passive: model.passive().map(|p| PassiveInfo {
                stiffness: p.stiffness.clone(),
                damping: p.damping.clone(),
                rest: p.rest.clone(),
            }),
            chambers: act
                .map(|a| {
                    a.chambers()
                        .iter()
                        .map(|c| {
                            let t = c.torque_per_pascal();
                            ChamberInfo {
                                name: c.name.clone(),
                                coord: c.coord,
                                angle_rad: c.angle,
                                moment_arm_m: c.moment_arm,
                                area_m2: c.area,
                                count: c.count,
                                p_min_pa: c.p_min,
                                p_max_pa: c.p_max,
                                tau_p_s: c.tau_p,
                                torque_per_kpa_nm: [t[0] * 1e3, t[1] * 1e3],
                            }
                        })
                        .collect()
                })
                .unwrap_or_default(),
            actuation: act.map(|a| ActuationInfo {
                pressure_to_torque: rows(a.pressure_to_torque()),
                allocation_matrix: rows(a.allocation_matrix()),
                bias_pressures_pa: a.bias_pressures().as_slice().to_vec(),
            }),
            unactuated_directions: match act {
                Some(a) => a.unactuated_directions(),
                None => (0..nq)
                    .map(|i| (0..nq).map(|j| f64::from(u8::from(i == j))).collect())
                    .collect(),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::soft_arm::SoftArm;

    /// The view of the shipped arm: sizes, limits, masses and chambers as the model has them.
    #[test]
    fn the_default_arm_s_facts() {
        let arm = SoftArm::default_robot();
        let info = RobotInfo::new(&arm).unwrap();
        assert_eq!((info.nq, info.coordinates.len()), (6, 6));
        assert_eq!(info.coordinates[0].name, "joint0.u");
        assert_eq!(info.coordinates[0].upper, arm.limits().upper[0]);
        assert_eq!(info.chambers.len(), 12);
        assert_eq!(info.chambers[0].p_max_pa, 310e3);
        let sum: f64 = info.bodies.iter().map(|b| b.mass_kg).sum();
        assert!((sum - info.total_mass_kg).abs() < 1e-12);
        assert!((info.total_mass_kg - 12.66).abs() < 0.01);
        assert!(info.unactuated_directions.is_empty());
        let act = info.actuation.as_ref().unwrap();
        assert_eq!(act.pressure_to_torque.len(), 6);
        assert_eq!(act.allocation_matrix.len(), 12);
        let v = serde_json::to_value(&info).unwrap();
        for key in [
            "nq",
            "coordinates",
            "total_mass_kg",
            "chambers",
            "tip_at_zero_m",
        ] {
            assert!(v.get(key).is_some(), "{key}");
        }
        assert!(v["chambers"][0].get("p_min_pa").is_some());
    }
}
