"""Forward simulation: the compiled right-hand side against the interpreted one, and
PAMINSA's counterweight bisection.

Run: ``.venv/bin/python benchmarks/bench_simulate.py [--paminsa] [--bisection]``. For the
runs of ``configs/five_bar_simulate.yaml`` (and, with ``--paminsa``, of
``configs/paminsa_simulate.yaml``): the wall time and the largest deviation of each run
with the right-hand side interpreted (the engine before; the baseline, measured in the
same run) and compiled (the default now, warm cache), and their ratio. ``--bisection`` re-runs docs/paminsa.md's bisection of
the m_7 error that joint PD still carries through the crossing within 1 mm (runs from
t = 1.6 s).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from _timing import run_header

ROOT = Path(__file__).resolve().parents[1]


def runs_of(config: str):
    from optsing.api.common import PaperMethodRequest
    from optsing.config import SimulateConfig, load_config

    built = load_config(ROOT / "configs" / config, SimulateConfig).build()
    mechanism = built["mechanism"]
    for run in built["runs"]:
        plan = run.plan.resolve(mechanism)[0] if isinstance(run.plan, PaperMethodRequest) else run.plan
        yield mechanism, run, plan


def compare(config: str) -> None:
    """Each run interpreted (the baseline: the engine before its right-hand side was
    compiled) and compiled (warm: the cache filled first, its time printed)."""
    from optsing.simulate import simulate

    print(f"{config}:")
    runs = list(runs_of(config))
    mechanism, run, plan = runs[0]
    started = time.perf_counter()
    simulate(mechanism, plan, model=mechanism, duration=0.01)  # fills the cache
    print(f"  first call (compiles the right-hand side if the cache is cold): "
          f"{time.perf_counter() - started:.1f} s")
    print(f"{'run':>36} {'interpreted':>12} {'compiled':>9} {'ratio':>6} "
          f"{'deviation interp.':>18} {'deviation comp.':>16}")
    for mechanism, run, plan in runs:
        results = {}
        for compile in (False, True):
            started = time.perf_counter()
            result = simulate(run.plant or mechanism, plan, model=mechanism,
                              controller=run.controller, perturbation=run.perturbation,
                              passive=run.passive, duration=run.duration,
                              start_time=run.start_time, compile=compile)
            results[compile] = (time.perf_counter() - started, result.max_deviation)
        (t_i, d_i), (t_c, d_c) = results[False], results[True]
        print(f"{run.name:>36} {t_i:11.2f}s {t_c:8.2f}s {t_i / t_c:6.1f} {d_i:18.6e} {d_c:16.6e}")


def bisection() -> None:
    from optsing.simulate import simulate
    from optsing_problems.paminsa import PaminsaParameters, paminsa

    mechanism, run, plan = list(runs_of("paminsa_simulate.yaml"))[3]

    def passes(error: float) -> bool:
        plant = paminsa(m_7=PaminsaParameters().m_7 * (1.0 + error / 100.0))
        started = time.perf_counter()
        result = simulate(plant, plan, model=mechanism, controller=run.controller,
                          start_time=1.6, tolerance=1e-3)
        print(f"  m_7 {error:+.4f} %: {result.max_deviation * 1e3:.3f} mm "
              f"({time.perf_counter() - started:.1f} s)")
        return bool(result.success)

    started, low, high = time.perf_counter(), 0.25, 2.5
    assert passes(low) and not passes(high)
    while high - low > 0.02:
        middle = 0.5 * (low + high)
        low, high = (middle, high) if passes(middle) else (low, middle)
    print(f"m_7 error carried within 1 mm: between {low:.3f} % and {high:.3f} % "
          f"({time.perf_counter() - started:.0f} s)")


def main() -> None:
    print(run_header())
    compare("five_bar_simulate.yaml")
    if "--paminsa" in sys.argv:
        compare("paminsa_simulate.yaml")
    if "--bisection" in sys.argv:
        bisection()


if __name__ == "__main__":
    main()
