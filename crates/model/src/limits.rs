//! The limits of the model's inputs: the sizes and magnitudes a robot description (TOML or
//! URDF) may have, and the sizes of the inverse-kinematics settings. A description beyond them is
//! refused with [`crate::ModelError::InvalidParameter`] naming the field and the limit; they
//! exist because the matrices grow with the square of the coordinates, the chain with the disks,
//! and products of huge or tiny SI values overflow the dynamics into NaN. The user guide lists
//! them ("Size limits").

/// Size limit: coordinates of a robot (soft joints give two each, URDF moving joints one); its
/// matrices grow with the square.
pub const MAX_DOF: usize = 256;
/// Size limit: disks `N` of one soft joint.
pub const MAX_DISKS: u32 = 1000;
/// Size limit: chain frames of a soft arm (disks plus tops and rigid links of every segment).
pub const MAX_FRAMES: usize = 10_000;
/// Lowest chamber pressure a gauge-pressure description can ask for: vacuum, -101.325 kPa
/// \[Pa\].
pub const VACUUM_GAUGE_PA: f64 = -101_325.0;
/// Largest magnitude of a fixed allocation bias and of a chamber's `p_max` \[Pa\] (100 MPa, far
/// beyond any pneumatic chamber; a larger one is a unit error).
pub const MAX_BIAS_PA: f64 = 1e8;
/// Largest magnitude of any number of a robot description, in its SI unit (1e9 m, kg, N m/rad,
/// rad, m/s^2, ...): beyond it a value is a unit error, and products of such values overflow the
/// dynamics into NaN.
pub const MAX_MAGNITUDE: f64 = 1e9;
/// Smallest value of a quantity that must be positive (lengths, masses, radii, moment arms,
/// areas, time constants): below it `1 / x` terms overflow (a `tau_p` of 1e-300 s).
pub const MIN_POSITIVE: f64 = 1e-9;

/// Size limit: IK seeds (`IkSettings::seeds`, the planner's `StaticIkSettings::ik_seeds`,
/// `softplan model ik --seeds`).
pub const MAX_IK_SEEDS: usize = 1000;
/// Size limit: iterations per IK seed (`IkSettings::max_iterations`).
pub const MAX_IK_ITERATIONS: usize = 100_000;
