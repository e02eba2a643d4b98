"""Studies: many runs (seeds, controllers, plants, robots, tasks, solvers) as Ray tasks, gathered
into one table (CSV or Parquet) and a figure.

Each :class:`Run` is a plan (robot, task, solver, step limit) executed in the simulator
(controller, plant, valve, seed). Runs that share a plan share one planning task: the study
first plans every distinct plan once, then simulates every run against its plan. The same code
runs serially (:func:`run_serial`), on a laptop (``ray.init()`` with local workers) and on a
Ray cluster (``ray.init(address="ray://head:10001")`` or ``address="auto"`` on a cluster node);
every node must have ``softplan`` installed (``pip install ./crates/python``) and the robot and
task files at the same paths.

>>> from softplan import study
>>> runs = study.grid(seed=range(4), controller=["default", "paper-pid"])
>>> result = study.run_study(runs, backend="serial", out_dir="out/study")  # doctest: +SKIP
"""

from __future__ import annotations

import csv
import itertools
import os
import time
from dataclasses import asdict, dataclass, fields
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple

__all__ = [
    "Run",
    "StudyResult",
    "COLUMNS",
    "DETERMINISTIC_COLUMNS",
    "grid",
    "run_serial",
    "run_ray",
    "run_study",
    "write_table",
    "read_table",
    "write_figure",
]


@dataclass(frozen=True)
class Run:
    """One run of a study. ``robot``: a ``.toml``/``.urdf`` path (None: the shipped arm);
    ``task``: a preset name or a task-file path; ``solver``: a registry name (None: the
    task's); ``max_steps``: a planning step limit (None: the task's); ``controller``,
    ``plant``, ``valve``: simulator preset names (None: the simulator's default); ``seed``: the
    hardware-like plant's draw; ``settle_s``: the hold after the reference [s]."""

    task: str = "paper-line"
    robot: Optional[str] = None
    solver: Optional[str] = None
    max_steps: Optional[int] = None
    controller: str = "default"
    plant: str = "hardware-like"
    valve: Optional[str] = None
    seed: int = 1
    settle_s: float = 2.0

    def plan_key(self) -> Tuple[Any, ...]:
        """What the plan depends on (runs with equal keys share one plan)."""
        return (self.robot, self.task, self.solver, self.max_steps)


_RUN_FIELDS = [f.name for f in fields(Run)]

#: The table's columns, in order.
COLUMNS: List[str] = (
    ["run"]
    + _RUN_FIELDS
    + [
        "plan_outcome",
        "plan_steps",
        "plan_duration_s",
        "plan_final_distance_m",
        "plan_feasible",
        "error",
        "perturbations",
        "mean_total_m",
        "median_total_m",
        "max_total_m",
        "mean_x_m",
        "mean_y_m",
        "mean_z_m",
        "final_error_m",
        "saturated_fraction",
        "plan_wall_s",
        "sim_wall_s",
    ]
)

#: The columns that do not depend on timing (a study equals its serial run in these).
DETERMINISTIC_COLUMNS: List[str] = [c for c in COLUMNS if not c.endswith("_wall_s")]


def grid(**axes: Any) -> List[Run]:
    """Every combination of the given :class:`Run` fields (each a value or an iterable of
    values), in order, e.g. ``grid(seed=range(8), controller=["default", "paper-pid"])``."""
    unknown = set(axes) - set(_RUN_FIELDS)
    if unknown:
        raise TypeError(f"unknown run fields {sorted(unknown)} (known: {', '.join(_RUN_FIELDS)})")
    keys = list(axes)
    values = []
    for k in keys:
        v = axes[k]
        if isinstance(v, (str, bytes)) or not isinstance(v, Iterable):
            v = [v]
        values.append(list(v))
    return [Run(**dict(zip(keys, combo))) for combo in itertools.product(*values)]


def _robot(path: Optional[str]) -> Any:
    from .robot import Robot

    return Robot.default() if path is None else Robot.load(path)


def _plan(key: Tuple[Any, ...]) -> Dict[str, Any]:
    """Plan one distinct plan: the trajectory (JSON) and the plan's columns."""
    from .trajectory import plan

    robot_path, task, solver, max_steps = key
    robot = _robot(robot_path)
    t0 = time.perf_counter()
    p = plan(robot, task, solver=solver, max_steps=max_steps)
    wall = time.perf_counter() - t0
    s = p.summary
    rep = p.trajectory.check(robot)
    return {
        "trajectory": p.trajectory.to_json(),
        "columns": {
            "plan_outcome": s["outcome"],
            "plan_steps": s["steps"],
            "plan_duration_s": s["duration_s"],
            "plan_final_distance_m": s["final_distance_m"],
            "plan_feasible": rep.feasible,
            "plan_wall_s": wall,
        },
    }


def _simulate(index: int, run: Run, planned: Dict[str, Any]) -> Dict[str, Any]:
    """Simulate one run against its plan: one table row."""
    from .simulation import simulate
    from .trajectory import Trajectory
    from .errors import SoftplanError

    row: Dict[str, Any] = {c: None for c in COLUMNS}
    row["run"] = index
    row.update(asdict(run))
    row.update(planned["columns"])
    row["error"] = ""
    robot = _robot(run.robot)
    traj = Trajectory.from_json(planned["trajectory"])
    t0 = time.perf_counter()
    try:
        r = simulate(robot, traj, plant=run.plant, controller=run.controller, valve=run.valve, seed=run.seed, settle_s=run.settle_s)
    except SoftplanError as e:
        row["error"] = f"{type(e).__name__}: {e}"
        row["sim_wall_s"] = time.perf_counter() - t0
        return row
    row["sim_wall_s"] = time.perf_counter() - t0
    tab = r.table
    row.update(
        perturbations=len(r.perturbations),
        mean_total_m=tab["mean"]["total"],
        median_total_m=tab["median"]["total"],
        max_total_m=tab["max"]["total"],
        mean_x_m=tab["mean"]["x"],
        mean_y_m=tab["mean"]["y"],
        mean_z_m=tab["mean"]["z"],
        final_error_m=r.statistics["final_error"],
        saturated_fraction=r.summary["saturated_fraction"],
    )
    return row


def run_serial(runs: Sequence[Run]) -> List[Dict[str, Any]]:
    """Every run in this process, in order (each distinct plan planned once)."""
    plans: Dict[Tuple[Any, ...], Dict[str, Any]] = {}
    rows = []
    for i, run in enumerate(runs):
        k = run.plan_key()
        if k not in plans:
            plans[k] = _plan(k)
        rows.append(_simulate(i, run, plans[k]))
    return rows


def ray_available() -> bool:
    """Whether Ray can be imported here."""
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return True


def run_ray(runs: Sequence[Run], *, address: Optional[str] = None, num_cpus: Optional[int] = None, init: bool = True) -> List[Dict[str, Any]]:
    """Every run as a Ray task (each distinct plan one task, each simulation one task that
    takes its plan's object reference), gathered in run order. ``init``: call
    ``ray.init(address=address, num_cpus=num_cpus)`` unless Ray is already initialized
    (``address=None`` starts a local instance; ``"auto"`` or ``"ray://host:10001"`` joins a
    cluster)."""
    import ray

    if init and not ray.is_initialized():
        kwargs: Dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if address is not None:
            kwargs["address"] = address
        if num_cpus is not None and address is None:
            kwargs["num_cpus"] = num_cpus
        ray.init(**kwargs)
    plan_task = ray.remote(_plan)
    sim_task = ray.remote(_simulate)
    plan_refs: Dict[Tuple[Any, ...], Any] = {}
    refs = []
    for i, run in enumerate(runs):
        k = run.plan_key()
        if k not in plan_refs:
            plan_refs[k] = plan_task.remote(k)
        refs.append(sim_task.remote(i, run, plan_refs[k]))
    return list(ray.get(refs))


def write_table(rows: Sequence[Dict[str, Any]], path: str) -> str:
    """Write the rows as CSV (or Parquet for ``.parquet``, which needs pandas and pyarrow),
    atomically; returns the path."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"
    if path.endswith(".parquet"):
        import pandas as pd

        pd.DataFrame(list(rows), columns=COLUMNS).to_parquet(tmp, index=False)
    else:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS)
            w.writeheader()
            for r in rows:
                w.writerow({c: ("" if r.get(c) is None else (repr(r[c]) if isinstance(r[c], float) else r[c])) for c in COLUMNS})
    os.replace(tmp, path)
    return path


def read_table(path: str) -> List[Dict[str, str]]:
    """The rows of a CSV table as written by :func:`write_table` (values as text)."""
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def write_figure(rows: Sequence[Dict[str, Any]], path: str, metric: str = "median_total_m") -> str:
    """A box plot of ``metric`` per (plant, controller, solver, task) group, every run a
    point; written atomically as PNG (or SVG by extension). Needs matplotlib."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    groups: Dict[str, List[float]] = {}
    for r in rows:
        if r.get(metric) is None:
            continue
        label = f"{r['task']}\n{r['plant']} / {r['controller']}" + (f"\n{r['solver']}" if r.get("solver") else "")
        groups.setdefault(label, []).append(float(r[metric]))
    fig, ax = plt.subplots(figsize=(max(4.0, 1.8 * len(groups) + 1.5), 4.0))
    labels = list(groups)
    data = [groups[k] for k in labels]
    if data:
        ax.boxplot(data)
        ax.set_xticks(range(1, len(labels) + 1))
        ax.set_xticklabels(labels, fontsize=8)
        for i, d in enumerate(data, start=1):
            ax.plot([i] * len(d), d, "o", alpha=0.6, markersize=4)
    nice = {"median_total_m": "median tip error [m]", "mean_total_m": "mean tip error [m]", "max_total_m": "max tip error [m]", "final_error_m": "final tip error [m]"}
    ax.set_ylabel(nice.get(metric, metric))
    ax.set_title(f"{len(rows)} runs")
    ax.grid(True, axis="y", alpha=0.3)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    root, ext = os.path.splitext(path)
    tmp = root + ".tmp" + (ext or ".png")
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    os.replace(tmp, path)
    return path


@dataclass
class StudyResult:
    """A finished study: the ``rows`` (dicts with :data:`COLUMNS`), and the ``table`` and
    ``figure`` paths (None when not written)."""

    rows: List[Dict[str, Any]]
    table: Optional[str]
    figure: Optional[str]


def run_study(
    runs: Sequence[Run],
    *,
    backend: str = "ray",
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    out_dir: Optional[str] = None,
    table_name: str = "study.csv",
    figure_name: Optional[str] = "study.png",
) -> StudyResult:
    """Run a study with ``backend`` ``ray`` (:func:`run_ray`) or ``serial``
    (:func:`run_serial`); with ``out_dir``, write the table (``study.csv``, or a
    ``.parquet`` name) and the figure (``study.png``; None: no figure) there."""
    if backend == "ray":
        rows = run_ray(runs, address=address, num_cpus=num_cpus)
    elif backend == "serial":
        rows = run_serial(runs)
    else:
        raise ValueError(f"unknown backend `{backend}` (known: ray, serial)")
    table = figure = None
    if out_dir is not None:
        table = write_table(rows, os.path.join(out_dir, table_name))
        if figure_name is not None:
            figure = write_figure(rows, os.path.join(out_dir, figure_name))
    return StudyResult(rows=rows, table=table, figure=figure)
