//! Task files, presets, the circle generator and their typed errors.

use softplan_model::SoftArm;
use softplan_planner::{Circle, PRESETS, PlanError, Task, TaskFile, TaskSpec, preset};

#[test]
fn presets_have_the_papers_numbers_and_round_trip_through_toml() {
    let line = preset("paper-line").unwrap();
    assert_eq!(line.start.position, Some([-0.769, 0.075, 0.541]));
    assert_eq!(
        line.task,
        TaskSpec::Goal {
            goal: [-0.075, 0.769, 0.541]
        }
    );
    let p = &line.planner;
    assert_eq!((p.horizon_s, p.dt_s, p.knots()), (0.3, 0.1, 3));
    assert_eq!(p.weights.tip, [5.0; 3]);
    assert_eq!(p.weights.r_diag(6), vec![10.0; 6]);
    assert_eq!(p.weights.h, [5.0; 3]);
    for name in PRESETS {
        let f = preset(name).unwrap();
        let text = f.to_toml().unwrap();
        let back = TaskFile::from_toml_str(&text, name).unwrap();
        assert_eq!(back, f, "{name}");
        assert!(f.task.build(&SoftArm::default_robot()).is_ok());
    }
    assert!(matches!(
        preset("nope"),
        Err(PlanError::UnknownPreset { .. })
    ));
}

#[test]
fn a_minimal_task_file_parses_with_defaults() {
    let text = r#"
        name = "mine"
        [start]
        q = [0.3, -0.4, 0.4, 0.0, 0.1, 0.0]
        [task]
        kind = "waypoints"
        points = [[-0.5, 0.5, 0.5], [-0.3, 0.6, 0.5]]
        [planner]
        epsilon_m = 0.02
    "#;
    let f = TaskFile::from_toml_str(text, "mine.toml").unwrap();
    assert_eq!(f.planner.epsilon_m, 0.02);
    assert_eq!(f.planner.horizon_s, 0.3);
    let robot = SoftArm::default_robot();
    let (start, task, _) = f.resolve(&robot).unwrap();
    assert_eq!(start.q.len(), 6);
    assert_eq!(task.points().len(), 2);
}

#[test]
fn task_files_deny_unknown_fields_and_name_bad_fields() {
    let robot = SoftArm::default_robot();
    let base = |task: &str| {
        format!("name = \"t\"\n[start]\nposition = [-0.769, 0.075, 0.541]\n[task]\n{task}\n")
    };
    // unknown field
    let e = TaskFile::from_toml_str(
        &(base("kind = \"goal\"\ngoal = [0,0,1]") + "colour = 3\n"),
        "t.toml",
    )
    .unwrap_err();
    assert!(
        matches!(e, PlanError::Parse { .. }) && e.to_string().contains("colour"),
        "{e}"
    );
    let e = TaskFile::from_toml_str(
        &base("kind = \"goal\"\ngoal = [0,0,1]\nspeed = 1"),
        "t.toml",
    )
    .unwrap_err();
    assert!(e.to_string().contains("speed"), "{e}");
    // goal outside the workspace
    let f = TaskFile::from_toml_str(&base("kind = \"goal\"\ngoal = [3.0, 0.0, 0.5]"), "t.toml")
        .unwrap();
    match f.resolve(&robot).unwrap_err() {
        PlanError::OutsideWorkspace { field, reach_m, .. } => {
            assert_eq!(field, "task.goal");
            assert!(reach_m > 1.0 && reach_m < 1.3);
        }
        other => panic!("{other:?}"),
    }
    // negative radius
    let f = TaskFile::from_toml_str(
        &base("kind = \"circle\"\ncentre = [-0.4, 0.4, 0.3]\nradius_m = -0.1\ncount = 8\nstart = [-0.3, 0.3, 0.3]"),
        "t.toml",
    )
    .unwrap();
    match f.resolve(&robot).unwrap_err() {
        PlanError::InvalidTask { field, .. } => assert_eq!(field, "task.radius_m"),
        other => panic!("{other:?}"),
    }
    // zero way points
    let f = TaskFile::from_toml_str(&base("kind = \"waypoints\"\npoints = []"), "t.toml").unwrap();
    match f.resolve(&robot).unwrap_err() {
        PlanError::InvalidTask { field, .. } => assert_eq!(field, "task.points"),
        other => panic!("{other:?}"),
    }
    // a way point outside the workspace names its index
    let f = TaskFile::from_toml_str(
        &base("kind = \"waypoints\"\npoints = [[-0.5, 0.5, 0.5], [0.0, 0.0, 5.0]]"),
        "t.toml",
    )
    .unwrap();
    match f.resolve(&robot).unwrap_err() {
        PlanError::OutsideWorkspace { field, .. } => assert_eq!(field, "task.points[1]"),
        other => panic!("{other:?}"),
    }
    // bad planner setting
    let mut f = preset("paper-line").unwrap();
    f.planner.dt_s = 0.07;
    match f.resolve(&robot).unwrap_err() {
        PlanError::InvalidSetting { field, .. } => assert_eq!(field, "horizon_s"),
        other => panic!("{other:?}"),
    }
    let mut f = preset("paper-line").unwrap();
    f.planner.solver = "no-such-solver".into();
    assert!(matches!(
        f.resolve(&robot).unwrap_err(),
        PlanError::Optim(_)
    ));
}

#[test]
fn the_circle_generator_puts_evenly_spaced_points_on_the_circle_back_to_the_start() {
    let c = Circle {
        centre: [0.1, 0.2, 0.3],
        radius_m: 0.15,
        normal: [0.0, 0.0, 2.0],
        count: 12,
        start: [0.25, 0.2, 0.3],
    };
    let pts = c.points().unwrap();
    assert_eq!(pts.len(), 12);
    let last = pts[11];
    for i in 0..3 {
        assert!((last[i] - c.start[i]).abs() < 1e-12);
    }
    for p in &pts {
        let r = ((p[0] - 0.1).powi(2) + (p[1] - 0.2).powi(2)).sqrt();
        assert!((r - 0.15).abs() < 1e-12 && (p[2] - 0.3).abs() < 1e-12);
    }
    // counter-clockwise about +z: the first point is at +30 degrees from the start direction (+x).
    assert!(pts[0][1] > 0.2);
    let chord = 2.0 * 0.15 * (std::f64::consts::PI / 12.0).sin();
    for w in pts.windows(2) {
        let d = ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt();
        assert!((d - chord).abs() < 1e-12);
    }
    let off = Circle {
        start: [0.3, 0.2, 0.3],
        ..c.clone()
    };
    assert!(
        matches!(off.points(), Err(PlanError::InvalidTask { ref field, .. }) if field == "task.start")
    );
    let two = Circle { count: 2, ..c };
    assert!(
        matches!(two.points(), Err(PlanError::InvalidTask { ref field, .. }) if field == "task.count")
    );
    let t = Task::Goal { goal: [0.0; 3] };
    assert_eq!(t.points().len(), 1);
}

#[test]
fn the_shipped_example_task_file_plans() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tasks/square.toml");
    let f = TaskFile::from_path(&path).unwrap();
    let robot = SoftArm::default_robot();
    let (start, task, settings) = f.resolve(&robot).unwrap();
    assert_eq!(task.points().len(), 4);
    let plan = softplan_planner::Planner::new(&robot, settings)
        .unwrap()
        .plan(&start, &task, None)
        .unwrap();
    assert_eq!(
        plan.outcome,
        softplan_planner::PlanOutcome::Reached,
        "{}",
        plan.summary().message
    );
    let cs = softplan_planner::CheckSettings::default();
    assert!(
        plan.trajectory
            .resample(&robot, 200.0)
            .unwrap()
            .check(&robot, &cs)
            .unwrap()
            .feasible
    );
}

/// Per-joint and per-axis weights may be written as one number for all.
#[test]
fn weights_broadcast_from_a_scalar() {
    let f = softplan_planner::TaskFile::from_toml_str(
        r#"
name = "scalar weights"
[start]
q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
[task]
kind = "goal"
goal = [-0.2, 0.3, 0.9]
[planner.weights]
q = 5.0
r = 10.0
h = [5.0, 5.0, 5.0]
"#,
        "<scalar>",
    )
    .unwrap();
    assert_eq!(f.planner.weights.tip, [5.0; 3]);
    assert_eq!(f.planner.weights.r_diag(4), vec![10.0; 4]);
    let bad = softplan_planner::TaskFile::from_toml_str(
        "name = \"x\"\n[start]\nq = [0.0]\n[task]\nkind = \"goal\"\ngoal = [0.0, 0.0, 1.0]\n[planner.weights]\nq = [1.0, 2.0]\nr = 1.0\nh = 1.0\n",
        "<bad>",
    )
    .unwrap_err()
    .to_string();
    assert!(
        bad.contains("<bad>") && bad.contains("3 (x, y, z)"),
        "{bad}"
    );
}

/// The tip weight is `tip` in a task file; `q` (its name before) still reads, and a file is
/// written with the new name.
#[test]
fn the_tip_weight_reads_under_its_old_name_and_is_written_under_its_new_one() {
    let read = |key: &str| {
        toml::from_str::<softplan_planner::Weights>(&format!("{key} = [1.0, 2.0, 3.0]"))
            .unwrap()
            .tip
    };
    assert_eq!(read("tip"), [1.0, 2.0, 3.0]);
    assert_eq!(read("q"), [1.0, 2.0, 3.0]);
    let text = toml::to_string(&softplan_planner::Weights::default()).unwrap();
    assert!(text.contains("tip = ") && !text.contains("q = "), "{text}");
    let e = softplan_planner::PlannerSettings {
        weights: softplan_planner::Weights {
            tip: [0.0; 3],
            ..Default::default()
        },
        ..Default::default()
    }
    .validate(6)
    .unwrap_err()
    .to_string();
    assert!(e.contains("weights.tip"), "{e}");
}
