//! `softplan plan` and `softplan check` end to end, through the binary.

use std::process::Command;

fn softplan(args: &[&str]) -> (bool, String, String) {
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

fn tmp(name: &str) -> std::path::PathBuf {
    std::env::temp_dir().join(format!("softplan-plan-{name}-{}", std::process::id()))
}

#[test]
fn plan_the_papers_circle_task_file_reaches_the_goal_and_passes_the_checker() {
    let dir = tmp("circle");
    let d = dir.to_str().unwrap();
    let (ok, out, err) = softplan(&[
        "plan",
        "--task",
        "examples/circle.toml",
        "--out",
        d,
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["summary"]["outcome"], "reached");
    // Measured: 370 steps, 37.0 s of robot time (the paper: 18.9 s).
    let t = v["summary"]["duration_s"].as_f64().unwrap();
    assert!(t > 18.0 && t < 60.0, "{t} s");
    assert_eq!(v["check_knots"]["feasible"], true);
    assert_eq!(v["check_resampled"]["feasible"], true);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_paper_line_writes_a_feasible_trajectory_and_check_agrees() {
    let dir = tmp("line");
    let d = dir.to_str().unwrap();
    let (ok, out, err) = softplan(&["plan", "--preset", "paper-line", "--out", d, "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["summary"]["outcome"], "reached");
    assert!(v["summary"]["duration_s"].as_f64().unwrap() > 1.0);
    assert_eq!(v["check_knots"]["feasible"], true);
    assert_eq!(v["check_resampled"]["feasible"], true);
    for f in [
        "trajectory.json",
        "trajectory.csv",
        "trajectory_resampled.json",
        "trajectory_resampled.csv",
        "summary.json",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let traj = dir.join("trajectory_resampled.json");
    let (ok, out, err) = softplan(&["check", "--trajectory", traj.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("feasible (0 violations)"), "{out}");
    // A tampered trajectory (one angle pushed past its limit) is reported with time and joint.
    let text = std::fs::read_to_string(dir.join("trajectory.json")).unwrap();
    let mut j: serde_json::Value = serde_json::from_str(&text).unwrap();
    j["q"][3][2] = serde_json::json!(2.0);
    let bad = dir.join("bad.json");
    std::fs::write(&bad, serde_json::to_string(&j).unwrap()).unwrap();
    let (ok, out, _) = softplan(&["check", "--trajectory", bad.to_str().unwrap()]);
    assert!(!ok);
    assert!(
        out.contains("joint1.u") && out.contains("t = 0.300 s"),
        "{out}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_task_file_names_the_field() {
    let dir = tmp("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let task = dir.join("t.toml");
    std::fs::write(
        &task,
        "name = \"t\"\n[start]\nposition = [-0.769, 0.075, 0.541]\n[task]\nkind = \"circle\"\ncentre = [-0.4, 0.4, 0.3]\nradius_m = -0.15\ncount = 8\nstart = [-0.25, 0.4, 0.3]\n",
    )
    .unwrap();
    let (ok, _, err) = softplan(&[
        "plan",
        "--task",
        task.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(err.contains("task.radius_m"), "{err}");
    let (ok, _, err) = softplan(&["plan", "--preset", "nope"]);
    assert!(!ok && err.contains("paper-line"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
