"""A Monte Carlo study of hardware-like draws: the paper's line planned once, then executed on
SEEDS hardware-like plants (perturbed model, sensor noise, valve deadband) with the default
controller (PID + lag-compensated feedforward) and the paper's PID only, each run a Ray task.

    python examples/python/monte_carlo.py --seeds 4                  # local Ray, 8 runs
    python examples/python/monte_carlo.py --seeds 50 --address auto  # on a Ray cluster
    python examples/python/monte_carlo.py --seeds 4 --serial         # no Ray

Writes study.csv and study.png into --out (default out/monte-carlo).
"""

import argparse

from softplan import study

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--seeds", type=int, default=4, help="hardware-like draws per controller")
parser.add_argument("--task", default="paper-line", help="preset name or task file")
parser.add_argument("--controllers", default="default,paper-pid", help="comma-separated presets")
parser.add_argument("--address", default=None, help="Ray cluster address (default: a local instance)")
parser.add_argument("--num-cpus", type=int, default=None, help="local Ray workers (default: all cores)")
parser.add_argument("--serial", action="store_true", help="run in this process, without Ray")
parser.add_argument("--out", default="out/monte-carlo", help="output directory")
args = parser.parse_args()

runs = study.grid(
    task=args.task,
    plant="hardware-like",
    controller=args.controllers.split(","),
    seed=range(1, args.seeds + 1),
)
result = study.run_study(
    runs,
    backend="serial" if args.serial else "ray",
    address=args.address,
    num_cpus=args.num_cpus,
    out_dir=args.out,
)
by: dict = {}
for row in result.rows:
    by.setdefault(row["controller"], []).append(row["median_total_m"])
for controller, medians in by.items():
    medians = sorted(medians)
    print(f"{controller:10s} {len(medians)} draws: median tip error {medians[len(medians) // 2]:.4f} m (min {medians[0]:.4f}, max {medians[-1]:.4f})")
print("table:", result.table)
print("figure:", result.figure)
