//! The joint PID tracks a slow sinusoid (0.05 Hz, 0.1 rad on every coordinate around the paper's
//! start configuration): PID only, and PID with the feedforward computed from the controller
//! model's inverse dynamics (the reference carries no pressures).

mod common;

use softplan_model::SoftArm;
use softplan_sim::{
    ControllerSettings, Reference, ReferenceTrajectory, Simulation, SimulationSettings,
    ValveSettings,
};

fn sinusoid(q0: &[f64], amplitude: f64, freq: f64, duration: f64, dt: f64) -> ReferenceTrajectory {
    let n = (duration / dt).round() as usize;
    let w = std::f64::consts::TAU * freq;
    let mut r = ReferenceTrajectory {
        t: vec![],
        q: vec![],
        qd: vec![],
        qdd: None,
        pressures: None,
        p_dot: None,
        tip: None,
    };
    for k in 0..=n {
        let t = k as f64 * dt;
        r.t.push(t);
        r.q.push(q0.iter().map(|q| q + amplitude * (w * t).sin()).collect());
        r.qd.push(q0.iter().map(|_| amplitude * w * (w * t).cos()).collect());
    }
    r
}

/// Reference frequency [Hz]: a 20 s period.
const FREQ: f64 = 0.05;

/// Worst joint error after the first 2 s [rad].
fn worst_joint_error(controller: ControllerSettings, valve: &str) -> f64 {
    let arm = SoftArm::default_robot();
    let (q0, _) = common::paper_line_configurations(&arm);
    let reference = Reference::Trajectory(sinusoid(&q0, 0.1, FREQ, 2.0 / FREQ, 0.05));
    let settings = SimulationSettings {
        controller,
        valve: ValveSettings::preset(valve).unwrap(),
        settle_time_s: 0.0,
        output_rate_hz: 200.0,
        ..SimulationSettings::default()
    };
    let res = Simulation::new(std::sync::Arc::new(arm.clone()), &reference, &settings)
        .unwrap()
        .run()
        .unwrap();
    let s = &res.series;
    let mut worst: f64 = 0.0;
    for k in 0..s.len() {
        if s.t[k] < 2.0 {
            continue;
        }
        for (a, b) in s.q.row(k).iter().zip(s.reference_q.row(k)) {
            worst = worst.max((a - b).abs());
        }
    }
    worst
}

#[test]
fn pid_alone_tracks_a_slow_sinusoid() {
    // The reference moves at up to 0.031 rad/s; PID alone (gains tuned for smooth steps behind
    // the pressure lag) trails it by about 0.025 rad.
    let e = worst_joint_error(ControllerSettings::paper_pid(), "lag");
    assert!(e < 0.035, "worst joint error {e} rad");
}

#[test]
fn pid_alone_tracks_a_slow_sinusoid_through_valves() {
    let e = worst_joint_error(ControllerSettings::paper_pid(), "orifice");
    assert!(e < 0.035, "worst joint error {e} rad");
}

#[test]
fn feedforward_tightens_the_tracking() {
    let pid = worst_joint_error(ControllerSettings::paper_pid(), "lag");
    let ff = worst_joint_error(ControllerSettings::default(), "lag");
    assert!(ff < 0.0015, "worst joint error with feedforward {ff} rad");
    assert!(ff < 0.1 * pid, "{ff} vs {pid}");
}
