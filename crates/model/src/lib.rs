//! # softplan-model
//!
//! Robot models for softplan: constant-curvature soft joints and rigid links in one serial chain,
//! with forward kinematics, the geometric tip Jacobian, recursive Newton-Euler inverse dynamics
//! (disk-discretized soft joints, model-spec §2), the mass matrix, forward dynamics, exact
//! derivatives by dual numbers, pressure actuation (`K_prs` from chamber geometry, torque-to-pressure
//! allocation, feasibility), inverse kinematics, and robot descriptions (versioned TOML).
//!
//! Units are SI (m, kg, s, rad, N m, Pa); the world frame has z up.
//!
//! ```
//! use softplan_model::{RobotModel, SoftArm, algorithms};
//! let arm = SoftArm::default_robot();
//! let mut data = arm.create_data();
//! let q = [0.3, -0.4, 0.4, 0.0, 0.1, 0.0];
//! let tip = algorithms::forward_kinematics(&arm, &mut data, &q).unwrap();
//! let tau = algorithms::inverse_dynamics(&arm, &mut data, &q, &[0.0; 6], &[0.0; 6]).unwrap();
//! // Static pressures that hold this configuration:
//! let act = arm.actuation().unwrap();
//! let mut p = vec![0.0; act.num_chambers()];
//! act.allocate(tau.as_slice(), &mut p);
//! assert!(tip.position.norm() > 0.5 && p.iter().all(|&x| x > 0.0));
//! ```

pub mod actuation;
pub mod algorithms;
pub mod cc;
pub mod chain;
pub mod description;
pub mod error;
pub mod ik;
pub mod model;
pub mod scalar;
pub mod soft_arm;
pub mod spatial;
pub mod urdf;
pub mod workspace;

pub use actuation::{Bias, Chamber, PressureActuation, TorqueFeasibility};
pub use algorithms::{Data, TipPose};
pub use chain::{Chain, Frame, JointKind};
pub use description::RobotDescription;
pub use error::ModelError;
pub use ik::{IkSettings, IkSolution, inverse_kinematics};
pub use model::{JointLimits, PassiveElements, RobotModel};
pub use scalar::Scalar;
pub use soft_arm::SoftArm;
pub use spatial::{Inertia, Pose};
pub use urdf::{UrdfChain, load_robot};
