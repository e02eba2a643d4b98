//! Trace a step (temporary).
#![allow(clippy::print_stdout, missing_docs)]
use softplan_model::SoftArm;
use softplan_sim::*;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let (coord, kp, ki, kd, delta) = (a[0] as usize, a[1], a[2], a[3], a[4]);
    let valve = if a.get(5).copied().unwrap_or(0.0) > 0.0 { ValveSettings::preset("orifice").unwrap() } else { ValveSettings::Lag };
    let arm = SoftArm::default_robot();
    let (q0, _) = paper_line_configurations(&arm).unwrap();
    let mut to = q0.clone();
    to[coord] += delta;
    let mut g = JointPidSettings::default();
    if kp >= 0.0 { for i in 0..6 { g.kp[i] = kp; g.ki[i] = ki; g.kd[i] = kd; } }
    let s = SimulationSettings {
        valve,
        controller: ControllerSettings { joint: g, ..ControllerSettings::paper_pid() },
        settle_time: 8.0, output_rate: a.get(7).copied().unwrap_or(10.0),
        integrator: if a.get(6).copied().unwrap_or(0.0) > 0.0 { IntegratorSettings::fast() } else { IntegratorSettings::default() },
        ..Default::default()
    };
    let res = Simulation::new(&arm, &Reference::Step { from: q0.clone(), to }, &s).unwrap().run().unwrap();
    for k in 0..res.series.len() {
        let q = res.series.q.row(k);
        let p = res.series.pressures.row(k);
        let pr = res.series.reference_pressures.row(k);
        let u = res.series.valve_commands.row(k);
        println!("{:5.2} dq {:+.3} {:+.3} {:+.3} {:+.3} {:+.3} {:+.3}  p {:6.0} {:6.0} {:6.0} {:6.0}", res.series.t[k],
            q[0]-q0[0], q[1]-q0[1], q[2]-q0[2], q[3]-q0[3], q[4]-q0[4], q[5]-q0[5], p[0]/1e3, p[1]/1e3, p[2]/1e3, p[3]/1e3);
        println!("      pref {:6.1} {:6.1} {:6.1} {:6.1} u {:+.3} {:+.3} {:+.3} {:+.3}", pr[0]/1e3, pr[1]/1e3, pr[2]/1e3, pr[3]/1e3, u[0], u[1], u[2], u[3]);
    }
}
