"""softplan: dynamically feasible trajectories for pneumatic soft robots, from Python.

Bindings of the softplan Rust library (not of its CLI): load robots (TOML soft arms, URDF
chains) and evaluate them (tip pose, Eq. 1 torques, gravity, bias, mass matrix, pressures,
forward dynamics, exact derivatives, IK); build or load tasks and plan them with the receding
horizon of the paper's Eq. 2; check trajectories; simulate them through the control cascade;
list and compare the optimizer backends; run the paper's experiments; run studies on Ray
(:mod:`softplan.study`).

>>> import softplan
>>> arm = softplan.Robot.default()
>>> p = softplan.plan(arm, "paper-line")
>>> p.outcome_kind
'reached'
"""

from . import errors
from ._native import __version__
from .core import (
    CheckReport,
    Derivatives,
    Eval,
    IkSolution,
    Plan,
    Robot,
    SimulationResult,
    Task,
    Trajectory,
    check,
    compare,
    default_solver,
    error_table,
    plan,
    read_trajectory,
    reference_of,
    simulate,
    simulation_preset,
    simulation_settings,
    solvers,
    step_reference,
)
from .errors import (
    InfeasibleStartError,
    InvalidInputError,
    RobotError,
    RobotFileError,
    SimulationError,
    SoftplanError,
    SolverError,
    TaskError,
    TrajectoryError,
)
from .experiment import Experiment, experiment

__all__ = [
    "__version__",
    "errors",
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
    "experiment",
    "Experiment",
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
