#![allow(clippy::print_stdout)]
//! IK residual of candidate goals.
use softplan_model::{IkSettings, RobotModel, SoftArm, inverse_kinematics};
fn main() {
    let robot = SoftArm::default_robot();
    let mut data = robot.create_data();
    for g in [[0.5, -0.5, 0.3], [0.3, -0.3, 0.0], [0.0, 0.0, -0.3], [0.6, -0.6, 0.6], [0.0, 0.0, 1.1], [0.2, -0.2, 0.9]] {
        let ik = inverse_kinematics(&robot, &mut data, g, None, &IkSettings::default()).unwrap();
        println!("{g:?}: {:.3}", ik.residual);
    }
}
