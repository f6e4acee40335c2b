"""What the 5R's whole command and its warm plan take at least, against what they take.

Run: ``.venv/bin/python benchmarks/bench_floors.py``. Issue 15 asks ``optsing solve
configs/five_bar_min_time.yaml`` to take at most 1.2 s of wall time and the 5R's
``PathOcp(...).solve(...)`` (N = 100, end accelerations free) at most 0.05 s warm. This
prints what neither can go below with the libraries the project uses:

- the command, each in a fresh interpreter, wall, best of 5: a bare interpreter (the
  baseline); importing optsing's command line; importing ``scipy.optimize`` beside it
  (Brent's method for the crossings, the bounded search for the certificate's peaks);
  importing matplotlib's ``Figure`` and its Agg canvas beside that; drawing and writing
  the command's four figures of the finished plan, the first time in a process
  (matplotlib imported before, not counted); the whole command;
- the warm plan, in this process, best of 7: IPOPT alone on the plan's NLP (set up
  before, the node torque compiled from the cache); CasADi's ``nlpsol`` set-up on the
  same NLP alone (its node Functions' derivatives already made); the whole call.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _timing import best, run_header

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "five_bar_min_time.yaml"

#: In a fresh interpreter: the plan without files, then the figures' writers timed.
FIGURES = f"""
import sys, tempfile, time
from pathlib import Path
from optsing.config import SolveConfig, load_config
config = load_config({str(CONFIG)!r}, SolveConfig)
report = config.job()(**config.build())
import matplotlib.figure, matplotlib.backends.backend_agg
figures = {{name: write for name, write in report.files().items() if name.endswith(".png")}}
folder = Path(tempfile.mkdtemp())
start = time.perf_counter()
for name, write in figures.items():
    write(folder / name)
print(len(figures), time.perf_counter() - start)
"""


def wall(argv: list[str], repeat: int = 5) -> float:
    """Best wall time of a fresh process running ``argv``, s."""
    return best(lambda: subprocess.run(argv, check=True, capture_output=True), repeat)[0]


def command_floor() -> None:
    python = [sys.executable, "-c"]
    bare = wall(python + ["pass"])
    cli = wall(python + ["import optsing.cli"])
    optimize = wall(python + ["import optsing.cli, scipy.optimize"])
    plots = wall(python + ["import optsing.cli, scipy.optimize, matplotlib.figure, "
                           "matplotlib.backends.backend_agg"])
    drawn = []
    for _ in range(3):
        out = subprocess.run(python + [FIGURES], check=True, capture_output=True, text=True)
        count, seconds = out.stdout.split()
        drawn.append(float(seconds))
    figures = min(drawn)
    with tempfile.TemporaryDirectory() as scratch:
        whole = wall([sys.executable, "-m", "optsing.cli", "-q", "solve", str(CONFIG),
                      "--out", os.path.join(scratch, "out")])
    floor = plots + figures
    print(f"optsing solve {CONFIG.name}, wall, best of 5 fresh processes:")
    rows = [("bare interpreter (baseline)", bare),
            ("import optsing.cli", cli - bare),
            ("  + scipy.optimize", optimize - cli),
            ("  + matplotlib Figure, Agg", plots - optimize),
            (f"draw and write the {count} figures (best of 3)", figures),
            ("floor before any planning: the sum", floor),
            ("the whole command", whole)]
    for label, seconds in rows:
        print(f"  {label:<44} {seconds:7.3f} s  {seconds / bare:6.1f}x bare")
    print(f"  asked: 1.2 s; the floor is {floor / 1.2:.2f}x that, the command {whole / 1.2:.2f}x")


def plan_floor() -> None:
    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_compiled import problem

    from optsing.ocp import BoundaryState, PathOcp

    free = BoundaryState(0.0, None)
    mechanism, path, law, limits, options = problem(CONFIG.name, nodes=100, start=free, end=free)

    def whole():
        ocp = PathOcp(mechanism, path, limits, **{**options, "compile": True})
        return ocp, ocp.solve(law)

    best(whole, 2)  # compiles into this run's cache the first time
    total, (ocp, result) = best(whole, 7)
    nlp = next(iter(ocp._built.values()))  # the plan's transcription, as it solves

    def setup():  # its IPOPT made anew (the node Functions' derivatives already made)
        nlp._solvers.clear()
        return nlp._solver(False)

    setup_time = best(setup, 7)[0]
    w0 = ocp._guess_vector(nlp, law, [0.0, *ocp._crossing_times(law), law.duration])
    outcomes = [nlp.solve(w0) for _ in range(7)]  # solve_time: the IPOPT call alone
    ipopt, iterations = min(o.solve_time for o in outcomes), outcomes[0].iterations
    print(f"PathOcp(...).solve(...), 5R, N = 100, end accelerations free, compiled, warm, "
          f"best of 7 ({result.iterations} iterations, {result.duration:.9f} s):")
    rows = [("IPOPT alone on the NLP (baseline)", ipopt),
            ("nlpsol set-up on the same NLP alone", setup_time),
            ("floor: the two", ipopt + setup_time),
            ("the whole call", total)]
    for label, seconds in rows:
        print(f"  {label:<44} {seconds * 1e3:7.1f} ms  {seconds / ipopt:5.2f}x IPOPT")
    print(f"  IPOPT alone: {iterations} iterations; asked: 50 ms, the whole call "
          f"{total / 0.05:.2f}x that")


def main() -> None:
    os.environ.setdefault("OPTSING_CACHE_DIR", tempfile.mkdtemp(prefix="optsing-bench-"))
    print(run_header(), "| cache:", os.environ["OPTSING_CACHE_DIR"])
    started = time.perf_counter()
    plan_floor()
    command_floor()
    print(f"({time.perf_counter() - started:.0f} s)")


if __name__ == "__main__":
    main()
