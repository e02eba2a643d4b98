"""The paper's line in Python, notebook style: plan it, check it, simulate it on the nominal and
a hardware-like plant, and plot the tip paths and the tip error.

    python examples/python/line.py [--out out/python-line]

Writes line_xy.png and line_error.png into the output directory and prints the error tables.
"""

# %% Setup
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import softplan

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--out", default="out/python-line", help="output directory")
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)

# %% The robot and the task
arm = softplan.Robot.default()
task = softplan.Task.preset("paper-line")
print(arm, "coordinates:", ", ".join(arm.coordinate_names))
print("goal:", task.data["task"]["goal"])

# %% Plan, with a progress observer
def progress(record):
    if record["step"] % 10 == 0:
        print(f"  step {record['step']:3d}  t = {record['t_s']:4.1f} s  distance {record['distance_m']:.3f} m")

plan = softplan.plan(arm, task, observer=progress)
traj = plan.trajectory
print(plan, "| final distance", round(plan.summary["final_distance_m"], 4), "m")

# %% Check the plan at its knots and at 200 Hz
for label, t in (("knots", traj), ("200 Hz", traj.resample(arm, 200.0))):
    report = t.check(arm)
    print(f"checker, {label}: {'feasible' if report.feasible else 'INFEASIBLE'} over {report.samples} samples")

# %% Simulate it on the nominal and a hardware-like plant
runs = {
    "nominal": softplan.simulate(arm, plan, plant="nominal"),
    "hardware-like": softplan.simulate(arm, plan, plant="hardware-like", seed=1),
}
for label, r in runs.items():
    t = r.table
    print(f"{label:14s} tip error mean {t['mean']['total']:.4f} m, median {t['median']['total']:.4f} m, max {t['max']['total']:.4f} m")

# %% Plot: the tip in the xy plane
fig, ax = plt.subplots(figsize=(5, 5))
ax.plot(traj.tip[:, 0], traj.tip[:, 1], "k--", label="planned")
for label, r in runs.items():
    ax.plot(r.tip[:, 0], r.tip[:, 1], label=f"tracked, {label}")
ax.set_xlabel("x [m]")
ax.set_ylabel("y [m]")
ax.set_aspect("equal")
ax.legend()
fig.savefig(os.path.join(args.out, "line_xy.png"), dpi=100)

# %% Plot: the tip error against time
fig, ax = plt.subplots(figsize=(6, 3))
for label, r in runs.items():
    ax.plot(r.t, np.linalg.norm(r.tip - r.reference_tip, axis=1), label=label)
ax.set_xlabel("t [s]")
ax.set_ylabel("tip error [m]")
ax.legend()
fig.tight_layout()
fig.savefig(os.path.join(args.out, "line_error.png"), dpi=100)
print("figures:", os.path.join(args.out, "line_xy.png"), os.path.join(args.out, "line_error.png"))
