//! Exploration (temporary): integrator accuracy on the paper line.
#![allow(clippy::print_stdout, missing_docs)]
use softplan_model::SoftArm;
use softplan_sim::*;
fn main() {
    let arm = SoftArm::default_robot();
    let reference = Reference::Trajectory(paper_line_reference(&arm, 4.3, 0.1).unwrap());
    for valve in ["lag", "orifice"] {
        for ctrl in ["paper-pid", "default"] {
            let mut base: Option<SimulationResult> = None;
            for integ in ["rk4-fine", "rk4", "fast"] {
                let s = SimulationSettings {
                    valve: ValveSettings::preset(valve).unwrap(),
                    controller: ControllerSettings::preset(ctrl).unwrap(),
                    integrator: IntegratorSettings::preset(integ).unwrap(),
                    ..Default::default()
                };
                let res = Simulation::new(&arm, &reference, &s).unwrap().run().unwrap();
                let rs = res.statistics.reference_span.as_ref().unwrap();
                let dev = base.as_ref().map(|b| {
                    b.series.tip.iter().zip(res.series.tip.iter()).map(|(a, c)| {
                        ((a[0]-c[0]).powi(2) + (a[1]-c[1]).powi(2) + (a[2]-c[2]).powi(2)).sqrt()
                    }).fold(0.0, f64::max)
                }).unwrap_or(0.0);
                println!("{valve:8} {ctrl:10} {integ:9} median {:.5} max {:.5}  max tip deviation from rk4-fine {:.2e} m  rt {:.0}x", rs.median.total, rs.max.total, dev, res.summary.realtime_factor);
                if base.is_none() { base = Some(res); }
            }
        }
    }
}
