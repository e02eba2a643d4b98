"""Tasks: the task files `softplan plan --task` reads (start, goal / way points / circle,
planner settings), held as dicts."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, Mapping, Optional, Union

import numpy as np

from . import _native
from ._util import ArrayLike, PathLike, _arr, _dumps, _jsonable
from .robot import Robot

__all__ = ["Task", "TaskLike"]


class Task:
    """A task file: ``name``, ``start`` (``position`` or ``q``), ``task`` (goal, way points or
    circle) and ``planner`` settings, exactly as ``softplan plan --task FILE`` reads it.

    Build one with :meth:`preset`, :meth:`load` (TOML), :meth:`goal`, :meth:`waypoints`,
    :meth:`circle`, or from a dict; :meth:`with_planner` returns a copy with settings changed.
    """

    def __init__(self, data: Mapping[str, Any]) -> None:
        self.data: Dict[str, Any] = json.loads(_dumps(data))

    @classmethod
    def preset(cls, name: str) -> "Task":
        """A built-in preset (``paper-line``, ``paper-circle``; see :func:`presets`)."""
        return cls(_native.task_preset(name))

    @staticmethod
    def presets() -> List[str]:
        """The names of the built-in presets."""
        return list(_native.task_presets())

    @classmethod
    def load(cls, path: PathLike) -> "Task":
        """Read a TOML task file. Raises :class:`~softplan.errors.TaskError` naming the file."""
        p = os.fspath(path)
        try:
            with open(p, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            from .errors import TaskError

            err = TaskError(f"{p}: {e.strerror or e}")
            err.kind, err.file = "Io", p
            raise err from None
        return cls(_native.task_from_toml(text, p))

    @classmethod
    def from_toml(cls, text: str, source_name: str = "<string>") -> "Task":
        """A task file from TOML text."""
        return cls(_native.task_from_toml(text, source_name))

    @classmethod
    def _build(cls, name: str, start: Mapping[str, Any], task: Mapping[str, Any], planner: Mapping[str, Any], description: str) -> "Task":
        return cls({"name": name, "description": description, "start": dict(start), "task": dict(task), "planner": dict(planner)})

    @staticmethod
    def _start(start_position: Optional[ArrayLike], start_q: Optional[ArrayLike]) -> Dict[str, Any]:
        if (start_position is None) == (start_q is None):
            raise TypeError("give exactly one of start_position and start_q")
        if start_q is not None:
            return {"q": np.asarray(start_q, dtype=np.float64).tolist()}
        return {"position": np.asarray(start_position, dtype=np.float64).tolist()}

    @classmethod
    def goal(cls, goal: ArrayLike, *, start_position: Optional[ArrayLike] = None, start_q: Optional[ArrayLike] = None, name: str = "goal", description: str = "", **planner: Any) -> "Task":
        """Reach one ``goal`` [m] from a start tip position (solved at rest) or configuration;
        ``planner`` are ``PlannerSettings`` fields (``solver``, ``max_steps``, ``horizon_s`` ...)."""
        return cls._build(name, cls._start(start_position, start_q), {"kind": "goal", "goal": np.asarray(goal, dtype=np.float64).tolist()}, planner, description)

    @classmethod
    def waypoints(cls, points: ArrayLike, *, start_position: Optional[ArrayLike] = None, start_q: Optional[ArrayLike] = None, name: str = "waypoints", description: str = "", switch_tolerance_m: Optional[float] = None, future_weight: Optional[float] = None, lookahead: Optional[int] = None, **planner: Any) -> "Task":
        """Visit way points [m] in order (the last is the goal)."""
        t: Dict[str, Any] = {"kind": "waypoints", "points": np.asarray(points, dtype=np.float64).tolist()}
        for k, v in (("switch_tolerance_m", switch_tolerance_m), ("future_weight", future_weight), ("lookahead", lookahead)):
            if v is not None:
                t[k] = v
        return cls._build(name, cls._start(start_position, start_q), t, planner, description)

    @classmethod
    def circle(cls, centre: ArrayLike, radius_m: float, *, normal: ArrayLike = (0.0, 0.0, 1.0), count: int = 16, start: Optional[ArrayLike] = None, start_position: Optional[ArrayLike] = None, start_q: Optional[ArrayLike] = None, name: str = "circle", description: str = "", **fields: Any) -> "Task":
        """Way points on a circle (``count`` of them, from ``start`` on the circle)."""
        t: Dict[str, Any] = {"kind": "circle", "centre": list(map(float, centre)), "radius_m": float(radius_m), "normal": list(map(float, normal)), "count": int(count)}
        if start is not None:
            t["start"] = list(map(float, start))
        task_keys = {"switch_tolerance_m", "future_weight", "lookahead"}
        for k in list(fields):
            if k in task_keys:
                t[k] = fields.pop(k)
        return cls._build(name, cls._start(start_position, start_q), t, fields, description)

    # -- views -------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The task's name."""
        return self.data["name"]

    @property
    def planner(self) -> Dict[str, Any]:
        """The planner settings given in the task (omitted fields take the defaults)."""
        return self.data.setdefault("planner", {})

    def with_planner(self, **settings: Any) -> "Task":
        """A copy with planner settings changed (e.g. ``solver="cobyla"``, ``max_steps=12``)."""
        d = json.loads(_dumps(self.data))
        d.setdefault("planner", {}).update(_jsonable(settings))
        return Task(d)

    def to_dict(self) -> Dict[str, Any]:
        """The task file as a dict (a deep copy)."""
        return json.loads(_dumps(self.data))

    def to_json(self) -> str:
        """The task file as JSON text."""
        return _dumps(self.data)

    def to_toml(self) -> str:
        """The task file as TOML text (``Task.from_toml`` reads it back)."""
        return _native.task_to_toml(self.to_json())

    def save(self, path: PathLike) -> None:
        """Write the task file as TOML."""
        _native.write_text(os.fspath(path), self.to_toml())

    def resolve(self, robot: Robot) -> Dict[str, Any]:
        """Check the task on ``robot``: the resolved start (``q``, ``qd``, ``p``, ``tip``), the
        targets and the kind. Raises :class:`~softplan.errors.TaskError` or
        :class:`~softplan.errors.InfeasibleStartError`."""
        d = _native.task_resolve(robot._native, self.to_json())
        d["start"] = {k: _arr(v) for k, v in d["start"].items()}
        d["targets"] = _arr(d["targets"], 3)
        return d

    def normalized(self) -> "Task":
        """The same task with every field explicit (the library's defaults filled in)."""
        return Task(_native.task_from_toml(self.to_toml(), self.name))

    def __eq__(self, other: object) -> bool:
        """Equal tasks plan alike: compared with every default filled in."""
        if not isinstance(other, Task):
            return NotImplemented
        if self.data == other.data:
            return True
        from .errors import SoftplanError

        try:
            return self.normalized().data == other.normalized().data
        except SoftplanError:
            return False

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"Task(name={self.name!r}, kind={self.data['task'].get('kind')!r})"


TaskLike = Union[Task, str, Mapping[str, Any]]


def _task(task: TaskLike) -> Task:
    if isinstance(task, Task):
        return task
    if isinstance(task, str):
        if task in _native.task_presets():
            return Task.preset(task)
        return Task.load(task)
    return Task(task)
