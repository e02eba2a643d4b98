//! Exploration (temporary): lag scale on orifice.
#![allow(clippy::print_stdout, missing_docs)]
use softplan_model::SoftArm;
use softplan_sim::*;
fn main() {
    let arm = SoftArm::default_robot();
    let reference = Reference::Trajectory(paper_line_reference(&arm, 4.3, 0.1).unwrap());
    for plant in ["nominal", "hardware-like"] {
        for scale in [0.0, 0.0625, 0.125, 0.25, 0.5] {
            let mut c = ControllerSettings::default();
            c.feedforward.lag_scale = Some(scale);
            let s = SimulationSettings {
                valve: ValveSettings::preset("orifice").unwrap(),
                plant: PlantSettings::preset(plant).unwrap(),
                controller: c,
                ..Default::default()
            };
            let res = Simulation::new(&arm, &reference, &s).unwrap().run().unwrap();
            let rs = res.statistics.reference_span.as_ref().unwrap();
            println!("{plant:14} scale {scale:6} span mean {:.4} median {:.4} max {:.4}", rs.mean.total, rs.median.total, rs.max.total);
        }
    }
}
