//! Offset-free tracking under model error: a plant whose links are 10 % heavier than the
//! controller's model and which carries a constant generalized-force offset, with the
//! hardware-like joint noise. With the disturbance observer in the horizon's inverse dynamics
//! the steady-state tip error falls to the noise floor; without it the error stays.

#![allow(clippy::print_stderr)] // the measured figures, for the docs

mod common;

use std::sync::Arc;

use softplan_model::{Segment, SoftArm};
use softplan_mpc::{MpcController, MpcSettings, ObserverSettings, Target, TrackReference};
use softplan_sim::{PlantSettings, Simulation};

/// The default arm with every mass (and every rigid link's inertia) 10 % larger.
fn heavier_arm() -> SoftArm {
    let mut d = SoftArm::default_robot().description().clone();
    for seg in &mut d.segments {
        match seg {
            Segment::SoftJoint(j) => j.mass *= 1.1,
            Segment::RigidLink(l) => {
                l.mass *= 1.1;
                l.inertia.iter_mut().for_each(|x| *x *= 1.1);
            }
        }
    }
    SoftArm::from_description(d, "heavier arm").unwrap()
}

/// Mean tip error over the last `window` seconds of the run, and its largest sample there.
/// With `model_error` the plant is the heavier arm with the offset, else the controller's model.
fn steady_state_error(model_error: bool, observer: bool, noise: f64) -> (f64, f64) {
    let traj = common::short_line();
    let model = SoftArm::default_robot();
    let plant = PlantSettings {
        joint_noise: noise,
        torque_offset: if model_error {
            vec![2.0, -1.5, 0.5, -0.4, 0.3, 0.2]
        } else {
            Vec::new()
        },
        ..PlantSettings::nominal()
    };
    let settings = common::settings(plant, 3.0);
    let sim = Simulation::new(
        Arc::new(if model_error {
            heavier_arm()
        } else {
            SoftArm::default_robot()
        }),
        &common::reference_of(traj),
        &settings,
    )
    .unwrap();
    let mpc = MpcSettings {
        observer: ObserverSettings {
            enabled: observer,
            ..ObserverSettings::default()
        },
        ..MpcSettings::default()
    };
    let target = Target::Track(TrackReference::new(&model, traj).unwrap());
    let mut c = MpcController::new(&model, &mpc, target, 1.0).unwrap();
    let r = sim.run_with(&mut c).unwrap();
    let s = &r.series;
    let t_end = *s.t.last().unwrap();
    let errs: Vec<f64> = (0..s.t.len())
        .filter(|&i| s.t[i] >= t_end - 1.0)
        .map(|i| {
            let (a, b) = (s.tip.row(i), s.reference_tip.row(i));
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        })
        .collect();
    let mean = errs.iter().sum::<f64>() / errs.len() as f64;
    (mean, errs.iter().copied().fold(0.0, f64::max))
}

#[test]
fn the_observer_removes_the_steady_state_error_of_a_model_error() {
    // Without noise: offset-free means no steady-state error at all.
    let (on, _) = steady_state_error(true, true, 0.0);
    let (off, _) = steady_state_error(true, false, 0.0);
    eprintln!("no noise: observer on {on:.2e} m, off {off:.2e} m");
    assert!(on < 1e-4, "with the observer: {on} m");
    assert!(
        off > 2e-3,
        "without the observer the offset must show: {off} m"
    );
}

#[test]
fn with_noise_the_observer_brings_the_error_to_the_noise_floor() {
    let noise = PlantSettings::hardware_like().joint_noise;
    let (floor, _) = steady_state_error(false, true, noise);
    let (on, on_max) = steady_state_error(true, true, noise);
    let (off, _) = steady_state_error(true, false, noise);
    eprintln!(
        "noise {noise} rad: floor {floor:.5} m, observer on {on:.5} m (max {on_max:.5}), off {off:.5} m"
    );
    assert!(
        on < 1.25 * floor + 1e-4,
        "with the observer: {on} m, floor {floor} m"
    );
    assert!(off > 2.5 * floor, "without: {off} m, floor {floor} m");
}
