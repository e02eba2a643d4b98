//! The retiming's second-order part against `toppra` (PyPI: Pham & Pham's TOPP-RA), and the rate
//! bound toppra does not honour. `softplan retime --rate-limit none --export-constraints`
//! writes the pressure rows of the planned paper line on its grid; `tests/python/
//! toppra_compare.py` solves them with toppra; the two durations must agree within 1 %.
//! toppra's time law, written as a plain trajectory, must fail `softplan check` on the lag bound
//! (its pressures stay in their box), while `softplan retime` with the lag bound passes it.
//!
//! The Python interpreter is `$SOFTPLAN_PYTHON` (default `python3`). Without it, numpy or toppra
//! (`python3 -m pip install numpy toppra`) the toppra comparison prints a skip notice and
//! passes, unless `SOFTPLAN_REQUIRE_PYTHON=1` (then it fails).

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
const SCRIPT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/python/toppra_compare.py"
);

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
    let d = std::env::temp_dir().join(format!("softplan-toppra-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run the toppra script; `None` (after a notice) when Python or a package is missing and
/// `SOFTPLAN_REQUIRE_PYTHON` is not `1`.
#[allow(clippy::print_stderr)] // the skip notice is the point: a skipped check must be visible
fn toppra(constraints: &Path, out: &Path) -> Option<Value> {
    let require = std::env::var("SOFTPLAN_REQUIRE_PYTHON").is_ok_and(|v| v == "1");
    let python = std::env::var("SOFTPLAN_PYTHON").unwrap_or_else(|_| "python3".into());
    let res = Command::new(&python)
        .arg(SCRIPT)
        .arg(constraints)
        .arg(out)
        .output();
    let res = match res {
        Ok(o) => o,
        Err(e) => {
            assert!(
                !require,
                "SOFTPLAN_REQUIRE_PYTHON=1 but {python} cannot run: {e}"
            );
            eprintln!("SKIPPED ({python} not found: {e}): the toppra comparison");
            return None;
        }
    };
    let err = String::from_utf8_lossy(&res.stderr);
    if res.status.code() == Some(3) {
        assert!(!require, "SOFTPLAN_REQUIRE_PYTHON=1 but {err}");
        eprintln!(
            "SKIPPED ({}; {python} -m pip install numpy toppra): the toppra comparison",
            err.trim()
        );
        return None;
    }
    assert!(res.status.success(), "toppra_compare.py failed: {err}");
    Some(serde_json::from_slice(&res.stdout).expect("toppra_compare.py prints JSON"))
}

#[test]
fn toppra_agrees_on_the_pressure_limits_and_violates_the_rate_bound_ours_honours() {
    let dir = tmp("line");
    let plan = dir.join("plan");
    ok(&[
        "plan",
        "--preset",
        "paper-line",
        "--out",
        &s(&plan),
        "--json",
    ]);
    let input = plan.join("trajectory.json");
    let constraints = dir.join("constraints.json");
    let free = dir.join("pressure-only");
    ok(&[
        "retime",
        &s(&input),
        "--out",
        &s(&free),
        "--rate-limit",
        "none",
        "--export-constraints",
        &s(&constraints),
    ]);
    // Ours with the lag bound passes the checker (whatever Python has).
    let lag = dir.join("lag");
    ok(&["retime", &s(&input), "--out", &s(&lag)]);
    for extra in [&[][..], &["--rate-hz", "200"][..]] {
        let mut args = vec!["check", "--trajectory"];
        let p = s(&lag.join("trajectory.json"));
        args.push(&p);
        args.extend_from_slice(extra);
        ok(&args);
    }
    let toppra_traj = dir.join("toppra.json");
    let Some(cmp) = toppra(&constraints, &toppra_traj) else {
        return;
    };
    let ratio = cmp["ratio"].as_f64().unwrap();
    assert!(
        (ratio - 1.0).abs() < 0.01,
        "toppra / softplan durations: {cmp}"
    );
    // toppra's law keeps the pressures in their box and breaks the lag bound.
    let (passed, out, _) = run(&["check", "--trajectory", &s(&toppra_traj), "--json"]);
    assert!(!passed, "toppra's trajectory passed the lag bound: {out}");
    let report: Value = serde_json::from_str(&out).unwrap();
    let kinds: Vec<&str> = report["violations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["kind"].as_str().unwrap_or(""))
        .collect();
    assert!(kinds.iter().any(|k| k.starts_with("command-")), "{kinds:?}");
    assert!(
        !kinds.iter().any(|k| k.starts_with("pressure-")),
        "{kinds:?}"
    );
}
