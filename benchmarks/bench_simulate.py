"""Forward simulation: CVODES's Adams method (the engine's default) against BDF, and
PAMINSA's counterweight bisection.

Run: ``.venv/bin/python benchmarks/bench_simulate.py [--paminsa] [--bisection]``. For the
runs of ``configs/five_bar_simulate.yaml`` (and, with ``--paminsa``, of
``configs/paminsa_simulate.yaml``): the wall time and the largest deviation with BDF at
1e-10 (the engine before; the baseline, measured in the same run) and with Adams at 1e-13
(the default now), and their ratio. ``--bisection`` re-runs docs/paminsa.md's bisection of
the m_7 error that joint PD still carries through the crossing within 1 mm (runs from
t = 1.6 s).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import casadi as ca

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


def with_method(method: str):
    """CVODES forced to one method (the engine tries Adams first, BDF as its fallback)."""
    import optsing.simulate.descriptor as engine

    original = ca.integrator

    def integrator(name, plugin, dae, t0, grid, options):
        if method == "bdf":
            options = {k: v for k, v in options.items()
                       if k not in ("linear_multistep_method", "nonlinear_solver_iteration")}
        return original(name, plugin, dae, t0, grid, options)

    engine.ca.integrator = integrator
    return original


def compare(config: str) -> None:
    import optsing.simulate.descriptor as engine

    print(f"{config}:")
    print(f"{'run':>36} {'BDF 1e-10':>10} {'Adams 1e-13':>12} {'ratio':>6} "
          f"{'deviation BDF':>14} {'deviation Adams':>16}")
    for mechanism, run, plan in runs_of(config):
        results = {}
        for method, tolerance in (("bdf", 1e-10), ("adams", 1e-13)):
            original = with_method(method)
            try:
                started = time.perf_counter()
                result = engine.simulate(run.plant or mechanism, plan, model=mechanism,
                                         controller=run.controller, perturbation=run.perturbation,
                                         passive=run.passive, duration=run.duration,
                                         start_time=run.start_time,
                                         integrator_tolerance=tolerance)
                results[method] = (time.perf_counter() - started, result.max_deviation)
            finally:
                engine.ca.integrator = original
        (t_b, d_b), (t_a, d_a) = results["bdf"], results["adams"]
        print(f"{run.name:>36} {t_b:9.2f}s {t_a:11.2f}s {t_b / t_a:6.1f} {d_b:14.6e} {d_a:16.6e}")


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
