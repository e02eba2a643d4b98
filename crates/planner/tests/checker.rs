//! The feasibility checker on its own: any joint trajectory, with or without velocities and
//! accelerations; every violated bound reported with time, joint or chamber, and amount.

use softplan_model::SoftArm;
use softplan_planner::{
    BoundKind, CheckSettings, PlanError, Quantity, RateLimit, TrajectoryView, check_trajectory,
};

#[test]
fn a_trajectory_at_rest_is_feasible_with_zero_rates() {
    let robot = SoftArm::default_robot();
    let t: Vec<f64> = (0..5).map(|i| 0.1 * i as f64).collect();
    let q = vec![vec![0.3, -0.4, 0.4, 0.0, 0.1, 0.0]; 5];
    let jt = TrajectoryView {
        t: &t,
        q: &q,
        qd: None,
        qdd: None,
        p_initial: None,
    };
    let r = check_trajectory(&robot, &jt, &CheckSettings::default()).unwrap();
    assert!(r.feasible, "{:?}", r.violations);
    assert_eq!(r.samples, 5);
    assert!(r.p_dot.iter().flatten().all(|v| v.abs() < 1e-6));
    assert!(r.margins.pressure_min_pa > 0.0 && r.margins.rate_upper > 0.0);
}

#[test]
fn every_violated_bound_is_reported_with_time_name_and_amount() {
    let robot = SoftArm::default_robot();
    let t = vec![0.0, 0.1, 0.2];
    // Sample 1 is bent far past what 310 kPa holds, and past joint1.u's limit.
    let q = vec![
        vec![0.3, -0.4, 0.4, 0.0, 0.1, 0.0],
        vec![0.85, 0.85, 1.6, 1.5, 1.5, 1.5],
        vec![0.3, -0.4, 0.4, 0.0, 0.1, 0.0],
    ];
    let zero = vec![vec![0.0; 6]; 3];
    let jt = TrajectoryView {
        t: &t,
        q: &q,
        qd: Some(&zero),
        qdd: Some(&zero),
        p_initial: None,
    };
    let r = check_trajectory(&robot, &jt, &CheckSettings::default()).unwrap();
    assert!(!r.feasible);
    let j = r
        .violations
        .iter()
        .find(|v| v.kind == BoundKind::JointUpper)
        .expect("joint limit violation");
    assert_eq!((j.sample, j.name.as_str()), (1, "joint1.u"));
    assert!((j.amount - (1.6 - 90f64.to_radians())).abs() < 1e-9);
    assert!((j.t - 0.1).abs() < 1e-12);
    let p = r
        .violations
        .iter()
        .find(|v| v.kind == BoundKind::PressureMax)
        .expect("pressure violation");
    assert!(p.value > 310e3 && (p.amount - (p.value - 310e3)).abs() < 1e-6);
    // Jumping there and back in 0.1 s also breaks the lag bound at samples 1 and 2.
    assert!(
        r.violations
            .iter()
            .any(|v| v.kind == BoundKind::CommandMax && v.sample == 1)
    );
    assert!(r.violations.iter().any(|v| v.sample == 2));
    // Every report line names the time, the chamber or joint, and the amount.
    let line = p.to_string();
    assert!(
        line.contains("t = 0.100 s") && line.contains(&p.name) && line.contains("Pa"),
        "{line}"
    );
    // The same motion against a constant box reports rate violations instead.
    let cs = CheckSettings {
        rate_limit: RateLimit::ConstantBox {
            rate_pa_s: Some(1e5),
        },
        ..Default::default()
    };
    let r = check_trajectory(&robot, &jt, &cs).unwrap();
    assert!(r.violations.iter().any(|v| v.kind == BoundKind::RateMax));
    assert!(!r.violations.iter().any(|v| v.kind == BoundKind::CommandMax));
}

#[test]
fn bad_input_is_an_error() {
    let robot = SoftArm::default_robot();
    let t = vec![0.0, 0.0];
    let q = vec![vec![0.0; 6]; 2];
    let jt = TrajectoryView {
        t: &t,
        q: &q,
        qd: None,
        qdd: None,
        p_initial: None,
    };
    assert!(check_trajectory(&robot, &jt, &CheckSettings::default()).is_err());
    let t = vec![0.0, 0.1];
    let q = vec![vec![0.0; 5]; 2];
    let jt = TrajectoryView {
        t: &t,
        q: &q,
        qd: None,
        qdd: None,
        p_initial: None,
    };
    assert!(check_trajectory(&robot, &jt, &CheckSettings::default()).is_err());
}

#[test]
fn non_finite_values_are_violations_and_margins_do_not_hide_them() {
    let robot = SoftArm::default_robot();
    let t = vec![0.0, 0.1, 0.2];
    let q = vec![vec![0.3, -0.4, 0.4, 0.0, 0.1, 0.0]; 3];
    // A velocity of 1e160 rad/s overflows the inverse dynamics (qd^2) into NaN pressures.
    let mut qd = vec![vec![0.0; 6]; 3];
    qd[1][2] = 1e160;
    let qdd = vec![vec![0.0; 6]; 3];
    let jt = TrajectoryView {
        t: &t,
        q: &q,
        qd: Some(&qd),
        qdd: Some(&qdd),
        p_initial: None,
    };
    let r = check_trajectory(&robot, &jt, &CheckSettings::default()).unwrap();
    assert!(!r.feasible, "NaN pressures must not pass");
    let v = r
        .violations
        .iter()
        .find(|v| matches!(v.kind, BoundKind::NonFinite(Quantity::Pressure)))
        .expect("a non-finite pressure violation");
    assert_eq!(v.sample, 1);
    assert!((v.t - 0.1).abs() < 1e-12);
    let line = v.to_string();
    assert!(
        line.contains("sample 1") && line.contains("pressure") && line.contains("not finite"),
        "{line}"
    );
    assert!(r.pressures[1].iter().any(|p| !p.is_finite()));
    for m in [
        r.margins.pressure_min_pa,
        r.margins.pressure_max_pa,
        r.margins.rate_lower,
        r.margins.rate_upper,
    ] {
        assert!(m.is_nan(), "a margin of {m} hides the NaN");
    }
    // A NaN angle is named as such, at its sample and coordinate.
    let mut q = q.clone();
    q[2][4] = f64::NAN;
    let jt = TrajectoryView {
        t: &t,
        q: &q,
        qd: None,
        qdd: None,
        p_initial: None,
    };
    let r = check_trajectory(&robot, &jt, &CheckSettings::default()).unwrap();
    assert!(!r.feasible);
    assert!(
        r.violations
            .iter()
            .any(|v| v.kind == BoundKind::NonFinite(Quantity::Q) && v.sample == 2 && v.index == 4)
    );
    assert!(r.margins.joint_rad.is_nan());
}

#[test]
fn an_empty_trajectory_is_refused() {
    let robot = SoftArm::default_robot();
    let jt = TrajectoryView {
        t: &[],
        q: &[],
        qd: None,
        qdd: None,
        p_initial: None,
    };
    let e = check_trajectory(&robot, &jt, &CheckSettings::default()).unwrap_err();
    assert!(matches!(e, PlanError::EmptyTrajectory), "{e}");
}
