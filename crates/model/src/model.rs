//! The plugin point: the [`RobotModel`] trait that every robot implements.

use crate::actuation::PressureActuation;
use crate::chain::Chain;
use crate::data::Data;
use crate::error::ModelError;
use crate::perturbable::PerturbableModel;

/// Linear passive elements per coordinate: `tau_passive = K (q - q_rest) + D qd` with diagonal
/// stiffness `K` \[N m/rad\] and damping `D` \[N m s/rad\].
#[derive(Clone, Debug, PartialEq)]
pub struct PassiveElements {
    /// Diagonal stiffness per coordinate.
    pub stiffness: Vec<f64>,
    /// Diagonal damping per coordinate.
    pub damping: Vec<f64>,
    /// Rest configuration (zero for the soft arm).
    pub rest: Vec<f64>,
}

impl PassiveElements {
    /// The passive torques `K (q - q_rest) + D qd` into `out` (one per coordinate).
    pub fn torque(&self, q: &[f64], qd: &[f64], out: &mut [f64]) {
        for i in 0..out.len() {
            out[i] = self.stiffness[i] * (q[i] - self.rest[i]) + self.damping[i] * qd[i];
        }
    }

    /// Elastic energy of the springs `1/2 sum K (q - q_rest)^2` \[J\].
    pub fn spring_energy(&self, q: &[f64]) -> f64 {
        (0..q.len())
            .map(|i| 0.5 * self.stiffness[i] * (q[i] - self.rest[i]).powi(2))
            .sum()
    }
}

/// Position limits of the coordinates.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower limit per coordinate \[rad or m\] (may be `-inf`).
    pub lower: Vec<f64>,
    /// Upper limit per coordinate \[rad or m\] (may be `+inf`).
    pub upper: Vec<f64>,
}

/// A robot model: an immutable, thread-safe description that the algorithms of
/// [`crate::algorithms`] evaluate with per-thread scratch from [`RobotModel::create_data`].
///
/// A new robot implements this trait by compiling itself to a [`Chain`] (frames reached through
/// fixed placements and fixed / revolute / prismatic / constant-curvature joints, each with a lumped
/// inertia), and by naming its passive elements and actuation, if any. The continuum arm
/// ([`crate::SoftArm`]) and the URDF chain ([`crate::UrdfChain`]) are the first two.
pub trait RobotModel: Send + Sync + std::fmt::Debug {
    /// Short name of the robot.
    fn name(&self) -> &str;
    /// The kinematic chain all algorithms run on.
    fn chain(&self) -> &Chain;
    /// Names of the coordinates, in `q` order (e.g. `joint0.u`).
    fn coordinate_names(&self) -> &[String];
    /// Position limits.
    fn limits(&self) -> &JointLimits;
    /// Spring and damping, if the robot has any (soft joints do; URDF chains do not).
    fn passive(&self) -> Option<&PassiveElements> {
        None
    }
    /// The pressure actuation, if the robot is pressure driven.
    fn actuation(&self) -> Option<&PressureActuation> {
        None
    }
    /// The pressure actuation, or [`ModelError::NotPressureActuated`] naming the robot: for the
    /// algorithms that need chambers (pressures from a state, the planner, the simulator).
    fn pressure_actuation(&self) -> Result<&PressureActuation, ModelError> {
        self.actuation()
            .ok_or_else(|| ModelError::NotPressureActuated {
                robot: self.name().to_string(),
            })
    }
    /// The model as a [`PerturbableModel`], if it can be rebuilt with changed physical
    /// parameters (what the simulator's model-mismatch plant needs; [`crate::SoftArm`] can).
    /// `None` by default: a model, or a wrapper of one, has the capability only when it says so.
    fn as_perturbable(&self) -> Option<&dyn PerturbableModel> {
        None
    }
    /// Number of coordinates (= velocities).
    fn nq(&self) -> usize {
        self.chain().nq()
    }
    /// Fresh scratch for the algorithms.
    fn create_data(&self) -> Data {
        Data::new(self.chain())
    }
}
