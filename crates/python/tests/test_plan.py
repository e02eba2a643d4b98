"""Tasks, plans, trajectories and the checker: shapes, round trips, the observer, the GIL, and
errors for bad input."""

import json
import threading
import time

import numpy as np
import pytest

import softplan
from softplan import InfeasibleStartError, SolverError, Task, TaskError, TrajectoryError


def test_plan_line_arrays(line_plan, arm):
    p = line_plan
    assert p.reached and p.outcome == {"kind": "reached"}
    tr = p.trajectory
    n = len(tr)
    assert n == p.summary["steps"] + 1
    for name, shape in [("t", (n,)), ("q", (n, 6)), ("qd", (n, 6)), ("qdd", (n, 6)), ("pressures", (n, 12)), ("p_dot", (n, 12)), ("tip", (n, 3))]:
        a = getattr(tr, name)
        assert isinstance(a, np.ndarray) and a.dtype == np.float64 and a.shape == shape, name
    assert np.all(np.diff(tr.t) > 0)
    # The knots are the model's: pressures and tips recomputed from q, qd, qdd.
    k = n // 2
    e = arm.eval(tr.q[k], tr.qd[k], tr.qdd[k])
    np.testing.assert_allclose(e.pressures, tr.pressures[k], rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(e.tip_position, tr.tip[k], atol=1e-12)
    goal = np.array(Task.preset("paper-line").data["task"]["goal"])
    assert np.linalg.norm(tr.tip[-1] - goal) == pytest.approx(p.summary["final_distance_m"], abs=1e-12)
    assert len(p.per_step) == p.summary["steps"]
    assert {"status", "iterations", "distance_m"} <= set(p.per_step[0])
    # Wall-clock figures live in the one `timing` section (trajectory schema 2).
    assert len(p.summary["timing"]["step_wall_time_s"]) == len(p.per_step)
    assert "wall_time_s" not in p.per_step[0]


def test_checker(line_plan, arm):
    rep = line_plan.trajectory.check(arm)
    assert rep.feasible and rep.samples == len(line_plan.trajectory) and rep.violations == []
    assert rep.pressures.shape == (rep.samples, 12)
    fine = line_plan.trajectory.resample(arm, 200.0)
    assert fine.sampling != "knots" and len(fine) == 1001
    assert softplan.check(arm, fine, rate_limit=line_plan.summary["rate_limit"]).feasible
    # A trajectory driven past the pressure limits is infeasible, with violations named.
    d = line_plan.trajectory.to_dict()
    d["qdd"] = (np.asarray(d["qdd"]) * 200.0).tolist()
    bad = softplan.check(arm, d)
    assert not bad.feasible and bad.violations
    assert {"kind", "index", "name", "value", "bound", "sample"} <= set(bad.violations[0])


def test_trajectory_round_trips(line_plan, arm, tmp_path):
    tr = line_plan.trajectory
    again = softplan.Trajectory.from_json(tr.to_json())
    np.testing.assert_array_equal(again.q, tr.q)
    assert again.summary == tr.summary
    path = tmp_path / "line.json"
    tr.save(path)
    read = softplan.read_trajectory(arm, path)
    np.testing.assert_array_equal(read.q, tr.q)
    # The reader recomputes pressures from q by inverse dynamics (RNEA); the planner's come
    # from the derivative sweep, which computes the same torques in world coordinates.
    np.testing.assert_allclose(read.pressures, tr.pressures, rtol=1e-12, atol=1e-9)
    csv_path = tmp_path / "line.csv"
    tr.save(csv_path)
    from_csv = softplan.read_trajectory(arm, csv_path)
    np.testing.assert_allclose(from_csv.q, tr.q, atol=1e-12)


def test_task_round_trips(tmp_path):
    t = Task.preset("paper-line")
    assert Task.from_toml(t.to_toml()) == t
    path = tmp_path / "line.toml"
    t.save(path)
    assert Task.load(path) == t
    assert set(Task.presets()) >= {"paper-line", "paper-circle"}
    built = Task.goal([-0.075, 0.769, 0.541], start_position=[-0.769, 0.075, 0.541], name="paper-line", horizon_s=0.3, dt_s=0.1)
    assert Task.from_toml(built.to_toml()).data["task"] == t.data["task"]


def test_task_built_in_python_plans_like_the_preset(arm, line_plan):
    t = Task.preset("paper-line")
    built = Task(t.to_dict())
    p = softplan.plan(arm, built)
    np.testing.assert_array_equal(p.trajectory.q, line_plan.trajectory.q)


def test_resolve(arm):
    r = Task.preset("paper-circle").resolve(arm)
    assert r["kind"] == "waypoints" and r["targets"].shape == (16, 3)
    np.testing.assert_allclose(arm.eval(r["start"]["q"]).tip_position, [-0.288, 0.288, 0.288], atol=1e-6)


def test_observer_sees_every_step_and_can_stop(arm):
    seen = []
    p = softplan.plan(arm, "paper-line", max_steps=5, observer=lambda r: seen.append(r))
    assert [r["step"] for r in seen] == [1, 2, 3, 4, 5]
    assert p.outcome_kind == "step-limit"
    assert {"t_s", "tip", "distance_m", "target", "targets", "iterations", "status"} <= set(seen[0])
    stopped = softplan.plan(arm, "paper-line", observer=lambda r: r["step"] < 3)
    assert stopped.outcome == {"kind": "stopped", "step": 3}
    assert len(stopped.trajectory) == 4


def test_observer_exception_propagates(arm):
    def boom(r):
        raise KeyError("from the observer")

    with pytest.raises(KeyError, match="from the observer"):
        softplan.plan(arm, "paper-line", observer=boom)


def test_gil_released_while_planning(arm):
    """Another Python thread makes progress while a plan runs. Holding the GIL, the native call
    would let it run not at all between the two reads of its counter."""
    counter = {"n": 0}
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter["n"] += 1

    th = threading.Thread(target=count)
    th.start()
    try:
        time.sleep(0.02)
        before = counter["n"]
        t0 = time.perf_counter()
        p = softplan.plan(arm, "paper-line")
        elapsed = time.perf_counter() - t0
        during = counter["n"] - before
    finally:
        stop.set()
        th.join()
    assert p.reached
    assert elapsed > 0.05, "the plan was too short to show anything"
    assert during > 10_000, f"the other thread counted only {during} in {elapsed:.2f} s"


def test_gil_released_while_simulating(arm, line_plan):
    counter = {"n": 0}
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter["n"] += 1

    th = threading.Thread(target=count)
    th.start()
    try:
        time.sleep(0.02)
        before = counter["n"]
        softplan.simulate(arm, line_plan, plant="hardware-like")
        during = counter["n"] - before
    finally:
        stop.set()
        th.join()
    assert during > 10_000, f"the other thread counted only {during}"


def test_task_errors(arm):
    with pytest.raises(TaskError) as info:
        Task.preset("nope")
    assert info.value.field == "preset" and info.value.value == "nope" and "paper-line" in str(info.value)
    far = Task.goal([3.0, 0.0, 0.5], start_position=[-0.769, 0.075, 0.541])
    with pytest.raises(TaskError) as info:
        softplan.plan(arm, far)
    assert info.value.kind == "OutsideWorkspace" and info.value.field == "task.goal"
    with pytest.raises(TaskError) as info:
        softplan.plan(arm, Task.preset("paper-line").with_planner(horizon_s=-1.0))
    assert info.value.field == "planner.horizon_s" and info.value.value == "-1.0"
    with pytest.raises(TaskError) as info:
        Task.from_toml("name = 'x'\n[start]\nq = [0,0,0,0,0,0]\n[task]\nkind = 'goal'\ngoal = [0,0]\n", "bad.toml")
    assert info.value.kind == "Parse" and info.value.file == "bad.toml"
    with pytest.raises(TaskError, match="unknown field `no_such`") as info:
        softplan.plan(arm, Task.preset("paper-line").with_planner(no_such=1))
    assert info.value.kind == "Parse"
    with pytest.raises(TaskError) as info:
        Task.load("/nonexistent/task.toml")
    assert info.value.kind == "Io" and info.value.file == "/nonexistent/task.toml"


def test_infeasible_start(arm):
    lo, hi = arm.limits
    q = 0.95 * hi  # bent hard: the static pressures leave the chamber limits
    t = Task.goal([-0.075, 0.769, 0.541], start_q=q)
    with pytest.raises(InfeasibleStartError) as info:
        softplan.plan(arm, t)
    assert info.value.violations and isinstance(info.value, TaskError)
    assert "infeasible start" in str(info.value)


def test_solver_errors(arm):
    with pytest.raises(SolverError) as info:
        softplan.plan(arm, "paper-line", solver="no-such-solver")
    assert info.value.field == "solver" and info.value.value == "no-such-solver"
    assert "cobyla" in str(info.value)
    names = [b["name"] for b in softplan.solvers()]
    assert "sqp" in names and "cobyla" in names
    assert softplan.default_solver() in names
    not_built = [b for b in softplan.solvers() if not b["built"]]
    for b in not_built:
        with pytest.raises(SolverError) as info:
            softplan.plan(arm, "paper-line", solver=b["name"])
        assert info.value.kind == "BackendNotBuilt"


def test_trajectory_errors(arm, tmp_path):
    with pytest.raises(TrajectoryError) as info:
        softplan.Trajectory.from_json(json.dumps({"schema_version": 999}), "old.json")
    assert info.value.file == "old.json"
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q0,q1,q2,q3,q4,q5\n0,0,0,0,0,0,0\n0,0,0,0,0,0,0\n")
    with pytest.raises(TrajectoryError) as info:
        softplan.read_trajectory(arm, bad)
    assert info.value.kind == "BadTrajectory" and info.value.file == str(bad) and info.value.field == "t"


def test_compare(arm):
    rows = softplan.compare(arm, "paper-line", solvers=["sqp", "cobyla"], max_steps=3, simulate_tracking=False)
    assert [r["solver"] for r in rows] == ["sqp", "cobyla"]
    for r in rows:
        assert r["outcome"] == "step-limit" and r["steps"] == 3 and r["feasible"] is True
    with pytest.raises(SolverError):
        softplan.compare(arm, "paper-line", solvers=["bogus"])
