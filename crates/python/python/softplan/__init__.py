"""softplan: dynamically feasible trajectories for pneumatic soft robots, from Python.

Bindings of the softplan Rust library (not of its CLI): load robots (TOML soft arms, URDF
chains) and evaluate them (tip pose, Eq. 1 torques, gravity, bias, mass matrix, pressures,
forward dynamics, exact derivatives, IK); build or load tasks and plan them with the receding
horizon of the paper's Eq. 2; check trajectories; simulate them through the control cascade
under a controller chosen by name (the joint PID, the paper's PID-only cascade, the closed-loop
replanner); list and compare the optimizer backends; run the paper's experiments; export plans
and simulations for ROS 2 and numpy; run studies on Ray (:mod:`softplan.study`). Every
orchestration (experiments, comparison, exports) is the Rust library's, the same the CLI runs.

>>> import softplan
>>> arm = softplan.Robot.default()
>>> p = softplan.plan(arm, "paper-line")
>>> p.outcome_kind
'reached'
"""

from . import errors
from ._native import __version__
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
from .export import EXPORT_FORMATS, export
from .robot import Derivatives, Eval, IkSolution, Robot
from .simulation import (
    SimulationResult,
    controllers,
    error_table,
    reference_of,
    simulate,
    simulation_preset,
    simulation_settings,
    step_reference,
)
from .solvers import compare, default_solver, solvers
from .task import Task
from .trajectory import CheckReport, Plan, Trajectory, check, plan, read_trajectory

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
    "controllers",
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
    "export",
    "EXPORT_FORMATS",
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
