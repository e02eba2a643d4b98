//! `softplan retime` and `plan --min-time` end to end: the retimed trajectory (JSON and CSV, as
//! `plan` writes them) passes `check` at its samples and at 200 Hz, is shorter than the plan,
//! and bad options are refused naming what is wrong.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_softplan"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .expect("run softplan");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn ok(args: &[&str]) -> String {
    let (ok, out, err) = run(args);
    assert!(ok, "softplan {args:?} failed: {err}{out}");
    out
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softplan-retime-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn json_file(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// The paper line, planned once for every test of this file.
fn plan_dir() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let d = tmp("plan-line");
        ok(&["plan", "--preset", "paper-line", "--out", &s(&d), "--json"]);
        d
    })
}

/// `check` passes on `traj` at its samples and after resampling at 200 Hz.
fn assert_checks(traj: &Path) {
    for extra in [&[][..], &["--rate-hz", "200"][..]] {
        let mut args = vec!["check", "--trajectory", traj.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let report: Value = serde_json::from_str(&ok(&args)).unwrap();
        assert_eq!(report["feasible"], true, "{report}");
    }
}

#[test]
fn retime_writes_a_shorter_trajectory_that_check_passes() {
    let out = tmp("line");
    let input = plan_dir().join("trajectory.json");
    let text = ok(&["retime", &s(&input), "--out", &s(&out)]);
    assert!(text.contains("retimed         5.000 s ->"), "{text}");
    let summary = json_file(&out.join("summary.json"));
    let r = &summary["retime"];
    let (before, after) = (
        r["duration_before_s"].as_f64().unwrap(),
        r["duration_after_s"].as_f64().unwrap(),
    );
    assert!(after < 0.5 * before, "{before} -> {after}");
    assert_eq!(r["rate_limit"], "lag");
    assert_eq!(summary["check_samples"]["feasible"], true);
    assert_eq!(summary["check_resampled"]["feasible"], true);
    let traj = json_file(&out.join("trajectory.json"));
    assert_eq!(traj["sampling"], "retimed");
    assert_eq!(traj["summary"]["duration_s"].as_f64().unwrap(), after);
    assert_checks(&out.join("trajectory.json"));
    // The CSV has one row per sample.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().count(), traj["t"].as_array().unwrap().len() + 1);
    // From the CSV of the plan (angles and derivatives only), the same path and bound.
    let out2 = tmp("line-csv");
    let csv_in = plan_dir().join("trajectory.csv");
    ok(&["retime", &s(&csv_in), "--out", &s(&out2), "--json"]);
    assert_checks(&out2.join("trajectory.json"));
}

#[test]
fn speed_factor_velocity_limits_and_the_constant_box() {
    let input = plan_dir().join("trajectory.json");
    let out = tmp("slow");
    let report: Value = serde_json::from_str(&ok(&[
        "retime",
        &s(&input),
        "--out",
        &s(&out),
        "--speed-factor",
        "0.5",
        "--joint-velocity-limit",
        "1.0",
        "--json",
    ]))
    .unwrap();
    let r = &report["retime"];
    assert_eq!(r["speed_factor"], 0.5);
    assert_checks(&out.join("trajectory.json"));
    let traj = json_file(&out.join("trajectory.json"));
    let top = traj["qd"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|row| {
            row.as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap().abs())
        })
        .fold(0.0_f64, f64::max);
    assert!(top <= 0.5 * 1.0 * 1.005, "{top}");
    // The constant box: written into the summary, so `check` tests the box by itself.
    let boxed = tmp("box");
    ok(&[
        "retime",
        &s(&input),
        "--out",
        &s(&boxed),
        "--rate-limit",
        "box",
    ]);
    let traj = json_file(&boxed.join("trajectory.json"));
    assert_eq!(traj["summary"]["rate_limit"]["kind"], "constant-box");
    assert_checks(&boxed.join("trajectory.json"));
}

#[test]
fn plan_min_time_writes_the_retimed_plan_beside_it() {
    let out = tmp("min-time");
    let text = ok(&[
        "plan",
        "--preset",
        "paper-line",
        "--out",
        &s(&out),
        "--min-time",
    ]);
    assert!(text.contains("retimed "), "{text}");
    for f in [
        "trajectory.json",
        "trajectory_resampled.json",
        "trajectory_min_time.json",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    assert!(out.join("trajectory_min_time.csv").is_file());
    assert_checks(&out.join("trajectory_min_time.json"));
    let summary = json_file(&out.join("summary.json"));
    let planned = summary["summary"]["duration_s"].as_f64().unwrap();
    let fast = summary["min_time"]["retime"]["duration_after_s"]
        .as_f64()
        .unwrap();
    assert!(fast < planned, "{fast} vs {planned}");
    // Without the flag the summary has no min_time section.
    let plain = json_file(&plan_dir().join("summary.json"));
    assert!(plain.get("min_time").is_none());
}

#[test]
fn bad_options_are_refused_naming_them() {
    let input = plan_dir().join("trajectory.json");
    let out = tmp("bad");
    for (args, needle) in [
        (vec!["--speed-factor", "1.5"], "speed_factor"),
        (
            vec!["--joint-velocity-limit", "1,2"],
            "joint_velocity_limits",
        ),
        (vec!["--box-rate", "1e5"], "--box-rate"),
        (vec!["--rate-hz", "0"], "control_rate_hz"),
    ] {
        let mut a = vec![
            "retime",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        a.extend(args.iter().copied());
        let (ok, _, err) = run(&a);
        assert!(!ok && err.contains(needle), "{a:?}: {err}");
    }
    let (ok, _, err) = run(&[
        "retime",
        "/nonexistent.json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("/nonexistent.json"), "{err}");
}
