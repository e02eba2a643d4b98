"""The optimizer registry and the solver comparison (`softplan compare`)."""

from __future__ import annotations

from typing import Any, Dict, Iterable, List, Optional

from . import _native
from .robot import Robot
from .task import TaskLike, _task

__all__ = ["solvers", "default_solver", "compare"]


def solvers() -> List[Dict[str, Any]]:
    """Every optimizer backend in the registry: ``name``, ``summary``, capabilities
    (``uses_derivatives``, ``inequality``, ``equality``, ``bounds``), ``built``, ``feature``."""
    return list(_native.solvers())


def default_solver() -> str:
    """The planner's default backend (``sqp`` when built)."""
    return _native.default_solver()


def compare(robot: Robot, task: TaskLike = "paper-line", *, solvers: Optional[Iterable[str]] = None, max_steps: Optional[int] = None, simulate_tracking: bool = True) -> List[Dict[str, Any]]:
    """Every backend (or those named) on one identical planning problem, as ``softplan
    compare --json`` does (the same library call): per backend the outcome, planned duration,
    final distance, worst margin [Pa], checker verdict, steps, iterations, evaluations and
    (unless ``simulate_tracking`` is false) the tracking median / max [m] in the nominal plant,
    with the plan's wall time (``wall_time_s``, ``wall_time_per_step_ms``; None without a plan).
    Backends not in this build get outcome ``not-built``; a plan that raises gets ``error``.
    Releases the GIL."""
    t = _task(task)
    if max_steps is not None:
        t = t.with_planner(max_steps=int(max_steps))
    names = None if solvers is None else [str(n) for n in solvers]
    c = _native.compare(robot._native, t.to_json(), names, bool(simulate_tracking))
    wall = {w["solver"]: w for w in c["timing"]}
    return [dict(e, wall_time_s=wall.get(e["solver"], {}).get("wall_time_s"), wall_time_per_step_ms=wall.get(e["solver"], {}).get("wall_time_per_step_ms")) for e in c["entries"]]
