//! `softplan experiment ... --quick` end to end: the statistics it writes are read back and checked.

use std::path::PathBuf;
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

fn total(v: &serde_json::Value, run: &str, stat: &str) -> f64 {
    v[run][stat]["total"]
        .as_f64()
        .unwrap_or_else(|| panic!("{run}.{stat}.total missing"))
}

fn quick(which: &str) -> serde_json::Value {
    let dir = std::env::temp_dir().join(format!("softplan-exp-{which}-{}", std::process::id()));
    let d = dir.to_string_lossy().into_owned();
    let (ok, stdout, err) = run(&["experiment", which, "--quick", "--out", &d, "--json"]);
    assert!(ok, "{err}");
    let printed: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("statistics.json")).unwrap())
            .unwrap();
    assert_eq!(printed, written, "--json prints what statistics.json holds");
    for f in [
        "trajectory.json",
        "trajectory.csv",
        "report.md",
        "tip_vs_time.svg",
        "tip_vs_time.png",
        "path_xy.svg",
        "path_xy.png",
        "pressures.png",
        "pressure_rates.png",
        "nominal/statistics.json",
        "step_baseline/timeseries.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("| Simulation Median (m) |"));
    std::fs::remove_dir_all(&dir).ok();
    written
}

fn common_checks(v: &serde_json::Value) {
    for run in [
        "nominal",
        "hardware_like",
        "nominal_pid_only",
        "hardware_like_pid_only",
        "step_baseline",
    ] {
        for stat in ["mean", "median", "max"] {
            for ax in ["x", "y", "z", "total"] {
                let x = v[run][stat][ax].as_f64().unwrap();
                assert!(x.is_finite() && x >= 0.0, "{run}.{stat}.{ax} = {x}");
            }
            // Each axis error is at most the total error.
            let t = total(v, run, stat);
            for ax in ["x", "y", "z"] {
                assert!(v[run][stat][ax].as_f64().unwrap() <= t + 1e-12);
            }
        }
        assert!(total(v, run, "median") <= total(v, run, "max") + 1e-12);
    }
    // The planned trajectory passes the checker; commanded pressures stay within the limits.
    assert_eq!(v["feasibility"]["knots_feasible"], true);
    assert_eq!(v["feasibility"]["resampled_200hz_feasible"], true);
    let range = &v["commanded_pressure_range_pa"];
    assert!(range[0].as_f64().unwrap() >= -1e-6 && range[1].as_f64().unwrap() <= 310e3 + 1e-6);
    // The feedforward controller tracks the plan better than the PID-only cascade and the step.
    let ff = total(v, "nominal", "median");
    assert!(ff < total(v, "nominal_pid_only", "median"), "{ff}");
    assert!(ff < total(v, "step_baseline", "median"), "{ff}");
    assert!(ff < 0.02, "nominal median {ff} m");
    assert!(total(v, "hardware_like", "median") < 0.04);
    assert!(
        v["paper"]["simulation"]["median"]["total"]
            .as_f64()
            .unwrap()
            > 0.0
    );
}

#[test]
fn quick_line_experiment_writes_consistent_statistics() {
    let v = quick("line");
    common_checks(&v);
    assert_eq!(v["experiment"], "line");
    assert_eq!(v["paper"]["planned_duration_s"], 4.3);
    assert!(v["plan"]["steps"].as_u64().unwrap() >= 1);
}

#[test]
fn quick_circle_experiment_writes_consistent_statistics() {
    let v = quick("circle");
    common_checks(&v);
    assert_eq!(v["experiment"], "circle");
    assert_eq!(v["paper"]["planned_duration_s"], 18.9);
}
