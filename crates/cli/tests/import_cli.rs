//! `softplan check` and `softplan simulate` on trajectories from anywhere: the planner's JSON,
//! its CSV export, plain JSON and CSV of angles only; pressures always from the model; files of
//! another robot refused; and every `check`/`simulate` command of docs/user-guide.md run as
//! written.

use std::path::{Path, PathBuf};
use std::process::Command;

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

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softplan-import-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

fn json(text: &str) -> serde_json::Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("{e}: {text}"))
}

/// Plan the paper line once into `dir`.
fn plan_line(dir: &Path) {
    let (ok, _, err) = run(&["plan", "--preset", "paper-line", "--out", &s(dir), "--json"]);
    assert!(ok, "{err}");
}

fn check(file: &Path, extra: &[&str]) -> serde_json::Value {
    let f = s(file);
    let mut args = vec!["check", "--trajectory", f.as_str(), "--json"];
    args.extend_from_slice(extra);
    let (ok, out, err) = run(&args);
    let v = json(&out);
    assert_eq!(ok, v["feasible"] == true, "{err}");
    v
}

fn simulate(file: &Path, out: &Path) -> serde_json::Value {
    let (ok, text, err) = run(&[
        "simulate",
        "--trajectory",
        &s(file),
        "--out",
        &s(out),
        "--json",
    ]);
    assert!(ok, "{err}");
    json(&text)["statistics"]["reference_span"].clone()
}

fn close(a: &serde_json::Value, b: &serde_json::Value, tol: f64) {
    for stat in ["mean", "median", "max"] {
        for axis in ["x", "y", "z", "total"] {
            let (x, y) = (
                a[stat][axis].as_f64().unwrap(),
                b[stat][axis].as_f64().unwrap(),
            );
            assert!((x - y).abs() <= tol, "{stat}.{axis}: {x} vs {y}");
        }
    }
}

#[test]
fn a_csv_exported_from_a_plan_checks_and_simulates_like_the_plan_json() {
    let dir = tmp("line");
    plan_line(&dir);
    let (js, cs) = (dir.join("trajectory.json"), dir.join("trajectory.csv"));
    let a = check(&js, &[]);
    let b = check(&cs, &[]);
    assert_eq!(a["format"], "plan");
    assert_eq!(b["format"], "csv");
    assert_eq!(a["feasible"], true);
    assert_eq!(
        (&a["feasible"], &a["margins"]),
        (&b["feasible"], &b["margins"])
    );
    // The CSV has no summary: its rate bound is the default lag bound, the plan's too.
    assert_eq!(a["rate_limit"], b["rate_limit"]);
    // Explicit --format agrees with the extension.
    assert_eq!(check(&cs, &["--format", "csv"])["margins"], b["margins"]);
    let sa = simulate(&js, &dir.join("sim-json"));
    let sb = simulate(&cs, &dir.join("sim-csv"));
    close(&sa, &sb, 1e-9);
    // Angles only, at 50 Hz (the shipped example): spline derivatives, similar tracking.
    let sc = simulate(
        &PathBuf::from(ROOT).join("examples/trajectories/reach.csv"),
        &dir.join("sim-reach"),
    );
    close(&sa, &sc, 2e-3);
}

/// Regression: the simulator used to take a plan file's pressures as its feedforward and
/// nothing recomputed them, so a file with all-zero (or garbage) pressures was "followed" with
/// the wrong pressures; now both commands compute them from the model and agree with the
/// untouched file.
#[test]
fn doctored_pressures_change_neither_the_verdict_nor_the_simulation() {
    let dir = tmp("doctored");
    plan_line(&dir);
    let orig = dir.join("trajectory.json");
    let base_check = check(&orig, &[]);
    let base_sim = simulate(&orig, &dir.join("sim-orig"));
    let mut v = json(&std::fs::read_to_string(&orig).unwrap());
    for (name, fill) in [("zero", 0.0), ("garbage", 7.7e8)] {
        for key in ["pressures", "p_dot"] {
            for row in v[key].as_array_mut().unwrap() {
                for x in row.as_array_mut().unwrap() {
                    *x = serde_json::json!(fill);
                }
            }
        }
        let f = dir.join(format!("{name}.json"));
        std::fs::write(&f, serde_json::to_string(&v).unwrap()).unwrap();
        let c = check(&f, &[]);
        assert_eq!(
            (&c["feasible"], &c["margins"]),
            (&base_check["feasible"], &base_check["margins"]),
            "{name}"
        );
        close(
            &simulate(&f, &dir.join(format!("sim-{name}"))),
            &base_sim,
            1e-12,
        );
    }
}

#[test]
fn a_trajectory_of_another_robot_is_refused_naming_both() {
    let dir = tmp("robot");
    plan_line(&dir);
    let toml =
        std::fs::read_to_string(PathBuf::from(ROOT).join("robots/bellows_arm.toml")).unwrap();
    let other = dir.join("other.toml");
    std::fs::write(
        &other,
        toml.replacen("name = \"bellows_arm\"", "name = \"other_arm\"", 1),
    )
    .unwrap();
    let tr = s(&dir.join("trajectory.json"));
    let (robot, sim_out) = (s(&other), s(&dir.join("x")));
    for cmd in ["check", "simulate"] {
        let mut args = vec![cmd, "--trajectory", tr.as_str(), "--robot", robot.as_str()];
        if cmd == "simulate" {
            args.extend(["--out", sim_out.as_str()]);
        }
        let (ok, _, err) = run(&args);
        assert!(!ok, "{cmd} accepted");
        assert!(
            err.contains("`bellows_arm`") && err.contains("`other_arm`") && err.contains(&tr),
            "{cmd}: {err}"
        );
    }
    // A CSV with three joint columns for the 6-DOF arm.
    let bad = dir.join("three.csv");
    std::fs::write(&bad, "t,q0,q1,q2\n0,0.1,0.2,0.3\n").unwrap();
    let (ok, _, err) = run(&["check", "--trajectory", &s(&bad)]);
    assert!(
        !ok && err.contains("dof 3") && err.contains("dof 6"),
        "{err}"
    );
}

#[test]
fn bad_rows_are_errors_naming_file_row_and_value() {
    let dir = tmp("bad");
    let f = dir.join("bad.csv");
    std::fs::write(&f, "t,q0,q1,q2,q3,q4,q5\n0,0.37,-0.48,0.4,0,0.1,0\n0.1,0.37,-0.48,0.4,0,0.1,0\n0.1,0.37,-0.48,0.4,0,0.1,0\n").unwrap();
    let (ok, out, err) = run(&["check", "--trajectory", &s(&f)]);
    assert!(!ok && out.is_empty(), "{out}");
    assert!(
        err.contains(&s(&f)) && err.contains("`t` at sample 2 = 0.1"),
        "{err}"
    );
    let (ok, _, err) = run(&["check", "--trajectory", &s(&f), "--format", "yaml"]);
    assert!(!ok && err.contains("yaml"), "{err}");
}

/// Every `softplan check` and `softplan simulate` line of the user guide runs as written (with
/// `--out` pointed at a temporary directory).
#[test]
fn the_documented_check_and_simulate_commands_run() {
    let guide = std::fs::read_to_string(PathBuf::from(ROOT).join("docs/user-guide.md")).unwrap();
    let out = tmp("docs");
    let mut ran = 0;
    let mut in_block = false;
    for line in guide.lines() {
        if line.starts_with("```") {
            in_block = !in_block;
            continue;
        }
        let cmd = line.split('#').next().unwrap().trim();
        if !in_block || !(cmd.starts_with("softplan check") || cmd.starts_with("softplan simulate"))
        {
            continue;
        }
        if !cmd.contains("examples/") {
            continue; // commands on files of an earlier `plan` run are covered by plan_cli.rs
        }
        let mut args: Vec<String> = cmd.split_whitespace().skip(1).map(String::from).collect();
        if let Some(i) = args.iter().position(|a| a == "--out") {
            args[i + 1] = s(&out.join(format!("run{ran}")));
        }
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (ok, stdout, err) = run(&refs);
        assert!(ok, "`{cmd}` failed: {err}");
        assert!(!stdout.is_empty(), "`{cmd}` printed nothing");
        ran += 1;
    }
    assert!(ran >= 4, "only {ran} documented commands found");
}
