"""Robots, tasks, plans, the checker, the simulator and the solver registry.

A thin layer over :mod:`softplan._native`: each function is one call into the Rust library, whose
results come back in the library's own serde form and are turned here into numpy arrays
(``float64``) and small classes. Units are SI throughout (m, rad, s, Pa).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native

PathLike = Union[str, "os.PathLike[str]"]
ArrayLike = Union[Sequence[float], np.ndarray]

__all__ = [
    "Robot",
    "Eval",
    "Derivatives",
    "IkSolution",
    "Task",
    "Plan",
    "Trajectory",
    "CheckReport",
    "SimulationResult",
    "plan",
    "check",
    "read_trajectory",
    "simulate",
    "reference_of",
    "step_reference",
    "simulation_settings",
    "simulation_preset",
    "error_table",
    "solvers",
    "default_solver",
    "compare",
]


def _jsonable(x: Any) -> Any:
    """Numpy arrays and scalars to plain Python, recursively (for the JSON bridge)."""
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, Mapping):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


def _dumps(x: Any) -> str:
    return json.dumps(_jsonable(x), allow_nan=True)


def _vec(x: Optional[ArrayLike], n: int, what: str) -> List[float]:
    if x is None:
        return [0.0] * n
    a = np.asarray(x, dtype=np.float64)
    if a.ndim != 1:
        from .errors import InvalidInputError

        e = InvalidInputError(f"{what} must be a 1-D array, got shape {a.shape}")
        e.field, e.value, e.kind = what, str(a.shape), "DimensionMismatch"
        raise e
    return a.tolist()


def _arr(x: Any, cols: Optional[int] = None) -> np.ndarray:
    a = np.asarray(x, dtype=np.float64)
    if cols is not None and a.size == 0:
        a = a.reshape(0, cols)
    return a


# --------------------------------------------------------------------------------------------
# Robots
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Eval:
    """Everything about one state ``(q, qd, qdd)``.

    ``tau`` is the full right-hand side of the paper's Eq. 1 (``M qdd + C qd + G + K q + D qd``)
    [N m]; ``tau_passive`` its spring and damping part; ``gravity`` is ``G(q)``, ``bias``
    ``C qd + G``; ``mass_matrix`` ``M(q)`` (nq x nq); ``pressures`` the chamber pressures that
    produce the state (gauge Pa, ``None`` for a robot without chambers); ``tip_position`` [m]
    and ``tip_rotation`` (3 x 3, tip axes in world coordinates)."""

    tip_position: np.ndarray
    tip_rotation: np.ndarray
    tau: np.ndarray
    tau_passive: np.ndarray
    gravity: np.ndarray
    bias: np.ndarray
    mass_matrix: np.ndarray
    pressures: Optional[np.ndarray]


@dataclass(frozen=True)
class Derivatives:
    """Exact derivatives of Eq. 1 (dual numbers): ``dtau_dq``, ``dtau_dqd`` and ``mass_matrix``
    (= ``dtau/dqdd``), all nq x nq; for a pressure-driven robot the ``pressures`` and their
    Jacobians ``dp_dq``, ``dp_dqd``, ``dp_dqdd`` (chambers x nq), else ``None``."""

    tau: np.ndarray
    dtau_dq: np.ndarray
    dtau_dqd: np.ndarray
    mass_matrix: np.ndarray
    pressures: Optional[np.ndarray]
    dp_dq: Optional[np.ndarray]
    dp_dqd: Optional[np.ndarray]
    dp_dqdd: Optional[np.ndarray]


@dataclass(frozen=True)
class IkSolution:
    """An inverse-kinematics result: ``q`` within the limits, the tip error ``residual`` [m],
    whether it ``converged``, the seed that produced it and its iterations."""

    q: np.ndarray
    residual: float
    converged: bool
    seed_index: int
    iterations: int


class Robot:
    """A robot model: a TOML soft arm or a URDF rigid chain. Immutable and thread safe.

    >>> arm = Robot.default()
    >>> arm.eval(np.zeros(arm.nq)).tip_position.shape
    (3,)
    """

    def __init__(
        self,
        native: "_native.Robot",
        source: Optional[str] = None,
        made: Optional[Tuple[Any, Tuple[Any, ...]]] = None,
    ) -> None:
        self._native = native
        self.source = source
        """The file it was loaded from (``None`` for the default robot or text)."""
        self._made = made  # the constructor and its arguments: how pickling rebuilds it

    # -- loading -----------------------------------------------------------------------------
    @classmethod
    def load(cls, path: PathLike, tip: Optional[str] = None) -> "Robot":
        """Load a description file by its extension (the model's format registry): ``.toml``
        (soft arm) or ``.urdf`` (rigid chain; ``tip`` names the tip link).

        Raises :class:`~softplan.errors.RobotFileError` naming the file, field and value."""
        p = os.fspath(path)
        return cls(_native.Robot.load(p, tip), p, (Robot.load, (p, tip)))

    @classmethod
    def default(cls) -> "Robot":
        """The shipped default robot (``robots/bellows_arm.toml``, the paper's arm)."""
        return cls(_native.Robot.default_robot(), None, (Robot.default, ()))

    @classmethod
    def from_text(
        cls, text: str, format: str, source_name: str = "<string>", tip: Optional[str] = None
    ) -> "Robot":
        """A robot from description text of the format named ``format`` (an extension of the
        format registry: ``"toml"``, ``"urdf"``); ``source_name`` names it in errors."""
        native = _native.Robot.from_text(text, format, source_name, tip)
        return cls(native, None, (Robot.from_text, (text, format, source_name, tip)))

    @classmethod
    def from_toml(cls, text: str, source_name: str = "<string>") -> "Robot":
        """A soft arm from TOML text (``source_name`` names it in errors)."""
        return cls.from_text(text, "toml", source_name)

    @classmethod
    def from_urdf(cls, text: str, source_name: str = "<string>", tip: Optional[str] = None) -> "Robot":
        """A rigid chain from URDF text."""
        return cls.from_text(text, "urdf", source_name, tip)

    # -- facts -------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The robot's name."""
        return self._native.name

    @property
    def nq(self) -> int:
        """Number of coordinates (= velocities)."""
        return self._native.nq

    @property
    def coordinate_names(self) -> List[str]:
        """Coordinate names in ``q`` order (e.g. ``joint0.u``)."""
        return list(self._native.coordinate_names)

    @property
    def limits(self) -> Tuple[np.ndarray, np.ndarray]:
        """Position limits ``(lower, upper)`` [rad or m]."""
        lo, hi = self._native.limits
        return _arr(lo), _arr(hi)

    def info(self) -> Dict[str, Any]:
        """Everything the model knows, with the keys of ``softplan model info --json``: ``name``,
        ``nq``, ``coordinates`` (``name``, ``lower``, ``upper``), ``bodies``, ``total_mass_kg``,
        ``backbone_length_m``, ``passive``, ``chambers`` (``name``, ``p_min_pa``, ``p_max_pa``,
        ``tau_p_s`` ...), ``actuation`` (the allocation matrices) and
        ``unactuated_directions``."""
        return self._native.info()

    @property
    def chamber_names(self) -> List[str]:
        """Chamber names (empty for a robot without pressure actuation)."""
        return [c["name"] for c in self.info()["chambers"]]

    # -- evaluations -------------------------------------------------------------------------
    def eval(self, q: ArrayLike, qd: Optional[ArrayLike] = None, qdd: Optional[ArrayLike] = None) -> Eval:
        """Tip pose, Eq. 1 torque, gravity, bias, mass matrix and pressures at ``(q, qd, qdd)``
        (``qd``, ``qdd`` default to zero: the static case)."""
        n = self.nq
        d = self._native.eval(_vec(q, n, "q"), _vec(qd, n, "qd"), _vec(qdd, n, "qdd"))
        p = d["pressures"]
        return Eval(
            tip_position=_arr(d["tip_position"]),
            tip_rotation=_arr(d["tip_rotation"]),
            tau=_arr(d["tau"]),
            tau_passive=_arr(d["tau_passive"]),
            gravity=_arr(d["gravity"]),
            bias=_arr(d["bias"]),
            mass_matrix=_arr(d["mass_matrix"], n),
            pressures=None if p is None else _arr(p),
        )

    def static_pressures(self, q: ArrayLike) -> np.ndarray:
        """The pressures that hold ``q`` at rest [Pa]."""
        p = self.eval(q).pressures
        if p is None:
            from .errors import RobotError

            e = RobotError(f"robot `{self.name}` has no pressure actuation")
            e.kind, e.value = "NotPressureActuated", self.name
            raise e
        return p

    def tip_jacobian(self, q: ArrayLike) -> np.ndarray:
        """The geometric tip Jacobian (6 x nq: linear rows, then angular; world frame)."""
        d = self._native.tip_jacobian(_vec(q, self.nq, "q"))
        return _arr(d["jacobian"], self.nq)

    def forward_dynamics(
        self,
        q: ArrayLike,
        qd: Optional[ArrayLike] = None,
        tau: Optional[ArrayLike] = None,
        *,
        pressures: Optional[ArrayLike] = None,
    ) -> np.ndarray:
        """Accelerations ``qdd`` [rad/s^2] under an actuation torque ``tau`` [N m], or under
        chamber ``pressures`` [Pa] (``tau = K_prs p``); neither: no actuation."""
        n = self.nq
        if pressures is not None:
            if tau is not None:
                raise TypeError("give tau or pressures, not both")
            tau_l = self._native.pressure_torque(np.asarray(pressures, dtype=np.float64).tolist())
        else:
            tau_l = _vec(tau, n, "tau_act")
        return _arr(self._native.forward_dynamics(_vec(q, n, "q"), _vec(qd, n, "qd"), tau_l))

    def pressure_torque(self, pressures: ArrayLike) -> np.ndarray:
        """The actuation torque ``K_prs p`` of chamber pressures [Pa] -> [N m]."""
        return _arr(self._native.pressure_torque(np.asarray(pressures, dtype=np.float64).tolist()))

    def derivatives(self, q: ArrayLike, qd: Optional[ArrayLike] = None, qdd: Optional[ArrayLike] = None) -> Derivatives:
        """Exact derivatives of Eq. 1 (and of the pressures) at ``(q, qd, qdd)``."""
        n = self.nq
        d = self._native.derivatives(_vec(q, n, "q"), _vec(qd, n, "qd"), _vec(qdd, n, "qdd"))
        pj = d["pressure_jacobians"]
        p = d["pressures"]
        return Derivatives(
            tau=_arr(d["tau"]),
            dtau_dq=_arr(d["dtau_dq"], n),
            dtau_dqd=_arr(d["dtau_dqd"], n),
            mass_matrix=_arr(d["mass_matrix"], n),
            pressures=None if p is None else _arr(p),
            dp_dq=None if pj is None else _arr(pj["dp_dq"], n),
            dp_dqd=None if pj is None else _arr(pj["dp_dqd"], n),
            dp_dqdd=None if pj is None else _arr(pj["dp_dqdd"], n),
        )

    def ik(self, target: ArrayLike, start: Optional[ArrayLike] = None, **settings: Any) -> IkSolution:
        """Inverse kinematics of the tip position [m] within the limits; ``settings`` are the
        library's ``IkSettings`` fields (``tolerance``, ``max_iterations``, ``damping``,
        ``seeds``, ``seed``). Releases the GIL."""
        t = np.asarray(target, dtype=np.float64).tolist()
        s = None if start is None else _vec(start, self.nq, "start")
        d = self._native.ik(t, s, _dumps(settings))
        return IkSolution(_arr(d["q"]), d["residual"], d["converged"], d["seed_index"], d["iterations"])

    def static_ik(self, position: ArrayLike, start: Optional[ArrayLike] = None, **settings: Any) -> Dict[str, Any]:
        """The configuration at rest with the tip at ``position`` and static pressures inside
        the limits (the planner's ``static_ik``; ``q`` and ``pressures`` as numpy arrays).
        Raises :class:`~softplan.errors.TaskError` when there is none."""
        p = np.asarray(position, dtype=np.float64).tolist()
        s = None if start is None else _vec(start, self.nq, "start")
        d = self._native.static_ik(p, s, _dumps(settings))
        for k in ("q", "pressures", "p", "tip"):
            if k in d and isinstance(d[k], list):
                d[k] = _arr(d[k])
        return d

    def __repr__(self) -> str:
        return f"Robot(name={self.name!r}, nq={self.nq})"

    def __reduce__(self) -> Any:
        # Pickling (Ray ships robots to workers): the constructor it was made by, with its
        # arguments (the file and tip link, or the text and its format).
        if self._made is None:
            raise TypeError("this robot was not made by Robot.load, default or from_text")
        return self._made


# --------------------------------------------------------------------------------------------
# Tasks
# --------------------------------------------------------------------------------------------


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
        text = self.to_toml()
        tmp = os.fspath(path) + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)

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


# --------------------------------------------------------------------------------------------
# Trajectories and plans
# --------------------------------------------------------------------------------------------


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
        text = self.to_csv() if p.endswith(".csv") else self.to_json()
        tmp = p + ".tmp"
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, p)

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


def read_trajectory(robot: Robot, path: PathLike, format: Optional[str] = None) -> Trajectory:
    """Read a joint trajectory file (the planner's JSON, a plain JSON ``{"t", "q"}`` or CSV, as
    ``softplan check`` reads it); missing velocities and accelerations come from a cubic spline
    and the pressures from the model."""
    d = _native.read_trajectory(robot._native, os.fspath(path), format)
    return Trajectory(d["trajectory"])


# --------------------------------------------------------------------------------------------
# Simulation
# --------------------------------------------------------------------------------------------


def simulation_settings() -> Dict[str, Any]:
    """The simulator's default settings (integrator, valve, plant, controller, settle time,
    output rate, divergence bounds) as a dict."""
    return _native.simulation_settings()


def simulation_preset(kind: str, name: str) -> Dict[str, Any]:
    """A settings preset: ``kind`` ``plant`` (nominal, hardware-like, hardware-like-severe),
    ``controller`` (default, paper-pid, feedforward-uncompensated), ``valve`` (lag, orifice,
    orifice-averaged) or ``integrator`` (rk4, rk4-fine, fast)."""
    return _native.simulation_preset(kind, name)


def reference_of(trajectory: Union[Trajectory, Plan]) -> Dict[str, Any]:
    """The simulator's reference from a planned trajectory (knots, velocities, accelerations,
    planned pressures and rates, tips), as the CLI builds it."""
    tr = trajectory.trajectory if isinstance(trajectory, Plan) else trajectory
    d = tr._data
    return {"kind": "trajectory", "t": d["t"], "q": d["q"], "qd": d["qd"], "qdd": d["qdd"], "pressures": d["pressures"], "p_dot": d["p_dot"], "tip": d["tip"]}


def step_reference(from_q: ArrayLike, to_q: ArrayLike) -> Dict[str, Any]:
    """A step of joint angles [rad]: at rest at ``from_q``, the reference jumps to ``to_q``."""
    return {"kind": "step", "from": np.asarray(from_q, dtype=np.float64).tolist(), "to": np.asarray(to_q, dtype=np.float64).tolist()}


@dataclass(frozen=True)
class SimulationResult:
    """A closed-loop run. Time series (``float64``, one row per recorded tick): ``t`` (n,),
    ``q``, ``qd``, ``reference_q`` (n x nq), ``pressures``, ``reference_pressures``,
    ``valve_commands`` (n x chambers), ``tip``, ``reference_tip`` (n x 3). ``statistics``:
    the paper-style tip error tables (``reference_span``, ``overall``: mean / median / max per
    axis and total [m]) and ``final_error``; ``summary``: steps, timing, saturation;
    ``perturbations``: every plant parameter that differs from the model; ``settings``: the
    settings of the run."""

    robot: str
    coordinates: List[str]
    chambers: List[str]
    valve_model: str
    command_kind: str
    settings: Dict[str, Any]
    perturbations: List[Dict[str, Any]]
    statistics: Dict[str, Any]
    summary: Dict[str, Any]
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    reference_q: np.ndarray
    pressures: np.ndarray
    reference_pressures: np.ndarray
    valve_commands: np.ndarray
    tip: np.ndarray
    reference_tip: np.ndarray
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @property
    def table(self) -> Dict[str, Any]:
        """The error table over the reference (the whole run when there is none)."""
        s = self.statistics
        return s["reference_span"] if s.get("reference_span") else s["overall"]

    def write_files(self, directory: PathLike) -> List[str]:
        """Write ``simulation.json``, ``statistics.json``, ``statistics.csv`` and
        ``timeseries.csv`` into ``directory`` (as ``softplan simulate``)."""
        return list(_native.write_simulation_files(_dumps(self.raw), os.fspath(directory)))


def _result(d: Dict[str, Any]) -> SimulationResult:
    s = d["series"]
    nq, nc = len(d["coordinates"]), len(d["chambers"])
    return SimulationResult(
        robot=d["robot"],
        coordinates=d["coordinates"],
        chambers=d["chambers"],
        valve_model=d["valve_model"],
        command_kind=d["command_kind"],
        settings=d["settings"],
        perturbations=d["perturbations"],
        statistics=d["statistics"],
        summary=d["summary"],
        t=_arr(s["t"]),
        q=_arr(s["q"], nq),
        qd=_arr(s["qd"], nq),
        reference_q=_arr(s["reference_q"], nq),
        pressures=_arr(s["pressures"], nc),
        reference_pressures=_arr(s["reference_pressures"], nc),
        valve_commands=_arr(s["valve_commands"], nc),
        tip=_arr(s["tip"], 3),
        reference_tip=_arr(s["reference_tip"], 3),
        raw=d,
    )


Preset = Union[str, Mapping[str, Any], None]


def _preset(kind: str, v: Preset) -> Any:
    if v is None or not isinstance(v, str):
        return v
    return simulation_preset(kind, v)


def simulate(
    robot: Robot,
    reference: Union[Plan, Trajectory, Mapping[str, Any]],
    *,
    plant: Preset = None,
    controller: Preset = None,
    valve: Preset = None,
    integrator: Preset = None,
    seed: Optional[int] = None,
    settle_s: Optional[float] = None,
    output_rate_hz: Optional[float] = None,
    settings: Optional[Mapping[str, Any]] = None,
) -> SimulationResult:
    """Execute a reference through the joint-PID -> pressure-PID -> valve cascade.

    ``reference``: a :class:`Plan` or :class:`Trajectory` (see :func:`reference_of`), a step
    (:func:`step_reference`) or a reference dict. ``plant``, ``controller``, ``valve``,
    ``integrator``: a preset name (see :func:`simulation_preset`) or a settings dict; ``seed``
    the hardware-like plant's seed; ``settle_s`` the hold after the reference ends [s];
    ``output_rate_hz`` the recording rate. Unset options keep the simulator's defaults;
    ``settings`` gives the whole ``SimulationSettings`` dict instead. Releases the GIL.

    Raises :class:`~softplan.errors.SimulationError` (bad setting or reference, a run that
    diverged)."""
    ref = reference_of(reference) if isinstance(reference, (Plan, Trajectory)) else dict(reference)
    s: Dict[str, Any] = dict(settings) if settings is not None else simulation_settings()
    for key, kind, v in (("plant", "plant", plant), ("controller", "controller", controller), ("valve", "valve", valve), ("integrator", "integrator", integrator)):
        pv = _preset(kind, v)
        if pv is not None:
            s[key] = dict(pv)
    if seed is not None:
        s["plant"] = dict(s.get("plant", {}), seed=int(seed))
    if settle_s is not None:
        s["settle_time_s"] = float(settle_s)
    if output_rate_hz is not None:
        s["output_rate_hz"] = float(output_rate_hz)
    return _result(_native.simulate(robot._native, _dumps(ref), _dumps(s)))


def error_table(t: ArrayLike, executed: ArrayLike, reference: ArrayLike) -> Dict[str, Any]:
    """Tip error statistics (mean, median, max of x, y, z and total [m]) of ``executed``
    against ``reference`` tips (n x 3) at times ``t`` (the simulator's own tables)."""
    return _native.error_table(
        np.asarray(t, dtype=np.float64).tolist(),
        np.asarray(executed, dtype=np.float64).reshape(-1, 3).tolist(),
        np.asarray(reference, dtype=np.float64).reshape(-1, 3).tolist(),
    )


# --------------------------------------------------------------------------------------------
# Solvers
# --------------------------------------------------------------------------------------------


def solvers() -> List[Dict[str, Any]]:
    """Every optimizer backend in the registry: ``name``, ``summary``, capabilities
    (``uses_derivatives``, ``inequality``, ``equality``, ``bounds``), ``built``, ``feature``."""
    return list(_native.solvers())


def default_solver() -> str:
    """The planner's default backend (``sqp`` when built)."""
    return _native.default_solver()


def compare(robot: Robot, task: TaskLike = "paper-line", *, solvers: Optional[Iterable[str]] = None, max_steps: Optional[int] = None, simulate_tracking: bool = True) -> List[Dict[str, Any]]:
    """Every backend (or those named) on one identical planning problem, as ``softplan
    compare --json`` does: per backend the outcome, planned duration, final distance, worst
    margin [Pa], checker verdict, steps, wall time, iterations, evaluations and (unless
    ``simulate_tracking`` is false) the tracking median / max [m] in the nominal plant.
    Backends not in this build get outcome ``not-built``; a plan that raises gets ``error``."""
    from .errors import SoftplanError

    t = _task(task)
    if max_steps is not None:
        t = t.with_planner(max_steps=int(max_steps))
    registry = {b["name"]: b for b in _native.solvers()}
    names = list(solvers) if solvers is not None else list(registry)
    for n in names:
        if n not in registry:
            plan(robot, t, solver=n)  # raises the registry's SolverError naming the known ones
    keys = ["duration_s", "final_distance_m", "worst_margin_pa", "feasible", "steps", "wall_time_s", "wall_time_per_step_ms", "iterations", "cost_evaluations", "constraint_evaluations", "gradient_evaluations", "jacobian_evaluations", "tracking_median_m", "tracking_max_m"]
    entries: List[Dict[str, Any]] = []
    for n in names:
        info = registry[n]
        e: Dict[str, Any] = {"solver": n, "built": info["built"], "outcome": "", "message": "", **{k: None for k in keys}}
        if not info["built"]:
            e.update(outcome="not-built", message=f"not in this build (enable with --features {info.get('feature') or '?'})")
            entries.append(e)
            continue
        try:
            p = plan(robot, t, solver=n)
        except SoftplanError as err:
            e.update(outcome="error", message=str(err))
            entries.append(e)
            continue
        s = p.summary
        rep = check(robot, p, rate_limit=s["rate_limit"])
        m = s["margins"]
        steps = max(s["steps"], 1)
        ev = s["totals"]["evaluations"]
        e.update(
            outcome=s["outcome"],
            message=s["message"],
            duration_s=s["duration_s"],
            final_distance_m=s["final_distance_m"],
            worst_margin_pa=min(m["pressure_min_pa"], m["pressure_max_pa"], m["rate_lower"], m["rate_upper"]),
            feasible=rep.feasible,
            steps=s["steps"],
            wall_time_s=s["timing"]["wall_time_s"],
            wall_time_per_step_ms=1e3 * s["timing"]["wall_time_s"] / steps,
            iterations=s["totals"]["iterations"],
            cost_evaluations=ev["cost"],
            constraint_evaluations=ev["constraints"],
            gradient_evaluations=ev["gradient"],
            jacobian_evaluations=ev["jacobian"],
        )
        if simulate_tracking and len(p.trajectory) > 1:
            r = simulate(robot, p)
            tab = r.table
            e.update(tracking_median_m=tab["median"]["total"], tracking_max_m=tab["max"]["total"])
        entries.append(e)
    return entries
