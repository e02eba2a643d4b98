//! The topic names softplan writes and the name of its metadata record (docs/interop.md).

/// The planned joint trajectory: one `trajectory_msgs/msg/JointTrajectory`.
pub const TOPIC_JOINT_TRAJECTORY: &str = "/softplan/joint_trajectory";
/// The chamber pressure references: one `std_msgs/msg/Float64MultiArray` per control tick.
pub const TOPIC_PRESSURE_REFERENCE: &str = "/softplan/pressure_reference";
/// The measured chamber pressures of a simulation: `std_msgs/msg/Float64MultiArray`.
pub const TOPIC_CHAMBER_PRESSURE: &str = "/softplan/chamber_pressure";
/// The measured joint states of a simulation: `sensor_msgs/msg/JointState`.
pub const TOPIC_JOINT_STATES: &str = "/joint_states";
/// Name of the MCAP metadata record softplan writes (what made the bag, robot, rate limit).
pub const METADATA_RECORD: &str = "softplan";
