//! Shared helpers of the integration tests (included with `mod common;`).
#![allow(dead_code)]

pub mod paper_line;
#[allow(unused_imports)]
pub use paper_line::{paper_line_configurations, paper_line_points, paper_line_reference};

use std::sync::Arc;

use softplan_model::{RobotModel, Segment, SoftArm};
use softplan_sim::{IntegratorSettings, Plant, ValveSettings};

/// The default arm with every joint's damping set to `factor` times its value.
pub fn arm_with_damping(factor: f64) -> SoftArm {
    let arm = SoftArm::default_robot();
    let mut d = arm.description().clone();
    for s in d.segments.iter_mut() {
        if let Segment::SoftJoint(j) = s {
            j.damping = [j.damping[0] * factor, j.damping[1] * factor];
        }
    }
    SoftArm::from_description(d, "<test arm>").unwrap()
}

/// A plant of `arm` with the given valves and integrator.
pub fn plant(arm: SoftArm, valve: &ValveSettings, integrator: IntegratorSettings) -> Plant {
    let pressure = valve.build(&arm, 0.0).unwrap();
    Plant::new(Arc::new(arm), pressure, integrator).unwrap()
}

/// Tip position of `model` at `q`.
pub fn tip(model: &dyn RobotModel, q: &[f64]) -> [f64; 3] {
    let mut d = model.create_data();
    let t = softplan_model::algorithms::forward_kinematics(model, &mut d, q).unwrap();
    [t.position[0], t.position[1], t.position[2]]
}
