//! The task files shipped in `examples/` parse, resolve on the default robot, plan to `reached`
//! with a trajectory that passes the checker at the knots and at 200 Hz, and (for the paper's two)
//! describe exactly the presets.

use std::path::PathBuf;

use softplan_model::SoftArm;
use softplan_planner::{CheckSettings, OutcomeKind, Planner, TaskFile, preset};

/// Every `examples/*.toml`, sorted (a task file added there is planned by the tests below).
fn example_names() -> Vec<String> {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples"));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    names.sort();
    names
}

fn example(name: &str) -> TaskFile {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples")).join(name);
    TaskFile::from_path(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn every_example_resolves_on_the_default_robot() {
    let arm = SoftArm::default_robot();
    let names = example_names();
    for shipped in [
        "line.toml",
        "circle.toml",
        "circle_radial.toml",
        "waypoints.toml",
    ] {
        assert!(names.iter().any(|n| n == shipped), "{shipped} missing");
    }
    for name in &names {
        let f = example(name);
        f.resolve(&arm)
            .unwrap_or_else(|e| panic!("{name} does not resolve: {e}"));
    }
}

/// Every shipped task file plans to `reached` with the solver it names (the default `sqp`), and
/// its knots and its 200 Hz resampling pass the checker. No coarser setting is needed: with
/// `sqp` the longest example (the circle, 226 steps) plans in well under a second here.
#[test]
fn every_example_plans_to_reached_and_passes_the_checker() {
    let arm = SoftArm::default_robot();
    for name in example_names() {
        let (start, task, settings) = example(&name).resolve(&arm).unwrap();
        let cs = CheckSettings {
            rate_limit: settings.rate_limit,
            ..CheckSettings::default()
        };
        let plan = Planner::new(&arm, settings)
            .unwrap()
            .plan(&start, &task, None)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let s = plan.summary();
        assert_eq!(
            s.outcome,
            OutcomeKind::Reached,
            "{name}: {} (closest {:.4} m)",
            s.message,
            s.closest_distance_m
        );
        let knots = plan.trajectory.check(&arm, &cs).unwrap();
        assert!(knots.feasible, "{name}: knots {:?}", knots.violations);
        let fine = plan.trajectory.resample(&arm, 200.0).unwrap();
        let fine = fine.check(&arm, &cs).unwrap();
        assert!(fine.feasible, "{name}: 200 Hz {:?}", fine.violations);
    }
}

#[test]
fn line_and_circle_examples_are_the_paper_presets() {
    for (file, name) in [("line.toml", "paper-line"), ("circle.toml", "paper-circle")] {
        let f = example(file);
        let p = preset(name).unwrap();
        assert_eq!(f.start, p.start, "{file}: start");
        assert_eq!(f.task, p.task, "{file}: task");
        assert_eq!(f.planner, p.planner, "{file}: planner settings");
    }
}

#[test]
fn bad_task_files_name_the_field() {
    let arm = SoftArm::default_robot();
    let cases = [
        (
            "unknown key",
            "name = \"x\"\nbogus = 1\n[start]\nposition = [-0.769, 0.075, 0.541]\n[task]\nkind = \"goal\"\ngoal = [0.0, 0.0, 0.0]\n",
            "bogus",
        ),
        (
            "negative radius",
            "name = \"x\"\n[start]\nposition = [-0.288, 0.288, 0.288]\n[task]\nkind = \"circle\"\ncentre = [-0.288, 0.138, 0.288]\nradius_m = -0.15\ncount = 8\nstart = [-0.288, 0.288, 0.288]\n",
            "radius",
        ),
        (
            "zero way points",
            "name = \"x\"\n[start]\nposition = [-0.769, 0.075, 0.541]\n[task]\nkind = \"waypoints\"\npoints = []\n",
            "points",
        ),
        (
            "goal outside the workspace",
            "name = \"x\"\n[start]\nposition = [-0.769, 0.075, 0.541]\n[task]\nkind = \"goal\"\ngoal = [5.0, 0.0, 0.0]\n",
            "goal",
        ),
    ];
    for (what, text, field) in cases {
        let err = match TaskFile::from_toml_str(text, "bad.toml") {
            Err(e) => e.to_string(),
            Ok(f) => match f.resolve(&arm) {
                Err(e) => e.to_string(),
                Ok(_) => panic!("{what}: accepted"),
            },
        };
        assert!(
            err.contains(field),
            "{what}: error does not name `{field}`: {err}"
        );
    }
}

#[test]
fn the_radial_circle_is_ours_and_not_the_papers() {
    let f = example("circle_radial.toml");
    assert_ne!(f.task, preset("paper-circle").unwrap().task);
    let text = std::fs::read_to_string(
        PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples"))
            .join("circle_radial.toml"),
    )
    .unwrap();
    assert!(
        text.contains("NOT THE PAPER'S"),
        "the file must say it is ours"
    );
}
