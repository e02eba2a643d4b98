//! Static reachability map of a circle's way points: for each, whether a configuration holds the
//! tip there at rest with static pressures at least the planner's margin (1 % of each range)
//! inside the chamber limits ([`softplan_planner::static_ik`]), and that margin; beside it the
//! margin of the plain IK answer (one configuration of the redundant arm, chosen without looking
//! at the pressures), which is not evidence of infeasibility.
//!
//! ```text
//! cargo run --release -p softplan-tools --bin circle_reach -- [preset | task.toml]
//! ```
//!
//! Default: the `paper-circle` preset.
#![allow(clippy::print_stdout)]
use softplan_model::{IkSettings, RobotModel, SoftArm, inverse_kinematics};
use softplan_planner::{StaticIkSettings, StaticMargin, Task, TaskFile, static_ik};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let robot = SoftArm::default_robot();
    let arg = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "paper-circle".into());
    let file = if arg.ends_with(".toml") {
        TaskFile::from_path(std::path::Path::new(&arg))?
    } else {
        softplan_planner::preset(&arg)?
    };
    let task: Task = file.task.build(&robot)?;
    let settings = StaticIkSettings {
        pressure_margin: file.planner.pressure_margin,
        ..StaticIkSettings::default()
    };
    println!(
        "{}: static reachability of {} way points (required margin {} of each range)",
        file.name,
        task.points().len(),
        settings.pressure_margin
    );
    println!(
        "point [m]                      | plain IK margin [kPa] | static IK: margin [kPa], p range [kPa], source"
    );
    let mut data = robot.create_data();
    let mut feasible = 0;
    for p in task.points() {
        let ik = inverse_kinematics(&robot, &mut data, *p, None, &IkSettings::default())?;
        let plain = StaticMargin::of(&robot, &mut data, &ik.q)?;
        let pt = format!("[{:7.3}, {:7.3}, {:7.3}]", p[0], p[1], p[2]);
        match static_ik(&robot, *p, None, &settings) {
            Ok(s) => {
                feasible += 1;
                let lo = s
                    .margin
                    .pressures
                    .iter()
                    .cloned()
                    .fold(f64::INFINITY, f64::min);
                let hi = s
                    .margin
                    .pressures
                    .iter()
                    .cloned()
                    .fold(f64::NEG_INFINITY, f64::max);
                println!(
                    "{pt} | {:8.1} | feasible: {:6.1}, [{:5.1}, {:5.1}], {:?}",
                    plain.margin_pa / 1e3,
                    s.margin.margin_pa / 1e3,
                    lo / 1e3,
                    hi / 1e3,
                    s.source
                );
            }
            Err(e) => println!("{pt} | {:8.1} | {e}", plain.margin_pa / 1e3),
        }
    }
    println!(
        "{feasible} of {} way points hold statically",
        task.points().len()
    );
    Ok(())
}
