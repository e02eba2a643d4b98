"""The study runner: 8 runs (the line on 4 hardware-like draws x 2 controllers) as Ray tasks on
a local Ray instance equal the same runs made serially; the table and the figure are written."""

import math
import os

import pytest

from softplan import study

from conftest import missing

RUNS = study.grid(seed=range(1, 5), controller=["default", "paper-pid"], settle_s=1.0)


@pytest.fixture(scope="module")
def ray_local():
    if not study.ray_available():
        missing("Ray is not installed (pip install ray)")
    import ray

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


@pytest.fixture(scope="module")
def serial_rows():
    return study.run_serial(RUNS)


def test_grid():
    assert len(RUNS) == 8
    assert [r.seed for r in RUNS[:2]] == [1, 1] and [r.controller for r in RUNS[:2]] == ["default", "paper-pid"]
    assert len({r.plan_key() for r in RUNS}) == 1
    with pytest.raises(TypeError, match="unknown run fields"):
        study.grid(sead=[1])


def test_serial_rows_are_real(serial_rows):
    assert [r["run"] for r in serial_rows] == list(range(8))
    for r in serial_rows:
        assert r["error"] == "" and r["plan_outcome"] == "reached" and r["plan_feasible"]
        assert r["perturbations"] > 0 and 0 < r["median_total_m"] < r["max_total_m"]
    # Different draws give different errors; the lag-compensated feedforward beats PID only.
    by = {c: [r["median_total_m"] for r in serial_rows if r["controller"] == c] for c in ("default", "paper-pid")}
    assert len(set(by["default"])) == 4
    assert max(by["default"]) < min(by["paper-pid"])


def test_ray_equals_serial(ray_local, serial_rows, tmp_path):
    result = study.run_study(RUNS, backend="ray", out_dir=str(tmp_path))
    assert len(result.rows) == 8
    for a, b in zip(serial_rows, result.rows):
        for c in study.DETERMINISTIC_COLUMNS:
            assert a[c] == b[c], (a["run"], c)
    assert os.path.getsize(result.figure) > 5000
    table = study.read_table(result.table)
    assert [list(t) for t in table[:1]] == [study.COLUMNS]
    for row, t in zip(serial_rows, table):
        assert float(t["median_total_m"]) == row["median_total_m"]  # repr round-trips exactly
        assert int(t["seed"]) == row["seed"] and t["controller"] == row["controller"]


def test_bad_run_is_a_row_not_a_crash(serial_rows):
    rows = study.run_serial([study.Run(plant="hardware-like", seed=1, valve="no-such-valve", settle_s=0.2)])
    assert rows[0]["error"].startswith("SimulationError") and "no-such-valve" in rows[0]["error"]
    assert rows[0]["median_total_m"] is None


def test_parquet_or_csv(serial_rows, tmp_path):
    p = study.write_table(serial_rows, str(tmp_path / "t.csv"))
    assert len(study.read_table(p)) == 8
    try:
        import pandas  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError:
        pytest.skip("pandas/pyarrow not installed: Parquet output not tested")
    import pandas as pd

    q = study.write_table(serial_rows, str(tmp_path / "t.parquet"))
    df = pd.read_parquet(q)
    assert list(df.columns) == study.COLUMNS and math.isclose(df["median_total_m"][0], serial_rows[0]["median_total_m"])
