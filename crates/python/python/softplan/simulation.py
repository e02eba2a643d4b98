"""The closed-loop simulator: references, settings and presets, runs under a controller of the
registry (the joint PID, the paper's PID-only cascade, the closed-loop replanner), results as
numpy arrays, and the paper-style error tables."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Mapping, Optional, Union

import numpy as np

from . import _native
from ._util import ArrayLike, PathLike, _arr, _dumps
from .robot import Robot
from .trajectory import Plan, Trajectory

__all__ = [
    "SimulationResult",
    "simulation_settings",
    "simulation_preset",
    "controllers",
    "reference_of",
    "step_reference",
    "simulate",
    "error_table",
]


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
    """The simulator's reference of a planned trajectory (knots, velocities, accelerations,
    planned pressures and rates, tips): the library's one bridge from plan to simulator, as the
    CLI uses it."""
    tr = trajectory.trajectory if isinstance(trajectory, Plan) else trajectory
    return _native.reference_of(tr.to_json())


def controllers() -> List[Dict[str, Any]]:
    """Every outer controller of the registry, by name: ``name``, ``aliases``, ``summary`` and
    ``needs_target`` (``pid`` = ``default``, ``paper-pid``, ``feedforward-uncompensated``,
    ``mpc``)."""
    return list(_native.controllers())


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
    mpc_settings: Optional[Mapping[str, Any]] = None,
    goal: Optional[ArrayLike] = None,
) -> SimulationResult:
    """Execute a reference through the control cascade under an outer controller.

    ``reference``: a :class:`Plan` or :class:`Trajectory` (see :func:`reference_of`), a step
    (:func:`step_reference`) or a reference dict. ``controller``: a name of the registry (see
    :func:`controllers`: ``default``/``pid``, ``paper-pid``, ``feedforward-uncompensated``,
    ``mpc``; the simulator's controller settings become that controller's) or a controller
    settings dict (the joint PID with those settings). ``mpc`` tracks the plan given as
    ``reference`` (or steers to the ``goal`` way points, n x 3 [m]) with ``mpc_settings`` (the
    replanner's settings block, docs/closed-loop.md). ``plant``, ``valve``, ``integrator``: a
    preset name (see :func:`simulation_preset`) or a settings dict; ``seed`` the hardware-like
    plant's seed; ``settle_s`` the hold after the reference ends [s]; ``output_rate_hz`` the
    recording rate. Unset options keep the simulator's defaults; ``settings`` gives the whole
    ``SimulationSettings`` dict instead. Releases the GIL.

    Raises :class:`~softplan.errors.SimulationError` (bad setting, controller or reference, a run
    that diverged)."""
    plan_json: Optional[str] = None
    if isinstance(reference, (Plan, Trajectory)):
        tr = reference.trajectory if isinstance(reference, Plan) else reference
        plan_json = tr.to_json()
        ref: Dict[str, Any] = reference_of(tr)
    else:
        ref = dict(reference)
    s: Dict[str, Any] = dict(settings) if settings is not None else simulation_settings()
    name = "pid"
    if isinstance(controller, str):
        name = controller
        s["controller"] = _native.controller_settings(controller)
    elif controller is not None:
        s["controller"] = dict(controller)
    for key, v in (("plant", plant), ("valve", valve), ("integrator", integrator)):
        pv = _preset(key, v)
        if pv is not None:
            s[key] = dict(pv)
    if seed is not None:
        s["plant"] = dict(s.get("plant", {}), seed=int(seed))
    if settle_s is not None:
        s["settle_time_s"] = float(settle_s)
    if output_rate_hz is not None:
        s["output_rate_hz"] = float(output_rate_hz)
    points = None if goal is None else np.asarray(goal, dtype=np.float64).reshape(-1, 3).tolist()
    d = _native.simulate(robot._native, _dumps(ref), _dumps(s), name, plan_json, points, _dumps(mpc_settings or {}))
    return _result(d)


def error_table(t: ArrayLike, executed: ArrayLike, reference: ArrayLike) -> Dict[str, Any]:
    """Tip error statistics (mean, median, max of x, y, z and total [m]) of ``executed``
    against ``reference`` tips (n x 3) at times ``t`` (the simulator's own tables)."""
    return _native.error_table(
        np.asarray(t, dtype=np.float64).tolist(),
        np.asarray(executed, dtype=np.float64).reshape(-1, 3).tolist(),
        np.asarray(reference, dtype=np.float64).reshape(-1, 3).tolist(),
    )
