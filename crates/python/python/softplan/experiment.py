"""The paper's experiments (and any task) end to end, through the library, as ``softplan
experiment`` runs them: plan, check at the knots and at 200 Hz, execute in the nominal and
hardware-like plants with and without the lag-compensated feedforward, execute the step-input
baseline, and gather the statistics (the same dict as ``softplan experiment line --json``,
without the paper's published numbers, which live in the CLI's report).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Union

import numpy as np

from .core import (
    Plan,
    Robot,
    SimulationResult,
    Task,
    check,
    error_table,
    plan,
    simulate,
    step_reference,
)
from .errors import TaskError

__all__ = ["Experiment", "experiment", "RUNS"]

#: The four runs of the planned trajectory: key, plant preset, controller preset.
RUNS = (
    ("nominal", "nominal", "default"),
    ("hardware_like", "hardware-like", "default"),
    ("nominal_pid_only", "nominal", "paper-pid"),
    ("hardware_like_pid_only", "hardware-like", "paper-pid"),
)


@dataclass
class Experiment:
    """An experiment's results: ``statistics`` (as ``softplan experiment --json``), the
    ``plan``, the four ``runs`` by key and the ``step`` baseline run."""

    statistics: Dict[str, Any]
    plan: Plan
    runs: Dict[str, SimulationResult]
    step: SimulationResult
    targets: np.ndarray


def _rows(table: Dict[str, Any]) -> Dict[str, Any]:
    return {k: table[k] for k in ("mean", "median", "max")}


def _table(r: SimulationResult) -> Dict[str, Any]:
    return _rows(r.table)


def _step_reference(robot: Robot, task: Dict[str, Any], p: Plan, static: bool) -> Dict[str, Any]:
    traj = p.trajectory
    first, last = traj.q[0], traj.q[-1]
    targets = task["targets"]
    if task["kind"] == "goal":
        sol = robot.ik(targets[0], start=last, seeds=4)
        if not sol.converged:
            raise TaskError(f"goal {targets[0].tolist()} has no IK solution (residual {sol.residual:.3e} m)")
        return step_reference(first, sol.q)
    n = len(targets)
    dur = max(traj.duration, n * 0.1)
    ramp = 0.005
    t: List[float] = [0.0]
    q: List[List[float]] = [first.tolist()]
    prev = first
    for k, pt in enumerate(targets):
        if static:
            qk = robot.static_ik(pt, start=prev)["q"]
        else:
            qk = robot.ik(pt, start=prev, seeds=4).q
        tk = dur * k / n
        if k > 0:
            t.append(tk)
            q.append(prev.tolist())
        t.append(tk + ramp)
        q.append(np.asarray(qk).tolist())
        prev = np.asarray(qk)
    return {"kind": "trajectory", "t": t, "q": q, "qd": [[0.0] * robot.nq for _ in t]}


def _step_against_plan(step: SimulationResult, nominal: SimulationResult) -> Dict[str, Any]:
    n = min(len(step.t), len(nominal.t))
    k = 0
    while k < n and abs(step.t[k] - nominal.t[k]) <= 1e-9:
        k += 1
    return error_table(step.t[:k], step.tip[:k], nominal.reference_tip[:k])


def experiment(
    which: Union[str, Task] = "line",
    *,
    robot: Optional[Robot] = None,
    solver: Optional[str] = None,
    seed: int = 1,
    quick: bool = False,
) -> Experiment:
    """Run ``line`` or ``circle`` (the presets ``paper-line``, ``paper-circle``), or a
    :class:`Task`, as ``softplan experiment`` does (``quick``: at most 12 planning steps and
    0.5 s of settling). ``seed`` seeds the hardware-like plant."""
    robot = robot or Robot.default()
    if isinstance(which, Task):
        name, task, static = which.name, which, True
    elif which in ("line", "circle"):
        name, task, static = which, Task.preset(f"paper-{which}"), False
    else:
        raise TaskError(f"unknown experiment `{which}` (known: line, circle, or a Task)")
    task = Task.from_toml(task.to_toml(), name)  # every planner field explicit
    over: Dict[str, Any] = {}
    if solver is not None:
        over["solver"] = solver
    if quick:
        over["max_steps"] = min(int(task.planner["max_steps"]), 12)
    if over:
        task = task.with_planner(**over)
    resolved = task.resolve(robot)
    p = plan(robot, task)
    traj = p.trajectory
    rate_limit = task.planner["rate_limit"]
    knots = check(robot, traj, rate_limit=rate_limit)
    fine = check(robot, traj.resample(robot, 200.0), rate_limit=rate_limit)
    settle = 0.5 if quick else 2.0
    runs: Dict[str, SimulationResult] = {}
    for key, plant, controller in RUNS:
        runs[key] = simulate(robot, p, plant=plant, controller=controller, seed=seed if plant != "nominal" else None, settle_s=settle)
    ref = _step_reference(robot, resolved, p, static)
    if ref["kind"] == "step":
        step_settle = traj.duration + settle
    else:
        step_settle = max(traj.duration - ref["t"][-1], 0.0) + settle
    step = simulate(robot, ref, plant="nominal", controller="paper-pid", settle_s=step_settle)
    lo = min(float(np.min(r.reference_pressures)) for r in runs.values())
    hi = max(float(np.max(r.reference_pressures)) for r in runs.values())
    stats: Dict[str, Any] = {
        "experiment": name,
        "quick": quick,
        **{key: _table(runs[key]) for key, _, _ in RUNS},
        "step_baseline": _rows(_step_against_plan(step, runs["nominal"])),
        "plan": p.summary,
        "feasibility": {
            "knots_feasible": knots.feasible,
            "knots_violations": len(knots.violations),
            "resampled_200hz_feasible": fine.feasible,
            "resampled_200hz_violations": len(fine.violations),
        },
        "commanded_pressure_range_pa": [lo, hi],
    }
    return Experiment(statistics=stats, plan=p, runs=runs, step=step, targets=resolved["targets"])
