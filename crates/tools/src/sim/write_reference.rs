//! Write a smooth joint-space stand-in for the paper's planned line to a JSON file that
//! `softplan simulate --trajectory` reads: a minimum-jerk blend between the IK configurations of
//! the paper's start and goal, with the model's pressures and pressure rates.
//!
//! `cargo run -p softplan-tools --bin write_reference -- [OUT.json] [DURATION_S]`
#![allow(missing_docs)]
use paper_line::paper_line_reference;
use softplan_model::SoftArm;

#[path = "../../../sim/tests/common/paper_line.rs"]
mod paper_line;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args
        .next()
        .unwrap_or_else(|| "paper_line_reference.json".into());
    let duration: f64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(4.3);
    let arm = SoftArm::default_robot();
    let r = paper_line_reference(&arm, duration, 0.1);
    softplan_files::write_atomic(std::path::Path::new(&out), r.to_json()?.as_bytes())?;
    Ok(())
}
