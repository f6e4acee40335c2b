"""Running a study on Dask: the cases not yet done, on an embedded ``LocalCluster`` or on
any cluster by its scheduler's address; each finished case stored as it comes back."""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterator

from .. import progress
from ..errors import InputError, OptsingError
from ..output import replace_file, versions
from .folder import FINAL_STATUSES, StudyFolder, statistics, table_rows
from .spec import Case, StudySpec, load_study, prepare_cases, validate_cases
from .worker import run_case

__all__ = ["StudyReport", "StudyError", "run_study", "default_workers", "version_mismatches"]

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
def _sigint_ignored() -> Iterator[None]:
    """SIGINT ignored while worker processes start, so that they inherit it ignored: a
    Ctrl-C then stops the client (which cancels the cases), not each worker with its
    traceback. Only the main thread can do this (elsewhere: a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _client(scheduler: str | None, workers: int, dashboard: bool) -> Iterator[Any]:
    """A Dask client: on an embedded cluster of single-threaded worker processes, or on
    the scheduler at ``scheduler``."""
    from distributed import Client, LocalCluster

    quiet = not logging.getLogger().isEnabledFor(logging.INFO)  # Dask's news: with -v only
    if quiet:
        logging.getLogger("distributed").setLevel(logging.WARNING)
    if scheduler is None:
        with _sigint_ignored():
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   silence_logs=logging.ERROR if quiet else logging.INFO,
                                   dashboard_address=":8787" if dashboard else None)
        with cluster, Client(cluster) as client:
            yield client
        return
    try:
        client = Client(scheduler, timeout=CONNECT_TIMEOUT)
    except Exception as exc:  # unreachable, refused, a scheme Dask does not speak …
        cause = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise InputError(f"--scheduler {scheduler}: no Dask scheduler answered ({cause})") from None
    with client:
        try:
            client.wait_for_workers(1, timeout=CONNECT_TIMEOUT)
        except TimeoutError:
            raise StudyError(f"--scheduler {scheduler}: no worker joined within "
                             f"{CONNECT_TIMEOUT:g} s") from None
        yield client


def version_mismatches(found: dict) -> list[str]:
    """Packages whose version differs between the client and a worker, from
    ``Client.get_versions()``: ``["optsing (client 0.1.0, tcp://…: 0.2.0)", …]``."""
    client = found["client"]["packages"]
    mismatches = []
    for name in sorted(client):
        differing = {address: info["packages"].get(name) for address, info in found["workers"].items()
                     if info["packages"].get(name) != client[name]}
        if differing:
            shown = ", ".join(f"{address}: {version}" for address, version in sorted(differing.items()))
            mismatches.append(f"{name} (client {client[name]}, {shown})")
    return mismatches


def _check_versions(client) -> None:
    """Client and workers run the same software: Dask's own packages, and optsing's stack.

    (``get_versions(check=True)`` only warns, in today's Dask: the comparison is ours.)
    """
    mismatches = version_mismatches(client.get_versions(packages=CHECKED_PACKAGES))
    if mismatches:
        raise StudyError("the workers' software differs from the client's: " + "; ".join(mismatches))


def _attempts(dask_scheduler, key: str) -> int | None:
    """On the scheduler: how many times the task ran (1 + workers lost under it)."""
    task = dask_scheduler.tasks.get(key)
    return None if task is None else task.suspicious + 1


class _Table:
    """The study table as cases finish: kept in memory, written whole (at most every
    ``interval`` s while cases come in, and at the end)."""

    def __init__(self, spec: StudySpec, folder: StudyFolder, cases: list[Case],
                 interval: float = 1.0) -> None:
        self.spec, self.folder, self.cases, self.interval = spec, folder, cases, interval
        self.records = {c.id: r for c in cases if (r := folder.record(c.id)) is not None}
        self.results = {i: folder.result(i) for i in self.records}
        self.written = -float("inf")

    def add(self, record: dict) -> None:
        self.records[record["id"]] = record
        self.results[record["id"]] = self.folder.result(record["id"])

    def missing(self) -> dict[str, list[str]]:
        """Collected fields absent from an ok case's result: name → case ids."""
        return table_rows(self.cases, self.records, self.results, self.spec.collect)[2]

    def write(self, force: bool = True
              ) -> tuple[list[str], list[dict], dict[str, int], dict[str, list[str]]] | None:
        """Write the table (unless one was written less than ``interval`` s ago and not
        ``force``); its columns, rows, counts per status and :meth:`missing` fields."""
        if not force and time.monotonic() - self.written < self.interval:
            return None
        columns, rows, missing = table_rows(self.cases, self.records, self.results,
                                            self.spec.collect)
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
        self.written = time.monotonic()
        return columns, rows, counts, missing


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
        Run again the cases that failed (infeasible, rejected, over time).
    dashboard : bool
        Serve the embedded cluster's dashboard on port 8787.

    Raises
    ------
    ConfigError, InputError
        A bad study, a bad case, a collected field missing from a finished case, or a
        scheduler that does not answer: nothing is run, nothing written.
    StudyError
        Mismatched software on the workers; interrupted (Ctrl-C). Every case finished
        until then is kept.
    """
    try:
        return _run_study(study, out_dir, study_dir, scheduler, workers, retry_failed, dashboard)
    except KeyboardInterrupt:
        raise StudyError("interrupted: the cases finished until then are kept; run the study "
                         "again to go on") from None


def _run_study(study, out_dir, study_dir, scheduler, workers, retry_failed, dashboard) -> StudyReport:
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
    kept = ("ok",) if retry_failed else FINAL_STATUSES
    pending = [c for c in cases if table.records.get(c.id, {}).get("status") not in kept]
    for name, ids in table.missing().items():  # before anything runs
        raise InputError(f"collect.{name}: case {ids[0]}'s result has no field "
                         f"{spec.collect[name]!r}")
    if pending:
        validate_cases(spec, base, pending)
    ran = retried = lost = used_workers = 0
    if pending:
        asked = min(workers or default_workers(), len(pending)) if scheduler is None else 0
        with _client(scheduler, asked, dashboard) as client:
            _check_versions(client)
            used_workers = len(client.nthreads())
            table.write()
            ran, retried, lost = _run_pending(client, spec, folder, table, pending, used_workers)
    columns, rows, counts, missing = table.write()
    for name, ids in missing.items():
        log.warning("collect.%s: %d ok case(s) have no field %r in their result (case %s …); "
                    "fix the study and run it again: nothing runs again", name, len(ids),
                    spec.collect[name], ids[0])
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
                except KilledWorker:
                    lost += 1
                    log.warning("case %d (%s): its workers were lost too often; run the study "
                                "again to retry it", case.index, case.label())
                    continue
                except Exception as exc:  # on the worker, around the command: not the case's fault
                    lost += 1
                    log.warning("case %d (%s) not run: %s: %s", case.index, case.label(),
                                type(exc).__name__, str(exc).splitlines()[0] if str(exc) else "")
                    continue
                try:
                    attempts = client.run_on_scheduler(_attempts, key=future.key)
                except Exception:  # a scheduler without optsing: the count is unknown
                    attempts = None
                future.release()
                retried += bool(attempts and attempts > 1)
                table.add(folder.save(case, spec.command, outcome, attempts))
                table.write(force=False)
                ran += 1
                failed += outcome["status"] != "ok"
                bar.update(ok=ran - failed, failed=failed, running=min(workers, len(futures)))
    finally:
        for future in futures:  # interrupted (or failed): stop what still runs
            future.cancel()
    return ran, retried, lost


def _write_figure(folder: StudyFolder, spec: StudySpec, columns: list[str], rows: list[dict]) -> None:
    """``study.png``: the collected outputs against the axes (replaced atomically)."""
    from ..plots import save, study_figure

    outputs = columns[columns.index("status") + 1:columns.index("reason")]
    figure = study_figure([a.field for a in spec.axes], outputs, rows, spec.combine)
    if figure is None:
        return
    replace_file(folder.path / "study.png", lambda path: save(figure, path))
