"""Robots read from MJCF against the declared ones: what planning without a closed form costs.

Run: ``.venv/bin/python benchmarks/bench_mjcf.py``. In one run, per robot with an MJCF file
in ``examples/mjcf/`` (5R, 3-RRR, 3-RPR, Gough–Stewart), minimum time along its config's
line, the same settings for every form:

1. the declared robot's closed-form inverse kinematics (the baseline),
2. for the 5R, the declared robot with Newton's method instead (``five_bar(newton_ik=True)``),
3. the robot read from its MJCF file (descriptor form, Newton's method on its loops);

each planned and certified (``optsing.api.solve``, best of 2): its wall time, IPOPT's
iterations and solve time, the minimum time and its relative gap to the baseline's. Then
the 5R's free path (one solve, 40 nodes, from the straight line), both forms; and the whole
command ``optsing solve`` of ``configs/five_bar_min_time.yaml`` and of
``configs/five_bar_mjcf.yaml`` (wall, best of 2, warm).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from _timing import best, run_header

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))


def main() -> None:
    import test_descriptor as cases
    from optsing import PathTrajectory, rest_to_rest_quintic
    from optsing.ocp import FreePathOcp
    from optsing_problems.five_bar import five_bar

    print(run_header())
    print(f"{'robot':>14} {'form':>20} {'wall':>7} {'ratio':>6} {'iter':>5} {'solve':>7} "
          f"{'minimum time':>18} {'gap':>9}")
    for name in cases.ROBOTS:
        forms = [("closed form", cases.ROBOTS[name]["declared"]())]
        if name == "five_bar":
            forms.append(("Newton, declared", five_bar(newton_ik=True)))
        forms.append(("MJCF (descriptor)", cases._read(name)))
        base = None
        for label, mechanism in forms:
            wall, summary = best(lambda: cases._minimum_time(mechanism, name), 2)
            base = base or (wall, summary["duration"])
            print(f"{name:>14} {label:>20} {wall:6.2f}s {wall / base[0]:5.1f}x "
                  f"{summary['iterations']:5d} {summary['solve_time']:6.2f}s "
                  f"{summary['duration']:18.13f} {summary['duration'] / base[1] - 1:9.1e}")

    line = cases.LinePath(*cases.ROBOTS["five_bar"]["path"])
    guess = PathTrajectory(line, rest_to_rest_quintic(2.0))
    base = None
    for label, mechanism in (("closed form", five_bar()), ("MJCF (descriptor)", cases._read("five_bar"))):
        def free_path(mechanism=mechanism):
            return FreePathOcp(mechanism, line.start, line.goal, torque_limit=0.3435, nodes=40).solve(guess)
        wall, result = best(free_path, 2)
        base = base or (wall, result.duration)
        print(f"{'5R free path':>14} {label:>20} {wall:6.2f}s {wall / base[0]:5.1f}x "
              f"{result.iterations:5d} {'':>7} {result.duration:18.13f} "
              f"{result.duration / base[1] - 1:9.1e}")

    base = None
    for config in ("five_bar_min_time", "five_bar_mjcf"):
        with tempfile.TemporaryDirectory() as out:
            def command(config=config, out=out):
                subprocess.run([sys.executable, "-m", "optsing", "solve", str(ROOT / "configs" / f"{config}.yaml"),
                                "--out", str(Path(out) / "result"), "--quiet"], check=True,
                               capture_output=True)
            wall, _ = best(command, 2)
        base = base or wall
        print(f"{'command':>14} {config:>20} {wall:6.2f}s {wall / base:5.1f}x")


if __name__ == "__main__":
    main()
