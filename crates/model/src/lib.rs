#![doc = include_str!("../README.md")]

pub mod actuation;
pub mod algorithms;
pub mod cc;
pub mod chain;
mod crba;
pub mod data;
mod derivatives;
pub use soft_arm::description;
pub mod energy;
pub mod error;
pub mod ik;
mod jet;
pub mod kinematics;
pub mod limits;
pub mod model;
pub mod rnea;
mod rng;
pub mod scalar;
pub mod serde_util;
pub mod soft_arm;
pub mod spatial;
pub mod urdf;

pub use actuation::{Bias, Chamber, PressureActuation, TorqueFeasibility};
pub use chain::{Chain, Frame, JointKind};
pub use data::{Data, TipPose};
pub use description::RobotDescription;
pub use energy::ChainEnergy;
pub use error::ModelError;
pub use ik::{IkSettings, IkSolution, inverse_kinematics};
pub use limits::{
    MAX_BIAS_PA, MAX_DISKS, MAX_DOF, MAX_FRAMES, MAX_IK_ITERATIONS, MAX_IK_SEEDS, MAX_MAGNITUDE,
    MIN_POSITIVE, VACUUM_GAUGE_PA,
};
pub use model::{JointLimits, PassiveElements, RobotModel};
pub use rng::Rng;
pub use scalar::Scalar;
pub use soft_arm::SoftArm;
pub use spatial::{Inertia, Pose};
pub use urdf::{UrdfChain, load_robot};
