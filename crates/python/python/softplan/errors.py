"""The exceptions of softplan: one hierarchy under :class:`SoftplanError`.

Each exception carries the Rust library's message (``str(e)``) and, where the Rust error has
them, the ``field`` at fault (dotted, e.g. ``segment[2].mass`` or ``task.goal``), the offending
``value`` (as text) and the ``file`` (path or ``<string>``); ``kind`` is the Rust variant's name
(e.g. ``InvalidParameter``).
"""

from typing import Any, List, Optional

__all__ = [
    "SoftplanError",
    "RobotError",
    "RobotFileError",
    "InvalidInputError",
    "TaskError",
    "InfeasibleStartError",
    "TrajectoryError",
    "SimulationError",
    "SolverError",
]


class SoftplanError(Exception):
    """Base class of every softplan error."""

    kind: Optional[str]
    field: Optional[str]
    value: Optional[str]
    file: Optional[str]

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.kind = None
        self.field = None
        self.value = None
        self.file = None

    @property
    def message(self) -> str:
        """The Rust error's message."""
        return str(self)


class RobotError(SoftplanError):
    """The robot model cannot do what was asked (no pressure actuation, a singular mass matrix)."""


class RobotFileError(RobotError):
    """A robot description (TOML or URDF) could not be read, parsed or has an invalid value."""


class InvalidInputError(SoftplanError, ValueError):
    """An argument has the wrong length or a non-finite entry (``field`` names it)."""


class TaskError(SoftplanError):
    """A task, task file, preset name or planner setting is invalid."""


class InfeasibleStartError(TaskError):
    """Holding the start at rest needs pressures (or joints) outside their limits.

    ``violations`` lists every violated bound (dicts in the planner's form)."""

    violations: List[Any]

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.violations = []


class TrajectoryError(SoftplanError):
    """A trajectory (file or object) is malformed, empty, or recorded for another robot."""


class SimulationError(SoftplanError):
    """A simulation setting or reference is invalid, or the run broke (diverged, non-finite)."""


class SolverError(SoftplanError):
    """An optimizer backend name is unknown or not built, or its settings are invalid."""
