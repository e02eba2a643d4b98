"""The Python results equal the CLI's: `softplan experiment line --json` against
`softplan.experiment("line")`, every number at 1e-9 (wall-clock times excepted; the paper's
published numbers are the CLI report's, not the library's)."""

import json
import subprocess

import pytest

import softplan

# Wall-clock figures: the `timing` sections (and, in Python's compare entries, the wall times the
# CLI keeps in compare.json's `timing` list).
TIMING = {"timing", "wall_time_s", "solver_time_s", "wall_time_per_step_ms"}


def assert_equal(cli, py, path="", tol=1e-9):
    if isinstance(cli, dict):
        assert isinstance(py, dict), path
        keys = set(cli) - TIMING
        assert keys == set(py) - TIMING, f"{path}: keys {sorted(keys ^ (set(py) - TIMING))}"
        for k in keys:
            assert_equal(cli[k], py[k], f"{path}.{k}", tol)
    elif isinstance(cli, list):
        assert isinstance(py, list) and len(cli) == len(py), path
        for i, (a, b) in enumerate(zip(cli, py)):
            assert_equal(a, b, f"{path}[{i}]", tol)
    elif isinstance(cli, float) or isinstance(py, float):
        assert py == pytest.approx(cli, rel=tol, abs=tol), path
    else:
        assert cli == py, path


@pytest.mark.parametrize("quick", [False, True])
def test_experiment_line_equals_cli(cli, root, tmp_path, quick):
    args = [cli, "experiment", "line", "--json", "--out", str(tmp_path / "cli")]
    if quick:
        args.append("--quick")
    out = subprocess.run(args, cwd=root, capture_output=True, text=True, check=True)
    expected = json.loads(out.stdout)
    expected.pop("paper")
    got = softplan.experiment("line", quick=quick).statistics
    assert_equal(expected, got)
    assert got["plan"]["outcome"] == ("reached" if not quick else got["plan"]["outcome"])


def test_plan_equals_cli(cli, root, tmp_path, arm):
    out = subprocess.run([cli, "plan", "--preset", "paper-line", "--json", "--out", str(tmp_path / "p")], cwd=root, capture_output=True, text=True, check=True)
    report = json.loads(out.stdout)
    p = softplan.plan(arm, "paper-line")
    assert_equal(report["summary"], p.summary)
    saved = softplan.Trajectory.from_json((tmp_path / "p" / "trajectory.json").read_text())
    assert_equal(saved.to_dict(), p.trajectory.to_dict())
    fine = p.trajectory.resample(arm, report["resampled_rate_hz"])
    check = softplan.check(arm, fine, rate_limit=p.summary["rate_limit"])
    assert check.feasible == report["check_resampled"]["feasible"]
    assert_equal(report["check_resampled"]["margins"], check.margins)


def test_compare_equals_cli(cli, root, tmp_path, arm):
    out = subprocess.run([cli, "compare", "--solvers", "sqp,cobyla", "--max-steps", "4", "--json", "--out", str(tmp_path / "c")], cwd=root, capture_output=True, text=True, check=True)
    expected = json.loads(out.stdout)["entries"]
    got = softplan.compare(arm, "paper-line", solvers=["sqp", "cobyla"], max_steps=4)
    for e in expected + got:
        for k in ("wall_time_s", "wall_time_per_step_ms"):
            e.pop(k, None)
    assert_equal(expected, got)
