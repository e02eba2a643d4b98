"""Exports for other tools, through the same library call as ``softplan export``: a plan or a
simulation as a rosbag2 MCAP bag (ROS 2), a JointTrajectory YAML message or FollowJointTrajectory
goal, or an NPZ archive (numpy); docs/interop.md has the topics, types, units and frames."""

from __future__ import annotations

import os
from typing import Dict, Optional, Union

from . import _native
from ._util import PathLike, _dumps
from .robot import Robot
from .simulation import SimulationResult
from .trajectory import Plan, Trajectory

__all__ = ["export", "EXPORT_FORMATS"]

#: The formats :func:`export` writes.
EXPORT_FORMATS = ("rosbag", "yaml", "goal-yaml", "npz")


def export(
    trajectory_or_result: Union[Plan, Trajectory, SimulationResult],
    format: str,
    path: PathLike,
    *,
    robot: Optional[Robot] = None,
    rate_hz: Optional[float] = None,
    control_rate_hz: float = 200.0,
    start_time_ns: int = 0,
    frame_id: str = "",
) -> Dict[str, str]:
    """Write a plan (or its trajectory) or a simulation result as ``format``: ``rosbag`` (a bag
    directory at ``path``), ``yaml`` (a JointTrajectory), ``goal-yaml`` (a FollowJointTrajectory
    goal) or ``npz``. A plan is resampled with its ``robot`` (default: the shipped arm; it must
    be the robot it was planned for) at ``rate_hz`` (default: its knots), its bag's pressure
    references at ``control_rate_hz``; ``start_time_ns`` is the bag time of t = 0 and the
    JointTrajectory's stamp, ``frame_id`` its frame. Returns ``{"path", "description"}``.
    Releases the GIL."""
    if isinstance(trajectory_or_result, Plan):
        trajectory_or_result = trajectory_or_result.trajectory
    if isinstance(trajectory_or_result, Trajectory):
        source = trajectory_or_result.to_json()
        robot = robot or Robot.default()
    elif isinstance(trajectory_or_result, SimulationResult):
        source = _dumps(trajectory_or_result.raw)
    else:
        raise TypeError(f"export takes a Plan, Trajectory or SimulationResult, not {type(trajectory_or_result).__name__}")
    return dict(
        _native.export(
            source,
            format,
            os.fspath(path),
            None if robot is None else robot._native,
            None if rate_hz is None else float(rate_hz),
            float(control_rate_hz),
            int(start_time_ns),
            frame_id,
        )
    )
