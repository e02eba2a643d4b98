//! Replays every committed fuzz corpus file (`fuzz/corpus/<target>/*`) and every shipped input
//! through the fuzz target bodies (`fuzz/src/lib.rs`), on stable: `cargo test --workspace` catches
//! a regression of a reader without nightly or cargo-fuzz. A crash the fuzzer finds gets a
//! regression test here named `fuzz_<target>_<what>` (none so far).

#[path = "../../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod targets;

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
}

/// Every regular file of `fuzz/corpus/<target>`, sorted.
fn corpus(target: &str) -> Vec<PathBuf> {
    let dir = root().join("fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("reading {}: {e}", dir.display()))
        .map(|e| e.expect("corpus entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

fn replay(target: &str, body: fn(&[u8])) {
    let files = corpus(target);
    assert!(
        !files.is_empty(),
        "the committed corpus of `{target}` is empty"
    );
    for f in &files {
        let data = std::fs::read(f).unwrap_or_else(|e| panic!("reading {}: {e}", f.display()));
        // A panic names the file: the body runs under catch_unwind to say which.
        if std::panic::catch_unwind(|| body(&data)).is_err() {
            panic!("fuzz target `{target}` panicked on {}", f.display());
        }
    }
}

#[test]
fn corpus_robot_toml() {
    replay("robot_toml", targets::robot_toml);
}

#[test]
fn corpus_urdf() {
    replay("urdf", targets::urdf);
}

#[test]
fn corpus_task_toml() {
    replay("task_toml", targets::task_toml);
}

#[test]
fn corpus_trajectory_json() {
    replay("trajectory_json", targets::trajectory_json);
}

#[test]
fn corpus_trajectory_csv() {
    replay("trajectory_csv", targets::trajectory_csv);
}

#[test]
fn corpus_sim_settings_json() {
    replay("sim_settings_json", targets::sim_settings_json);
}

/// Found by `task_toml` (a mutated `examples/tri_chamber_arm/reach.toml`): a fixed-size TOML array
/// with an extra element (`position = [0.15, -0, 0, 0.5]`) was accepted and silently truncated
/// to its first three values; the same held for every `[f64; N]` field of the TOML readers (robot
/// `gravity = [0, 0, -9.81, 5]` read as `[0, 0, -9.81]`). Every reader now checks the length
/// (`softplan_model::serde_util::array`).
#[test]
fn fuzz_task_toml_extra_array_element_is_refused() {
    let text = "name = \"x\"\n[start]\nposition = [0.15, -0.0, 0.0, 0.5]\n\
                [task]\nkind = \"goal\"\ngoal = [0.15, 0.0, 0.5]\n";
    let e = softplan_planner::TaskFile::from_toml_str(text, "<test>")
        .expect_err("a 4-element `start.position` was accepted")
        .to_string();
    assert!(
        e.contains("in `start.position`") && e.contains("invalid length 4"),
        "{e}"
    );
    let robot = softplan_model::DEFAULT_ROBOT_TOML.replacen(
        "gravity = [0.0, 0.0, -9.81]",
        "gravity = [0, 0, -9.81, 5]",
        1,
    );
    let e = softplan_model::RobotDescription::from_toml_str(&robot, "<robot>")
        .expect_err("a 4-element `gravity` was accepted")
        .to_string();
    assert!(
        e.contains("in `gravity`") && e.contains("invalid length 4"),
        "{e}"
    );
}
