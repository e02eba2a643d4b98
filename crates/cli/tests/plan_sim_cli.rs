//! `softplan plan`, `check` and `simulate` chained through their files, in both plant modes and
//! with both valve models.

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
    std::env::temp_dir().join(format!("softplan-{name}-{}", std::process::id()))
}

#[test]
fn plan_check_and_simulate_the_paper_line() {
    let plan_dir = tmp("plan-line");
    let pd = plan_dir.to_string_lossy().into_owned();
    let (ok, out, err) = run(&["plan", "--preset", "paper-line", "--out", &pd, "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["summary"]["outcome"], "reached");
    assert!(v["summary"]["final_distance_m"].as_f64().unwrap() <= 0.01);
    let traj = plan_dir.join("trajectory.json");
    let t: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&traj).unwrap()).unwrap();
    for key in [
        "t",
        "q",
        "qd",
        "qdd",
        "pressures",
        "p_dot",
        "tip",
        "summary",
    ] {
        assert!(t.get(key).is_some(), "trajectory.json lacks {key}");
    }
    let tr = traj.to_string_lossy().into_owned();

    let (ok, out, err) = run(&["check", "--trajectory", &tr]);
    assert!(ok, "{err}");
    assert!(out.contains("feasible (0 violations)"), "{out}");

    for (plant, valve) in [
        ("nominal", "lag"),
        ("nominal", "orifice"),
        ("hardware-like", "lag"),
        ("hardware-like", "orifice"),
    ] {
        let sim_dir = tmp(&format!("sim-{plant}-{valve}"));
        let sd = sim_dir.to_string_lossy().into_owned();
        let (ok, out, err) = run(&[
            "simulate",
            "--trajectory",
            &tr,
            "--plant",
            plant,
            "--valve",
            valve,
            "--out",
            &sd,
            "--json",
        ]);
        assert!(ok, "{plant}/{valve}: {err}");
        let s: serde_json::Value = serde_json::from_str(&out).unwrap();
        let median = s["statistics"]["overall"]["median"]["total"]
            .as_f64()
            .unwrap();
        assert!(
            median.is_finite() && median < 0.05,
            "{plant}/{valve}: median {median} m"
        );
        let written: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(sim_dir.join("statistics.json")).unwrap(),
        )
        .unwrap();
        assert!(written.to_string().contains("median"));
        assert!(sim_dir.join("timeseries.csv").is_file());
        std::fs::remove_dir_all(&sim_dir).ok();
    }
    std::fs::remove_dir_all(&plan_dir).ok();
}

#[test]
fn simulate_a_step_and_refuse_bad_input() {
    let dir = tmp("sim-step");
    let d = dir.to_string_lossy().into_owned();
    let (ok, _, err) = run(&[
        "simulate",
        "--step-to",
        "0.1,-0.1,0.2,0.0,0.1,0.0",
        "--out",
        &d,
        "--json",
    ]);
    assert!(ok, "{err}");
    std::fs::remove_dir_all(&dir).ok();
    let (ok, _, err) = run(&["simulate", "--step-to", "0.1,0.2"]);
    assert!(!ok && !err.is_empty());
    let (ok, _, err) = run(&["simulate", "--trajectory", "no/such/file.json"]);
    assert!(!ok && err.contains("no/such/file.json"), "{err}");
    let (ok, _, err) = run(&["plan", "--preset", "no-such-preset"]);
    assert!(!ok && err.contains("paper-line"), "{err}");
}
