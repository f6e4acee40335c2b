"""PAMINSA: what its pantographs cost the optimal control, against the 5R in the same run.

Run: ``.venv/bin/python benchmarks/bench_paminsa.py``. Prints the minimum-time problem on
the paper's line P0 -> Pf (rotary drives 30 N·m, vertical drive 320 N), at N = 50 and 100,
with IPOPT's exact Hessian and with its limited-memory approximation, and toppra's
re-timing of the same line; every time also as a ratio to the 5R's N = 100 solve measured
first, in the same run. Sizes of the derived CasADi Functions are printed for scale.
"""

from __future__ import annotations

from optsing import LinePath, Objective, PathOcp, paper_method_law
from optsing.retime import retime
from optsing_problems.five_bar import five_bar
from optsing_problems.paminsa import paminsa

from _timing import best, run_header

LIMIT = (30.0, 30.0, 30.0, 320.0)


def main():
    print(run_header())
    five = five_bar()
    line5 = LinePath((0.1, 0.345), (-0.1, 0.145))
    guess5 = paper_method_law(five, line5, 2.0, 1.0, 1.0).law
    base, _ = best(lambda: PathOcp(five, line5, torque_limit=0.3435, nodes=100).solve(guess5))
    print(f"5R baseline, N = 100, model+build+solve: {base:.3f} s")

    robot = paminsa()
    for name in ("mass_matrix", "inverse_dynamics"):
        fn = getattr(robot.functions, name)
        print(f"paminsa {name}: {fn.n_nodes()} SX nodes (5R: {getattr(five.functions, name).n_nodes()})")
    line = LinePath((0.0, 0.0, -0.45, 0.0), (0.3, 0.0, -0.45, 0.0))
    guess = paper_method_law(robot, line, 2.4, 1.2, 0.2 / 0.3).law
    print(f"{'case':>28} {'total':>9} {'build':>8} {'IPOPT':>8} {'iter':>5} {'duration':>10} "
          f"{'vs 5R':>8}")
    for N in (50, 100):
        for hessian in ("exact", "limited-memory"):
            total, r = best(lambda: PathOcp(
                robot, line, torque_limit=LIMIT, objective=Objective(time=1.0), nodes=N,
                ipopt_options={"hessian_approximation": hessian}).solve(guess))
            print(f"{f'OCP N={N}, {hessian}':>28} {total:8.2f}s {r.build_time:7.2f}s "
                  f"{r.solve_time:7.2f}s {r.iterations:5d} {r.duration:10.6f} {total / base:7.0f}x"
                  f"  {r.status.value}")
    total, r = best(lambda: retime(robot, line, torque_limit=LIMIT, grid=400))
    print(f"{'toppra, 401 points':>28} {total:8.2f}s {'':>8} {'':>8} {'':>5} {r.duration:10.6f} "
          f"{total / base:7.0f}x")


if __name__ == "__main__":
    main()
