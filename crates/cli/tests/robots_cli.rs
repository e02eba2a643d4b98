//! The second and third shipped robots (a two-joint arm with three chambers per joint at 120
//! degrees, and a four-joint arm) go through plan, check, simulate (nominal and hardware-like) and
//! experiment with nothing but the robot file and their task file: every default follows the robot.

use std::path::PathBuf;
use std::process::Command;

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_softplan"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .output()
        .expect("run softplan");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn tmp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("softplan-robots-{name}-{}", std::process::id()))
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

/// Plan, check and simulate one robot's shipped task; returns the nominal and hardware-like
/// median and max tip errors.
fn end_to_end(robot: &str, dof: usize, chambers: usize) -> [[f64; 2]; 2] {
    let robot_file = format!("robots/{robot}.toml");
    let task_file = format!("examples/{robot}/reach.toml");
    let (ok, out, err) = run(&["model", "info", "--robot", &robot_file, "--json"]);
    assert!(ok, "{err}");
    let info = json(&out);
    assert_eq!(info["coordinates"].as_array().unwrap().len(), dof);
    assert_eq!(info["chambers"].as_array().unwrap().len(), chambers);

    let dir = tmp(robot);
    let d = dir.to_string_lossy().into_owned();
    let (ok, out, err) = run(&[
        "plan",
        "--robot",
        &robot_file,
        "--task",
        &task_file,
        "--out",
        &d,
        "--json",
    ]);
    assert!(ok, "{robot}: {err}");
    let plan = json(&out);
    assert_eq!(plan["summary"]["outcome"], "reached", "{robot}");
    assert!(plan["summary"]["final_distance_m"].as_f64().unwrap() <= 0.01);

    let traj = dir.join("trajectory.json").to_string_lossy().into_owned();
    let (ok, out, err) = run(&[
        "check",
        "--robot",
        &robot_file,
        "--trajectory",
        &traj,
        "--json",
    ]);
    assert!(ok, "{robot}: {err}");
    let report = json(&out);
    assert_eq!(report["feasible"], true, "{robot}: {out}");
    // A trajectory is checked against the robot it was planned for: another robot is refused.
    let (ok, _, err) = run(&["check", "--trajectory", &traj]);
    assert!(!ok, "{robot}: checked against the default arm");
    assert!(
        err.contains(robot) || err.contains(&dof.to_string()),
        "{err}"
    );

    let mut errors = [[0.0; 2]; 2];
    for (k, plant) in ["nominal", "hardware-like"].into_iter().enumerate() {
        let sim_dir = dir.join(plant).to_string_lossy().into_owned();
        let (ok, out, err) = run(&[
            "simulate",
            "--robot",
            &robot_file,
            "--trajectory",
            &traj,
            "--plant",
            plant,
            "--out",
            &sim_dir,
            "--json",
        ]);
        assert!(ok, "{robot} {plant}: {err}");
        let s = json(&out);
        let overall = &s["statistics"]["overall"];
        errors[k] = [
            overall["median"]["total"].as_f64().unwrap(),
            overall["max"]["total"].as_f64().unwrap(),
        ];
    }
    // The whole experiment (plan, four simulated runs and the step baseline, report, plots) on
    // the robot's own task, again with nothing but the two files.
    let exp_dir = dir.join("experiment").to_string_lossy().into_owned();
    let (ok, out, err) = run(&[
        "experiment",
        "--robot",
        &robot_file,
        "--task",
        &task_file,
        "--quick",
        "--out",
        &exp_dir,
        "--json",
    ]);
    assert!(ok, "{robot} experiment: {err}");
    let stats = json(&out);
    assert!(
        stats.get("paper").is_none(),
        "{robot}: no paper numbers for a task file"
    );
    for f in [
        "report.md",
        "statistics.json",
        "tip_vs_time.png",
        "path_xy.png",
    ] {
        let p = dir.join("experiment").join(f);
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{robot}: {} missing or empty", p.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
    errors
}

#[test]
fn the_tri_chamber_arm_plans_checks_and_simulates_with_defaults() {
    let [nominal, hardware] = end_to_end("tri_chamber_arm", 4, 6);
    assert!(nominal[0] < 0.002 && nominal[1] < 0.01, "{nominal:?}");
    assert!(hardware[0] < 0.01 && hardware[1] < 0.05, "{hardware:?}");
}

#[test]
fn the_four_joint_arm_plans_checks_and_simulates_with_defaults() {
    let [nominal, hardware] = end_to_end("four_joint_arm", 8, 16);
    assert!(nominal[0] < 0.002 && nominal[1] < 0.03, "{nominal:?}");
    assert!(hardware[0] < 0.02 && hardware[1] < 0.08, "{hardware:?}");
}
