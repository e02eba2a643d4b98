//! Time one horizon evaluation (values, derivatives):
//! `cargo run --release -p softplan-tools --bin eval_cost`.
#![allow(clippy::print_stdout)]
use softplan_model::{RobotModel, SoftArm, algorithms};
use softplan_optim::{Constraints, Gradient, Jacobians, Problem};
use softplan_planner::{Planner, preset};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = SoftArm::default_robot();
    for m in [1usize, 2, 3, 4] {
        let mut file = preset("paper-line")?;
        file.planner.substeps = m;
        let (start, task, settings) = file.resolve(&robot)?;
        let planner = Planner::new(&robot, settings)?;
        let mut hp = planner.horizon_problem(&start, task.final_goal())?;
        let mut x = hp.hold_start();
        let n = x.len();
        let mi = hp.num_ineq();
        let mut g = vec![0.0; mi];
        let mut jac = vec![0.0; mi * n];
        let mut grad = vec![0.0; n];
        let t = Instant::now();
        for i in 0..2000 {
            x[0] += 1e-9 * (i as f64);
            hp.evaluate(&x, &mut g, &mut [])?;
        }
        let tv = t.elapsed().as_secs_f64() / 2000.0;
        let t = Instant::now();
        for i in 0..500 {
            x[0] += 1e-9 * (i as f64);
            hp.gradient(&x, &mut grad)?;
            hp.ineq_jacobian(&x, &mut jac)?;
        }
        let td = t.elapsed().as_secs_f64() / 500.0;
        println!(
            "m={m}: rows {mi}, values {:.1} us, derivatives {:.1} us",
            tv * 1e6,
            td * 1e6
        );
    }
    let mut data = robot.create_data();
    let q = [0.3, -0.4, 0.4, 0.0, 0.1, 0.0];
    let t = Instant::now();
    for _ in 0..2000 {
        algorithms::inverse_dynamics(&robot, &mut data, &q, &q, &q)?;
    }
    println!("ID {:.1} us", t.elapsed().as_secs_f64() / 2000.0 * 1e6);
    let t = Instant::now();
    for _ in 0..500 {
        algorithms::inverse_dynamics_derivatives(&robot, &mut data, &q, &q, &q)?;
    }
    println!(
        "ID derivatives {:.1} us",
        t.elapsed().as_secs_f64() / 500.0 * 1e6
    );
    let t = Instant::now();
    for _ in 0..2000 {
        algorithms::forward_kinematics(&robot, &mut data, &q)?;
    }
    println!("FK {:.1} us", t.elapsed().as_secs_f64() / 2000.0 * 1e6);
    Ok(())
}
