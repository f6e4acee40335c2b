"""Running a study on Dask: the cases not yet done, on an embedded ``LocalCluster`` or on
any cluster by its scheduler's address; each finished case stored as it comes back."""

from __future__ import annotations

import contextlib
import logging
import os
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterator

from .. import progress
from ..errors import InputError, OptsingError
from ..output import versions
from .folder import StudyFolder, statistics, table_rows
from .spec import Case, StudySpec, load_study, prepare_cases, validate_cases
from .worker import run_case

__all__ = ["StudyReport", "StudyError", "run_study"]

log = logging.getLogger(__name__)

#: How long to wait for a scheduler given by address, and for its first worker (s).
CONNECT_TIMEOUT = 20.0
#: Packages that must be the same on the client and every worker, beyond Dask's own.
CHECKED_PACKAGES = ["optsing", "casadi", "toppra", "scipy", "pydantic"]


class StudyError(OptsingError):
    """The study could not be run to its end (workers lost, interrupted, mismatched)."""


@dataclass(frozen=True)
class StudyReport:
    """What a run of a study did, and the table it left in ``out_dir``."""

    out_dir: Path
    columns: list[str]
    rows: list[dict]
    counts: dict[str, int]
    ran: int          #: cases run now
    reused: int       #: cases found finished in ``out_dir``
    retried: int      #: cases Dask ran again after losing their worker
    lost: int         #: cases whose workers were lost more often than Dask allows
    workers: int
    elapsed: float    #: s

    @property
    def complete(self) -> bool:
        return self.counts.get("pending", 0) == 0 and self.lost == 0


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


@contextlib.contextmanager
def _client(scheduler: str | None, workers: int, dashboard: bool) -> Iterator[Any]:
    """A Dask client: on an embedded cluster of single-threaded worker processes, or on
    the scheduler at ``scheduler``."""
    from distributed import Client, LocalCluster

    if not logging.getLogger().isEnabledFor(logging.INFO):  # Dask's start-up news: with -v only
        logging.getLogger("distributed").setLevel(logging.WARNING)
    if scheduler is None:
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=":8787" if dashboard else None) as cluster, \
                Client(cluster) as client:
            yield client
        return
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise InputError(f"--scheduler {scheduler}: no Dask scheduler answered "
                         f"({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})") from None
    with client:
        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
        except TimeoutError:
            raise StudyError(f"--scheduler {scheduler}: no worker joined within "
                             f"{CONNECT_TIMEOUT:g} s") from None
        yield client


def _check_versions(client) -> None:
    """Client and workers run the same software (Dask's check, and optsing's own stack)."""
    try:
        client.get_versions(check=True, packages=CHECKED_PACKAGES)
    except ValueError as exc:
        rows = [line.split("|")[1].strip() for line in str(exc).splitlines()
                if line.startswith("|") and line.count("|") > 2]
        names = [name for name in rows[1:] if name] or ["see dask's get_versions"]
        raise StudyError("the workers' software differs from the client's: "
                         f"{', '.join(names)}") from None


def _attempts(dask_scheduler, key: str) -> int | None:
    """On the scheduler: how many times the task ran (1 + workers lost under it)."""
    task = dask_scheduler.tasks.get(key)
    return None if task is None else task.suspicious + 1


class _Table:
    """The study table as cases finish: kept in memory, written whole each time."""

    def __init__(self, spec: StudySpec, folder: StudyFolder, cases: list[Case]) -> None:
        self.spec, self.folder, self.cases = spec, folder, cases
        self.records = {c.id: r for c in cases if (r := folder.record(c.id)) is not None}
        self.results = {i: folder.result(i) for i in self.records}

    def add(self, record: dict) -> None:
        self.records[record["id"]] = record
        self.results[record["id"]] = self.folder.result(record["id"])

    def write(self) -> tuple[list[str], list[dict], dict[str, int]]:
        columns, rows, missing = table_rows(self.cases, self.records, self.results,
                                            self.spec.collect)
        for name, case_id in missing.items():
            raise InputError(f"collect.{name}: case {case_id}'s result has no field "
                             f"{self.spec.collect[name]!r}")
        counts: dict[str, int] = {}
        for row in rows:
            counts[row["status"]] = counts.get(row["status"], 0) + 1
        outputs = columns[columns.index("status") + 1:columns.index("reason")]
        self.folder.write_tables(columns, rows, {
            "command": self.spec.command, "axes": [a.field for a in self.spec.axes],
            "combine": self.spec.combine, "collect": dict(self.spec.collect),
            "counts": counts, "statistics": statistics(rows, outputs),
            "study": self.spec.model_dump(mode="json", exclude_none=True),
        })
        return columns, rows, counts


def run_study(study: str | os.PathLike | StudySpec, out_dir: str | os.PathLike, *,
              study_dir: str | os.PathLike | None = None, scheduler: str | None = None,
              workers: int | None = None, retry_failed: bool = False,
              dashboard: bool = False) -> StudyReport:
    """Run the cases of a study that are not done yet; return the whole table.

    Parameters
    ----------
    study : path or StudySpec
        The study file (or a spec, with ``study_dir`` the folder its base resolves from).
    out_dir : path
        New, empty, or an earlier run of this study (whose finished cases are kept).
    scheduler : str, optional
        A Dask scheduler's address (``tcp://host:8786``); by default an embedded
        ``LocalCluster`` of ``workers`` single-threaded processes (one per core).
    retry_failed : bool
        Run again the cases that failed (infeasible, rejected, over time, crashed).
    dashboard : bool
        Serve the embedded cluster's dashboard on port 8787.

    Raises
    ------
    ConfigError, InputError
        A bad study, a bad case or a scheduler that does not answer: nothing is run.
    StudyError
        Mismatched software on the workers; cases lost with their workers; interrupted.
        Every case finished until then is kept.
    """
    start = time.perf_counter()
    started = datetime.now(timezone.utc).isoformat(timespec="seconds")
    if isinstance(study, StudySpec):
        spec, base = study, Path(study_dir or ".")
    else:
        spec, base = load_study(study)
    if scheduler is not None and workers is not None:
        raise InputError("--workers: sizes the embedded cluster; a cluster at --scheduler has its own")
    if workers is not None and workers < 1:
        raise InputError(f"--workers: {workers}; give at least 1")
    folder = StudyFolder(out_dir)
    cases = prepare_cases(spec, base)
    table = _Table(spec, folder, cases)
    pending = [c for c in cases if c.id not in table.records
               or (retry_failed and table.records[c.id]["status"] != "ok")]
    if pending:
        validate_cases(spec, base, pending)
    table.write()  # a bad collect path in a finished case stops here, before any run
    ran = retried = lost = used_workers = 0
    if pending:
        used_workers = min(workers or default_workers(), len(pending)) if scheduler is None else 0
        with _client(scheduler, used_workers, dashboard) as client:
            _check_versions(client)
            used_workers = len(client.scheduler_info()["workers"])
            ran, retried, lost = _run_pending(client, spec, folder, table, pending, used_workers)
    columns, rows, counts = table.write()
    _write_figure(folder, spec, columns, rows)
    elapsed = time.perf_counter() - start
    report = StudyReport(folder.path, columns, rows, counts, ran, len(cases) - len(pending),
                         retried, lost, used_workers, elapsed)
    folder.append_run({"started": started, "elapsed": elapsed, "ran": ran, "reused": report.reused,
                       "retried": retried, "lost": lost,
                       "scheduler": (scheduler or "embedded") if pending else None,
                       "workers": used_workers, "counts": counts, "versions": versions()})
    return report


def _run_pending(client, spec: StudySpec, folder: StudyFolder, table: _Table,
                 pending: list[Case], workers: int) -> tuple[int, int, int]:
    """Submit the pending cases, store each as it finishes; (ran, retried, lost)."""
    from distributed import as_completed
    from distributed.client import FutureCancelledError
    from distributed.scheduler import KilledWorker

    futures = {client.submit(run_case, spec.command, case.config, case.files,
                             spec.case_time_limit, key=f"optsing-case-{case.id}-{os.urandom(4).hex()}",
                             pure=False): case for case in pending}
    ran = retried = lost = failed = 0
    try:
        with progress.task("study", total=len(pending), unit="case") as bar:
            for future in as_completed(futures):
                case = futures.pop(future)
                try:
                    outcome = future.result()
                except (KilledWorker, FutureCancelledError) as exc:
                    lost += 1
                    log.warning("case %d (%s) lost: %s", case.index, case.label(), exc)
                    continue
                try:
                    attempts = client.run_on_scheduler(_attempts, key=future.key)
                except Exception:  # a scheduler without optsing: the count is unknown
                    attempts = None
                future.release()
                retried += bool(attempts and attempts > 1)
                table.add(folder.save(case, spec.command, outcome, attempts))
                table.write()
                ran += 1
                failed += outcome["status"] != "ok"
                bar.update(ok=ran - failed, failed=failed,
                           running=min(workers, len(futures)))
    except KeyboardInterrupt:
        for future in futures:
            future.cancel()
        done = sum(1 for case in table.cases if case.id in table.records)
        raise StudyError(f"interrupted: {done} of {len(table.cases)} cases done and kept; "
                         "run the study again to go on") from None
    return ran, retried, lost


def _write_figure(folder: StudyFolder, spec: StudySpec, columns: list[str], rows: list[dict]) -> None:
    """``study.png``: the collected outputs against the axes (replaced atomically)."""
    from ..plots import save, study_figure

    outputs = columns[columns.index("status") + 1:columns.index("reason")]
    figure = study_figure([a.field for a in spec.axes], outputs, rows, spec.combine)
    if figure is None:
        return
    staged = folder.path / ".study.png.new.png"
    save(figure, staged)
    os.replace(staged, folder.path / "study.png")
