//! Errors as a user sees them: printed once, each cause once, and bad names refused before any
//! work is done.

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

#[test]
fn a_missing_file_is_reported_once_with_its_path() {
    let missing = "no/such/trajectory.json";
    for cmd in ["simulate", "check"] {
        let (ok, _, err) = run(&[cmd, "--trajectory", missing]);
        assert!(!ok, "{cmd}");
        assert_eq!(err.matches("error:").count(), 1, "{cmd}: {err}");
        assert!(err.contains(missing), "{cmd}: {err}");
        assert_eq!(err.matches("os error 2").count(), 1, "{cmd}: {err}");
    }
}

#[test]
fn compare_refuses_an_unknown_solver_before_solving_anything() {
    let out = std::env::temp_dir().join(format!("softplan-compare-bad-{}", std::process::id()));
    let o = out.to_string_lossy().into_owned();
    let (ok, stdout, err) = run(&["compare", "--solvers", "sqp,nope", "--out", &o]);
    assert!(!ok);
    assert!(err.contains("`nope`") && err.contains("sqp"), "{err}");
    // Nothing was planned: no per-solver progress, no output directory.
    assert!(!err.contains("reached"), "{err}");
    assert!(stdout.is_empty(), "{stdout}");
    assert!(!out.exists());
}

#[test]
fn bad_replanner_settings_are_named_before_any_work() {
    let dir = std::env::temp_dir().join(format!("softplan-mpc-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("out");
    let o = out.to_string_lossy().into_owned();
    let knots = dir.join("knots.json");
    std::fs::write(&knots, r#"{"knots": 0}"#).unwrap();
    let unknown = dir.join("unknown.json");
    std::fs::write(&unknown, r#"{"filter": {"bandwidth": 8}}"#).unwrap();
    let k = knots.to_string_lossy().into_owned();
    let u = unknown.to_string_lossy().into_owned();
    // The settings without the replanner.
    let (ok, _, err) = run(&["experiment", "line", "--mpc-settings", &k, "--out", &o]);
    assert!(!ok);
    assert!(err.contains("--controller mpc"), "{err}");
    let (ok, _, err) = run(&["experiment", "line", "--mpc-goal", "--out", &o]);
    assert!(!ok);
    assert!(err.contains("--controller mpc"), "{err}");
    // An out-of-range field and an unknown one, named with the file.
    let (ok, _, err) = run(&[
        "experiment",
        "line",
        "--controller",
        "mpc",
        "--mpc-settings",
        &k,
        "--out",
        &o,
    ]);
    assert!(!ok);
    assert!(
        err.contains("mpc.knots") && err.contains("knots.json"),
        "{err}"
    );
    assert!(!err.contains("planning"), "nothing planned first: {err}");
    let (ok, _, err) = run(&[
        "experiment",
        "line",
        "--controller",
        "mpc",
        "--mpc-settings",
        &u,
        "--out",
        &o,
    ]);
    assert!(!ok);
    assert!(
        err.contains("bandwidth") && err.contains("unknown.json"),
        "{err}"
    );
    let (ok, _, err) = run(&["experiment", "line", "--seeds", "0", "--out", &o]);
    assert!(!ok);
    assert!(err.contains("--seeds"), "{err}");
    assert!(!out.exists());
    std::fs::remove_dir_all(&dir).ok();
}
