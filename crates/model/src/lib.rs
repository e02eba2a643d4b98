#![doc = include_str!("../README.md")]

// Modules are private: the crate's API is what the root re-exports below, plus three public
// modules of free functions and constants (`algorithms`, `cc`, `limits`), as Pinocchio keeps its
// `algorithm::` namespace.
mod actuation;
pub mod algorithms;
pub mod cc;
mod chain;
mod checks;
mod crba;
mod data;
mod derivatives;
#[cfg(feature = "dual-reference")]
mod dual_reference;
mod energy;
mod error;
mod ik;
mod info;
mod jet;
mod kinematics;
pub mod limits;
mod load;
mod model;
mod perturbable;
mod rnea;
mod rng;
mod scalar;
// The strict readers' helpers (exact-length arrays, key paths in parse errors, numbers in error
// messages), shared with the readers of the planner, the simulator and the CLI: workspace
// plumbing, not part of the model's API.
#[doc(hidden)]
pub mod serde_util;
mod soft_arm;
mod spatial;
mod subframe;
mod urdf;

// The plug-in point and its capabilities.
pub use model::{JointLimits, PassiveElements, RobotModel};
pub use perturbable::{Parameter, ParameterKind, PerturbableModel};
// Model / Data.
pub use chain::{Chain, Frame, JointKind};
pub use data::{Data, TipPose};
pub use energy::ChainEnergy;
pub use error::ModelError;
// Actuation.
pub use actuation::{Bias, Chamber, PressureActuation, TorqueFeasibility};
// The shipped robot types, their description formats and the loader registry.
pub use load::{ROBOT_FORMATS, RobotFormat, load_robot, load_robot_str};
pub use soft_arm::DEFAULT_ROBOT_TOML;
pub use soft_arm::SoftArm;
pub use soft_arm::description::{
    ChamberDesc, FORMAT_VERSION, Placement, RigidLink, RobotDescription, Segment, SoftJoint,
};
pub use urdf::{URDF_GRAVITY, UrdfChain};
// Views, inverse kinematics, randomness.
pub use ik::{IkSettings, IkSolution, inverse_kinematics};
pub use info::{ActuationInfo, BodyInfo, ChamberInfo, CoordinateInfo, PassiveInfo, RobotInfo};
pub use rng::Rng;
// Scalars and small spatial algebra at the API (poses, inertias, chain construction).
pub use scalar::Scalar;
pub use spatial::{Inertia, M3, Pose, V3, V6, axis_angle, rpy};
