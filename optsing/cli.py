"""The ``optsing`` command line: argument parsing only, each subcommand one API call.

Exit codes (DESIGN.md §6): 0 on success; 2 on bad input (config, arguments, a pose
out of reach, a Type-1 singularity on the path), with one line on stderr and
nothing written; 1 when a job fails for another reason that optsing names.
"""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Sequence

from . import api, compiled, progress
from .config import (
    AnalyzeConfig,
    InverseDynamicsConfig,
    RetimeConfig,
    SimulateConfig,
    SolveConfig,
    load_config,
    registered_mechanisms,
)
from .errors import InputError, OptsingError

__all__ = ["main"]

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


class _BadArguments(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, not usage + traceback
        raise _BadArguments(message)


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="optsing", description=__doc__.splitlines()[0])
    parser.add_argument("-v", "--verbose", action="store_true", help="log progress to stderr")
    parser.add_argument("-q", "--quiet", action="store_true",
                        help="no progress bars (they are drawn only when stderr is a terminal)")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    jobs = [
        ("analyze", "certify time laws on a path: crossings, bounded torques, verdicts",
         "five_bar_paper.yaml", _analyze),
        ("solve", "optimal time law along a path through the singularity, certified",
         "five_bar_min_time.yaml", _solve),
        ("retime", "re-time a path to drive limits with toppra, through the singularity",
         "five_bar_retime.yaml", _retime),
        ("simulate", "forward-simulate planned motions through the singularity (ADAMS' role)",
         "five_bar_simulate.yaml", _simulate),
        ("inverse-dynamics", "joint motion and torques of time laws on a path (no certificate)",
         "five_bar_inverse_dynamics.yaml", _inverse_dynamics),
    ]
    for name, help_text, example, run in jobs:
        job = sub.add_parser(name, help=help_text)
        job.add_argument("config", help=f"YAML config (see configs/{example})")
        job.add_argument("--out", required=True, help="output folder")
        job.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                         help="no progress bars")
        job.set_defaults(run=run)

    study = sub.add_parser("study", help="run a command over many cases on Dask: sweeps, grids, "
                           "Monte Carlo (resumable)")
    study.add_argument("study", help="study YAML (see configs/study_five_bar_torque_limit.yaml)")
    study.add_argument("--out", required=True, help="output folder (an earlier run is resumed)")
    study.add_argument("--scheduler", help="a Dask scheduler's address (default: an embedded "
                       "local cluster)")
    study.add_argument("--workers", type=int, help="worker processes of the embedded cluster "
                       "(default: one per core)")
    study.add_argument("--retry-failed", action="store_true",
                       help="run again the cases that failed (infeasible, rejected, over time)")
    study.add_argument("--dashboard", action="store_true",
                       help="serve the embedded cluster's Dask dashboard on port 8787")
    study.add_argument("-q", "--quiet", action="store_true", default=argparse.SUPPRESS,
                       help="no progress bars")
    study.set_defaults(run=_study)

    mech = sub.add_parser("mechanisms", help="list the registered mechanisms")
    mech.set_defaults(run=_mechanisms)
    cache = sub.add_parser("clear-cache", help="remove the compiled functions (ocp.compile)")
    cache.set_defaults(run=_clear_cache)
    return parser


def _job(args: argparse.Namespace, model, job):
    """Check --out, read the config into ``model``, run the one API call ``job``."""
    api.check_output_folder(args.out)
    config = load_config(args.config, model)
    return job(**config.build(), out_dir=args.out)


def _listed(values, spec: str = ".4g") -> str:
    """Numbers for a printed line: ``a, b, c``."""
    return ", ".join(f"{v:{spec}}" for v in values)


def _print_robustness(robustness: dict | None, indent: str = "") -> None:
    """The worst case over the config's box of model errors, in a few lines."""
    if robustness is None:
        return
    box = ", ".join(p["label"] for p in robustness["parameters"])
    margin = robustness["margin"]
    shown = ("none (no torque limit, or no crossing depends on the box)" if margin is None
             else f"{margin:.3g} (insensitive)" if margin > 1e6 else f"{margin:.3g}")
    ratio = robustness["worst_peak_ratio"]
    peak = "" if ratio is None else f", worst-case peak |tau|/tau_max [{_listed(ratio, '.3f')}]"
    print(f"{indent}over the box ({box}): margin {shown} at delta = "
          f"{robustness['controller_period'] * 1e3:g} ms{peak}: "
          f"{'robust' if robustness['robust'] else 'not robust'}")
    for c in robustness["crossings"]:
        sens = ", ".join(f"{name} {value:.3e}" for name, value in c["sensitivity"].items())
        print(f"{indent}  crossing at t = {c['t']:.4g} s: d residual/d parameter: {sens}; worst "
              f"residual {c['worst_residual']:.3e}, worst k [{_listed(c['worst_singular_coefficient'], '.3e')}]")


def _inverse_dynamics(args: argparse.Namespace) -> int:
    report = _job(args, InverseDynamicsConfig, api.inverse_dynamics)
    for entry in report.summary["trajectories"]:
        peaks = _listed(entry["grid_peak_torque"])
        print(f"{entry['name']:>24}: {entry['duration']:.3g} s, grid peak |tau| = [{peaks}]")
    print(f"wrote {args.out}")
    return EXIT_OK


def _analyze(args: argparse.Namespace) -> int:
    report = _job(args, AnalyzeConfig, api.analyze)
    print(f"{'law':>24}  {'duration':>8}  {'verdict':<15}  {'peak |tau|':<22}  {'k (max)':>9}  residual")
    for entry in report.summary["trajectories"]:
        if entry["verdict"] == "out_of_reach":
            spans = ", ".join(f"{name} from {lo:.4g} to {hi:.4g}" for name, (lo, hi)
                              in entry["coordinate_range"].items() if hi > lo)
            print(f"{entry['name']:>24}  {entry['duration']:8.3g}  out_of_reach     "
                  f"leaves the reachable set ({spans})")
            continue
        peaks = _listed(entry["peak_torque"])
        ks = [max(c["singular_coefficient"]) for c in entry["crossings"]]
        residuals = [c["residual"] for c in entry["crossings"]]
        k = f"{max(ks):.2e}" if ks else "-"
        r = _listed(residuals, ".2e") or "-"
        print(f"{entry['name']:>24}  {entry['duration']:8.3g}  {entry['verdict']:<15}  "
              f"[{peaks}]{'':<{max(0, 20 - len(peaks))}}  {k:>9}  {r}")
        for name, check in entry["limits"].items():
            if check["exceeded"] and check["overshoot_span"]:
                lo, hi = check["overshoot_span"]
                print(f"{'':>26}{name} exceeded from t = {lo:.4g} to {hi:.4g} s")
        for note in entry["notes"]:
            print(f"{'':>26}note: {note}")
        _print_robustness(entry.get("robustness"), " " * 26)
    print(f"wrote {args.out}")
    return EXIT_OK


def _solve(args: argparse.Namespace) -> int:
    api.check_output_folder(args.out)
    config = load_config(args.config, SolveConfig)
    report = config.job()(**config.build(), out_dir=args.out)
    summary = report.summary
    if not report.success:
        print(f"optsing: failed: {report.reason}", file=sys.stderr)
        return EXIT_FAILED
    cert = summary["certificate"]
    peaks = _listed(cert["peak_torque"])
    print(f"{report.reason}: duration {summary['duration']:.6g} s, objective "
          f"{summary['objective']:.6g}, peak |tau| [{peaks}], IPOPT {summary['ipopt_status']} in "
          f"{summary['iterations']} iterations, build {summary['build_time']:.3f} s + solve "
          f"{summary['solve_time']:.3f} s")
    _print_robustness(summary.get("robustness"))
    print(f"wrote {args.out}")
    return EXIT_OK


def _retime(args: argparse.Namespace) -> int:
    report = _job(args, RetimeConfig, api.retime)
    summary = report.summary
    if not report.success:
        print(f"optsing: failed: {report.reason}", file=sys.stderr)
        return EXIT_FAILED
    peaks = _listed(summary["certificate"]["peak_torque"])
    print(f"{report.reason}: duration {summary['duration']:.6g} s on {summary['grid_points']} "
          f"grid points, peak |tau| [{peaks}], coefficients {summary['coefficient_time'] * 1e3:.1f} ms "
          f"+ toppra {summary['solve_time'] * 1e3:.1f} ms")
    print(f"wrote {args.out}")
    return EXIT_OK


def _simulate(args: argparse.Namespace) -> int:
    report = _job(args, SimulateConfig, api.simulate)
    print(f"{'run':>28}  {'max deviation':>14}  {'final mode':>10}  {'drift':>8}  verdict")
    for run in report.summary["runs"]:
        verdict = {True: "success", False: "failure", None: "-"}[run["success"]]
        if run["energy_error"] is not None:
            verdict = f"passive, energy error {run['energy_error']:.1e}"
        print(f"{run['name']:>28}  {run['max_deviation'] * 1e3:11.4g} mm  "
              f"{run['final_assembly_mode']:>10}  {run['constraint_drift']:8.1e}  {verdict}")
    print(f"wrote {args.out}")
    return EXIT_OK


def _study(args: argparse.Namespace) -> int:
    from .study import run_study  # Dask is imported only for a study

    report = run_study(args.study, args.out, scheduler=args.scheduler, workers=args.workers,
                       retry_failed=args.retry_failed, dashboard=args.dashboard)
    counts = ", ".join(f"{n} {status}" for status, n in report.counts.items())
    retried = f", {report.retried} retried after a lost worker" if report.retried else ""
    ran = (f"{report.ran} run now on {report.workers} worker(s), " if report.ran else "")
    print(f"{len(report.rows)} cases: {counts} ({ran}{report.reused} kept from earlier{retried}) "
          f"in {report.elapsed:.1f} s")
    print(f"wrote {args.out}")
    if report.lost:
        print(f"optsing: failed: {report.lost} case(s) lost with their workers; run the study "
              "again to run them", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def _clear_cache(args: argparse.Namespace) -> int:
    removed = compiled.clear()
    print(f"removed {removed} compiled function(s) from {compiled.cache_folder()}")
    return EXIT_OK


def _mechanisms(args: argparse.Namespace) -> int:
    for name, entry in sorted(registered_mechanisms().items()):
        print(f"{name}: {entry.value}")
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    try:
        args = _parser().parse_args(argv)
    except _BadArguments as exc:
        print(f"optsing: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    # Warnings (no C compiler, a damaged cache entry …) are one line each on stderr.
    logging.basicConfig(level=logging.INFO if args.verbose else logging.WARNING,
                        format="%(name)s: %(message)s" if args.verbose else "optsing: %(message)s")
    try:
        with progress.quiet(args.quiet):
            return args.run(args)
    except InputError as exc:
        print(f"optsing: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OptsingError as exc:
        print(f"optsing: failed: {exc}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
