"""Compiled node functions against interpreted ones, and the robots against the 5R.

Run: ``.venv/bin/python benchmarks/bench_compiled.py [--cold]``. For the shipped minimum-time
configs of the 5R (N = 100, end accelerations free), PAMINSA (N = 100, exact Hessian,
from the config's paper's-method guess) and the Gough–Stewart platform (N = 60): the
whole ``PathOcp(...).solve(...)`` call ("model+build+solve": crossing search, symbolic
node functions, the NLP, IPOPT; the mechanism is built before), interpreted and with
``compile=True`` from a warm cache, best of a few; every time also against the
interpreted 5R's first plan, measured first in the same run (the baseline). The cache lives in a
scratch folder of this run: the first compiled call of each robot is the cold one
(generate + compile), reported apart with the compiler flags. ``--cold`` only prints
the cold compiles (use an empty ``$OPTSING_CACHE_DIR``).

A process makes a path's node Functions once and loads a compiled library once
(:mod:`optsing.ocp.path_nodes`, :mod:`optsing.compiled`): "first" is a plan as a new
process makes it (both forgotten before each run: what ``optsing solve`` does, the disk
cache warm for "warm, first"); "interpreted" and "warm" are later plans on the same
mechanism and path in one process (another limit, a back-off round, a sweep).
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from pathlib import Path

from _timing import best, run_header

ROOT = Path(__file__).resolve().parents[1]


def problem(config: str, **ocp):
    """Mechanism, path, guess law, limits and OCP options of a shipped solve config."""
    from optsing.api.plan import _inputs
    from optsing.config import SolveConfig, load_config

    built = load_config(ROOT / "configs" / config, SolveConfig).build()
    limits, options, _, law = _inputs(built["mechanism"], built["limits"], {},
                                      built["ocp_options"], None, built["initial_guess"])
    options.update(ocp)
    return built["mechanism"], built["path"], law, limits, options


def main() -> None:
    os.environ.setdefault("OPTSING_CACHE_DIR", tempfile.mkdtemp(prefix="optsing-bench-"))
    print(run_header(), "| cache:", os.environ["OPTSING_CACHE_DIR"])
    import optsing.compiled as compiled_module
    from optsing.compiled import FLAGS
    from optsing.ocp import BoundaryState, PathOcp, path_nodes

    free_end = BoundaryState(0.0, None)
    cases = [
        ("5R, N = 100", "five_bar_min_time.yaml", {"nodes": 100, "start": free_end, "end": free_end}, 5),
        ("PAMINSA, N = 100, exact", "paminsa_min_time.yaml",
         {"nodes": 100, "ipopt_options": {"hessian_approximation": "exact"}}, 2),
        ("Gough-Stewart, N = 60", "gough_stewart_min_time.yaml", {"nodes": 60}, 3),
    ]
    print(f"compiler flags: {' '.join(FLAGS)}")
    base = None
    header = (f"{'case':>26} {'mode':>14} {'total':>8} {'build':>7} {'IPOPT':>7} {'it':>4} "
              f"{'duration':>12} {'vs 5R':>7} {'vs interp.':>10}")
    print(header)
    for label, config, ocp, repeat in cases:
        started = time.perf_counter()
        mechanism, path, law, limits, options = problem(config, **ocp)
        model = time.perf_counter() - started
        interpreted = None
        for mode in ("interp., first", "interpreted", "cold", "warm, first", "warm"):
            if "--cold" in sys.argv and mode != "cold":
                continue
            compile_ = not mode.startswith("interp")
            first = mode.endswith("first") or mode == "cold"
            runs = 1 if mode == "cold" else repeat

            def run():
                if first:  # as a new process: no node Functions made, no library loaded
                    path_nodes.clear()
                    compiled_module._LOADED.clear()
                ocp_ = PathOcp(mechanism, path, limits, **{**options, "compile": compile_})
                return ocp_, ocp_.solve(law)

            total, (ocp_, r) = best(run, runs)
            if mode == "interp., first":  # the baselines: the 5R's for "vs 5R"
                interpreted = total
                base = base or total
            extra = ""
            if compile_:
                extra = "  " + ", ".join(f"{c.name} {c.cache} {c.seconds:.1f} s"
                                         for c in ocp_.compilation)
            ratio = f"{total / interpreted:9.2f}x" if interpreted else ""
            print(f"{label:>26} {mode:>14} {total:7.3f}s {r.build_time:6.3f}s {r.solve_time:6.3f}s "
                  f"{r.iterations:4d} {r.duration:12.9f} {total / base if base else 0:6.1f}x "
                  f"{ratio}{extra}")
        print(f"{'':>26} (mechanism built in {model:.2f} s)")


if __name__ == "__main__":
    main()
