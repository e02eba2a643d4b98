//! Exploration (temporary): orifice pressure-PID gains vs tracking.
#![allow(clippy::print_stdout, missing_docs)]
use softplan_model::SoftArm;
use softplan_sim::*;
fn main() {
    let arm = SoftArm::default_robot();
    let r = paper_line_reference(&arm, 4.3, 0.1).unwrap();
    let reference = Reference::Trajectory(r);
    for pwm in ["orifice", "orifice-averaged"] {
    for (kp, ki) in [(1.0, 0.0), (1.0, 2.0), (1.0, 5.0), (2.0, 5.0), (4.0, 10.0), (8.0, 20.0)] {
        for ctrl in ["paper-pid", "feedforward-uncompensated", "default"] {
            let mut c = ControllerSettings::preset(ctrl).unwrap();
            c.pressure.kp = kp;
            c.pressure.ki = ki;
            let s = SimulationSettings {
                valve: ValveSettings::preset(pwm).unwrap(),
                controller: c,
                ..Default::default()
            };
            let res = Simulation::new(&arm, &reference, &s).unwrap().run().unwrap();
            let rs = res.statistics.reference_span.as_ref().unwrap();
            println!("{pwm:17} kp {kp:4} ki {ki:4} {ctrl:26} span mean {:.4} median {:.4} max {:.4} final {:.4}",
                rs.mean.total, rs.median.total, rs.max.total, res.statistics.final_error);
        }
    }
    }
}
