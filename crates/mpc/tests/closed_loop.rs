//! The closed-loop replanner's real-time rules (latency, budget and fallback) and its
//! disturbance observer.

mod common;

use softplan_model::{RobotModel, SoftArm, algorithms};
use softplan_mpc::{MomentumObserver, MpcController, MpcSettings, Target, TrackReference};
use softplan_sim::{OuterController, PlantSettings, SimError, Simulation, TickInput};

/// Records what the wrapped replanner computed and what it sent at every tick.
struct Recorder<'a> {
    inner: MpcController<'a>,
    computed: Vec<Vec<f64>>,
    sent: Vec<Vec<f64>>,
    measured_p: Vec<Vec<f64>>,
}

impl OuterController for Recorder<'_> {
    fn tick(&mut self, input: &TickInput<'_>, p_ref: &mut [f64]) -> Result<(), SimError> {
        self.inner.tick(input, p_ref)?;
        self.computed.push(
            self.inner
                .last_command()
                .map(<[f64]>::to_vec)
                .unwrap_or_default(),
        );
        self.sent.push(p_ref.to_vec());
        self.measured_p.push(input.p_meas.to_vec());
        Ok(())
    }
    fn summary(&self) -> Option<softplan_sim::ControllerSummary> {
        self.inner.summary()
    }
}

fn short_sim() -> Simulation {
    Simulation::new(
        common::arm(),
        &common::reference_of(common::short_line()),
        &common::settings(PlantSettings::nominal(), 0.0),
    )
    .unwrap()
}

#[test]
fn the_command_of_tick_k_is_applied_at_tick_k_plus_latency() {
    let sim = short_sim();
    let model = sim.model().clone();
    for latency in [0usize, 1, 2] {
        let mpc = MpcSettings {
            latency_ticks: latency,
            ..MpcSettings::default()
        };
        let target =
            Target::Track(TrackReference::new(model.as_ref(), common::short_line()).unwrap());
        let mut rec = Recorder {
            inner: MpcController::new(model.as_ref(), &mpc, target, 1.0).unwrap(),
            computed: Vec::new(),
            sent: Vec::new(),
            measured_p: Vec::new(),
        };
        let r = sim.run_with(&mut rec).unwrap();
        assert!(r.summary.joint_ticks > 40);
        for k in 0..latency {
            // Before anything computed arrives, the start's measured pressures are held.
            assert_eq!(
                rec.sent[k], rec.measured_p[0],
                "latency {latency}, tick {k}"
            );
        }
        for k in 0..100 {
            assert_eq!(
                rec.sent[k + latency],
                rec.computed[k],
                "latency {latency}: the command computed at tick {k} must be sent at tick {}",
                k + latency
            );
        }
        // A different latency changes what is sent (the rule is not vacuous).
        if latency > 0 {
            assert_ne!(rec.sent[latency + 5], rec.computed[latency + 5]);
        }
    }
}

#[test]
fn a_solve_over_budget_falls_back_and_is_counted() {
    let sim = short_sim();
    let traj = common::short_line();
    let tight = MpcSettings {
        max_iterations: 1,
        ..MpcSettings::default()
    };
    let r = common::run_mpc_on(&sim, traj, &tight);
    let c = r.controller.unwrap();
    assert_eq!(c.solves, r.summary.joint_ticks);
    assert!(
        c.fallbacks > 0,
        "a one-iteration budget must run over: {c:?}"
    );
    assert!(c.iterations_max <= 1);
    assert!((c.fallback_fraction - c.fallbacks as f64 / c.solves as f64).abs() < 1e-15);
    // Reproducible: the fallback decision is the iteration budget, not the clock.
    let again = common::run_mpc_on(&sim, traj, &tight);
    assert_eq!(again.controller.unwrap().fallbacks, c.fallbacks);
    assert_eq!(again.series.tip, r.series.tip);
    // The default budget needs no fallback on the nominal plant.
    let nominal = common::run_mpc_on(&sim, traj, &MpcSettings::default());
    let c = nominal.controller.unwrap();
    assert_eq!(c.fallbacks, 0, "{c:?}");
    assert!(c.solve_time_median_s > 0.0 && c.solve_time_median_s <= c.solve_time_p99_s);
    assert!(c.solve_time_p99_s <= c.solve_time_max_s);
}

#[test]
fn the_momentum_observer_finds_a_constant_torque_offset() {
    // The arm at rest at the line's start holding its static pressures; at t = 0 a constant
    // generalized force `d` appears. Integrate the true dynamics finely and feed the observer
    // the exact state at 200 Hz: its estimate must converge to `d`.
    let arm = SoftArm::default_robot();
    let act = arm.actuation().unwrap();
    let nq = arm.nq();
    let q_start = common::line().q[0].clone();
    let mut data = arm.create_data();
    let p = algorithms::static_pressures(&arm, &mut data, &q_start)
        .unwrap()
        .as_slice()
        .to_vec();
    let mut tau = vec![0.0; nq];
    act.torque(&p, &mut tau);
    let d_true: Vec<f64> = (0..nq)
        .map(|i| 0.05 * (i as f64 + 1.0) * (-1f64).powi(i as i32))
        .collect();
    let mut obs = MomentumObserver::new(nq, 3.0);
    let (mut q, mut v) = (q_start.clone(), vec![0.0; nq]);
    let (dt, sub) = (0.005, 100);
    let h = dt / sub as f64;
    let total: Vec<f64> = (0..nq).map(|i| tau[i] + d_true[i]).collect();
    obs.update(&arm, act, &mut data, &q, &v, &p, dt).unwrap();
    for i in 0..nq {
        assert!(
            obs.disturbance()[i].abs() < 1e-6,
            "at rest the residual is zero"
        );
    }
    for _ in 0..400 {
        for _ in 0..sub {
            let a = algorithms::forward_dynamics(&arm, &mut data, &q, &v, &total)
                .unwrap()
                .as_slice()
                .to_vec();
            for i in 0..nq {
                v[i] += h * a[i];
                q[i] += h * v[i];
            }
        }
        obs.update(&arm, act, &mut data, &q, &v, &p, dt).unwrap();
    }
    for i in 0..nq {
        let e = (obs.disturbance()[i] - d_true[i]).abs();
        assert!(
            e < 0.02 * d_true[i].abs() + 1e-3,
            "coordinate {i}: {:?} vs {d_true:?}",
            obs.disturbance()
        );
    }
}

#[test]
fn bad_settings_are_named() {
    let arm = SoftArm::default_robot();
    let bad = MpcSettings {
        knot_dt_s: -0.1,
        ..MpcSettings::default()
    };
    let err = MpcController::new(
        &arm,
        &bad,
        Target::Goal {
            points: vec![[0.0; 3]],
        },
        1.0,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("mpc.knot_dt_s"), "{err}");
    let err = MpcController::new(
        &arm,
        &MpcSettings::default(),
        Target::Goal { points: vec![] },
        1.0,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("target.points"), "{err}");
}
