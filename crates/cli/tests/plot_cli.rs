//! `softplan plot DIR` and `softplan experiment --task FILE`: the figures are drawn for a plan
//! directory, a simulation directory and a task-file experiment, and bad inputs name the file.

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

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softplan-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `stem.png` is a non-empty PNG and `stem.svg` a non-empty SVG, in both widths.
fn assert_figure(dir: &Path, stem: &str) {
    for s in [stem.to_string(), format!("{stem}_wide")] {
        let png = std::fs::read(dir.join(format!("{s}.png")))
            .unwrap_or_else(|e| panic!("{s}.png in {}: {e}", dir.display()));
        assert!(png.len() > 1000 && &png[1..4] == b"PNG", "{s}.png");
        let svg = std::fs::read_to_string(dir.join(format!("{s}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.len() > 1000, "{s}.svg");
    }
}

fn no_temporaries(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(
            !n.contains(".tmp"),
            "temporary file {n} left in {}",
            dir.display()
        );
    }
}

#[test]
fn experiment_with_a_task_file_writes_report_statistics_and_figures() {
    let dir = tmp("exp-task");
    let d = dir.to_string_lossy().into_owned();
    let (ok, stdout, err) = run(&[
        "experiment",
        "--task",
        "examples/waypoints.toml",
        "--quick",
        "--out",
        &d,
        "--json",
    ]);
    assert!(ok, "{err}");
    let printed: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("statistics.json")).unwrap())
            .unwrap();
    assert_eq!(printed, written);
    assert_eq!(written["experiment"], "waypoints");
    assert!(
        written.get("paper").is_none(),
        "no paper numbers for a task file"
    );
    for run in ["nominal", "hardware_like", "step_baseline"] {
        assert!(
            written[run]["median"]["total"]
                .as_f64()
                .unwrap()
                .is_finite()
        );
    }
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(report.contains("# softplan experiment: waypoints"));
    assert!(report.contains("| Simulation Median (m) |"));
    assert!(!report.contains("The paper's own numbers"));
    assert!(report.contains("static (at rest, pressures within the limits) configurations"));
    assert!(report.contains("![tip_vs_time.png](tip_vs_time.png)"));
    for f in [
        "trajectory.json",
        "targets.json",
        "step_baseline/simulation.json",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    for stem in ["tip_vs_time", "path_xy", "pressures", "pressure_rates"] {
        assert_figure(&dir, stem);
    }
    no_temporaries(&dir);

    // The experiment directory redraws with `plot`, into another directory.
    let again = tmp("exp-task-plot");
    let (ok, stdout, err) = run(&["plot", &d, "--out", &again.to_string_lossy(), "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["kind"], "experiment");
    assert_eq!(v["files"].as_array().unwrap().len(), 16);
    assert_figure(&again, "pressure_rates");
    std::fs::remove_dir_all(&dir).ok();
    std::fs::remove_dir_all(&again).ok();
}

#[test]
fn a_missing_task_file_is_named() {
    let (ok, _, err) = run(&[
        "experiment",
        "--task",
        "examples/no-such-task.toml",
        "--quick",
    ]);
    assert!(!ok);
    assert!(err.contains("examples/no-such-task.toml"), "{err}");
}

#[test]
fn plot_draws_a_plan_directory_next_to_its_data() {
    let dir = tmp("plot-plan");
    let d = dir.to_string_lossy().into_owned();
    let (ok, _, err) = run(&["plan", "--preset", "paper-line", "--out", &d]);
    assert!(ok, "{err}");
    let (ok, stdout, err) = run(&["plot", &d]);
    assert!(ok, "{err}");
    assert!(
        stdout.contains("(plan directory): wrote 16 figures"),
        "{stdout}"
    );
    for stem in ["tip_vs_time", "path_xy", "pressures", "pressure_rates"] {
        assert_figure(&dir, stem);
        assert!(stdout.contains(&format!("{stem}.png")));
    }
    no_temporaries(&dir);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plot_draws_a_simulation_directory() {
    let dir = tmp("plot-sim");
    let d = dir.to_string_lossy().into_owned();
    let (ok, _, err) = run(&[
        "simulate",
        "--trajectory",
        "examples/trajectories/reach.csv",
        "--settle",
        "0.2",
        "--out",
        &d,
    ]);
    assert!(ok, "{err}");
    let (ok, stdout, err) = run(&["plot", &d]);
    assert!(ok, "{err}");
    assert!(stdout.contains("(simulation directory)"), "{stdout}");
    for stem in ["tip_vs_time", "path_xy", "pressures"] {
        assert_figure(&dir, stem);
    }
    // A simulation has no planned pressure rates to draw against their bound.
    assert!(!dir.join("pressure_rates.png").exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plot_names_a_directory_without_data() {
    let dir = tmp("plot-empty");
    std::fs::create_dir_all(&dir).unwrap();
    let (ok, _, err) = run(&["plot", &dir.to_string_lossy()]);
    assert!(!ok);
    assert!(
        err.contains(&*dir.to_string_lossy()) && err.contains("trajectory.json"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
