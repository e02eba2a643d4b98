//! `softplan model ...` and `softplan solvers` end to end, through the binary.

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

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn eval_json_has_the_documented_keys_and_consistent_values() {
    let (ok, out, err) = softplan(&[
        "model",
        "eval",
        "--robot",
        "robots/bellows_arm.toml",
        "--q",
        "0.3,-0.2,0.4,0.1,-0.5,0.2",
        "--qd",
        "0.5,-0.4,0.3,0.2,-0.1,0.6",
        "--qdd",
        "1,-2,0.5,0.3,-1,2",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "tip_position",
        "tip_rotation",
        "tau",
        "gravity",
        "bias",
        "mass_matrix",
        "pressures",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // tau = M qdd + bias + K q + D qd (default arm: K, D diagonal per joint).
    let q = [0.3, -0.2, 0.4, 0.1, -0.5, 0.2];
    let qd = [0.5, -0.4, 0.3, 0.2, -0.1, 0.6];
    let qdd = [1.0, -2.0, 0.5, 0.3, -1.0, 2.0];
    let k = [136.0, 136.0, 27.0, 27.0, 27.0, 27.0];
    let d = [7.5, 7.5, 2.0, 2.0, 2.0, 2.0];
    let tau = floats(&v["tau"]);
    let bias = floats(&v["bias"]);
    let m: Vec<Vec<f64>> = v["mass_matrix"]
        .as_array()
        .unwrap()
        .iter()
        .map(floats)
        .collect();
    for i in 0..6 {
        let mq: f64 = (0..6).map(|j| m[i][j] * qdd[j]).sum();
        let expect = mq + bias[i] + k[i] * q[i] + d[i] * qd[i];
        assert!((tau[i] - expect).abs() < 1e-9 * (1.0 + tau[i].abs()), "{i}");
    }
    let rot: Vec<Vec<f64>> = v["tip_rotation"]
        .as_array()
        .unwrap()
        .iter()
        .map(floats)
        .collect();
    // Rotation is orthonormal (row-major 3x3).
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| rot[i][k] * rot[j][k]).sum();
            assert!((dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
        }
    }
    assert_eq!(floats(&v["pressures"]).len(), 12);
}

#[test]
fn default_robot_is_used_without_robot_flag_and_info_works() {
    let (ok, out, err) = softplan(&["model", "info", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["nq"], 6);
    assert_eq!(v["coordinates"][0]["name"], "joint0.u");
    assert_eq!(v["chambers"][0]["p_max_pa"], 310000.0);
    assert_eq!(v["chambers"].as_array().unwrap().len(), 12);
    let m = v["total_mass_kg"].as_f64().unwrap();
    assert!((m - 12.66).abs() < 0.01);
}

#[test]
fn ik_finds_the_papers_start_within_limits() {
    let (ok, out, err) = softplan(&["model", "ik", "--target", "-0.769,0.075,0.541", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["converged"], true);
    assert!(v["residual_m"].as_f64().unwrap() < 1e-6);
    assert_eq!(v["static_pressures_feasible"], true);
    assert_eq!(v["method"], "static-ik");
    // The answer states its static pressure margin, at least the planner's 1 % of the range.
    let margin = v["static_margin_pa"].as_f64().unwrap();
    let fraction = v["static_margin_fraction"].as_f64().unwrap();
    assert!(
        fraction >= 0.01 - 1e-6 && margin >= 0.01 * 310e3 - 1.0,
        "{margin} {fraction}"
    );
    let p = floats(&v["static_pressures"]);
    let lowest = p.iter().cloned().fold(f64::INFINITY, f64::min);
    let highest = p.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!((margin - lowest.min(310e3 - highest)).abs() < 1e-6);
}

#[test]
fn ik_holds_the_papers_circle_bottom_within_the_pressure_limits() {
    // The way point whose plain IK answer needs about 50 kPa below p_min.
    let (ok, out, err) = softplan(&["model", "ik", "--target", "-0.288,-0.012,0.288", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["residual_m"].as_f64().unwrap() < 1e-6);
    assert!(v["static_margin_fraction"].as_f64().unwrap() >= 0.01 - 1e-6);
    for p in floats(&v["static_pressures"]) {
        assert!((0.0..=310e3).contains(&p), "{p}");
    }
    // A point no configuration holds: a clear error, non-zero exit.
    let (ok, _, err) = softplan(&["model", "ik", "--target", "0,0,0.3"]);
    assert!(
        !ok && err.contains("no statically feasible configuration found"),
        "{err}"
    );
}

#[test]
fn ik_of_a_rigid_urdf_robot_is_plain_ik() {
    let (ok, out, err) = softplan(&[
        "model",
        "ik",
        "--robot",
        "crates/model/tests/data/panda_like.urdf",
        "--target",
        "0.3,0.0,0.5",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["method"], "ik");
    assert!(v.get("static_margin_pa").is_none());
    assert!(v.get("static_pressures").is_none());
}

#[test]
fn bad_input_gives_clear_errors() {
    let (ok, _, err) = softplan(&["model", "eval", "--q", "1,2"]);
    assert!(!ok && err.contains("--q has 2 values"), "{err}");
    let (ok, _, err) = softplan(&["model", "info", "--robot", "no/such/robot.toml"]);
    assert!(!ok && err.contains("no/such/robot.toml"), "{err}");
    let (ok, _, err) = softplan(&["model", "eval", "--q", "0,0,0,0,0,nan"]);
    assert!(!ok && err.contains("not finite"), "{err}");
    let (ok, _, err) = softplan(&["model", "ik", "--target", "1,2"]);
    assert!(!ok && err.contains("--target needs 3 values"), "{err}");
    // `--tip` names a URDF tip link in every `model` command (not a position).
    let (ok, _, err) = softplan(&["model", "ik", "--tip", "-0.769,0.075,0.541"]);
    assert!(!ok && err.contains("--target"), "{err}");
    // A tip link for a soft arm (whose description fixes its tip) is refused, named.
    for robot in [&["--robot", "robots/bellows_arm.toml"][..], &[]] {
        let args = [&["model", "info", "--tip", "tool"][..], robot].concat();
        let (ok, _, err) = softplan(&args);
        assert!(
            !ok && err.contains("tool") && err.contains("soft arm"),
            "{err}"
        );
    }
}

#[test]
fn solvers_lists_the_registry() {
    let (ok, out, err) = softplan(&["solvers", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let names: Vec<&str> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["name"].as_str().unwrap())
        .collect();
    assert!(names.contains(&"cobyla"), "{names:?}");
    assert!(names.iter().any(|n| n.starts_with("nlopt-")), "{names:?}");
}

#[test]
fn urdf_chains_evaluate_without_pressures() {
    let (ok, out, err) = softplan(&[
        "model",
        "eval",
        "--robot",
        "crates/model/tests/data/panda_like.urdf",
        "--q",
        "0.1,0.2,0.3,-1.0,0.1,1.0,0.2",
        "--json",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v.get("pressures").is_none());
    assert_eq!(floats(&v["tau"]).len(), 7);
    // No passive terms: at rest tau equals gravity.
    let tau = floats(&v["tau"]);
    let g = floats(&v["gravity"]);
    for i in 0..7 {
        assert!((tau[i] - g[i]).abs() < 1e-12);
    }
    let (ok, _, err) = softplan(&["model", "info", "--robot", "README.md"]);
    assert!(
        !ok && err.contains("unknown robot description format"),
        "{err}"
    );
}

/// `model info` names the torque directions no chamber can produce.
#[test]
fn info_names_unactuated_directions() {
    let (ok, out, err) = softplan(&["model", "info", "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["unactuated_directions"].as_array().unwrap().len(), 0);
    // The default arm with joint 0's chambers removed.
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/bellows_arm.toml"
    ))
    .unwrap();
    let first = text.find("[[segment.chamber]]").unwrap();
    let next = first + text[first..].find("[[segment]]").unwrap();
    let cut = format!("{}{}", &text[..first], &text[next..]);
    let path = std::env::temp_dir().join(format!("softplan-passive-{}.toml", std::process::id()));
    std::fs::write(&path, cut).unwrap();
    let p = path.to_string_lossy().into_owned();
    let (ok, out, err) = softplan(&["model", "info", "--robot", &p, "--json"]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let dirs = v["unactuated_directions"].as_array().unwrap();
    assert_eq!(dirs.len(), 2, "{dirs:?}");
    let (ok, text_out, err) = softplan(&["model", "info", "--robot", &p]);
    assert!(ok, "{err}");
    assert!(
        text_out.contains("unactuated")
            && text_out.contains("joint0.u")
            && text_out.contains("joint0.v"),
        "{text_out}"
    );
    let _ = std::fs::remove_file(&path);
}
