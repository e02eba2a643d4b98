//! `softplan export` read back by tools softplan did not write: the Python `rosbags` package
//! (rosbag2 MCAP bags, decoded with the standard ROS 2 Humble message types), PyYAML built into
//! rosbags' JointTrajectory type, and numpy for NPZ; every value compared with the plan's or
//! the simulation's JSON. A bag recorded by rosbags (JointState, as on a robot) and the bag
//! `export` writes both import into `check` and `simulate`.
//!
//! Without python3 or its packages (`python3 -m pip install rosbags numpy pyyaml`) the Python
//! comparisons print a skip notice and pass, unless `SOFTPLAN_REQUIRE_PYTHON=1` (then they
//! fail); the Rust-only round trips always run.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use serde_json::Value;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/python/interop.py");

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

fn json_file(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// A fresh directory for one test.
fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softplan-interop-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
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

/// Run the Python reader; `None` (after a notice) when python3 or a package is missing and
/// `SOFTPLAN_REQUIRE_PYTHON` is not `1`.
#[allow(clippy::print_stderr)] // the skip notice is the point: a skipped check must be visible
fn python(args: &[&str]) -> Option<Value> {
    let require = std::env::var("SOFTPLAN_REQUIRE_PYTHON").is_ok_and(|v| v == "1");
    let out = match Command::new("python3").arg(SCRIPT).args(args).output() {
        Ok(o) => o,
        Err(e) => {
            assert!(
                !require,
                "SOFTPLAN_REQUIRE_PYTHON=1 but python3 cannot run: {e}"
            );
            eprintln!(
                "SKIPPED (python3 not found: {e}): the independent reader checks of {args:?}"
            );
            return None;
        }
    };
    let err = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(3) {
        assert!(!require, "SOFTPLAN_REQUIRE_PYTHON=1 but {err}");
        eprintln!(
            "SKIPPED ({}; python3 -m pip install rosbags numpy pyyaml): the independent reader checks of {args:?}",
            err.trim()
        );
        return None;
    }
    assert!(out.status.success(), "interop.py {args:?} failed: {err}");
    Some(serde_json::from_slice(&out.stdout).expect("interop.py prints JSON"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Equal at 1e-12 (relative to the magnitude, absolute below 1).
fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-12 * b.abs().max(1.0),
        "{what}: {a} vs {b}"
    );
}

fn rows_close(a: &Value, b: &Value, what: &str) {
    let (a, b) = (a.as_array().unwrap(), b.as_array().unwrap());
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        close(f(x), f(y), &format!("{what}[{i}]"));
    }
}

fn ns_of(d: &Value) -> i64 {
    d["sec"].as_i64().unwrap() * 1_000_000_000 + d["nanosec"].as_i64().unwrap()
}

/// Every point of a JointTrajectory (as the Python reader prints it) equals the trajectory
/// JSON: values at 1e-12, `time_from_start` the time rounded to the nanosecond.
fn assert_points_equal(msg: &Value, traj: &Value) {
    assert_eq!(msg["joint_names"], traj["coordinates"]);
    let pts = msg["points"].as_array().unwrap();
    let t = traj["t"].as_array().unwrap();
    assert_eq!(pts.len(), t.len(), "one point per sample");
    for (j, p) in pts.iter().enumerate() {
        for (field, key) in [
            ("positions", "q"),
            ("velocities", "qd"),
            ("accelerations", "qdd"),
        ] {
            rows_close(&p[field], &traj[key][j], &format!("point {j} {field}"));
        }
        assert_eq!(p["effort"], serde_json::json!([]));
        let ns = ns_of(&p["time_from_start"]);
        assert_eq!(ns, (f(&t[j]) * 1e9).round() as i64, "point {j} time");
        assert!((ns as f64 / 1e9 - f(&t[j])).abs() <= 0.5e-9);
    }
}

#[test]
fn a_plan_bag_reads_back_with_rosbags_equal_to_the_json() {
    let plan = plan_dir();
    let out = tmp("bag");
    let bag = out.join("line");
    let start: i64 = 1_700_000_000_123_456_789;
    ok(&[
        "export",
        &s(plan),
        "--format",
        "rosbag",
        "--out",
        &s(&bag),
        "--start-time-ns",
        &start.to_string(),
        "--frame-id",
        "base",
    ]);
    assert!(bag.join("metadata.yaml").is_file() && bag.join("line_0.mcap").is_file());
    let Some(read) = python(&["bag", &s(&bag)]) else {
        return;
    };
    let traj = json_file(&plan.join("trajectory.json"));
    let fine = json_file(&plan.join("trajectory_resampled.json"));
    let topics = &read["topics"];
    assert_eq!(
        topics["/softplan/joint_trajectory"]["type"],
        "trajectory_msgs/msg/JointTrajectory"
    );
    assert_eq!(topics["/softplan/joint_trajectory"]["count"], 1);
    assert_eq!(
        topics["/softplan/pressure_reference"]["type"],
        "std_msgs/msg/Float64MultiArray"
    );
    assert_eq!(read["start_time_ns"].as_i64(), Some(start));
    // The trajectory: one message at the start, every point equal to the JSON.
    let jt = &read["messages"]["/softplan/joint_trajectory"][0];
    assert_eq!(jt["log_time_ns"].as_i64(), Some(start));
    assert_eq!(ns_of(&jt["stamp"]), start);
    assert_eq!(jt["frame_id"], "base");
    assert_points_equal(jt, &traj);
    // The pressure references: one per 200 Hz tick, equal to the plan's 200 Hz resampling.
    let refs = read["messages"]["/softplan/pressure_reference"]
        .as_array()
        .unwrap();
    let ft = fine["t"].as_array().unwrap();
    assert_eq!(refs.len(), ft.len());
    let chambers: Vec<&str> = fine["chambers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    for (j, m) in refs.iter().enumerate() {
        assert_eq!(
            m["log_time_ns"].as_i64(),
            Some(start + (f(&ft[j]) * 1e9).round() as i64)
        );
        let d = &m["dim"][0];
        assert_eq!(
            d["label"],
            format!("chamber pressure [Pa]: {}", chambers.join(", "))
        );
        assert_eq!(d["size"].as_u64(), Some(chambers.len() as u64));
        assert_eq!(m["data_offset"], 0);
        rows_close(
            &m["data"],
            &fine["pressures"][j],
            &format!("pressure tick {j}"),
        );
    }
    assert_eq!(read["message_count"].as_u64(), Some(1 + refs.len() as u64));
}

#[test]
fn resampled_export_matches_the_planners_resampling() {
    let plan = plan_dir();
    let out = tmp("resampled");
    let bag = out.join("bag200");
    ok(&[
        "export",
        &s(&plan.join("trajectory.json")),
        "--format",
        "rosbag",
        "--rate-hz",
        "200",
        "--out",
        &s(&bag),
    ]);
    let Some(read) = python(&["bag", &s(&bag)]) else {
        return;
    };
    let fine = json_file(&plan.join("trajectory_resampled.json"));
    assert_points_equal(&read["messages"]["/softplan/joint_trajectory"][0], &fine);
}

#[test]
fn the_yaml_forms_parse_as_a_joint_trajectory() {
    let plan = plan_dir();
    let out = tmp("yaml");
    let msg = out.join("jt.yaml");
    let goal = out.join("goal.yaml");
    ok(&["export", &s(plan), "--format", "yaml", "--out", &s(&msg)]);
    ok(&[
        "export",
        &s(plan),
        "--format",
        "goal-yaml",
        "--out",
        &s(&goal),
    ]);
    let traj = json_file(&plan.join("trajectory.json"));
    let Some(m) = python(&["yaml", &s(&msg)]) else {
        return;
    };
    assert_points_equal(&m, &traj);
    let g = python(&["yaml", &s(&goal), "goal"]).unwrap();
    assert_eq!(g, m, "the goal holds the same message");
}

#[test]
fn npz_reads_back_in_numpy() {
    let plan = plan_dir();
    let out = tmp("npz");
    let file = out.join("line.npz");
    ok(&["export", &s(plan), "--format", "npz", "--out", &s(&file)]);
    let Some(z) = python(&["npz", &s(&file)]) else {
        return;
    };
    let traj = json_file(&plan.join("trajectory.json"));
    let n = traj["t"].as_array().unwrap().len();
    let nq = traj["coordinates"].as_array().unwrap().len();
    let nc = traj["chambers"].as_array().unwrap().len();
    for (name, key, width) in [
        ("q_rad", "q", nq),
        ("qd_rad_s", "qd", nq),
        ("qdd_rad_s2", "qdd", nq),
        ("pressure_pa", "pressures", nc),
        ("p_dot_pa_s", "p_dot", nc),
        ("tip_m", "tip", 3),
    ] {
        let a = &z[name];
        assert_eq!(a["dtype"], "<f8", "{name}");
        assert_eq!(a["shape"], serde_json::json!([n, width]), "{name}");
        for j in 0..n {
            rows_close(&a["data"][j], &traj[key][j], &format!("{name}[{j}]"));
        }
    }
    assert_eq!(z["t_s"]["shape"], serde_json::json!([n]));
    rows_close(&z["t_s"]["data"], &traj["t"], "t_s");
    assert_eq!(z["coordinates"]["data"], traj["coordinates"]);
    assert_eq!(z["chambers"]["data"], traj["chambers"]);
    assert!(
        z["coordinates"]["dtype"]
            .as_str()
            .unwrap()
            .starts_with("<U")
    );
}

fn check_json(path: &Path, extra: &[&str]) -> Value {
    let p = s(path);
    let mut args = vec!["check", "--trajectory", p.as_str(), "--json"];
    args.extend_from_slice(extra);
    let (ok, out, err) = run(&args);
    let v: Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}{err}"));
    assert_eq!(ok, v["feasible"] == true, "{err}");
    v
}

fn same_verdict(a: &Value, b: &Value) {
    for k in ["feasible", "samples", "rate_limit", "qd", "qdd"] {
        assert_eq!(a[k], b[k], "{k}");
    }
    assert_eq!(
        a["violations"].as_array().unwrap().len(),
        b["violations"].as_array().unwrap().len()
    );
    for (k, x) in a["margins"].as_object().unwrap() {
        let (x, y) = (f(x), f(&b["margins"][k]));
        assert!(
            (x - y).abs() <= 1e-6 * y.abs().max(1.0),
            "margin {k}: {x} vs {y}"
        );
    }
}

#[test]
fn an_exported_bag_checks_like_the_plan() {
    let plan = plan_dir();
    let out = tmp("roundtrip");
    let bag = out.join("bag");
    ok(&["export", &s(plan), "--format", "rosbag", "--out", &s(&bag)]);
    let original = check_json(&plan.join("trajectory.json"), &[]);
    let from_bag = check_json(&bag, &[]);
    assert_eq!(from_bag["format"], "rosbag");
    same_verdict(&from_bag, &original);
    // The same through the bare .mcap file, with the topic named, and with the paper's box.
    let mcap = bag.join("bag_0.mcap");
    same_verdict(
        &check_json(&mcap, &["--topic", "/softplan/joint_trajectory"]),
        &original,
    );
    same_verdict(
        &check_json(&bag, &["--constant-box", "0"]),
        &check_json(&plan.join("trajectory.json"), &["--constant-box", "0"]),
    );
    // A bag exported a second time replaces the first.
    ok(&[
        "export",
        &s(plan),
        "--format",
        "rosbag",
        "--out",
        &s(&bag),
        "--start-time-ns",
        "5",
    ]);
    same_verdict(&check_json(&bag, &[]), &original);
    // Wrong topics are named errors.
    let (okk, _, err) = run(&["check", "--trajectory", &s(&bag), "--topic", "/nope"]);
    assert!(!okk && err.contains("no topic `/nope`"), "{err}");
    let (okk, _, err) = run(&[
        "check",
        "--trajectory",
        &s(&bag),
        "--topic",
        "/softplan/pressure_reference",
    ]);
    assert!(!okk && err.contains("Float64MultiArray"), "{err}");
    // The bag of another robot is refused naming both.
    let (okk, _, err) = run(&[
        "check",
        "--trajectory",
        &s(&bag),
        "--robot",
        "robots/four_joint_arm.toml",
    ]);
    assert!(!okk, "{err}");
    // Simulating the bag tracks like simulating the JSON.
    let sim = |traj: &Path, dir: &Path| -> Value {
        let out = ok(&[
            "simulate",
            "--trajectory",
            &s(traj),
            "--out",
            &s(dir),
            "--settle",
            "0.5",
            "--json",
        ]);
        serde_json::from_str(&out).unwrap()
    };
    let a = sim(&bag, &out.join("sim-bag"));
    let b = sim(&plan.join("trajectory.json"), &out.join("sim-json"));
    let (x, y) = (
        f(&a["statistics"]["final_error"]),
        f(&b["statistics"]["final_error"]),
    );
    assert!((x - y).abs() <= 1e-9, "final tip error {x} vs {y}");
}

#[test]
fn a_joint_state_bag_recorded_by_rosbags_imports() {
    let plan = plan_dir();
    let out = tmp("recorded");
    let fine = json_file(&plan.join("trajectory_resampled.json"));
    // Joints in another order than the robot's, and one the robot does not have.
    let coords: Vec<String> = fine["coordinates"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap().to_string())
        .collect();
    let mut names: Vec<String> = coords.iter().rev().cloned().collect();
    names.push("gripper".into());
    let perm: Vec<usize> = names
        .iter()
        .map(|n| coords.iter().position(|c| c == n).unwrap_or(usize::MAX))
        .collect();
    let pick = |key: &str, j: usize| -> Vec<f64> {
        perm.iter()
            .map(|&i| {
                if i == usize::MAX {
                    0.25
                } else {
                    f(&fine[key][j][i])
                }
            })
            .collect()
    };
    let n = fine["t"].as_array().unwrap().len();
    let spec = serde_json::json!({
        "start_ns": 1_000_000_000_000u64,
        "t": fine["t"],
        "names": names,
        "q": (0..n).map(|j| pick("q", j)).collect::<Vec<_>>(),
        "qd": (0..n).map(|j| pick("qd", j)).collect::<Vec<_>>(),
    });
    let spec_path = out.join("spec.json");
    std::fs::write(&spec_path, spec.to_string()).unwrap();
    let bag = out.join("recorded");
    if python(&["record", &s(&bag), &s(&spec_path)]).is_none() {
        return;
    }
    let v = check_json(&bag, &[]);
    assert_eq!(v["format"], "rosbag");
    assert_eq!(v["samples"].as_u64(), Some(n as u64));
    assert_eq!(v["qd"], "file");
    assert_eq!(v["qdd"], "cubic-spline");
    let ignored = v["ignored"].to_string();
    assert!(
        ignored.contains("/chatter") && ignored.contains("gripper"),
        "{ignored}"
    );
    // The same samples as plain JSON (t, q, qd) check the same.
    let plain = serde_json::json!({
        "t": fine["t"], "q": fine["q"], "qd": fine["qd"],
    });
    let plain_path = out.join("plain.json");
    std::fs::write(&plain_path, plain.to_string()).unwrap();
    same_verdict(&v, &check_json(&plain_path, &[]));
    ok(&[
        "simulate",
        "--trajectory",
        &s(&bag),
        "--out",
        &s(&out.join("sim")),
        "--settle",
        "0.2",
    ]);
}

#[test]
fn a_simulation_exports_joint_states_and_npz() {
    let plan = plan_dir();
    let out = tmp("sim");
    let sim = out.join("sim");
    ok(&[
        "simulate",
        "--trajectory",
        &s(&plan.join("trajectory.json")),
        "--out",
        &s(&sim),
        "--settle",
        "0.5",
    ]);
    ok(&["export", &s(&sim), "--format", "rosbag"]);
    ok(&[
        "export",
        &s(&sim.join("simulation.json")),
        "--format",
        "npz",
    ]);
    let (okk, _, err) = run(&["export", &s(&sim), "--format", "yaml"]);
    assert!(!okk && err.contains("no planned JointTrajectory"), "{err}");
    let result = json_file(&sim.join("simulation.json"));
    let series = &result["series"];
    let n = series["t"].as_array().unwrap().len();
    // The recorded joint states import back into check.
    let v = check_json(&sim.join("rosbag"), &[]);
    assert_eq!(v["samples"].as_u64(), Some(n as u64));
    let Some(read) = python(&["bag", &s(&sim.join("rosbag"))]) else {
        return;
    };
    let states = read["messages"]["/joint_states"].as_array().unwrap();
    assert_eq!(states.len(), n);
    for (j, m) in states.iter().enumerate() {
        assert_eq!(m["name"], result["coordinates"]);
        rows_close(&m["position"], &series["q"][j], &format!("q[{j}]"));
        rows_close(&m["velocity"], &series["qd"][j], &format!("qd[{j}]"));
        let ns = (f(&series["t"][j]) * 1e9).round() as i64;
        assert_eq!(ns_of(&m["stamp"]), ns);
        assert_eq!(m["log_time_ns"].as_i64(), Some(ns));
    }
    for (topic, key) in [
        ("/softplan/pressure_reference", "reference_pressures"),
        ("/softplan/chamber_pressure", "pressures"),
    ] {
        let msgs = read["messages"][topic].as_array().unwrap();
        assert_eq!(msgs.len(), n, "{topic}");
        for (j, m) in msgs.iter().enumerate() {
            rows_close(&m["data"], &series[key][j], &format!("{topic} {j}"));
        }
    }
    let z = python(&["npz", &s(&sim.join("simulation.npz"))]).unwrap();
    for (name, key) in [
        ("q_rad", "q"),
        ("qd_rad_s", "qd"),
        ("reference_q_rad", "reference_q"),
        ("pressure_pa", "pressures"),
        ("reference_pressure_pa", "reference_pressures"),
        ("valve_command_pa", "valve_commands"),
        ("tip_m", "tip"),
        ("reference_tip_m", "reference_tip"),
    ] {
        for j in 0..n {
            rows_close(
                &z[name]["data"][j],
                &series[key][j],
                &format!("{name}[{j}]"),
            );
        }
    }
    rows_close(&z["t_s"]["data"], &series["t"], "t_s");
}

#[test]
fn export_refuses_bad_input_and_foreign_destinations() {
    let plan = plan_dir();
    let out = tmp("refuse");
    let (okk, _, err) = run(&["export", &s(&out), "--format", "npz"]);
    assert!(!okk && err.contains("neither trajectory.json"), "{err}");
    // A directory that is not a bag is not replaced.
    let keep = out.join("keep");
    std::fs::create_dir_all(&keep).unwrap();
    std::fs::write(keep.join("notes.txt"), "mine").unwrap();
    let (okk, _, err) = run(&["export", &s(plan), "--format", "rosbag", "--out", &s(&keep)]);
    assert!(!okk && err.contains("not a rosbag2 bag"), "{err}");
    assert_eq!(
        std::fs::read_to_string(keep.join("notes.txt")).unwrap(),
        "mine"
    );
    // A plan is exported for the robot it was made for only.
    let (okk, _, err) = run(&[
        "export",
        &s(plan),
        "--format",
        "rosbag",
        "--out",
        &s(&out.join("b")),
        "--robot",
        "robots/four_joint_arm.toml",
    ]);
    assert!(!okk && err.contains("was planned for robot"), "{err}");
    assert!(!out.join("b").exists());
}
