//! How the default joint-PID gains were tuned: step responses of each joint (one coordinate at a
//! time, +0.15 rad from the paper's start configuration, PID only, nominal plant), over a grid of
//! gains `kp = a K_spring`, `ki = kp / T_i`, `kd = c kp` (the same `a, T_i, c` on every joint while
//! one joint is stepped); per joint, the candidate with the
//! shortest 5 % settling time whose overshoot stays below 10 % is printed, then
//! the step responses of the default gains.
//!
//! `cargo run --release -p softplan-tools --bin tune_joint_pid -- [lag|orifice]`
#![allow(clippy::print_stdout, missing_docs)]
use paper_line::paper_line_configurations;
use softplan_model::{RobotModel, SoftArm};
use softplan_sim::*;

#[path = "../../../sim/tests/common/paper_line.rs"]
mod paper_line;

const OVERSHOOT: f64 = 0.10;
const BAND: f64 = 0.05;

struct Metrics {
    overshoot: f64,
    settling: f64,
    rise: f64,
}

fn step_metrics(
    arm: &SoftArm,
    valve: &ValveSettings,
    gains: &JointPidSettings,
    q0: &[f64],
    coord: usize,
    delta: f64,
) -> Option<Metrics> {
    let mut to = q0.to_vec();
    to[coord] += delta;
    let reference = Reference::Step {
        from: q0.to_vec(),
        to,
    };
    let s = SimulationSettings {
        valve: valve.clone(),
        controller: ControllerSettings {
            joint: gains.clone(),
            ..ControllerSettings::paper_pid()
        },
        settle_time_s: 8.0,
        integrator: IntegratorSettings::fast(),
        output_rate_hz: 200.0,
        ..Default::default()
    };
    let res = Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &s)
        .ok()?
        .run()
        .ok()?;
    let t = &res.series.t;
    let y: Vec<f64> = res
        .series
        .q
        .iter()
        .map(|r| (r[coord] - q0[coord]) / delta)
        .collect();
    let overshoot = y.iter().copied().fold(f64::MIN, f64::max) - 1.0;
    let settling = (0..y.len())
        .rev()
        .find(|&k| (y[k] - 1.0).abs() > BAND)
        .map(|k| t[k.min(t.len() - 1)])
        .unwrap_or(0.0);
    let rise = (0..y.len())
        .find(|&k| y[k] >= 0.9)
        .map(|k| t[k])
        .unwrap_or(f64::INFINITY);
    Some(Metrics {
        overshoot: overshoot.max(0.0),
        settling,
        rise,
    })
}

fn main() {
    let arm = SoftArm::default_robot();
    let valves: Vec<ValveSettings> = match std::env::args().nth(1).as_deref() {
        Some("both") | None => vec![
            ValveSettings::Lag,
            ValveSettings::preset("orifice").unwrap(),
        ],
        Some(v) => vec![ValveSettings::preset(v).unwrap()],
    };
    let (q0, _) = paper_line_configurations(&arm);
    let k = arm.passive().unwrap().stiffness.clone();
    // The default gains as the simulator resolves them on this arm (the settings' default
    // leaves them empty, to be derived from the robot).
    let base = derive_joint_gains(&arm, &q0).unwrap();
    println!("default gains: {base:?}");
    for joint in 0..3 {
        let mut best: Option<(f64, f64, f64, f64, f64, f64)> = None;
        for a in [0.25, 0.5, 1.0, 2.0, 4.0] {
            for ti in [0.5, 1.0, 2.0, 4.0] {
                for c in [0.0, 0.05, 0.1, 0.2, 0.4, 0.8] {
                    let mut g = base.clone();
                    for i in 0..6 {
                        g.kp[i] = a * k[i];
                        g.ki[i] = a * k[i] / ti;
                        g.kd[i] = c * a * k[i];
                    }
                    let mut worst_os: f64 = 0.0;
                    let mut worst_ts: f64 = 0.0;
                    let mut worst_rise: f64 = 0.0;
                    let mut ok = true;
                    for (coord, valve) in [2 * joint, 2 * joint + 1]
                        .into_iter()
                        .flat_map(|c| valves.iter().map(move |v| (c, v)))
                    {
                        match step_metrics(&arm, valve, &g, &q0, coord, 0.15) {
                            Some(m) => {
                                worst_os = worst_os.max(m.overshoot);
                                worst_ts = worst_ts.max(m.settling);
                                worst_rise = worst_rise.max(m.rise);
                            }
                            None => ok = false,
                        }
                    }
                    if !ok {
                        continue;
                    }
                    if worst_os <= OVERSHOOT && best.is_none_or(|b| worst_ts < b.4) {
                        best = Some((a, ti, c, worst_os, worst_ts, worst_rise));
                    }
                }
            }
        }
        match best {
            Some((a, ti, c, os, ts, rise)) => println!(
                "joint {joint}: kp = {a} K = {:.1}, Ti = {ti} s (ki = {:.1}), kd = {c} kp = {:.2}: overshoot {:.1} %, 5 % settling {ts:.2} s, 90 % rise {rise:.2} s",
                a * k[2 * joint],
                a * k[2 * joint] / ti,
                c * a * k[2 * joint],
                os * 100.0
            ),
            None => println!("joint {joint}: no candidate below 5 % overshoot"),
        }
    }
    // The defaults themselves.
    for (coord, valve) in (0..6).flat_map(|c| valves.iter().map(move |v| (c, v))) {
        if let Some(m) = step_metrics(&arm, valve, &base, &q0, coord, 0.15) {
            let name = match valve {
                ValveSettings::Lag => "lag",
                _ => "orifice",
            };
            println!(
                "default, {name}, coordinate {coord}: overshoot {:.1} %, settling {:.2} s, rise {:.2} s",
                m.overshoot * 100.0,
                m.settling,
                m.rise
            );
        }
    }
}
