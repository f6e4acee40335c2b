"""MuJoCo against the built-in engine on the same runs: wall time and deviation.

Run: ``.venv/bin/python benchmarks/bench_mujoco.py``. For each run of
``configs/{five_bar,three_rrr,gough_stewart}_mujoco.yaml`` (plans resolved once, before
the clock): the built-in descriptor engine (the baseline, compiled right-hand side, warm
cache) and MuJoCo, in one run; their wall times, ratio and maximum deviations.
"""

from __future__ import annotations

import time
from pathlib import Path

from _timing import run_header

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ("five_bar_mujoco.yaml", "three_rrr_mujoco.yaml", "gough_stewart_mujoco.yaml")


def main() -> None:
    from optsing.api import PaperMethodRequest, PlanRequest
    from optsing.config import SimulateConfig, load_config
    from optsing.simulate import ENGINES, SimulationCase

    print(run_header())
    engines = {name: ENGINES[name]() for name in ("descriptor", "mujoco")}
    print(f"{'run':>44} {'built-in':>9} {'MuJoCo':>8} {'ratio':>6} {'dev. built-in':>14} "
          f"{'dev. MuJoCo':>12}")
    for config in CONFIGS:
        built = load_config(ROOT / "configs" / config, SimulateConfig).build()
        mechanism = built["mechanism"]
        for run in built["runs"]:
            plan = run.plan
            if isinstance(plan, (PaperMethodRequest, PlanRequest)):
                plan = plan.resolve(mechanism)[0]
            case = SimulationCase(plan, run.plant or mechanism, model=mechanism,
                                  controller=run.controller, perturbation=run.perturbation,
                                  passive=run.passive, duration=run.duration,
                                  start_time=run.start_time, tolerance=built["tolerance"])
            engines["descriptor"].run(case)  # the compiled right-hand side in the cache
            timings = {}
            for name, engine in engines.items():
                started = time.perf_counter()
                result = engine.run(case)
                timings[name] = (time.perf_counter() - started, result.max_deviation)
            (t_d, d_d), (t_m, d_m) = timings["descriptor"], timings["mujoco"]
            label = f"{config.removesuffix('_mujoco.yaml')}: {run.name}"
            print(f"{label:>44} {t_d:8.2f}s {t_m:7.2f}s {t_m / t_d:6.2f} {d_d:14.4e} {d_m:12.4e}")


if __name__ == "__main__":
    main()
