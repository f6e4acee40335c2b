"""Robust plans against nominal ones: the 5R's trade-off curve and both Monte Carlos.

Run: ``.venv/bin/python benchmarks/bench_robust.py [--skip-monte-carlo]``. In one run:

1. The 5R on the paper's line, minimum time, a payload of 0–0.5 kg at C
   (``configs/five_bar_robust.yaml``): the nominal plan (the baseline) and robust plans
   for several margins ρ*, each certified, with its duration against the nominal's and
   the margin its robust certificate finds.
2. The shipped Monte Carlos (``configs/study_five_bar_robust_monte_carlo.yaml``, 100
   payloads; ``configs/study_paminsa_robust_monte_carlo.yaml``, 100 errors of m7): the
   four plans they read are solved first into a scratch folder laid out like the repo,
   then each study runs on the embedded cluster; the success rates of the robust and the
   nominal plan of the same objective, and their durations.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

import yaml

from _timing import run_header

ROOT = Path(__file__).resolve().parents[1]


def trade_off() -> None:
    from optsing.api import solve
    from optsing.config import SolveConfig, load_config
    from optsing.ocp import RobustCrossings

    built = load_config(ROOT / "configs" / "five_bar_robust.yaml", SolveConfig).build()
    built["workspace"] = None
    box = built["uncertainty"]
    print(f"{'rho*':>8} {'duration':>10} {'vs nominal':>10} {'margin':>10} {'worst peak':>16} "
          f"{'robust':>7} {'wall':>7}")
    base = None
    for rho in (None, 0.1, 0.25, 0.5, 1.0, 2.0):
        options = {k: v for k, v in built["ocp_options"].items() if k != "robust"}
        if rho is not None:
            options["robust"] = RobustCrossings(box, margin=rho)
        started = time.perf_counter()
        report = solve(**{**built, "ocp_options": options})
        wall = time.perf_counter() - started
        if not report.success:
            print(f"{rho!s:>8} failed: {report.reason}")
            continue
        robust = report.robustness
        duration = report.summary["duration"]
        base = base or duration
        peak = ", ".join(f"{r:.4f}" for r in robust.worst_peak_ratio)
        print(f"{'none' if rho is None else rho:>8} {duration:10.4f} {duration / base:9.3f}x "
              f"{robust.margin:10.4g} {peak:>16} {str(robust.robust):>7} {wall:6.1f}s")


def monte_carlo() -> None:
    from optsing.cli import main as cli
    from optsing.study import run_study

    scratch = Path(tempfile.mkdtemp(prefix="optsing-bench-robust-"))
    (scratch / "configs").mkdir()
    for config in (ROOT / "configs").glob("*robust*.yaml"):
        shutil.copy(config, scratch / "configs" / config.name)
    for study, plans in (("study_five_bar_robust_monte_carlo", ("five_bar_robust_free_path",
                                                                "five_bar_robust_free_path_nominal")),
                         ("study_paminsa_robust_monte_carlo", ("paminsa_robust_m7",
                                                               "paminsa_robust_m7_nominal"))):
        durations = {}
        for plan in plans:
            out = scratch / "results" / plan
            started = time.perf_counter()
            assert cli(["solve", str(scratch / "configs" / f"{plan}.yaml"), "--out", str(out)]) == 0
            result = json.loads((out / "result.json").read_text())
            durations[plan] = result["duration"]
            print(f"{plan}: {result['duration']:.6g} s, margin {result['robustness']['margin']:.4g}, "
                  f"robust {result['robustness']['robust']} ({time.perf_counter() - started:.1f} s)")
        started = time.perf_counter()
        report = run_study(scratch / "configs" / f"{study}.yaml", scratch / study)
        summary = json.loads((scratch / study / "study.json").read_text())
        stats = summary["statistics"]
        robust, nominal = (stats[f"{k}_success"]["true_fraction"] for k in ("robust", "nominal"))
        deviation = {k: stats[f"{k}_deviation"]["max"] * 1e3 for k in ("robust", "nominal")}
        spec = yaml.safe_load((scratch / "configs" / f"{study}.yaml").read_text())
        count = spec["axes"][0]["samples"]["count"]
        print(f"{study}: {count} runs each ({report.counts}, {time.perf_counter() - started:.0f} s): "
              f"robust {robust:.0%} (worst deviation {deviation['robust']:.3g} mm), nominal "
              f"{nominal:.0%} ({deviation['nominal']:.3g} mm); robust/nominal duration "
              f"{durations[plans[0]] / durations[plans[1]]:.3f}")


def main() -> None:
    print(run_header())
    trade_off()
    if "--skip-monte-carlo" not in sys.argv:
        monte_carlo()


if __name__ == "__main__":
    main()
