"""The experiments from Python: the library's own orchestration (the one `softplan experiment`
runs), its statistics consistent with the runs it returns, the replanner's rows and the
Monte-Carlo study."""

import numpy as np
import pytest

import softplan


@pytest.fixture(scope="module")
def quick_line():
    return softplan.experiment("line", quick=True)


def rows(table):
    return {k: table[k] for k in ("mean", "median", "max")}


def test_statistics_are_the_runs_tables(quick_line):
    e = quick_line
    s = e.statistics
    assert s["experiment"] == "line" and s["quick"] is True
    assert set(e.runs) == {"nominal", "hardware_like", "nominal_pid_only", "hardware_like_pid_only"}
    for key, run in e.runs.items():
        assert s[key] == rows(run.table), key
    assert s["plan"] == e.plan.summary and e.plan.summary["steps"] <= 12
    # The paper's published numbers come with the library's statistics too.
    assert s["paper"]["planned_duration_s"] == 4.3
    assert s["feasibility"]["knots_feasible"] and s["feasibility"]["resampled_200hz_feasible"]
    lo, hi = s["commanded_pressure_range_pa"]
    refs = np.concatenate([r.reference_pressures for r in e.runs.values()])
    assert (lo, hi) == (refs.min(), refs.max())
    # The step baseline's row compares its tip with the planned tip at the same times.
    step = softplan.error_table(e.step.t, e.step.tip, e.runs["nominal"].reference_tip[: len(e.step.t)])
    assert s["step_baseline"]["max"]["total"] == pytest.approx(step["max"]["total"], rel=1e-12)
    np.testing.assert_array_equal(e.targets, [[-0.075, 0.769, 0.541]])
    assert e.closed_loop == {} and "mpc_nominal" not in s and "monte_carlo" not in s


def test_the_feedforward_tracks_better_than_pid_only(quick_line):
    s = quick_line.statistics
    assert s["nominal"]["median"]["total"] < s["nominal_pid_only"]["median"]["total"]
    assert s["nominal"]["median"]["total"] < s["step_baseline"]["median"]["total"]


def test_the_replanner_rows_and_a_study():
    e = softplan.experiment("line", quick=True, controller="mpc", seeds=2, seed=5)
    s = e.statistics
    assert set(e.closed_loop) == {"mpc_nominal", "mpc_hardware_like"}
    for key, run in e.closed_loop.items():
        assert s[key] == rows(run.table), key
        assert run.raw["controller"]["name"] == "mpc"
    assert [r["run"] for r in s["mpc_realtime"]] == ["mpc_nominal", "mpc_hardware_like"]
    mc = s["monte_carlo"]
    assert (mc["draws"], mc["first_seed"]) == (2, 5)
    assert [c["controller"] for c in mc["controllers"]] == ["default", "paper-pid", "mpc"]
    # The first draw of each controller is the experiment's own hardware-like run (seed 5).
    assert mc["controllers"][0]["draws"][0]["median_m"] == s["hardware_like"]["median"]["total"]
    assert mc["controllers"][2]["draws"][0]["max_m"] == s["mpc_hardware_like"]["max"]["total"]
    assert mc["mpc_solve_times"]["solves"] > 0


def test_a_task_and_bad_experiments():
    task = softplan.Task.goal([-0.3, 0.6, 0.5], start_position=[-0.769, 0.075, 0.541], name="mine", max_steps=6)
    e = softplan.experiment(task, quick=True)
    assert e.statistics["experiment"] == "mine" and "paper" not in e.statistics
    with pytest.raises(softplan.TaskError) as info:
        softplan.experiment("square")
    assert info.value.field == "which" and info.value.value == "square"
    with pytest.raises(softplan.SimulationError) as info:
        softplan.experiment("line", quick=True, controller="mpc", mpc_settings={"knots": 0})
    assert info.value.field == "mpc.knots"
