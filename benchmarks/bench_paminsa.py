"""PAMINSA: what its pantographs cost the optimal control, and the gap to toppra.

Run: ``.venv/bin/python benchmarks/bench_paminsa.py``. Prints the sizes of the derived
CasADi Functions (against the 5R's; a Function's nodes with those of the Functions it
calls, each once), then the minimum-time problem on the paper's line
P0 -> Pf (rotary drives 30 N·m, vertical drive 320 N) from the config's paper's-method
guess, exact Hessian, node torque compiled (``compile=True``; the first call compiles
into a scratch cache of this run, the later ones load it): rest to rest at N = 100, and
with the end accelerations free at N = 100, 200 and 400 against toppra's re-timing of
the same line at the same limits (toppra's ``s̈`` may jump at the ends, the
jerk-controlled plan's cannot: the gap), each against the 5R's N = 100 solve measured
first in the same run.
"""

from __future__ import annotations

import os
import tempfile
import time

from _timing import best, run_header

LIMIT = (30.0, 30.0, 30.0, 320.0)


def nodes(function) -> int:
    """SX nodes of a Function and of the Functions it calls, each counted once (the
    pantograph, a sub-assembly, is one Function called three times)."""
    return function.n_nodes() + sum(f.n_nodes() for f in function.find_functions())


def main():
    os.environ.setdefault("OPTSING_CACHE_DIR", tempfile.mkdtemp(prefix="optsing-bench-"))
    from optsing import BoundaryState, LinePath, Objective, PathOcp, paper_method_law
    from optsing.retime import retime
    from optsing_problems.five_bar import five_bar
    from optsing_problems.paminsa import paminsa

    print(run_header())
    five = five_bar()
    line5 = LinePath((0.1, 0.345), (-0.1, 0.145))
    guess5 = paper_method_law(five, line5, 2.0, 1.0, 1.0).law
    base, _ = best(lambda: PathOcp(five, line5, torque_limit=0.3435, nodes=100).solve(guess5), 3)
    print(f"5R baseline, N = 100, model+build+solve (interpreted): {base:.3f} s")

    started = time.perf_counter()
    robot = paminsa()
    print(f"paminsa built (derived) in {time.perf_counter() - started:.2f} s")
    F, G = robot.functions, five.functions
    for name in ("mass_matrix", "wrench", "inertial_wrench", "lagrangian"):
        called = getattr(F, name).find_functions()
        print(f"paminsa {name}: {nodes(getattr(F, name))} SX nodes (5R: {nodes(getattr(G, name))})"
              + (f", of which {', '.join(f'{f.name()} {f.n_nodes()}' for f in called)} "
                 "called from it" if called else ""))
    line = LinePath((0.0, 0.0, -0.45, 0.0), (0.3, 0.0, -0.45, 0.0))
    guess = paper_method_law(robot, line, 2.4, 1.2, 0.2 / 0.3).law
    options = dict(torque_limit=LIMIT, objective=Objective(time=1.0), compile=True)
    first = PathOcp(robot, line, nodes=100, **options)
    print("compile:", ", ".join(f"{c.name} {c.cache} {c.seconds:.1f} s" for c in first.compilation))
    total, toppra = best(lambda: retime(robot, line, torque_limit=LIMIT, grid=400), 3)
    print(f"toppra, 401 points: {total:.3f} s, {toppra.duration:.6f} s")
    print(f"{'case':>30} {'total':>8} {'build':>7} {'IPOPT':>7} {'it':>4} {'duration':>11} "
          f"{'vs toppra':>10} {'vs 5R':>6}")
    free = BoundaryState(0.0, None)
    cases = [("rest to rest, N = 100", 100, {})] + [
        (f"end accelerations free, N = {N}", N, {"start": free, "end": free}) for N in (100, 200, 400)]
    for label, N, ends in cases:
        total, r = best(lambda: PathOcp(robot, line, nodes=N, **options, **ends).solve(guess), 2)
        print(f"{label:>30} {total:7.2f}s {r.build_time:6.2f}s {r.solve_time:6.2f}s "
              f"{r.iterations:4d} {r.duration:11.7f} {(r.duration / toppra.duration - 1) * 100:+9.3f}% "
              f"{total / base:5.1f}x  {r.status.value}")


if __name__ == "__main__":
    main()
