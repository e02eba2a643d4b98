#![doc = include_str!("../README.md")]

pub mod actuation;
pub mod algorithms;
pub mod cc;
pub mod chain;
mod crba;
pub mod data;
mod derivatives;
pub mod description;
pub mod error;
pub mod ik;
pub mod kinematics;
pub mod model;
pub mod rnea;
pub mod scalar;
pub mod soft_arm;
pub mod spatial;
pub mod urdf;

pub use actuation::{Bias, Chamber, PressureActuation, TorqueFeasibility};
pub use chain::{Chain, Frame, JointKind};
pub use data::{Data, TipPose};
pub use description::RobotDescription;
pub use error::ModelError;
pub use ik::{IkSettings, IkSolution, inverse_kinematics};
pub use model::{JointLimits, PassiveElements, RobotModel};
pub use scalar::Scalar;
pub use soft_arm::SoftArm;
pub use spatial::{Inertia, Pose};
pub use urdf::{UrdfChain, load_robot};
