//! Constant chamber pressures settle the plant at the static equilibrium
//! `K q + G(q) = K_prs p`, solved here independently of the integrator by Newton's method on the
//! model's gravity torques (Jacobian by central differences).

mod common;

use softplan_model::{RobotModel, SoftArm, algorithms};
use softplan_sim::{IntegratorSettings, PlantState, ValveSettings};

/// Newton on `F(q) = K q + G(q) - K_prs p`.
fn equilibrium(arm: &SoftArm, p: &[f64]) -> Vec<f64> {
    let n = arm.nq();
    let mut d = arm.create_data();
    let k = arm.passive().unwrap().stiffness.clone();
    let mut tau_p = vec![0.0; n];
    arm.actuation().unwrap().torque(p, &mut tau_p);
    let f = |q: &[f64], d: &mut softplan_model::Data| -> Vec<f64> {
        let g = algorithms::gravity(arm, d, q).unwrap().clone();
        (0..n).map(|i| k[i] * q[i] + g[i] - tau_p[i]).collect()
    };
    let mut q = vec![0.0; n];
    for _ in 0..50 {
        let r = f(&q, &mut d);
        let norm: f64 = r.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm < 1e-12 {
            break;
        }
        let h = 1e-6;
        let mut jac = nalgebra::DMatrix::zeros(n, n);
        for j in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[j] += h;
            qm[j] -= h;
            let (fp, fm) = (f(&qp, &mut d), f(&qm, &mut d));
            for i in 0..n {
                jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
            }
        }
        let dq = jac.lu().solve(&nalgebra::DVector::from_vec(r)).unwrap();
        for i in 0..n {
            q[i] -= dq[i];
        }
    }
    q
}

fn settle(integrator: IntegratorSettings, steps: usize) -> (Vec<f64>, Vec<f64>) {
    let arm = SoftArm::default_robot();
    // Pressures that hold a bent configuration, perturbed, so the equilibrium is not a
    // configuration the allocation produced.
    let mut d = arm.create_data();
    let q_hold = [0.3, -0.2, 0.5, 0.1, -0.2, 0.3];
    let tau = algorithms::inverse_dynamics(&arm, &mut d, &q_hold, &[0.0; 6], &[0.0; 6])
        .unwrap()
        .clone();
    let mut p = vec![0.0; 12];
    arm.actuation().unwrap().allocate(tau.as_slice(), &mut p);
    for (i, x) in p.iter_mut().enumerate() {
        *x += 5e3 * ((i as f64) * 1.7).sin();
    }
    let q_star = equilibrium(&arm, &p);
    let plant = common::plant(arm, &ValveSettings::Lag, integrator);
    let mut pd = plant.create_data();
    let mut state = PlantState {
        q: vec![0.0; 6],
        qd: vec![0.0; 6],
        p: p.clone(),
    };
    let dt = 1e-3;
    for k in 0..steps {
        plant
            .step(&mut pd, &mut state, &p, k as f64 * dt, dt)
            .unwrap();
    }
    assert!(state.qd.iter().all(|v| v.abs() < 1e-7), "{:?}", state.qd);
    (state.q, q_star)
}

#[test]
fn rk4_settles_at_the_independent_equilibrium() {
    let (q, q_star) = settle(IntegratorSettings::rk4(), 25_000);
    for i in 0..6 {
        assert!(
            (q[i] - q_star[i]).abs() < 1e-7,
            "{i}: {} vs {}",
            q[i],
            q_star[i]
        );
    }
    // The equilibrium is a real bend, not the start.
    assert!(q_star.iter().map(|x| x.abs()).sum::<f64>() > 0.5);
}

#[test]
fn semi_implicit_euler_settles_at_the_independent_equilibrium() {
    let (q, q_star) = settle(IntegratorSettings::fast(), 25_000);
    for i in 0..6 {
        assert!(
            (q[i] - q_star[i]).abs() < 1e-7,
            "{i}: {} vs {}",
            q[i],
            q_star[i]
        );
    }
}

#[test]
fn the_default_energy_guarded_integrator_settles_at_the_independent_equilibrium() {
    // The guard only ever scales velocities down, so it cannot move the fixed point, but the last
    // approach is slower than rk4's (measured: 2e-7 rad off after 25 s, 7e-8 after 100 s).
    let (q, q_star) = settle(IntegratorSettings::default(), 100_000);
    for i in 0..6 {
        assert!(
            (q[i] - q_star[i]).abs() < 1e-7,
            "{i}: {} vs {}",
            q[i],
            q_star[i]
        );
    }
}
