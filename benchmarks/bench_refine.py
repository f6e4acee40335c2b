"""The certify-and-refine loop on the 5R's free path: local refinement against a global back-off.

Run: ``.venv/bin/python benchmarks/bench_refine.py``. The free-path minimum-time problem of
``configs/five_bar_free_path.yaml`` (N = 100, τ_max = 0.3435 N·m, from the straight line),
planned four ways in the same run:

- the first plan alone (not certified: τ_max is exceeded between nodes);
- the baseline: a global back-off (the whole torque limit tightened by each overshoot,
  what optsing did before the loop refined locally; a node budget of 0 forces it);
- interior bounds on the offending intervals (the default, the node count kept);
- nodes added where the certificate asks (at the overshoots and the switches).

Each row: the duration, its excess over the N → ∞ estimate 1.5019 s (N = 400: 1.50567 s,
N = 800: 1.50378 s, from the issue), nodes, rounds, wall time and its ratio to the baseline.
"""

from __future__ import annotations

from optsing import LinePath, PathTrajectory, api, certify, rest_to_rest_quintic
from optsing.ocp import FreePathOcp
from optsing_problems.five_bar import five_bar

from _timing import best, run_header

TAU_MAX = 0.3435
LIMIT = 1.5019  # s, N → ∞


def main():
    print(run_header())
    robot = five_bar()
    line = LinePath((0.1, 0.345), (-0.1, 0.145))
    guess = rest_to_rest_quintic(2.0)
    seconds, first = best(lambda: FreePathOcp(robot, line.start, line.goal, torque_limit=TAU_MAX,
                                              nodes=100).solve(PathTrajectory(line, guess)))
    verdict = certify(robot, first.trajectory, torque_limit=TAU_MAX).verdict.value
    print(f"{'plan':>34} {'duration':>10} {'vs 1.5019':>9} {'nodes':>5} {'rounds':>6} "
          f"{'planned τ_max':>13} {'wall':>7} {'vs base':>7}")
    print(f"{'first plan, N = 100':>34} {first.duration:10.6f} "
          f"{100 * (first.duration / LIMIT - 1):8.3f}% {100:5d} {1:6d} {TAU_MAX:13.6f} "
          f"{seconds:6.2f}s {'':>7}  {verdict}")
    cases = [("global back-off (baseline)", {"mode": "nodes", "max_added_nodes": 0}),
             ("interior bounds (default)", {"mode": "interior"}),
             ("nodes where the certificate asks", {"mode": "nodes", "max_rounds": 16})]
    base = None
    for name, policy in cases:
        seconds, report = best(lambda: api.solve_free_path(
            robot, line.start, line.goal, guess, torque_limit=TAU_MAX,
            ocp_options={"nodes": 100}, bows=(0.0,), refinement=policy))
        base = base or seconds
        r = report.result
        planned = report.summary["planned_limits"]["torque_limit"][0]
        print(f"{name:>34} {r.duration:10.6f} {100 * (r.duration / LIMIT - 1):8.3f}% "
              f"{r.grid.intervals:5d} {len(report.summary['refinement']):6d} {planned:13.6f} "
              f"{seconds:6.2f}s {seconds / base:6.2f}x  {report.certificate.verdict.value}")


if __name__ == "__main__":
    main()
