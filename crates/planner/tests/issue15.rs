//! Regression tests of issue 15 ("Sound and hardened"), one per defect, named after it.

use softplan_model::SoftArm;
use softplan_planner::{CheckSettings, Planner, StartState, Task, preset};

/// A start moving at 3 rad/s: every plan step keeps the lag bound at 200 Hz, also right after
/// the first knots where the start's motion still drives the spline (the sub-step rate rows
/// differentiate the pressure to fourth order inside each interval; the second-order stencil
/// missed the curvature there by 5 kPa).
#[test]
fn issue15_moving_start_lag_bound() {
    let robot = SoftArm::default_robot();
    let q = [
        0.3709727216831285,
        -0.4823278104545044,
        0.39600446894701274,
        -0.013774137458482553,
        0.09793112267151725,
        0.012257434181417785,
    ];
    let goal = [-0.075, 0.769, 0.541];
    let mut file = preset("paper-line").unwrap();
    file.planner.max_steps = 3;
    let (_, _, settings) = file.resolve(&robot).unwrap();
    let planner = Planner::new(&robot, settings).unwrap();
    for qd in [
        [0.0, -3.0, 3.0, 0.0, 0.0, 0.0],
        [-3.0, 0.0, 3.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 3.0, 0.0, 0.0, 0.0],
    ] {
        let start = StartState::new(&robot, &q, &qd).unwrap();
        let plan = planner.plan(&start, &Task::Goal { goal }, None).unwrap();
        assert_eq!(plan.trajectory.len(), 4, "{qd:?}: {:?}", plan.outcome);
        let fine = plan.trajectory.resample(&robot, 200.0).unwrap();
        let report = fine.check(&robot, &CheckSettings::default()).unwrap();
        assert!(
            report.feasible,
            "{qd:?}: {:?} (margins {:?})",
            report.violations.first(),
            report.margins
        );
    }
}

/// A start whose torque no chamber can make (joint 0 of this arm has no chambers, and the start
/// holds it bent) is infeasible: `StartState::violations` names the torque residual, and the
/// planner refuses the start.
#[test]
fn issue15_start_violations_include_the_torque_residual() {
    use softplan_model::Segment;
    use softplan_planner::{BoundKind, PlanError};
    let mut d = SoftArm::default_robot().description().clone();
    match &mut d.segments[0] {
        Segment::SoftJoint(j) => j.chambers.clear(),
        Segment::RigidLink(_) => panic!("the default arm starts with a soft joint"),
    }
    let robot = SoftArm::from_description(d, "<passive base>").unwrap();
    let start = StartState::new(&robot, &[0.3, 0.0, 0.2, 0.0, 0.1, 0.0], &[0.0; 6]).unwrap();
    let v = start.violations(&robot);
    assert!(
        v.iter()
            .any(|x| x.kind == BoundKind::TorqueResidual && x.name == "joint0.u"),
        "{v:?}"
    );
    let mut file = preset("paper-line").unwrap();
    file.planner.max_steps = 1;
    let (_, _, settings) = file.resolve(&SoftArm::default_robot()).unwrap();
    let planner = Planner::new(&robot, settings).unwrap();
    let e = planner
        .plan(&start, &Task::Goal { goal: start.tip }, None)
        .unwrap_err();
    assert!(matches!(e, PlanError::InfeasibleStart { .. }), "{e}");
    // The same configuration on the fully actuated arm is a feasible start.
    let full = SoftArm::default_robot();
    let ok = StartState::new(&full, &[0.3, 0.0, 0.2, 0.0, 0.1, 0.0], &[0.0; 6]).unwrap();
    assert!(ok.violations(&full).is_empty());
}

fn task_err(text: &str) -> String {
    match softplan_planner::TaskFile::from_toml_str(text, "task.toml") {
        Ok(f) => panic!("accepted: {f:?}"),
        Err(e) => e.to_string(),
    }
}

const START: &str = "name = \"x\"\n[start]\nposition = [-0.769, 0.075, 0.541]\n";

/// Item A: every fixed-size array of a task file is length-checked (the reader took the first
/// three of `position = [a, b, c, d]`); the error names the file, the key path, the length found
/// and the one expected.
#[test]
fn issue15_task_file_arrays_of_the_wrong_length_are_refused() {
    let goal = "[task]\nkind = \"goal\"\ngoal = [-0.075, 0.769, 0.541]\n";
    let cases = [
        (
            format!("name = \"x\"\n[start]\nposition = [-0.769, 0.075, 0.541, 0.5]\n{goal}"),
            "start.position",
            4,
        ),
        (
            format!("{START}[task]\nkind = \"goal\"\ngoal = [0.1, 0.2, 0.3, 0.4]\n"),
            "task.goal",
            4,
        ),
        (
            format!("{START}[task]\nkind = \"goal\"\ngoal = [0.1, 0.2]\n"),
            "task.goal",
            2,
        ),
        (
            format!(
                "{START}[task]\nkind = \"waypoints\"\npoints = [[0.1, 0.2, 0.3], [0.1, 0.2, 0.3, 0.4]]\n"
            ),
            "task.points[1]",
            4,
        ),
        (
            format!(
                "{START}[task]\nkind = \"circle\"\ncentre = [0, 0, 0.5]\nradius_m = 0.1\n\
                 normal = [0, 0, 1, 0]\ncount = 8\nstart = [0.1, 0, 0.5]\n"
            ),
            "task.normal",
            4,
        ),
        (
            format!(
                "{START}[task]\nkind = \"circle\"\ncentre = [0, 0, 0.5, 9]\nradius_m = 0.1\n\
                 count = 8\nstart = [0.1, 0, 0.5]\n"
            ),
            "task.centre",
            4,
        ),
        (
            format!("{START}{goal}[planner.weights]\nh = [1.0, 2.0, 3.0, 4.0]\n"),
            "planner.weights.h",
            4,
        ),
    ];
    for (text, key, found) in cases {
        let m = task_err(&text);
        assert!(m.contains("task.toml"), "no file in {m}");
        assert!(m.contains(&format!("in `{key}`")), "no `{key}` in {m}");
        assert!(m.contains(&found.to_string()), "no length {found} in {m}");
        assert!(m.contains('3'), "no expected length in {m}");
    }
}

/// Item 13 (rest): a type error in `[task]` points at the key, not at the `[task]` header.
#[test]
fn issue15_task_type_error_points_at_the_key() {
    let m = task_err(&format!(
        "{START}[task]\nkind = \"circle\"\ncentre = [0, 0, 0.5]\nradius_m = \"x\"\ncount = 8\n\
         start = [0.1, 0, 0.5]\n"
    ));
    assert!(
        m.contains("in `task.radius_m`") && m.contains("invalid type"),
        "{m}"
    );
    assert!(m.contains("line 7"), "{m}");
    let m = task_err(&format!(
        "{START}[task]\nkind = \"goal\"\ngoal = \"here\"\n"
    ));
    assert!(m.contains("in `task.goal`"), "{m}");
    let m = task_err(&format!(
        "{START}[task]\nkind = \"goal\"\ngoal = [0.1, 0.2, 0.3]\nradius_m = 1.0\n"
    ));
    assert!(
        m.contains("unknown field `radius_m`") && m.contains("`task`"),
        "{m}"
    );
    let m = task_err(&format!(
        "{START}[task]\nkind = \"circle\"\ncentre = [0, 0, 0.5]\n"
    ));
    assert!(m.contains("missing field `radius_m`"), "{m}");
    let m = task_err(&format!(
        "{START}[task]\nkind = \"goal\"\ngoal = [0.1, 0.2, 0.3]\n[planner]\nepsilon_m = \"x\"\n"
    ));
    assert!(m.contains("in `planner.epsilon_m`"), "{m}");
}

/// Item 13 (rest): a partial `[planner.weights]` keeps the omitted fields' defaults.
#[test]
fn issue15_partial_weights_keep_their_defaults() {
    let text = format!(
        "{START}[task]\nkind = \"goal\"\ngoal = [-0.075, 0.769, 0.541]\n[planner.weights]\nq = 7.0\n"
    );
    let f = softplan_planner::TaskFile::from_toml_str(&text, "task.toml").unwrap();
    let d = softplan_planner::Weights::default();
    assert_eq!(f.planner.weights.tip, [7.0; 3]);
    assert_eq!(f.planner.weights.r, d.r);
    assert_eq!(f.planner.weights.h, d.h);
    let text = format!(
        "{START}[task]\nkind = \"goal\"\ngoal = [-0.075, 0.769, 0.541]\n[planner.weights]\nr = [1, 2, 3, 4, 5, 6]\n"
    );
    let f = softplan_planner::TaskFile::from_toml_str(&text, "task.toml").unwrap();
    assert_eq!(f.planner.weights.tip, d.tip);
    assert_eq!(f.planner.weights.h, d.h);
    assert_eq!(f.planner.weights.r.len(), 6);
    // The way points and circles of the shipped examples still read and round-trip.
    for name in ["line", "circle", "circle_radial", "waypoints"] {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples")
            .join(format!("{name}.toml"));
        let f = softplan_planner::TaskFile::from_path(&p).unwrap();
        let back =
            softplan_planner::TaskFile::from_toml_str(&f.to_toml().unwrap(), "back").unwrap();
        assert_eq!(f, back, "{name}");
    }
}

/// Item A: a trajectory JSON whose `tip` rows have 4 numbers is refused, naming the row.
#[test]
fn issue15_trajectory_json_tip_of_the_wrong_length_is_refused() {
    let robot = SoftArm::default_robot();
    let mut file = preset("paper-line").unwrap();
    file.planner.max_steps = 2;
    let (start, task, settings) = file.resolve(&robot).unwrap();
    let plan = Planner::new(&robot, settings)
        .unwrap()
        .plan(&start, &task, None)
        .unwrap();
    let json = plan.trajectory.to_json().unwrap();
    softplan_planner::Trajectory::from_json_str(&json, "plan.json").unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let mut v2 = v.clone();
    v2["tip"][1]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!(1.0));
    let text = serde_json::to_string_pretty(&v2).unwrap();
    let e = softplan_planner::Trajectory::from_json_str(&text, "plan.json")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("plan.json") && e.contains("in `tip[1]`") && e.contains("invalid length 4"),
        "{e}"
    );
    // A version-1 "trajectory" that is a JSON array (serde reads a struct from a sequence) is an
    // error, not a panic of the version-1 migration (found by the trajectory_json corpus).
    for text in ["[1]", "[1, 2]", "{\"schema_version\": 1, \"summary\": 5}"] {
        assert!(
            softplan_planner::Trajectory::from_json_str(text, "x.json").is_err(),
            "{text}"
        );
    }
}

/// Item E (found by probing): a weight of 1e300 was accepted and stalled the plan at step 0 (the
/// cost overflowed); a start moving at 1e300 rad/s was accepted and the plan failed with NaN.
#[test]
fn issue15_huge_weights_and_start_velocities_are_refused() {
    let text = format!(
        "{START}[task]\nkind = \"goal\"\ngoal = [-0.075, 0.769, 0.541]\n[planner.weights]\nq = 1e300\n"
    );
    let f = softplan_planner::TaskFile::from_toml_str(&text, "task.toml").unwrap();
    let robot = SoftArm::default_robot();
    let e = f.resolve(&robot).unwrap_err().to_string();
    assert!(
        e.contains("weights.tip") && e.contains("1e300") && e.contains("1e12"),
        "{e}"
    );
    let text = "name = \"x\"\n[start]\nq = [0, 0, 0, 0, 0, 0]\nqd = [1e300, 0, 0, 0, 0, 0]\n\
                [task]\nkind = \"goal\"\ngoal = [-0.075, 0.769, 0.541]\n";
    let f = softplan_planner::TaskFile::from_toml_str(text, "task.toml").unwrap();
    match f.resolve(&robot) {
        Err(softplan_planner::PlanError::InfeasibleStart { violations }) => assert!(
            violations
                .iter()
                .any(|v| matches!(v.kind, softplan_planner::BoundKind::NonFinite(_))),
            "{violations:?}"
        ),
        other => panic!("expected an infeasible start, got {:?}", other.err()),
    }
}
