"""Robots: a TOML soft arm or a URDF rigid chain, and its evaluations (kinematics, dynamics,
pressures, exact derivatives, IK)."""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from . import _native
from ._util import ArrayLike, PathLike, _arr, _dumps, _vec

__all__ = ["Eval", "Derivatives", "IkSolution", "Robot"]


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
