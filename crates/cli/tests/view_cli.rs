//! `softplan view`: every shipped robot, and the directories of `plan`, `simulate`,
//! `experiment` and `experiment --controller mpc`, give a self-contained page and still images;
//! bad inputs are refused with a message naming them.

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
}

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_softplan"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run softplan");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn ok(args: &[&str]) -> String {
    let (ok, stdout, stderr) = run(args);
    assert!(ok, "softplan {}: {stderr}", args.join(" "));
    stdout
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softplan-view-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn assert_page(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(text.starts_with("<!doctype html>"), "{}", path.display());
    assert!(text.contains("id=\"scene-data\"") && text.contains("OrbitControls"));
    assert!(
        !text.contains("<script src") && !text.contains("<link "),
        "nothing is fetched"
    );
}

fn assert_image(path: &Path, magic: &[u8]) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(b.len() > 1000 && b.starts_with(magic), "{}", path.display());
}

#[test]
fn every_shipped_robot_is_viewed() {
    let dir = tmp("robots");
    for robot in ["bellows_arm", "tri_chamber_arm", "four_joint_arm"] {
        let html = dir.join(format!("{robot}.html"));
        let png = dir.join(format!("{robot}.png"));
        ok(&[
            "view",
            &format!("robots/{robot}.toml"),
            "--out",
            &s(&html),
            "--png",
            &s(&png),
            "--size",
            "400x300",
        ]);
        assert_page(&html);
        assert_image(&png, b"\x89PNG");
    }
    // A configuration, checked against the robot.
    ok(&[
        "view",
        "robots/tri_chamber_arm.toml",
        "--q",
        "0.3,-0.2,0.4,0.1",
        "--out",
        &s(&dir.join("q.html")),
    ]);
    let (good, _, err) = run(&[
        "view",
        "robots/tri_chamber_arm.toml",
        "--q",
        "0.3,0.2",
        "--out",
        &s(&dir.join("bad.html")),
    ]);
    assert!(!good && err.contains("q"), "{err}");
}

#[test]
fn plan_simulation_and_experiment_directories_are_viewed() {
    let dir = tmp("dirs");
    let plan = dir.join("plan");
    ok(&["plan", "--preset", "paper-line", "--out", &s(&plan)]);
    let out = ok(&["view", &s(&plan), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["kind"], "plan");
    assert_eq!(v["samples"], 251);
    assert_page(&plan.join("view.html"));
    // Still images at a time and camera, and a GIF.
    ok(&[
        "view",
        &s(&plan),
        "--png",
        &s(&dir.join("plan.png")),
        "--t",
        "2.5",
        "--camera",
        "30,20",
        "--size",
        "320x240",
    ]);
    assert_image(&dir.join("plan.png"), b"\x89PNG");
    ok(&[
        "view",
        &s(&plan),
        "--gif",
        &s(&dir.join("plan.gif")),
        "--fps",
        "2",
        "--size",
        "200x150",
    ]);
    assert_image(&dir.join("plan.gif"), b"GIF89a");

    let sim = dir.join("sim");
    ok(&[
        "simulate",
        "--trajectory",
        &s(&plan.join("trajectory.json")),
        "--out",
        &s(&sim),
    ]);
    let v: serde_json::Value = serde_json::from_str(&ok(&["view", &s(&sim), "--json"])).unwrap();
    assert_eq!(v["kind"], "simulation");
    assert_eq!(v["arms"], serde_json::json!(["simulation"]));
    assert_page(&sim.join("view.html"));

    let exp = dir.join("exp");
    ok(&[
        "experiment",
        "line",
        "--quick",
        "--controller",
        "mpc",
        "--out",
        &s(&exp),
    ]);
    let html = dir.join("exp.html");
    let v: serde_json::Value =
        serde_json::from_str(&ok(&["view", &s(&exp), "--out", &s(&html), "--json"])).unwrap();
    assert_eq!(v["kind"], "experiment");
    let arms: Vec<&str> = v["arms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    for run in [
        "nominal",
        "hardware_like",
        "mpc_nominal",
        "mpc_hardware_like",
        "step_baseline",
    ] {
        assert!(arms.contains(&run), "{run} in {arms:?}");
    }
    assert_page(&html);
    ok(&[
        "view",
        &s(&exp),
        "--png",
        &s(&dir.join("mpc.png")),
        "--arm",
        "mpc_nominal",
        "--size",
        "320x240",
    ]);
    assert_image(&dir.join("mpc.png"), b"\x89PNG");
    let (good, _, err) = run(&[
        "view",
        &s(&exp),
        "--png",
        &s(&dir.join("x.png")),
        "--arm",
        "nope",
    ]);
    assert!(
        !good && err.contains("nope") && err.contains("mpc_nominal"),
        "{err}"
    );
    // A directory's data checked against the robot.
    let (good, _, err) = run(&[
        "view",
        &s(&plan),
        "--robot",
        "robots/tri_chamber_arm.toml",
        "--out",
        &s(&dir.join("y.html")),
    ]);
    assert!(
        !good && err.contains("bellows_arm") && err.contains("tri_chamber_arm"),
        "{err}"
    );
    let (good, _, err) = run(&[
        "view",
        &s(&plan),
        "--q",
        "0,0,0,0,0,0",
        "--out",
        &s(&dir.join("z.html")),
    ]);
    assert!(!good && err.contains("robot file"), "{err}");
}

#[test]
fn a_directory_that_is_none_of_them_is_refused() {
    let dir = tmp("none");
    let (good, _, err) = run(&["view", &s(&dir)]);
    assert!(!good, "an empty directory was viewed");
    assert!(
        err.contains(&s(&dir))
            && err.contains("trajectory.json")
            && err.contains("simulation.json"),
        "{err}"
    );
    let (good, _, err) = run(&["view", "README.md"]);
    assert!(
        !good && err.contains("README.md") && err.contains(".toml"),
        "{err}"
    );
    let (good, _, err) = run(&[
        "view",
        "robots/bellows_arm.toml",
        "--camera",
        "1,95",
        "--png",
        &s(&dir.join("a.png")),
    ]);
    assert!(!good && err.contains("camera"), "{err}");
}
