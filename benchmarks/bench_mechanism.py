"""Mechanism core timings: derivation (build) and inverse dynamics along a path.

Run: ``.venv/bin/python benchmarks/bench_mechanism.py``. Prints each timing and its
ratio against the baseline measured in the same run (per-sample Python loop for the
evaluation; the rigid-body build for the builds).
"""

from __future__ import annotations

import platform
import time

import numpy as np

from optsing import LinePath, PathTrajectory, rest_to_rest_quintic
from optsing_problems.five_bar import five_bar


def best_of(fn, repeat=5):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def time_build():
    rigid = best_of(lambda: five_bar("rigid_bodies"))
    points = best_of(lambda: five_bar("point_masses"))
    newton = best_of(lambda: five_bar("rigid_bodies", newton_ik=True))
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
        loop = best_of(lambda: [robot.torque(x[k], xd[k], xdd[k], q[k]) for k in range(n)], 3)
        batch = best_of(lambda: robot.torque(x, xd, xdd, q), 5)
        along = best_of(lambda: robot.inverse_dynamics_along(traj, t), 3)
        print(
            f"N={n:6d}  torque loop {loop * 1e3:9.2f} ms (baseline)  "
            f"batched {batch * 1e3:8.2f} ms ({loop / batch:6.1f}x faster)  "
            f"IK+ID along path {along * 1e3:8.2f} ms"
        )


if __name__ == "__main__":
    print(f"{platform.machine()}, {platform.python_version()}, {time.strftime('%Y-%m-%d')}")
    time_build()
    time_inverse_dynamics()
