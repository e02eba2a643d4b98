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
        &["settle_time_s", "100000.0", "size limit"],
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
    let robot = write(
        &d,
        "disks.toml",
        &arm.replacen("disks = 5", "disks = 1000000", 1),
    );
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

fn run_in(dir: &Path, args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_softplan"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run softplan");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Files whose name marks them as temporary, anywhere under `dir`.
fn litter(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        let name = e.file_name().to_string_lossy().into_owned();
        if p.is_dir() {
            found.extend(litter(&p));
        } else if name.contains(".tmp") || name == ".softplan.lock" {
            found.push(p);
        }
    }
    found
}

/// A plan directory of the paper's line (a few seconds).
fn plan_dir(d: &Path) -> PathBuf {
    let pl = d.join("plan");
    let (ok, _, err) = run(&["plan", "--preset", "paper-line", "--out", &s(&pl)]);
    assert!(ok, "{err}");
    pl
}

#[test]
fn issue15_plot_writes_atomically_with_unique_temp_names() {
    let d = scratch("atomic");
    let pl = plan_dir(&d);
    assert!(litter(&pl).is_empty(), "{:?}", litter(&pl));
    // What a killed run of the old code left behind: its fixed temporary name, here in the way
    // as a directory. A later run must not trip on it.
    std::fs::create_dir_all(pl.join("tip_vs_time.tmp.png")).unwrap();
    let (ok, _, err) = run(&["plot", &s(&pl)]);
    assert!(ok, "{err}");
    assert!(pl.join("tip_vs_time.png").is_file());
    std::fs::remove_dir_all(pl.join("tip_vs_time.tmp.png")).unwrap();
    assert!(litter(&pl).is_empty(), "{:?}", litter(&pl));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn issue15_output_directory_is_locked() {
    let d = scratch("lock");
    let pl = plan_dir(&d);
    let figs = d.join("figs");
    std::fs::create_dir_all(&figs).unwrap();
    // Held by a live process (pid 1 always exists): refused, naming the directory and holder.
    std::fs::write(figs.join(".softplan.lock"), "1\n").unwrap();
    let (ok, _, err) = run(&["plot", &s(&pl), "--out", &s(&figs)]);
    assert!(!ok);
    assert!(
        err.contains("in use by another softplan run") && err.contains("process 1"),
        "{err}"
    );
    assert!(!figs.join("tip_vs_time.png").exists(), "nothing written");
    // A lock left by a killed run (its process is gone) is stale and replaced.
    std::fs::write(figs.join(".softplan.lock"), "4000000000\n").unwrap();
    let (ok, _, err) = run(&["plot", &s(&pl), "--out", &s(&figs)]);
    assert!(ok, "{err}");
    assert!(figs.join("tip_vs_time.png").is_file());
    assert!(
        !figs.join(".softplan.lock").exists(),
        "the lock is released"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn issue15_task_name_is_a_safe_path_component() {
    let d = scratch("name");
    let work = d.join("a").join("b");
    std::fs::create_dir_all(&work).unwrap();
    let task = write(
        &d,
        "escape.toml",
        &format!("{GOAL_TASK}max_steps = 1\n")
            .replace("name = \"big\"", "name = \"x/../../../escaped_by_name\""),
    );
    let (_, _, err) = run_in(&work, &["plan", "--task", &task]);
    assert!(!err.contains("panicked"), "{err}");
    assert!(!d.join("escaped_by_name").exists(), "escaped: {err}");
    assert!(
        !d.join("a").join("escaped_by_name").exists(),
        "escaped: {err}"
    );
    let out = work.join("out").join("plan-x__________escaped_by_name");
    assert!(out.join("trajectory.json").is_file(), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn issue15_nonsense_robot_and_task_values_are_refused() {
    let d = scratch("nonsense");
    let arm = std::fs::read_to_string(root().join("robots/bellows_arm.toml")).unwrap();
    let cases = [
        (
            "p_min below vacuum",
            arm.replacen("p_min = 0.0", "p_min = -200000.0", 1),
            vec!["segment[0].chamber[0].p_min", "vacuum"],
        ),
        (
            "bias of 1e9 Pa",
            arm.replacen(
                "mode = \"mid-range\"",
                "mode = \"fixed\"\npressure = 1e9",
                1,
            ),
            vec!["allocation.pressure", "1e9"],
        ),
        (
            "duplicate chamber",
            arm.replacen("name = \"-u\"", "name = \"+u\"", 1),
            vec!["segment[0].chamber[1].name", "+u"],
        ),
        (
            "duplicate segment",
            arm.replacen("name = \"joint1\"", "name = \"joint0\"", 1),
            vec!["name", "joint0", "another segment"],
        ),
    ];
    for (what, text, needles) in cases {
        assert_ne!(text, arm, "{what}: the edit applied");
        let robot = write(&d, "robot.toml", &text);
        assert_refused(what, run(&["model", "info", "--robot", &robot]), &needles);
    }
    let urdf = std::fs::read_to_string(root().join("crates/model/tests/data/double_pendulum.urdf"))
        .unwrap();
    let first = urdf
        .split("<joint name=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .unwrap()
        .to_string();
    let second = urdf
        .split("<joint name=\"")
        .nth(2)
        .and_then(|r| r.split('"').next())
        .unwrap()
        .to_string();
    let dup = urdf.replacen(
        &format!("<joint name=\"{second}\""),
        &format!("<joint name=\"{first}\""),
        1,
    );
    let robot = write(&d, "dup.urdf", &dup);
    assert_refused(
        "duplicate URDF joint",
        run(&["model", "info", "--robot", &robot]),
        &[&first, "used twice"],
    );
    let task = write(&d, "eps.toml", &format!("{GOAL_TASK}epsilon_m = 100\n"));
    assert_refused(
        "epsilon_m = 100",
        run(&["plan", "--task", &task, "--out", &s(&d.join("out"))]),
        &["epsilon_m", "100"],
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn issue15_exit_status_and_messages() {
    let d = scratch("exit");
    assert_refused(
        "ik not converged",
        run(&[
            "model",
            "ik",
            "--robot",
            "crates/model/tests/data/double_pendulum.urdf",
            "--target=5,5,5",
        ]),
        &["did not converge"],
    );
    assert_refused(
        "eval NaN",
        run(&["model", "eval", "--q", "1e300,0,0,0,0,0"]),
        &["non-finite", "NaN"],
    );
    assert_refused(
        "--tip on TOML",
        run(&["model", "eval", "--q", "0,0,0,0,0,0", "--tip", "foo"]),
        &["--tip foo", "TOML"],
    );
    for b in [
        "--constant-box=NaN",
        "--constant-box=inf",
        "--constant-box=-5",
    ] {
        assert_refused(
            b,
            run(&[
                "check",
                "--trajectory",
                "examples/trajectories/reach.csv",
                b,
            ]),
            &["--constant-box"],
        );
    }
    // A partial [planner.weights] keeps the omitted fields' defaults.
    let task = write(
        &d,
        "weights.toml",
        &format!("{GOAL_TASK}max_steps = 1\n[planner.weights]\nq = [1.0, 1.0, 1.0]\n"),
    );
    let (_, _, err) = run(&["plan", "--task", &task, "--out", &s(&d.join("out"))]);
    assert!(
        err.contains("step-limit") && !err.contains("weights"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn issue15_check_refuses_malformed_plan_arrays() {
    let d = scratch("arrays");
    let pl = plan_dir(&d);
    let text = std::fs::read_to_string(pl.join("trajectory.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit, &[&str]); 5] = [
        (
            "short pressures",
            |v| {
                v["pressures"].as_array_mut().unwrap().pop();
            },
            &["`pressures`", "one per sample of `t`"],
        ),
        (
            "short tips",
            |v| {
                v["tip"].as_array_mut().unwrap().pop();
            },
            &["`tip`", "one per sample of `t`"],
        ),
        (
            "11 pressure columns",
            |v| {
                for r in v["pressures"].as_array_mut().unwrap() {
                    r.as_array_mut().unwrap().pop();
                }
            },
            &["`pressures`", "needs 12"],
        ),
        (
            "5 coordinate names",
            |v| {
                v["coordinates"].as_array_mut().unwrap().pop();
            },
            &["`q`", "needs 5"],
        ),
        (
            "another robot",
            |v| v["robot"] = serde_json::json!("other_arm"),
            &["`other_arm`", "bellows_arm"],
        ),
    ];
    for (what, edit, needles) in cases {
        let mut e = v.clone();
        edit(&mut e);
        let f = write(&d, "bad.json", &e.to_string());
        let mut n = needles.to_vec();
        n.push(&f);
        assert_refused(what, run(&["check", "--trajectory", &f]), &n);
        assert_refused(
            what,
            run(&["simulate", "--trajectory", &f, "--out", &s(&d.join("sim"))]),
            needles,
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn issue15_simulate_reads_trajectories_like_check() {
    let d = scratch("reader");
    let pl = plan_dir(&d);
    let text = std::fs::read_to_string(pl.join("trajectory.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit, &str); 4] = [
        (
            "no schema_version",
            |v| {
                v.as_object_mut().unwrap().remove("schema_version");
            },
            "unknown field",
        ),
        (
            "a future schema_version",
            |v| v["schema_version"] = serde_json::json!(99),
            "schema_version 99",
        ),
        (
            "an unknown key",
            |v| v["bogus"] = serde_json::json!(1),
            "bogus",
        ),
        (
            "a bad enum value",
            |v| v["sampling"] = serde_json::json!("nope"),
            "nope",
        ),
    ];
    for (what, edit, needle) in cases {
        let mut e = v.clone();
        edit(&mut e);
        let f = write(&d, "bad.json", &e.to_string());
        for cmd in ["check", "simulate"] {
            assert_refused(
                &format!("{cmd}: {what}"),
                run(&[cmd, "--trajectory", &f, "--out", &s(&d.join("sim"))]
                    [..if cmd == "check" { 3 } else { 5 }]),
                &[needle],
            );
        }
    }
    // Fake stored pressures are not the feedforward: the run tracks as well as the real file.
    let mut e = v.clone();
    let n = e["t"].as_array().unwrap().len();
    e["pressures"] = serde_json::json!(vec![vec![1e12; 12]; n]);
    let f = write(&d, "fake.json", &e.to_string());
    let stats = |file: &str| {
        let (ok, out, err) = run(&[
            "simulate",
            "--trajectory",
            file,
            "--out",
            &s(&d.join("sim")),
            "--json",
        ]);
        assert!(ok, "{err}");
        let r: serde_json::Value = serde_json::from_str(&out).unwrap();
        r["statistics"].clone()
    };
    assert_eq!(stats(&f), stats(&s(&pl.join("trajectory.json"))));
    let _ = std::fs::remove_dir_all(&d);
}

/// `v` without its `timing` sections (at any depth): the one place of every JSON output that
/// holds wall-clock figures.
fn without_timing(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.remove("timing");
            m.values_mut().for_each(without_timing);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(without_timing),
        _ => {}
    }
}

/// Every file under `dir`, relative to it, sorted.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out.sort();
    out
}

/// Two output directories of identical runs hold the same files, byte-identical once the
/// `timing` sections are removed (JSON: the `timing` objects; Markdown: the final `## Timing`
/// section); CSV, PNG and SVG files byte-identical as they are; no file names the output
/// directory's absolute path.
fn assert_identical_but_timing(a: &Path, b: &Path) -> usize {
    let fa = files_under(a);
    assert_eq!(fa, files_under(b), "different files");
    for f in &fa {
        let name = f.to_string_lossy();
        let [x, y] = [a, b].map(|d| std::fs::read(d.join(f)).unwrap());
        for (bytes, dir) in [(&x, a), (&y, b)] {
            let text = String::from_utf8_lossy(bytes);
            assert!(
                !text.contains(&*dir.to_string_lossy()),
                "{name} names its absolute output directory"
            );
        }
        if name.ends_with(".json") {
            let [mut x, mut y]: [serde_json::Value; 2] =
                [x, y].map(|t| serde_json::from_slice(&t).unwrap());
            without_timing(&mut x);
            without_timing(&mut y);
            let [x, y] = [x, y].map(|v| serde_json::to_string_pretty(&v).unwrap());
            assert!(x == y, "{name} differs beyond its `timing` sections");
        } else if name.ends_with(".md") {
            let cut = |t: Vec<u8>| {
                let t = String::from_utf8(t).unwrap();
                match t.find("\n## Timing\n") {
                    Some(i) => t[..i].to_string(),
                    None => t,
                }
            };
            assert!(
                cut(x) == cut(y),
                "{name} differs beyond its `## Timing` section"
            );
        } else {
            assert!(x == y, "{name} differs");
        }
    }
    fa.len()
}

/// Item 7: identical runs of `plan` and of `experiment line --quick` (plan, five simulations,
/// statistics, report and plots) differ only in their `timing` sections.
#[test]
fn issue15_identical_runs_differ_only_in_timings() {
    let d = scratch("determinism");
    let dirs = [d.join("one"), d.join("two")];
    for dir in &dirs {
        let (ok, _, err) = run(&["plan", "--preset", "paper-line", "--out", &s(dir)]);
        assert!(ok, "{err}");
    }
    assert_eq!(assert_identical_but_timing(&dirs[0], &dirs[1]), 5);
    // The wall-clock fields are all in the one section.
    let tr: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dirs[0].join("trajectory.json")).unwrap())
            .unwrap();
    let timing = &tr["summary"]["timing"];
    assert!(timing["wall_time_s"].as_f64().unwrap() > 0.0, "{timing}");
    assert!(timing["solver_time_s"].as_f64().unwrap() > 0.0, "{timing}");
    assert_eq!(
        timing["step_wall_time_s"].as_array().unwrap().len(),
        tr["summary"]["per_step"].as_array().unwrap().len()
    );
    assert!(tr["summary"]["per_step"][0].get("wall_time_s").is_none());
    assert!(tr["summary"]["totals"].get("solver_time_s").is_none());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dirs[0].join("summary.json")).unwrap())
            .unwrap();
    assert!(
        summary["files"]
            .as_array()
            .unwrap()
            .iter()
            .all(|f| !f.as_str().unwrap().contains('/')),
        "paths relative to the output directory: {}",
        summary["files"]
    );
    let dirs = [d.join("exp-one"), d.join("exp-two")];
    for dir in &dirs {
        let (ok, _, err) = run(&["experiment", "line", "--quick", "--out", &s(dir)]);
        assert!(ok, "{err}");
    }
    let n = assert_identical_but_timing(&dirs[0], &dirs[1]);
    assert!(n > 20, "{n} files");
    let sim: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dirs[0].join("nominal/simulation.json")).unwrap(),
    )
    .unwrap();
    assert!(sim["summary"]["timing"]["wall_time_s"].as_f64().unwrap() > 0.0);
    assert!(sim["summary"].get("wall_time").is_none());
    let _ = std::fs::remove_dir_all(&d);
}

/// Item 7: a trajectory file written by the previous schema (version 1: wall times in
/// `summary.wall_time_s`, `totals.solver_time_s` and each `per_step[i].wall_time_s`) is still
/// read by `check` and `simulate`, its wall times moved into `timing`.
#[test]
fn issue15_schema_1_trajectories_are_still_read() {
    let d = scratch("schema1");
    let (ok, _, err) = run(&["plan", "--preset", "paper-line", "--out", &s(&d.join("p"))]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(d.join("p/trajectory.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["schema_version"], 2);
    // Rewrite it as version 1 wrote it.
    let t = v["summary"]["timing"].clone();
    let sm = v["summary"].as_object_mut().unwrap();
    sm.remove("timing");
    sm.insert("wall_time_s".into(), t["wall_time_s"].clone());
    sm["totals"]["solver_time_s"] = t["solver_time_s"].clone();
    for (i, row) in sm["per_step"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .enumerate()
    {
        row["wall_time_s"] = t["step_wall_time_s"][i].clone();
    }
    v["schema_version"] = 1.into();
    let old = write(&d, "old.json", &serde_json::to_string_pretty(&v).unwrap());
    let back = softplan_planner::Trajectory::from_json_str(
        &std::fs::read_to_string(&old).unwrap(),
        "old.json",
    )
    .unwrap();
    assert_eq!(
        back.summary.as_ref().unwrap().timing.wall_time_s,
        t["wall_time_s"].as_f64().unwrap()
    );
    let now = softplan_planner::Trajectory::from_json_str(&text, "new.json").unwrap();
    assert_eq!(back, now);
    let (ok, out, err) = run(&["check", "--trajectory", &old]);
    assert!(ok, "{out} {err}");
    let (ok, _, err) = run(&[
        "simulate",
        "--trajectory",
        &old,
        "--out",
        &s(&d.join("sim")),
    ]);
    assert!(ok, "{err}");
    // Version 3 is refused.
    v["schema_version"] = 3.into();
    let future = write(&d, "future.json", &v.to_string());
    let (ok, _, err) = run(&["check", "--trajectory", &future]);
    assert!(!ok && err.contains("schema_version 3"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn issue15_messages_blame_the_robot_and_print_huge_numbers_compactly() {
    let d = scratch("messages");
    // A task written for the 6-coordinate arm, run on the 8-coordinate one.
    let task = write(
        &d,
        "six.toml",
        &format!("{GOAL_TASK}[planner.weights]\nr = [10.0, 10.0, 10.0, 10.0, 10.0, 10.0]\n")
            .replace(
                "position = [-0.769, 0.075, 0.541]",
                "q = [0, 0, 0, 0, 0, 0, 0, 0]",
            ),
    );
    assert_refused(
        "another robot's weights.r",
        run(&[
            "plan",
            "--task",
            &task,
            "--robot",
            "robots/four_joint_arm.toml",
            "--out",
            &s(&d.join("out")),
        ]),
        &["weights.r", "the robot has 8 coordinates", "another robot"],
    );
    let (ok, _, err) = run(&[
        "simulate",
        "--trajectory",
        "examples/trajectories/reach.csv",
        "--settle=-1e300",
        "--out",
        &s(&d.join("out")),
    ]);
    assert!(!ok);
    assert!(err.contains("-1e300") && err.len() < 400, "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

/// Item D: `check --rate-hz 200` checks between the samples and reports the torque residual of
/// an under-actuated trajectory there (joint 0's chambers all at one angle: one direction of
/// joint 0 unactuated) with its time and coordinate; at the knots (each statically balanced) the
/// same file has no residual.
#[test]
fn issue15_check_rate_hz_reports_the_torque_residual_between_knots() {
    use softplan_model::{RobotModel, Segment, SoftArm, algorithms};
    let dir = scratch("residual");
    let mut d = SoftArm::default_robot().description().clone();
    if let Segment::SoftJoint(j) = &mut d.segments[0] {
        let a = j.chambers[0].angle;
        for c in &mut j.chambers {
            c.angle = a;
        }
    }
    let robot_path = write(&dir, "one_angle.toml", &d.to_toml_string().unwrap());
    let robot = SoftArm::from_description(d, "one_angle").unwrap();
    let w = robot.pressure_actuation().unwrap().unactuated_directions()[0].clone();
    let mut data = robot.create_data();
    let z = vec![0.0; 6];
    let mut traj = softplan_planner::Trajectory::new(&robot, softplan_planner::Sampling::Knots);
    for (k, a) in [0.0, 0.15, 0.3].into_iter().enumerate() {
        // Balanced along `w` (secant method): no static residual at the knot.
        let at = |s: f64| -> Vec<f64> {
            (0..6)
                .map(|i| s * w[i] + if i == 2 { a } else { 0.0 })
                .collect()
        };
        let mut f = |s: f64| {
            let t = algorithms::inverse_dynamics(&robot, &mut data, &at(s), &z, &z).unwrap();
            (0..6).map(|i| w[i] * t[i]).sum::<f64>()
        };
        let (mut s0, mut s1) = (0.0, 0.05);
        let (mut f0, mut f1) = (f(s0), f(s1));
        for _ in 0..50 {
            if f1.abs() < 1e-12 || f1 == f0 {
                break;
            }
            let s2 = s1 - f1 * (s1 - s0) / (f1 - f0);
            (s0, f0, s1) = (s1, f1, s2);
            f1 = f(s1);
        }
        let q = at(s1);
        let st = softplan_planner::StartState::at_rest(&robot, &q).unwrap();
        traj.push(
            0.2 * k as f64,
            q,
            z.clone(),
            z.clone(),
            st.p.clone(),
            vec![0.0; st.p.len()],
            st.tip,
        );
    }
    let traj_path = write(&dir, "knots.json", &traj.to_json().unwrap());
    let (_, out, _) = run(&["check", "--robot", &robot_path, "--trajectory", &traj_path]);
    assert!(!out.contains("torque residual"), "{out}");
    let (ok, out, err) = run(&[
        "check",
        "--robot",
        &robot_path,
        "--trajectory",
        &traj_path,
        "--rate-hz",
        "200",
    ]);
    assert!(!ok, "{out}");
    assert!(err.contains("violated bounds"), "{err}");
    assert!(out.contains("resampled at 200 Hz"), "{out}");
    let line = out
        .lines()
        .find(|l| l.starts_with("torque residual:"))
        .unwrap_or_else(|| panic!("no residual line in {out}"));
    assert!(
        line.contains("joint0.") && line.contains("at t = "),
        "{line}"
    );
    assert!(
        out.lines().any(|l| l.contains("torque residual")
            && l.contains("t = 0.1")
            && l.contains("joint0.")),
        "{out}"
    );
    // JSON output carries the rate.
    let (_, out, _) = run(&[
        "check",
        "--robot",
        &robot_path,
        "--trajectory",
        &traj_path,
        "--rate-hz",
        "200",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["rate_hz"], 200.0);
    assert!(
        v["violations"]
            .as_array()
            .unwrap()
            .iter()
            .any(|x| x["kind"] == "torque-residual")
    );
}
