"""`optsing study` on the embedded Dask cluster: 1 worker against 2, and a resume.

Run: ``.venv/bin/python benchmarks/bench_study.py [STUDY.yaml]`` (default
``configs/study_five_bar_torque_limit.yaml``: the 5R's minimum time for 20 torque limits).
In one run, each into a fresh folder: the study on 1 worker (the baseline), on 2 workers,
then the 2-worker study run again (every case kept: no cluster, no mechanism). Wall times
of the whole ``run_study`` call, cluster start-up included; the tables must agree.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from optsing.study import default_workers, run_study

from _timing import best, run_header

ROOT = Path(__file__).resolve().parents[1]


def _table(report) -> list[tuple]:
    return [tuple(v for k, v in row.items() if k != "wall_time") for row in report.rows]


def main() -> None:
    study = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "configs" / "study_five_bar_torque_limit.yaml"
    print(run_header(), f"{default_workers()} cores;", study.name)
    scratch = Path(tempfile.mkdtemp(prefix="optsing-bench-study-"))
    one_time, one = best(lambda: run_study(study, scratch / "one", workers=1))
    two_time, two = best(lambda: run_study(study, scratch / "two", workers=2))
    again_time, again = best(lambda: run_study(study, scratch / "two"))
    assert _table(one) == _table(two) == _table(again), "the tables differ"
    cases = len(one.rows)
    case_time = sum(row["wall_time"] for row in one.rows) / cases
    print(f"{cases} cases ({one.counts}); mean case wall time on 1 worker {case_time:.2f} s")
    print(f"{'run':<26} {'wall':>8} {'ratio':>8}")
    print(f"{'1 worker (baseline)':<26} {one_time:7.1f}s {1.0:8.2f}")
    print(f"{'2 workers':<26} {two_time:7.1f}s {one_time / two_time:7.2f}x faster")
    print(f"{'again: every case kept':<26} {again_time:7.1f}s {two_time / again_time:7.1f}x faster "
          f"than its first run (ran {again.ran})")


if __name__ == "__main__":
    main()
