"""Optimal control along the paper's line: build and solve time against N; laws compared.

Run: ``.venv/bin/python benchmarks/bench_ocp.py``. Prints, for N = 50 ... 800, the build
and solve times of the minimum-time problem (each the best of 3) with the fitted growth
exponent of build + solve in N, the durations with their Richardson-extrapolated limit,
and the paper's-method polynomial against the minimum-time and minimum-effort plans
(duration, peak and RMS torque on the certification grid). Times are relative to the
N = 100 solve measured in the same run.
"""

from __future__ import annotations

import numpy as np

from optsing import LinePath, Objective, PathOcp, PathTrajectory, certify, paper_method_law
from optsing_problems.five_bar import five_bar

from _timing import best, run_header

TAU_MAX = 0.3435
NODES = (50, 100, 200, 400, 800)


def timed_solve(robot, path, guess, N, repeat=3, **options):
    """Best of ``repeat`` whole ``PathOcp(...).solve(...)`` calls: ``(seconds, result)``."""
    return best(lambda: PathOcp(robot, path, torque_limit=TAU_MAX, nodes=N, **options).solve(guess), repeat)


def main():
    print(run_header())
    robot = five_bar()
    path = LinePath((0.1, 0.345), (-0.1, 0.145))
    guess = paper_method_law(robot, path, 2.0, 1.0, 1.0).law

    rows = {N: timed_solve(robot, path, guess, N) for N in NODES}
    base = rows[100][0]
    print(f"{'N':>5} {'model+build+solve':>18} {'NLP build':>10} {'IPOPT':>8} {'iter':>5} "
          f"{'duration':>10} {'vs N=100':>9}")
    for N, (total, r) in rows.items():
        print(f"{N:5d} {total:17.3f}s {r.build_time:9.3f}s {r.solve_time:7.3f}s {r.iterations:5d} "
              f"{r.duration:10.6f} {total / base:8.2f}x")
    n = np.array(NODES, float)
    totals = np.array([rows[N][0] for N in NODES])
    exponent = np.polyfit(np.log(n[1:]), np.log(totals[1:]), 1)[0]
    print(f"growth exponent of model+build+solve in N (N >= 100): {exponent:.2f}")
    T = np.array([rows[N][1].duration for N in NODES])
    order = np.log2((T[-3] - T[-2]) / (T[-2] - T[-1]))
    limit = T[-1] - (T[-2] - T[-1]) / (2**order - 1)
    print(f"durations: observed order {order:.2f}, extrapolated limit {limit:.6f} s")

    lam = timed_solve(robot, path, guess, 100, condition_form="lambda")
    print(f"lambda form at N=100: {lam[0]:.3f} s, duration {lam[1].duration:.9f} "
          f"(point form {rows[100][1].duration:.9f}, rel. diff "
          f"{abs(lam[1].duration / rows[100][1].duration - 1):.1e})")

    effort = timed_solve(robot, path, guess, 100, objective=Objective(effort=1.0), final_time=2.0)
    plans = {
        "paper's method (2 s)": PathTrajectory(path, guess),
        "minimum time": rows[100][1].trajectory,
        "minimum effort (2 s)": effort[1].trajectory,
    }
    print(f"{'law':>22} {'verdict':>9} {'duration':>9} {'peak |tau|':>20} {'RMS tau':>20}")
    for name, traj in plans.items():
        cert = certify(robot, traj, torque_limit=TAU_MAX)
        rms = np.sqrt([np.trapezoid(cert.motion.tau[:, i] ** 2, cert.motion.t) / cert.duration
                       for i in range(2)])
        peaks = ", ".join(f"{p:.4f}" for p in cert.peak_torque)
        print(f"{name:>22} {cert.verdict.value:>9} {cert.duration:9.4f} [{peaks:>18}] "
              f"[{', '.join(f'{v:.4f}' for v in rms):>18}]")


if __name__ == "__main__":
    main()
