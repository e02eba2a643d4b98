//! softplan's trajectories and time series for ROS 2 and numpy:
//!
//! - [`bag`]: rosbag2 bags in MCAP storage (a directory of `metadata.yaml` and one `.mcap`
//!   file), written with the `mcap` crate and read back;
//! - [`cdr`] and [`msg`]: the CDR encoding and the three standard messages softplan uses
//!   (`trajectory_msgs/msg/JointTrajectory`, `sensor_msgs/msg/JointState`,
//!   `std_msgs/msg/Float64MultiArray`) with their definitions;
//! - [`joints`]: topic names, joint samples to messages and a recorded bag back to joint
//!   samples;
//! - [`yaml`]: one JointTrajectory as the YAML `ros2 topic pub` / `ros2 action send_goal` take;
//! - [`npz`]: numpy's NPZ archives.
//!
//! The crate knows nothing of robots or planners: it takes and returns plain names and rows
//! (docs/interop.md has the topics, types, units and frames softplan writes).

pub mod bag;
pub mod cdr;
pub mod error;
pub mod joints;
pub mod msg;
pub mod npz;
pub mod yaml;

pub use bag::{Bag, BagWriter, read_bag};
pub use error::InteropError;
pub use joints::read::{JointSamples, joint_samples};
pub use joints::topics::{
    METADATA_RECORD, TOPIC_CHAMBER_PRESSURE, TOPIC_JOINT_STATES, TOPIC_JOINT_TRAJECTORY,
    TOPIC_PRESSURE_REFERENCE,
};
pub use joints::write::{BagContents, joint_trajectory_message, write_bag};
pub use joints::{JointSeries, PressureSeries};
pub use msg::{JointTrajectory, MessageType, Time};
pub use npz::NpzWriter;
pub use yaml::{follow_joint_trajectory_goal_yaml, joint_trajectory_yaml};
