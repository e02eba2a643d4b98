//! The paper's presets plan to the goal, and the plans pass the feasibility checker at their
//! knots and resampled at 200 Hz; the trajectory round-trips through JSON.

use softplan_model::SoftArm;
use softplan_planner::{
    CheckSettings, OutcomeKind, PlanOutcome, Planner, SCHEMA_VERSION, Sampling, Trajectory, preset,
};

fn plan(
    name: &str,
) -> (
    SoftArm,
    softplan_planner::Plan,
    softplan_planner::PlannerSettings,
) {
    let robot = SoftArm::default_robot();
    let (start, task, settings) = preset(name).unwrap().resolve(&robot).unwrap();
    let plan = Planner::new(&robot, settings.clone())
        .unwrap()
        .plan(&start, &task, None)
        .unwrap();
    (robot, plan, settings)
}

#[test]
fn paper_line_reaches_the_goal_and_is_feasible_at_knots_and_200_hz() {
    let (robot, plan, settings) = plan("paper-line");
    assert_eq!(
        plan.outcome,
        PlanOutcome::Reached,
        "{}",
        plan.summary().message
    );
    let s = plan.summary();
    assert!(s.final_distance_m <= settings.epsilon_m);
    assert_eq!(s.steps + 1, plan.trajectory.len());
    assert!((s.duration_s - s.steps as f64 * settings.dt_s).abs() < 1e-9);
    // Robot time comparable with the paper's 4.3 s (same order; the model differs).
    assert!(
        s.duration_s > 2.0 && s.duration_s < 10.0,
        "{} s",
        s.duration_s
    );
    let cs = CheckSettings::default();
    let knots = plan.trajectory.check(&robot, &cs).unwrap();
    assert!(
        knots.feasible,
        "{:?}",
        &knots.violations[..knots.violations.len().min(3)]
    );
    // The checker recomputes exactly the planned pressures at the knots.
    for (a, b) in knots.pressures.iter().zip(&plan.trajectory.pressures) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-6 * 310e3);
        }
    }
    let fine = plan.trajectory.resample(&robot, 200.0).unwrap();
    assert_eq!(fine.sampling, Sampling::QuinticHermite);
    assert!((fine.t[1] - fine.t[0] - 0.005).abs() < 1e-12);
    assert_eq!(*fine.t.last().unwrap(), *plan.trajectory.t.last().unwrap());
    let r = fine.check(&robot, &cs).unwrap();
    assert!(
        r.feasible,
        "{:?}",
        &r.violations[..r.violations.len().min(3)]
    );
    // The resampling passes through every knot exactly (knots are every 20th sample).
    for (k, q) in plan.trajectory.q.iter().enumerate() {
        let j = (k * 20).min(fine.len() - 1);
        for (a, b) in q.iter().zip(&fine.q[j]) {
            assert!((a - b).abs() < 1e-12);
        }
        for (a, b) in plan.trajectory.pressures[k].iter().zip(&fine.pressures[j]) {
            assert!((a - b).abs() < 1e-6, "pressures at knot {k}");
        }
    }
}

#[test]
fn paper_line_json_and_csv_round_trip() {
    let (_robot, plan, _) = plan("paper-line");
    let json = plan.trajectory.to_json().unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    for key in [
        "schema_version",
        "t",
        "q",
        "qd",
        "qdd",
        "pressures",
        "p_dot",
        "tip",
        "summary",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    let s = &v["summary"];
    for key in [
        "outcome",
        "duration_s",
        "final_distance_m",
        "solver",
        "steps",
        "timing",
        "margins",
        "per_step",
    ] {
        assert!(s.get(key).is_some(), "missing summary key {key}");
    }
    assert_eq!(s["outcome"], "reached");
    assert_eq!(v["schema_version"], SCHEMA_VERSION);
    assert_eq!(v["pressures"][0].as_array().unwrap().len(), 12);
    let back = Trajectory::from_json_str(&json, "<test>").unwrap();
    assert_eq!(back, plan.trajectory);
    let bad = json.replacen("\"schema_version\": 2", "\"schema_version\": 99", 1);
    assert_ne!(bad, json);
    assert!(Trajectory::from_json_str(&bad, "<test>").is_err());
    let csv = plan.trajectory.to_csv();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 3 * 6 + 2 * 12 + 3);
    assert_eq!(header[0], "t [s]");
    assert_eq!(header[1], "q.joint0.u [rad]");
    assert_eq!(lines.count(), plan.trajectory.len());
}

#[test]
fn paper_circle_goes_around_and_back() {
    let (robot, plan, _) = plan("paper-circle");
    assert_eq!(
        plan.summary().outcome,
        OutcomeKind::Reached,
        "{}",
        plan.summary().message
    );
    let s = plan.summary();
    // It visited every way point: the last target index is the last way point.
    assert_eq!(s.per_step.last().unwrap().target, 15);
    // The paper's circle: centre [-0.288, 0.138, 0.288], so the tip passes near y = -0.012 (the
    // way points near y = 0, whose plain IK answers need pressures below p_min).
    let min_y = plan
        .trajectory
        .tip
        .iter()
        .map(|t| t[1])
        .fold(f64::INFINITY, f64::min);
    assert!(min_y < 0.01, "lowest tip y {min_y}");
    // Measured 37.0 s (370 steps) against the paper's 18.9 s; a change here is a planner change.
    assert!(
        s.duration_s > 18.0 && s.duration_s < 60.0,
        "{} s",
        s.duration_s
    );
    let cs = CheckSettings::default();
    assert!(plan.trajectory.check(&robot, &cs).unwrap().feasible);
    assert!(
        plan.trajectory
            .resample(&robot, 200.0)
            .unwrap()
            .check(&robot, &cs)
            .unwrap()
            .feasible
    );
}
