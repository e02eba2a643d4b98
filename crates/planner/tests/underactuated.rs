//! A robot whose joint 0 has no chambers: the torque the allocation would drop is a checker
//! violation, and the planner constrains it to zero with equality rows (or refuses a backend
//! that cannot take them).

use softplan_model::{RobotModel, Segment, SoftArm};
use softplan_planner::{
    BoundKind, CheckSettings, PlanError, Planner, StartState, Task, TrajectoryView,
    check_trajectory, preset,
};

/// The default arm with joint 0's chambers removed (coordinates 0 and 1 passive).
fn passive_base() -> SoftArm {
    let mut d = SoftArm::default_robot().description().clone();
    match &mut d.segments[0] {
        Segment::SoftJoint(j) => j.chambers.clear(),
        Segment::RigidLink(_) => panic!("the default arm starts with a soft joint"),
    }
    SoftArm::from_description(d, "<passive base>").unwrap()
}

#[test]
fn the_unactuated_directions_are_the_passive_coordinates() {
    let robot = passive_base();
    let dirs = robot.pressure_actuation().unwrap().unactuated_directions();
    assert_eq!(dirs.len(), 2);
    assert_eq!(dirs[0][0].abs(), 1.0);
    assert_eq!(dirs[1][1].abs(), 1.0);
    let full = SoftArm::default_robot();
    assert!(
        full.pressure_actuation()
            .unwrap()
            .unactuated_directions()
            .is_empty()
    );
}

#[test]
fn torque_no_chamber_makes_is_a_checker_violation() {
    let robot = passive_base();
    // Held bent at joint 0: the spring torque there has no chamber to balance it.
    let t = vec![0.0, 0.1];
    let q = vec![vec![0.3, 0.0, 0.2, 0.0, 0.1, 0.0]; 2];
    let jt = TrajectoryView {
        t: &t,
        q: &q,
        qd: None,
        qdd: None,
        p_initial: None,
    };
    let r = check_trajectory(&robot, &jt, &CheckSettings::default()).unwrap();
    assert!(!r.feasible);
    let v = r
        .violations
        .iter()
        .find(|v| v.kind == BoundKind::TorqueResidual)
        .expect("a torque residual violation");
    assert_eq!((v.index, v.name.as_str()), (0, "joint0.u"));
    assert!(v.to_string().contains("torque residual"), "{v}");
    // The default arm at the same configuration makes every torque.
    let full = SoftArm::default_robot();
    let r = check_trajectory(&full, &jt, &CheckSettings::default()).unwrap();
    assert!(
        !r.violations
            .iter()
            .any(|v| v.kind == BoundKind::TorqueResidual)
    );
}

#[test]
fn the_plan_of_a_passive_base_passes_the_checker_including_the_residual() {
    let robot = passive_base();
    let mut file = preset("paper-line").unwrap();
    file.planner.max_steps = 8;
    let (_, _, settings) = file.resolve(&SoftArm::default_robot()).unwrap();
    // At rest where the passive joint balances itself (static torque on joints 0 zero), found
    // by Newton's method on (u0, v0) with the other joints straight.
    let mut data = robot.create_data();
    let mut q = vec![0.0; 6];
    let z = [0.0; 6];
    let tau0 = |q: &[f64], data: &mut softplan_model::Data| {
        let t = softplan_model::algorithms::inverse_dynamics(&robot, data, q, &z, &z).unwrap();
        [t[0], t[1]]
    };
    for _ in 0..20 {
        let f = tau0(&q, &mut data);
        let mut jac = [[0.0; 2]; 2];
        for c in 0..2 {
            let mut qp = q.clone();
            qp[c] += 1e-7;
            let fp = tau0(&qp, &mut data);
            for r in 0..2 {
                jac[r][c] = (fp[r] - f[r]) / 1e-7;
            }
        }
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        q[0] -= (jac[1][1] * f[0] - jac[0][1] * f[1]) / det;
        q[1] -= (-jac[1][0] * f[0] + jac[0][0] * f[1]) / det;
    }
    let f = tau0(&q, &mut data);
    assert!(f[0].abs() + f[1].abs() < 1e-9, "{f:?}");
    let start = StartState::at_rest(&robot, &q).unwrap();
    let goal = [start.tip[0] + 0.1, start.tip[1], start.tip[2] - 0.05];
    let plan = Planner::new(&robot, settings)
        .unwrap()
        .plan(&start, &Task::Goal { goal }, None)
        .unwrap();
    let traj = &plan.trajectory;
    assert!(
        traj.t.len() > 3,
        "the plan made progress: {:?}",
        plan.outcome
    );
    let cs = CheckSettings::default();
    let r = traj.check(&robot, &cs).unwrap();
    assert!(r.feasible, "{:?}", r.violations.first());
    // The passive joint moved from its start, by the dynamics alone, and the tip toward the
    // goal.
    assert!(
        traj.q
            .iter()
            .any(|qk| (qk[0] - q[0]).abs() + (qk[1] - q[1]).abs() > 1e-4),
        "the passive joint stayed at {:?}",
        &q[..2]
    );
    let dist = |p: &[f64; 3]| {
        ((p[0] - goal[0]).powi(2) + (p[1] - goal[1]).powi(2) + (p[2] - goal[2]).powi(2)).sqrt()
    };
    assert!(dist(traj.tip.last().unwrap()) < dist(&start.tip) - 0.01);
}

#[test]
fn a_backend_without_equality_rows_is_refused() {
    let robot = passive_base();
    let mut settings = preset("paper-line").unwrap().planner;
    settings.solver = "nlopt-mma".into();
    if softplan_optim::backend_info("nlopt-mma").is_none() {
        return;
    }
    match Planner::new(&robot, settings) {
        Err(PlanError::EqualityUnsupported {
            solver,
            directions,
            coordinates,
        }) => {
            assert_eq!((solver.as_str(), directions), ("nlopt-mma", 2));
            assert_eq!(coordinates, "joint0.u, joint0.v");
        }
        other => panic!("expected EqualityUnsupported, got {:?}", other.err()),
    }
}

/// The default arm with joint 0's chambers all at the angle of its first one: they make torque
/// about one axis only, so one direction of joint 0 is unactuated.
fn one_angle_base() -> SoftArm {
    let mut d = SoftArm::default_robot().description().clone();
    match &mut d.segments[0] {
        Segment::SoftJoint(j) => {
            let a = j.chambers[0].angle;
            for c in &mut j.chambers {
                c.angle = a;
            }
        }
        Segment::RigidLink(_) => panic!("the default arm starts with a soft joint"),
    }
    SoftArm::from_description(d, "<one-angle base>").unwrap()
}

/// A rest configuration of `robot` where gravity and the spring balance along the unactuated
/// direction `w`: `q = base + s w` with `w . tau(q) = 0`, by the secant method on `s`.
fn balanced(robot: &SoftArm, w: &[f64], base: &[f64]) -> Vec<f64> {
    let mut data = robot.create_data();
    let z = vec![0.0; base.len()];
    let at = |s: f64| -> Vec<f64> { base.iter().zip(w).map(|(b, x)| b + s * x).collect() };
    let mut f = |s: f64| {
        let t =
            softplan_model::algorithms::inverse_dynamics(robot, &mut data, &at(s), &z, &z).unwrap();
        w.iter().zip(t.iter()).map(|(a, b)| a * b).sum::<f64>()
    };
    let (mut s0, mut s1) = (0.0, 0.05);
    let (mut f0, mut f1) = (f(s0), f(s1));
    for _ in 0..50 {
        if f1.abs() < 1e-12 || f1 == f0 {
            break;
        }
        let s2 = s1 - f1 * (s1 - s0) / (f1 - f0);
        (s0, f0, s1) = (s1, f1, s2);
        f1 = f(s1);
    }
    assert!(f1.abs() < 1e-9, "{f1}");
    at(s1)
}

/// Issue 15, item D: an under-actuated trajectory whose knots are each statically balanced along
/// the unactuated direction (zero torque residual at the knots: what the horizon's rows
/// `W tau = 0` enforce) but which moves joint 1 between them: the knot check calls it feasible,
/// the 200 Hz check (`check --rate-hz 200`) reports the residual between the knots with its time
/// and coordinate.
#[test]
fn issue15_resampled_check_reports_the_residual_between_knots() {
    let robot = one_angle_base();
    let dirs = robot.pressure_actuation().unwrap().unactuated_directions();
    assert_eq!(dirs.len(), 1, "{dirs:?}");
    let w = dirs[0].clone();
    let mut knots = softplan_planner::Trajectory::new(&robot, softplan_planner::Sampling::Knots);
    let mut data = robot.create_data();
    let z = vec![0.0; 6];
    for (k, a) in [0.0, 0.15, 0.3].into_iter().enumerate() {
        let q = balanced(&robot, &w, &[0.0, 0.0, a, 0.0, 0.0, 0.0]);
        let s = StartState::at_rest(&robot, &q).unwrap();
        let tip = softplan_model::algorithms::forward_kinematics(&robot, &mut data, &q)
            .unwrap()
            .position;
        knots.push(
            0.2 * k as f64,
            q,
            z.clone(),
            z.clone(),
            s.p.clone(),
            vec![0.0; s.p.len()],
            [tip[0], tip[1], tip[2]],
        );
    }
    let r = knots.check(&robot, &CheckSettings::default()).unwrap();
    assert!(
        !r.violations
            .iter()
            .any(|v| v.kind == BoundKind::TorqueResidual),
        "{:?}",
        r.violations.first()
    );
    let fine = knots.resample(&robot, 200.0).unwrap();
    let r = fine.check(&robot, &CheckSettings::default()).unwrap();
    let residual: Vec<_> = r
        .violations
        .iter()
        .filter(|v| v.kind == BoundKind::TorqueResidual)
        .collect();
    assert!(
        !r.feasible && !residual.is_empty(),
        "{:?}",
        r.violations.first()
    );
    let names = robot.coordinate_names();
    for v in &residual {
        assert!(
            knots.t.iter().all(|&tk| (tk - v.t).abs() > 1e-9),
            "at a knot: {v}"
        );
        assert!(w[v.index].abs() > 1e-9, "{v}: not an unactuated coordinate");
        assert_eq!(v.name, names[v.index]);
        let s = v.to_string();
        assert!(s.contains("torque residual") && s.contains(&v.name), "{s}");
    }
}

/// The planner's plan for an under-actuated arm moves toward the goal. (It used not to move at
/// all: every step's SQP ended at `MaxIterations` at the start, because the l1 merit's penalty
/// never came down from 1 to the size of the torque rows' multipliers, so the constraints'
/// curvature cut every line-search step to a sliver; see `softplan-optim`'s
/// `tests/scaled_equality.rs`.) `the_plan_of_a_passive_base_passes_the_checker_including_the_residual`
/// checks the residual; this checks the motion.
#[test]
fn issue15_underactuated_plan_moves_toward_the_goal() {
    let robot = one_angle_base();
    let w = robot.pressure_actuation().unwrap().unactuated_directions()[0].clone();
    let q = balanced(&robot, &w, &[0.0; 6]);
    let start = StartState::at_rest(&robot, &q).unwrap();
    let mut file = preset("paper-line").unwrap();
    file.planner.max_steps = 6;
    let (_, _, settings) = file.resolve(&SoftArm::default_robot()).unwrap();
    let goal = [start.tip[0] + 0.15, start.tip[1] - 0.1, start.tip[2] - 0.1];
    let plan = Planner::new(&robot, settings)
        .unwrap()
        .plan(&start, &Task::Goal { goal }, None)
        .unwrap();
    let last = plan.trajectory.tip.last().unwrap();
    let dist = |p: &[f64; 3]| {
        ((p[0] - goal[0]).powi(2) + (p[1] - goal[1]).powi(2) + (p[2] - goal[2]).powi(2)).sqrt()
    };
    assert!(dist(last) < dist(&start.tip) - 0.01, "{:?}", plan.outcome);
}

/// Issue 15, item D: static IK tests the residual of the static torque. For joint 0 without
/// chambers, a point whose configurations bend joint 0 under gravity is not statically feasible
/// (the plain IK answer was accepted before); whatever static IK returns holds without residual.
#[test]
fn issue15_static_ik_refuses_an_unbalanced_passive_joint() {
    use softplan_planner::{StaticIkSettings, static_ik};
    let robot = passive_base();
    let mut data = robot.create_data();
    let cs = CheckSettings::default();
    for q in [
        [0.3, 0.0, 0.2, 0.0, 0.1, 0.0],
        [0.2, -0.2, 0.3, 0.1, 0.0, 0.2],
        [-0.4, 0.1, 0.0, 0.3, 0.2, 0.0],
    ] {
        let target = softplan_model::algorithms::forward_kinematics(&robot, &mut data, &q)
            .unwrap()
            .position;
        let target = [target[0], target[1], target[2]];
        match static_ik(&robot, target, None, &StaticIkSettings::default()) {
            Ok(sol) => {
                let t = [0.0];
                let qs = [sol.q.clone()];
                let z = [vec![0.0; 6]];
                let jt = TrajectoryView {
                    t: &t,
                    q: &qs,
                    qd: Some(&z),
                    qdd: Some(&z),
                    p_initial: None,
                };
                let r = check_trajectory(&robot, &jt, &cs).unwrap();
                assert!(
                    !r.violations
                        .iter()
                        .any(|v| v.kind == BoundKind::TorqueResidual),
                    "{q:?}: static IK returned an unbalanced {:?}: {:?}",
                    sol.q,
                    r.violations.first()
                );
            }
            Err(PlanError::NoStaticConfiguration { unbalanced, .. }) => {
                let (name, r) = unbalanced.expect("refused for the residual");
                assert!(name.starts_with("joint0.") && r.abs() > 1e-6, "{name} {r}");
            }
            Err(e) => panic!("{q:?}: {e}"),
        }
    }
    // The fully actuated arm still holds the same points.
    let full = SoftArm::default_robot();
    let q = [0.3, 0.0, 0.2, 0.0, 0.1, 0.0];
    let target = softplan_model::algorithms::forward_kinematics(&full, &mut data, &q)
        .unwrap()
        .position;
    static_ik(
        &full,
        [target[0], target[1], target[2]],
        None,
        &StaticIkSettings::default(),
    )
    .unwrap();
}
