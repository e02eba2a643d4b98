#!/usr/bin/env python3
"""Solve the second-order problem `softplan retime --export-constraints` wrote with `toppra`
(PyPI, Pham & Pham's TOPP-RA), and write toppra's time law along the same path as a plain JSON
trajectory that `softplan check` reads.

    toppra_compare.py CONSTRAINTS.json OUT_TRAJECTORY.json

The exported problem, per grid point `i` and chamber `c` (docs/planner.md, "Time-optimal
retiming"): `p_lower[c] <= a[i][c] u + b_linearized[i][c] x + c_linearized[i][c] <= p_upper[c]`
with `x = sd^2`, `u = sdd`, and `0 <= x <= x_cap[i]`; rest at both ends. It is given to toppra
as one canonical linear constraint (`toppra.constraint.LinearConstraint`: `F (a u + b x + c) <=
g` with `F = [I; -I]`, `g = [p_upper; -p_lower]`), discretized with toppra's interpolation
scheme, on the exported grid, solved by toppra's default `seidel` solver wrapper.

Prints JSON: toppra's duration, ours (from the export), their ratio, and the largest
difference of the path velocities. The trajectory written has `t`, `q`, `qd`, `qdd` at the grid
points of toppra's law (`qd = q' sd`, `qdd = q' sdd + q'' sd^2`).

Exit 3 with a note on stderr when numpy or toppra is missing (the Rust test decides what that
means). Any other failure is a non-zero exit with Python's traceback.
"""

import json
import sys


def need(modules):
    try:
        return [__import__(m) for m in modules]
    except ImportError as e:
        print(f"missing Python package: {e.name}", file=sys.stderr)
        sys.exit(3)


def main():
    np, ta = need(["numpy", "toppra"])
    from toppra.constraint import (
        DiscretizationType,
        LinearConstraint,
        canlinear_colloc_to_interpolate,
    )

    src, out_path = sys.argv[1], sys.argv[2]
    with open(src) as f:
        p = json.load(f)
    s = np.array(p["s"])
    a = np.array(p["a"])
    b = np.array(p["b_linearized"])
    c = np.array(p["c_linearized"])
    lo, hi = np.array(p["p_lower"]), np.array(p["p_upper"])
    m = a.shape[1]
    F = np.vstack([np.eye(m), -np.eye(m)])
    g = np.concatenate([hi, -lo])
    caps = [x if x is not None else np.inf for x in p["x_cap"]]
    xbound = None
    if np.isfinite(caps).any():
        xbound = np.column_stack([np.zeros(len(s)), np.array(caps)])

    class Exported(LinearConstraint):
        """The exported pressure rows, identical F and g at every point."""

        def __init__(self):
            super().__init__()
            self.set_discretization_type(DiscretizationType.Interpolation)
            self.identical = True

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            assert np.allclose(gridpoints, s)
            return canlinear_colloc_to_interpolate(
                a, b, c, F, g, xbound, None, gridpoints, identical=True
            )

    q = np.array(p["q"])
    path = ta.SplineInterpolator(s, q)
    instance = ta.algorithm.TOPPRA([Exported()], path, gridpoints=s, solver_wrapper="seidel")
    instance.compute_parameterization(0.0, 0.0)
    data = instance.problem_data
    if data.sd_vec is None:
        raise SystemExit(f"toppra found no parameterization: {data.return_code}")
    sd = np.maximum(np.array(data.sd_vec), 0.0)
    sdd = np.array(data.sdd_vec)
    dt = 2.0 * np.diff(s) / (sd[:-1] + sd[1:])
    t = np.concatenate([[0.0], np.cumsum(dt)])
    dq, ddq = np.array(p["dq"]), np.array(p["ddq"])
    # sdd is per interval; the last point takes the last interval's.
    sdd_pts = np.concatenate([sdd, sdd[-1:]])
    qd = dq * sd[:, None]
    qdd = dq * sdd_pts[:, None] + ddq * (sd**2)[:, None]
    traj = {
        "robot": p["robot"],
        "t": t.tolist(),
        "q": q.tolist(),
        "qd": qd.tolist(),
        "qdd": qdd.tolist(),
    }
    with open(out_path, "w") as f:
        json.dump(traj, f)
    ours = float(p["duration_s"])
    print(
        json.dumps(
            {
                "toppra_duration_s": float(t[-1]),
                "softplan_duration_s": ours,
                "ratio": float(t[-1]) / ours,
                "max_sd_difference": float(np.max(np.abs(sd - np.array(p["sd"])))),
                "max_sd": float(np.max(sd)),
                "points": int(len(s)),
            }
        )
    )


if __name__ == "__main__":
    main()
