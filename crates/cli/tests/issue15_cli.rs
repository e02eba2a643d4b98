//! Regression tests of issue 15 ("Sound and hardened"), one per defect, named after it: each
//! failed on the main branch before its fix.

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

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softplan-issue15-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

fn s(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// A refused run: not successful, one error naming every `needles`, no panic, no abort.
fn assert_refused(what: &str, (ok, _, err): (bool, String, String), needles: &[&str]) {
    assert!(!ok, "{what}: exit 0");
    assert!(!err.contains("panicked"), "{what}: {err}");
    assert!(!err.contains("memory allocation"), "{what}: {err}");
    assert_eq!(err.matches("error:").count(), 1, "{what}: {err}");
    for n in needles {
        assert!(err.contains(n), "{what}: `{n}` missing in {err}");
    }
}

const GOAL_TASK: &str = r#"name = "big"
[start]
position = [-0.769, 0.075, 0.541]
[task]
kind = "goal"
goal = [-0.075, 0.769, 0.541]
[planner]
"#;

#[test]
fn issue15_sizes_are_bounded_before_allocation() {
    let d = scratch("sizes");
    let out = s(&d.join("out"));
    for (planner, field) in [
        ("horizon_s = 1e308", "horizon_s"),
        ("horizon_s = 1e6", "horizon_s"),
        ("dt_s = 1e5\nhorizon_s = 3e5", "dt_s"),
        ("max_duration_s = 1e9", "max_duration_s"),
        ("max_steps = 1000000000000", "max_steps"),
    ] {
        let task = write(&d, "big.toml", &format!("{GOAL_TASK}{planner}\n"));
        assert_refused(
            planner,
            run(&["plan", "--task", &task, "--out", &out]),
            &[field, "size limit"],
        );
    }
    let circle = write(
        &d,
        "circle.toml",
        r#"name = "c"
[start]
position = [-0.288, 0.288, 0.288]
[task]
kind = "circle"
centre = [-0.288, 0.138, 0.288]
radius_m = 0.15
normal = [0.0, 0.0, 1.0]
count = 1000000000000
start = [-0.288, 0.288, 0.288]
"#,
    );
    assert_refused(
        "circle count",
        run(&["plan", "--task", &circle, "--out", &out]),
        &["task.count", "1000000000000", "size limit"],
    );
    assert_refused(
        "--rate-hz",
        run(&[
            "plan",
            "--preset",
            "paper-line",
            "--rate-hz",
            "1e9",
            "--out",
            &out,
        ]),
        &["--rate-hz", "1e9", "size limit"],
    );
    assert_refused(
        "--settle",
        run(&[
            "simulate",
            "--trajectory",
            "examples/trajectories/reach.csv",
            "--settle",
            "1e5",
            "--out",
            &out,
        ]),
        &["settle_time_s", "1e5", "size limit"],
    );
    let gap = write(
        &d,
        "gap.csv",
        "t,q0,q1,q2,q3,q4,q5\n0,0,0,0,0,0,0\n0.1,0,0,0,0,0,0\n1000000,0,0,0,0,0,0\n",
    );
    assert_refused(
        "a 1e6 s gap",
        run(&["simulate", "--trajectory", &gap, "--out", &out]),
        &["reference duration", "1e6", "size limit"],
    );
    // A 20,000-DOF URDF.
    let n = 20_000;
    let mut urdf = String::from("<robot name=\"big\">");
    for i in 0..=n {
        urdf.push_str(&format!(
            "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"0.01\" iyy=\"0.01\" izz=\"0.01\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"
        ));
    }
    for i in 0..n {
        urdf.push_str(&format!(
            "<joint name=\"j{i}\" type=\"revolute\"><parent link=\"l{i}\"/><child link=\"l{}\"/><origin xyz=\"0 0 0.1\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
            i + 1
        ));
    }
    urdf.push_str("</robot>");
    let big = write(&d, "big.urdf", &urdf);
    assert_refused(
        "20,000-DOF URDF",
        run(&["model", "info", "--robot", &big]),
        &["20000 moving joints", "256", "size limit"],
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn issue15_disks_and_ik_seeds_are_bounded() {
    let d = scratch("hangs");
    let arm = std::fs::read_to_string(root().join("robots/bellows_arm.toml")).unwrap();
    assert!(arm.contains("disks = 5"));
    let robot = write(&d, "disks.toml", &arm.replacen("disks = 5", "disks = 1000000", 1));
    assert_refused(
        "disks",
        run(&["model", "info", "--robot", &robot]),
        &["segment[0].disks", "1000000", "size limit"],
    );
    assert_refused(
        "--seeds",
        run(&[
            "model",
            "ik",
            "--target=-0.769,0.075,0.541",
            "--seeds",
            "100000000",
        ]),
        &["seeds", "100000000", "size limit"],
    );
    let _ = std::fs::remove_dir_all(&d);
}
