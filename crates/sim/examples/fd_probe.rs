//! Probe: cost of the model's forward dynamics.
#![allow(clippy::print_stdout, missing_docs)]
use softplan_model::{RobotModel, SoftArm, algorithms};
use std::time::Instant;
fn main() {
    let arm = SoftArm::default_robot();
    let mut d = arm.create_data();
    let q = [0.3, -0.4, 0.4, 0.1, 0.1, 0.05];
    let qd = [0.1; 6];
    let tau = [10.0; 6];
    let n = 200_000;
    let t = Instant::now();
    let mut s = 0.0;
    for i in 0..n {
        let mut qq = q; qq[0] += i as f64 * 1e-9;
        s += algorithms::forward_dynamics(&arm, &mut d, &qq, &qd, &tau).unwrap()[0];
    }
    println!("forward_dynamics: {:.2} us  ({s})", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let t = Instant::now();
    for i in 0..n {
        let mut qq = q; qq[0] += i as f64 * 1e-9;
        s += algorithms::bias(&arm, &mut d, &qq, &qd).unwrap()[0];
    }
    println!("bias: {:.2} us  ({s})", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let t = Instant::now();
    for i in 0..n {
        let mut qq = q; qq[0] += i as f64 * 1e-9;
        s += algorithms::mass_matrix(&arm, &mut d, &qq).unwrap()[(0,0)];
    }
    println!("mass_matrix: {:.2} us  ({s})", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    let t = Instant::now();
    for i in 0..n {
        let mut qq = q; qq[0] += i as f64 * 1e-9;
        s += algorithms::forward_kinematics(&arm, &mut d, &qq).unwrap().position[0];
    }
    println!("fk: {:.2} us  ({s})", t.elapsed().as_secs_f64() / n as f64 * 1e6);
    println!("frames {}", arm.chain().frames().len());
}
