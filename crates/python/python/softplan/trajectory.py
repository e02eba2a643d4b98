"""Trajectories and plans: the planner's trajectory schema as numpy arrays, the receding-horizon
planner, the feasibility checker and the trajectory readers."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Mapping, Optional, Union

import numpy as np

from . import _native
from ._util import PathLike, _arr, _dumps
from .robot import Robot
from .task import TaskLike, _task

__all__ = ["CheckReport", "Trajectory", "Plan", "plan", "check", "read_trajectory"]


@dataclass(frozen=True)
class CheckReport:
    """The feasibility checker's verdict: ``feasible``, the number of ``samples``, every
    ``violations`` entry (dicts: t, sample, kind, index, name, value, bound, amount), the worst
    ``margins`` and the recomputed ``pressures`` and ``p_dot`` (samples x chambers)."""

    samples: int
    feasible: bool
    violations: List[Dict[str, Any]]
    margins: Dict[str, float]
    pressures: np.ndarray
    p_dot: np.ndarray


class Trajectory:
    """A joint trajectory in the planner's schema. Arrays (``float64``): ``t`` (n,), ``q``,
    ``qd``, ``qdd`` (n x nq) [rad, rad/s, rad/s^2], ``pressures``, ``p_dot`` (n x chambers)
    [Pa, Pa/s], ``tip`` (n x 3) [m]; ``summary`` is the plan's summary dict (or None)."""

    def __init__(self, data: Mapping[str, Any]) -> None:
        self._data: Dict[str, Any] = dict(data)
        nq = len(self._data.get("coordinates", [])) or None
        nc = len(self._data.get("chambers", [])) or None
        self.t: np.ndarray = _arr(self._data["t"])
        self.q: np.ndarray = _arr(self._data["q"], nq)
        self.qd: np.ndarray = _arr(self._data["qd"], nq)
        self.qdd: np.ndarray = _arr(self._data["qdd"], nq)
        self.pressures: np.ndarray = _arr(self._data["pressures"], nc)
        self.p_dot: np.ndarray = _arr(self._data["p_dot"], nc)
        self.tip: np.ndarray = _arr(self._data["tip"], 3)

    @property
    def robot(self) -> str:
        """The robot's name."""
        return self._data["robot"]

    @property
    def coordinates(self) -> List[str]:
        """Coordinate names."""
        return list(self._data["coordinates"])

    @property
    def chambers(self) -> List[str]:
        """Chamber names."""
        return list(self._data["chambers"])

    @property
    def sampling(self) -> str:
        """``knots`` (the planner's), ``quintic-hermite`` (resampled) or ``imported``."""
        return self._data["sampling"]

    @property
    def summary(self) -> Optional[Dict[str, Any]]:
        """The plan's summary (outcome, duration, distances, solver totals, per-step records)."""
        return self._data.get("summary")

    @property
    def duration(self) -> float:
        """Duration [s]."""
        return float(self.t[-1] - self.t[0]) if len(self.t) else 0.0

    def __len__(self) -> int:
        return len(self.t)

    def to_dict(self) -> Dict[str, Any]:
        """The planner's JSON form as a dict."""
        return json.loads(self.to_json())

    def to_json(self) -> str:
        """The planner's JSON text (``softplan check`` reads it)."""
        return _dumps(self._data)

    def to_csv(self) -> str:
        """The planner's CSV text."""
        return _native.trajectory_to_csv(self.to_json())

    @classmethod
    def from_json(cls, text: str, source_name: str = "<string>") -> "Trajectory":
        """Parse the planner's trajectory JSON (schema version checked)."""
        return cls(_native.trajectory_from_json(text, source_name))

    def save(self, path: PathLike) -> None:
        """Write JSON (``.json``) or CSV (``.csv``) atomically."""
        p = os.fspath(path)
        _native.write_text(p, self.to_csv() if p.endswith(".csv") else self.to_json())

    def check(self, robot: Robot, rate_limit: Optional[Mapping[str, Any]] = None, **settings: Any) -> CheckReport:
        """The feasibility checker (pressures recomputed from the model): ``rate_limit``
        defaults to the one the trajectory was planned with (``{"kind": "lag"}`` without a
        summary); ``settings`` are further ``CheckSettings`` fields (tolerances)."""
        s = dict(settings)
        if rate_limit is not None:
            s["rate_limit"] = dict(rate_limit)
        elif self.summary is not None:
            s["rate_limit"] = self.summary["rate_limit"]
        return check(robot, self, **s)

    def resample(self, robot: Robot, rate_hz: float) -> "Trajectory":
        """Resampled at ``rate_hz`` (cubic spline through the knots, pressures from the model)."""
        return Trajectory(_native.trajectory_resample(robot._native, self.to_json(), float(rate_hz)))

    def __repr__(self) -> str:
        return f"Trajectory(robot={self.robot!r}, samples={len(self)}, duration={self.duration:.3f} s)"


class Plan:
    """A finished plan: ``outcome`` (dict with ``kind``: reached, stalled, step-limit,
    solver-failure, stopped), the ``trajectory`` of knots, its ``summary`` and ``per_step``
    records (status, iterations, evaluations, wall time, cost, distance per step)."""

    def __init__(self, data: Mapping[str, Any]) -> None:
        self.outcome: Dict[str, Any] = dict(data["outcome"])
        self.trajectory: Trajectory = Trajectory(data["trajectory"])

    @property
    def summary(self) -> Dict[str, Any]:
        """The plan's summary (as ``softplan plan --json`` shows it)."""
        s = self.trajectory.summary
        assert s is not None
        return s

    @property
    def outcome_kind(self) -> str:
        """``reached``, ``stalled``, ``step-limit``, ``solver-failure`` or ``stopped``."""
        return self.outcome["kind"]

    @property
    def reached(self) -> bool:
        """Whether the predicted tip came within ``epsilon_m`` of the goal."""
        return self.outcome_kind == "reached"

    @property
    def per_step(self) -> List[Dict[str, Any]]:
        """One record per receding-horizon step."""
        return list(self.summary["per_step"])

    def __repr__(self) -> str:
        s = self.summary
        return f"Plan(outcome={self.outcome_kind!r}, steps={s['steps']}, duration_s={s['duration_s']:.2f})"


Observer = Callable[[Dict[str, Any]], Optional[bool]]


def plan(robot: Robot, task: TaskLike, *, solver: Optional[str] = None, max_steps: Optional[int] = None, observer: Optional[Observer] = None) -> Plan:
    """Plan ``task`` (a :class:`Task`, a preset name, a TOML path or a task-file dict) on
    ``robot`` with the receding horizon of the paper's Eq. 2.

    ``solver`` and ``max_steps`` override the task's planner settings. ``observer(record)`` is
    called after every accepted step with ``step``, ``t_s``, ``tip``, ``distance_m``,
    ``target``, ``targets``, ``max_steps``, ``iterations``, ``cost``, ``status``; returning
    ``False`` stops the plan (outcome ``stopped``), raising stops it and re-raises. The GIL is
    released while the planner runs, so other Python threads make progress.

    Raises :class:`~softplan.errors.TaskError`, :class:`~softplan.errors.InfeasibleStartError`,
    :class:`~softplan.errors.SolverError` for bad input; how the plan ended is data
    (:attr:`Plan.outcome`)."""
    t = _task(task)
    over: Dict[str, Any] = {}
    if solver is not None:
        over["solver"] = solver
    if max_steps is not None:
        over["max_steps"] = int(max_steps)
    if over:
        t = t.with_planner(**over)
    return Plan(_native.plan(robot._native, t.to_json(), observer))


def _traj_json(trajectory: Union[Trajectory, Plan, Mapping[str, Any]]) -> str:
    if isinstance(trajectory, Plan):
        return trajectory.trajectory.to_json()
    if isinstance(trajectory, Trajectory):
        return trajectory.to_json()
    return _dumps(trajectory)


def check(robot: Robot, trajectory: Union[Trajectory, Plan, Mapping[str, Any]], **settings: Any) -> CheckReport:
    """The feasibility checker on a trajectory; ``settings`` are ``CheckSettings`` fields
    (``rate_limit={"kind": "lag"}`` or ``{"kind": "constant-box", "rate_pa_s": 2e5}``,
    tolerances). Releases the GIL."""
    d = _native.trajectory_check(robot._native, _traj_json(trajectory), _dumps(settings))
    return CheckReport(
        samples=d["samples"],
        feasible=d["feasible"],
        violations=d["violations"],
        margins=d["margins"],
        pressures=_arr(d["pressures"]),
        p_dot=_arr(d["p_dot"]),
    )


def read_trajectory(robot: Robot, path: PathLike, format: Optional[str] = None, topic: Optional[str] = None) -> Trajectory:
    """Read a joint trajectory as ``softplan check`` reads it: the planner's JSON, a plain JSON
    ``{"t", "q"}``, CSV, or a rosbag2 bag (a directory or ``.mcap`` file; ``topic`` picks its
    JointTrajectory or JointState topic); ``format`` is ``json``, ``csv``, ``plan`` or ``rosbag``
    (default: from the path). Missing velocities and accelerations come from a cubic spline and
    the pressures from the model."""
    d = _native.read_trajectory(robot._native, os.fspath(path), format, topic)
    return Trajectory(d["trajectory"])
