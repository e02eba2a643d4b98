//! Calibration of the cascade on fast references: minimum-jerk blends between the IK
//! configurations of the paper's start and goal over several durations (the paper's plan took
//! 4.3 s), executed with PID only (`paper-pid`), with the planned pressures as feedforward
//! (`feedforward-uncompensated`), and with the lag-compensated feedforward (`default`), on the
//! nominal and hardware-like plants, with both valve models. Prints the median / max tip error
//! during the reference [m].
//!
//! `cargo run --release -p softplan-tools --bin calibration`
#![allow(clippy::print_stdout, missing_docs)]
use paper_line::paper_line_reference;
use softplan_model::SoftArm;
use softplan_sim::*;

#[path = "../../../sim/tests/common/paper_line.rs"]
mod paper_line;

fn main() -> Result<(), SimError> {
    let arm = SoftArm::default_robot();
    println!(
        "| valve | plant | duration [s] | paper-pid median / max | ff median / max | ff + lag comp. median / max |"
    );
    println!("|---|---|---|---|---|---|");
    for valve in ["lag", "orifice"] {
        for plant in ["nominal", "hardware-like"] {
            for duration in [4.3, 3.0, 2.0, 1.5] {
                let reference = Reference::Trajectory(paper_line_reference(&arm, duration, 0.1));
                let mut cells = Vec::new();
                for controller in ["paper-pid", "feedforward-uncompensated", "default"] {
                    let s = SimulationSettings {
                        valve: ValveSettings::preset(valve)?,
                        plant: PlantSettings::preset(plant)?,
                        controller: ControllerSettings::preset(controller)?,
                        ..Default::default()
                    };
                    let res =
                        Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &s)?.run()?;
                    let span = res.statistics.reference_span.unwrap_or_default();
                    cells.push(format!("{:.4} / {:.4}", span.median.total, span.max.total));
                }
                println!("| {valve} | {plant} | {duration} | {} |", cells.join(" | "));
            }
        }
    }
    Ok(())
}
