//! Exploration (temporary).
#![allow(clippy::print_stdout, missing_docs)]
use softplan_model::SoftArm;
use softplan_sim::*;
fn main() {
    let arm = SoftArm::default_robot();
    let args: Vec<String> = std::env::args().collect();
    let dur: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(4.3);
    let r = paper_line_reference(&arm, dur, 0.1).unwrap();
    println!("start {:?}\n goal {:?}", r.q[0], r.q[r.len() - 1]);
    let reference = Reference::Trajectory(r);
    for valve in ["lag", "orifice"] {
        for ctrl in ["paper-pid", "feedforward-uncompensated", "default"] {
            for plant in ["nominal", "hardware-like"] {
                let s = SimulationSettings {
                    valve: ValveSettings::preset(valve).unwrap(),
                    controller: ControllerSettings::preset(ctrl).unwrap(),
                    plant: PlantSettings::preset(plant).unwrap(),
                    ..Default::default()
                };
                let sim = Simulation::new(&arm, &reference, &s).unwrap();
                match sim.run() {
                    Ok(res) => {
                        let o = &res.statistics.overall;
                        let rs = res.statistics.reference_span.as_ref().unwrap();
                        println!(
                            "{valve:8} {ctrl:26} {plant:14} span mean {:.4} median {:.4} max {:.4} | overall median {:.4} final {:.4} sat {:.2} rt {:.0}x",
                            rs.mean.total, rs.median.total, rs.max.total, o.median.total,
                            res.statistics.final_error, res.summary.saturated_fraction,
                            res.summary.realtime_factor
                        );
                    }
                    Err(e) => println!("{valve} {ctrl} {plant}: {e}"),
                }
            }
        }
    }
}
