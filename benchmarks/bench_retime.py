"""Re-timing along the paper's line: time against the grid, duration against the OCP.

Run: ``.venv/bin/python benchmarks/bench_retime.py``. For 100 ... 2000 grid points:
the whole re-timing the first time on a path model (coefficients computed: path model,
interpreted, or through C compiled into a scratch cache of this run, "compiled";
adjugate, crossing, condition) and again (other limits on the same model and grid reuse
them), each the best of 7, with a path model built once (as a user re-timing many times
would); the re-timed duration against the optimal control's minimum time on the same
path with the end accelerations free (N = 400). Baselines in the same run: toppra alone
on the same constraints given as precomputed arrays ("arrays"), and toppra with its stock
joint-acceleration constraint on the same grid ("stock").
"""

from __future__ import annotations

import os
import tempfile

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint

from optsing import BoundaryState, LinePath, PathOcp, certify, paper_method_law
from optsing.retime import _COMPUTED, _torque_constraint, retime
from optsing.retime.engine import ToppraPath, parametrize
from optsing.singularity import PathModel
from optsing_problems.five_bar import five_bar

from _timing import best, run_header

TAU_MAX = 0.3435


def main():
    print(run_header())
    robot = five_bar()
    path = LinePath((0.1, 0.345), (-0.1, 0.145))
    build, model = best(lambda: PathModel(robot, path), 3)
    print(f"path model built once: {build * 1e3:.1f} ms")
    os.environ.setdefault("OPTSING_CACHE_DIR", tempfile.mkdtemp(prefix="optsing-bench-"))
    fast = PathModel(robot, path, compile=True)  # its coefficients compiled (cold here)
    print("compiled coefficients:", ", ".join(f"{c.name} {c.cache} {c.seconds:.1f} s"
                                              for c in fast.compilation))
    guess = paper_method_law(robot, path, 2.0, 1.0, 1.0).law
    free = BoundaryState(0.0, None)
    ocp = PathOcp(robot, path, torque_limit=TAU_MAX, nodes=400, start=free, end=free).solve(guess)
    print(f"OCP minimum time, end accelerations free, N = 400: {ocp.duration:.6f} s")
    print(f"{'grid':>5} {'first':>8} {'compiled':>8} {'again':>8} {'toppra':>8} {'arrays':>8} "
          f"{'stock':>8} {'first/arr':>9} {'comp./arr':>9} {'again/arr':>9} {'duration':>10} "
          f"{'vs OCP':>8} {'verdict':>9}")
    for K in (100, 200, 400, 1000, 2000):
        def first():  # the first re-timing on the model: its coefficients computed
            _COMPUTED.pop(model, None)
            return retime(robot, path, torque_limit=TAU_MAX, grid=K, model=model)

        cold, result = best(first, 7)

        def first_compiled():
            _COMPUTED.pop(fast, None)
            return retime(robot, path, torque_limit=TAU_MAX, grid=K, model=fast)

        compiled_cold, _ = best(first_compiled, 7)
        again, _ = best(lambda: retime(robot, path, torque_limit=TAU_MAX, grid=K, model=model), 7)
        grid = result.grid
        # toppra alone on the same constraints, given as precomputed arrays.
        constraints = [_torque_constraint(result.coefficients, np.full(2, TAU_MAX))]
        arrays, _ = best(lambda: parametrize(constraints, path, grid), 7)
        accel = toppra.constraint.JointAccelerationConstraint(np.array([[-1.0, 1.0]] * 2))

        def stock():
            algorithm = toppra.algorithm.TOPPRA([accel], ToppraPath(path), gridpoints=grid,
                                                solver_wrapper="seidel")
            return algorithm.compute_parameterization(0.0, 0.0)

        baseline, _ = best(stock, 7)
        cert = certify(robot, result.trajectory, torque_limit=TAU_MAX)
        print(f"{K:5d} {cold * 1e3:7.2f}ms {compiled_cold * 1e3:7.2f}ms {again * 1e3:7.2f}ms "
              f"{result.solve_time * 1e3:7.2f}ms {arrays * 1e3:7.2f}ms {baseline * 1e3:7.2f}ms "
              f"{cold / arrays:9.2f} {compiled_cold / arrays:9.2f} {again / arrays:9.2f} "
              f"{result.duration:10.6f} "
              f"{(result.duration / ocp.duration - 1) * 100:+7.3f}% {cert.verdict.value:>9}")


if __name__ == "__main__":
    main()
