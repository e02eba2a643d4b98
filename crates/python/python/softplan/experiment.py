"""The paper's experiments (and any task) end to end, through the same library call as
``softplan experiment``: plan, check at the knots and at 200 Hz, execute in the nominal and
hardware-like plants with and without the lag-compensated feedforward, execute the step-input
baseline, optionally the closed-loop replanner's rows (``controller="mpc"``) and a Monte-Carlo
study (``seeds=N``), and gather the statistics (the dict of ``softplan experiment line --json``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional, Union

import numpy as np

from . import _native
from ._util import _arr, _dumps
from .robot import Robot
from .simulation import SimulationResult, _result
from .task import Task
from .trajectory import Plan

__all__ = ["Experiment", "experiment"]


@dataclass
class Experiment:
    """An experiment's results: ``statistics`` (the dict of ``softplan experiment --json``),
    the ``plan``, the four ``runs`` by key (``nominal``, ``hardware_like``,
    ``nominal_pid_only``, ``hardware_like_pid_only``), the ``step`` baseline run, the task's
    ``targets`` (n x 3 [m]) and the replanner's runs by key (``closed_loop``: ``mpc_nominal``,
    ``mpc_hardware_like``; empty without ``controller="mpc"``)."""

    statistics: Dict[str, Any]
    plan: Plan
    runs: Dict[str, SimulationResult]
    step: SimulationResult
    targets: np.ndarray
    closed_loop: Dict[str, SimulationResult]


def experiment(
    which: Union[str, Task] = "line",
    *,
    robot: Optional[Robot] = None,
    solver: Optional[str] = None,
    seed: int = 1,
    quick: bool = False,
    controller: str = "pid",
    mpc_settings: Optional[Mapping[str, Any]] = None,
    mpc_goal: bool = False,
    seeds: Optional[int] = None,
) -> Experiment:
    """Run ``line`` or ``circle`` (the presets ``paper-line``, ``paper-circle``, with the paper's
    published numbers in ``statistics["paper"]``), or a :class:`Task`, as ``softplan
    experiment`` does. ``quick``: at most 12 planning steps and 0.5 s of settling; ``seed`` seeds
    the hardware-like plant; ``controller="mpc"`` adds the closed-loop replanner's rows (with
    ``mpc_settings``, and ``mpc_goal`` to steer to the task's way points instead of tracking the
    plan); ``seeds=N`` adds the Monte-Carlo study over N hardware-like draws. Releases the GIL.

    Raises :class:`~softplan.errors.TaskError` for an unknown experiment or a bad task, and the
    errors of planning and simulating."""
    robot = robot or Robot.default()
    spec: Dict[str, Any] = {"solver": solver, "quick": bool(quick), "seed": int(seed), "controller": controller, "mpc_goal": bool(mpc_goal)}
    if isinstance(which, Task):
        spec["task"] = which.to_dict()
    else:
        spec["which"] = which
    if mpc_settings is not None:
        spec["mpc_settings"] = dict(mpc_settings)
    if seeds is not None:
        spec["seeds"] = int(seeds)
    d = _native.experiment(robot._native, _dumps(spec))
    ex = d["executed"]
    return Experiment(
        statistics=d["statistics"],
        plan=Plan(d["planned"]),
        runs={r["key"]: _result(r["result"]) for r in ex["runs"]},
        step=_result(ex["step"]["result"]),
        targets=_arr(d["targets"], 3),
        closed_loop={r["key"]: _result(r["result"]) for r in d["closed_loop"]},
    )
