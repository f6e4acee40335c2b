"""Mechanism core timings: derivation (build) and inverse dynamics along a path.

Run: ``.venv/bin/python benchmarks/bench_mechanism.py``. Prints each timing and its
ratio against the baseline measured in the same run (per-sample Python loop for the
evaluation; the rigid-body build for the builds).
"""

from __future__ import annotations

import numpy as np

from optsing import LinePath, PathTrajectory, rest_to_rest_quintic
from optsing_problems.five_bar import five_bar

from _timing import best, run_header


def time_build():
    rigid = best(lambda: five_bar("rigid_bodies"), 5)[0]
    points = best(lambda: five_bar("point_masses"), 5)[0]
    newton = best(lambda: five_bar("rigid_bodies", newton_ik=True), 5)[0]
    print(f"build five_bar rigid_bodies   {rigid * 1e3:8.2f} ms   1.00x (baseline)")
    print(f"build five_bar point_masses   {points * 1e3:8.2f} ms   {points / rigid:.2f}x")
    print(f"build five_bar + newton IK    {newton * 1e3:8.2f} ms   {newton / rigid:.2f}x")


def time_inverse_dynamics(samples=(100, 1000, 10000)):
    robot = five_bar()
    traj = PathTrajectory(LinePath((0.1, 0.345), (-0.1, 0.145)), rest_to_rest_quintic(2.0))
    for n in samples:
        t = np.linspace(0.0, 2.0, n)
        x, xd, xdd = (traj(t, k) for k in range(3))
        q = robot.joint_path(x)
        loop = best(lambda: [robot.torque(x[k], xd[k], xdd[k], q[k]) for k in range(n)], 3)[0]
        batch = best(lambda: robot.torque(x, xd, xdd, q), 5)[0]
        along = best(lambda: robot.inverse_dynamics_along(traj, t), 3)[0]
        print(
            f"N={n:6d}  torque loop {loop * 1e3:9.2f} ms (baseline)  "
            f"batched {batch * 1e3:8.2f} ms ({loop / batch:6.1f}x faster)  "
            f"IK+ID along path {along * 1e3:8.2f} ms"
        )


if __name__ == "__main__":
    print(run_header())
    time_build()
    time_inverse_dynamics()
